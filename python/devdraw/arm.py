"""NAO's 2-DOF drawing arm and the pen tablet of paper 1 (Python face of the ``planar_arm`` crate).

Geometry (details in the crate docs of ``planar_arm``): ShoulderPitch and ElbowYaw are held at 0,
so ShoulderRoll and ElbowRoll turn about parallel vertical axes and the arm is a planar 2R arm in
a horizontal plane, where the tablet lies. All positions are metres in the **tablet frame**:
x forward (away from the robot), y to the robot's left, origin at the centre of the tablet's
active area; joint angles are radians, ordered (ShoulderRoll, ElbowRoll). The left arm is the
mirror image of the right through y = 0: ``left.forward(-q) == right.forward(q) * (1, -1)``.

Reach: each arm reaches only part of the default 147.2 × 92 mm tablet (placed with its centre
160 mm in front of the shoulders, on the midline): 50.5 % for either arm, 19.8 % for both, 81.2 %
for at least one. Use :meth:`NaoArm.reachable` before asking an arm to draw somewhere.

The motor model (:class:`MotorModel`) follows one joint target per frame with a velocity limit,
a first-order lag, Gaussian noise, and extra roughness (joint jitter and pen bounce that loses
tablet contact) when ShoulderRoll moves away from the body, as paper 1 observed.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from devdraw import _core
from devdraw._checks import check_memory, integer, real_array
from devdraw._core import MotorModelCore
from devdraw.errors import ConfigError, NonFiniteError, ShapeError

__all__ = [
    "DEFAULT_TABLET_CENTRE",
    "ArmFrame",
    "ArmRun",
    "Execution",
    "MotorModel",
    "NaoArm",
    "PenTablet",
]

#: Where the tablet's active-area centre lies in the torso frame (x forward, y left), metres.
DEFAULT_TABLET_CENTRE: tuple[float, float] = (
    float(_core.DEFAULT_TABLET_CENTRE[0]),
    float(_core.DEFAULT_TABLET_CENTRE[1]),
)

_MOTOR_DEFAULTS: dict[str, float] = _core.motor_model_defaults()
_MAX_SAMPLES = 10_000
"""The finest grid :meth:`NaoArm.reach_fraction` samples (10⁸ points: about a minute and a half)."""
_MAX_COUNTS = 2.0**53
"""The most reading counts across a tablet: whole numbers of counts stay exact in float64."""
_BYTES_PER_POINT = 64
"""What the core needs per point of an (N, 2) call: the input copy and its output (at most a 2 × 2 Jacobian)."""
_TABLET_DEFAULTS: dict[str, float] = _core.pen_tablet_defaults()


def _points(x: npt.ArrayLike, name: str) -> tuple[np.ndarray, tuple[int, ...]]:
    """``x`` as a contiguous (N, 2) float64 array, and its leading shape (...)."""
    a = real_array(x, name)
    if a.ndim < 1 or a.shape[-1] != 2:
        raise ShapeError(f"{name} must have shape (..., 2), got {a.shape}")
    check_memory(f"{a.size // 2} points", a.size // 2 * _BYTES_PER_POINT)
    return np.ascontiguousarray(a.reshape(-1, 2)), a.shape[:-1]


def _pair(x: Any, name: str) -> tuple[float, float]:
    a = real_array(x, name)
    if a.shape != (2,):
        raise ShapeError(f"{name} must be a pair of numbers, got shape {a.shape}")
    return (float(a[0]), float(a[1]))


def _number(x: Any, name: str) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number, got {x!r}") from None


def _check_type(x: Any, cls: type, name: str) -> Any:
    if not isinstance(x, cls):
        raise ConfigError(f"{name} must be a {cls.__name__}, got {type(x).__name__}")
    return x


def _settings(cls: type, d: Mapping[str, Any], names: tuple[str, ...]) -> dict[str, Any]:
    unknown = set(d) - set(names)
    if unknown:
        raise ConfigError(f"unknown {cls.__name__} settings {sorted(unknown)}; known: {list(names)}")
    return dict(d)


@dataclass(frozen=True)
class MotorModel:
    """How NAO's roll joints follow a joint-target trajectory, one target per frame.

    Per frame (dt = 1/fps): the target is clipped into the joint limits; the smooth step is
    ``(target − q)·(1 − exp(−dt/lag))``, limited to ``±max_speed·dt`` per joint; with
    ``s = min(1, v_out/roughness_speed)`` (``v_out`` ≥ 0 the ShoulderRoll speed away from the body:
    decreasing for the right arm, increasing for the left) each joint gets Gaussian noise of sd
    ``sqrt(noise_sd² + (s·outward_roughness_sd)²)``; the noisy step is limited to
    ``±max_speed·dt`` again and the joints clipped into the limits. The pen tip's height above
    the tablet is ``|N(0, sqrt(lift_sd² + (s·outward_lift_sd)²))|``; above the tablet's
    ``proximity_height`` there is no reading, so fast outward strokes come out dotted.

    Attributes:
        fps: frames per second of targets and readings, Hz (paper 1: 30).
        max_speed: per-joint speed limit, rad/s (75 % of NAO's 7.19 rad/s no-load speed).
        lag: first-order lag time constant, s (0 = none).
        noise_sd: joint noise per frame at rest or moving inward, rad.
        outward_roughness_sd: extra joint noise per frame at full outward roughness, rad.
        roughness_speed: outward ShoulderRoll speed at which roughness is full, rad/s.
        lift_sd: pen bounce above the surface at rest or moving inward, m.
        outward_lift_sd: extra pen bounce at full outward roughness, m.
    """

    fps: float = _MOTOR_DEFAULTS["fps"]
    max_speed: float = _MOTOR_DEFAULTS["max_speed"]
    lag: float = _MOTOR_DEFAULTS["lag"]
    noise_sd: float = _MOTOR_DEFAULTS["noise_sd"]
    outward_roughness_sd: float = _MOTOR_DEFAULTS["outward_roughness_sd"]
    roughness_speed: float = _MOTOR_DEFAULTS["roughness_speed"]
    lift_sd: float = _MOTOR_DEFAULTS["lift_sd"]
    outward_lift_sd: float = _MOTOR_DEFAULTS["outward_lift_sd"]

    def __post_init__(self) -> None:
        _ = self._core  # built now, so that bad settings raise here

    @functools.cached_property
    def _core(self) -> MotorModelCore:
        """The validated core model (not a dataclass field: ``asdict`` and ``==`` ignore it)."""
        return MotorModelCore(*self._values())

    @classmethod
    def _names(cls) -> tuple[str, ...]:
        """The settings, in the core constructor's order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def _values(self) -> tuple[float, ...]:
        return tuple(_number(getattr(self, name), name) for name in self._names())

    def noiseless(self) -> MotorModel:
        """This model without noise, roughness or pen bounce (its deterministic part)."""
        return dataclasses.replace(self, noise_sd=0.0, outward_roughness_sd=0.0, lift_sd=0.0, outward_lift_sd=0.0)

    def to_dict(self) -> dict[str, float]:
        """The settings as a plain JSON-able dict."""
        return dict(zip(self._names(), self._values(), strict=True))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> MotorModel:
        """The model :meth:`to_dict` described; missing keys take the defaults."""
        return cls(**_settings(cls, d, cls._names()))


class PenTablet:
    """A pen tablet in the drawing plane, its active area centred on the tablet frame's origin.

    The active area spans x ∈ [−height/2, height/2] (forward) and y ∈ [−width/2, width/2] (to the
    robot's left): the robot faces the long edge. A reading exists only when the pen is in
    proximity: at most ``proximity_height`` above the surface and over the active area. Readings
    are quantised to whole counts of ``resolution`` from the corner (x_min, y_min).

    Args (keyword-only, metres): width (along y, default 0.1472), height (along x, default
    0.092), resolution (default 1e-5, 0.01 mm counts), proximity_height (default 0.005).
    Raises ConfigError for non-positive or non-finite settings.
    """

    _NAMES = ("width", "height", "resolution", "proximity_height")

    def __init__(
        self,
        *,
        width: float = _TABLET_DEFAULTS["width"],
        height: float = _TABLET_DEFAULTS["height"],
        resolution: float = _TABLET_DEFAULTS["resolution"],
        proximity_height: float = _TABLET_DEFAULTS["proximity_height"],
    ) -> None:
        self.width = _number(width, "width")
        self.height = _number(height, "height")
        self.resolution = _number(resolution, "resolution")
        self.proximity_height = _number(proximity_height, "proximity_height")
        self._core = _core.PenTabletCore(self.width, self.height, self.resolution, self.proximity_height)
        counts = max(self.width, self.height) / self.resolution
        if not counts <= _MAX_COUNTS:  # also inf: the readings would be infinite
            raise ConfigError(
                f"tablet resolution {self.resolution:g} m gives {counts:.3g} counts across "
                f"{max(self.width, self.height):g} m; at most 2**53 keep readings exact"
            )

    @classmethod
    def default(cls) -> PenTablet:
        """The 147.2 × 92 mm tablet with 0.01 mm counts and 5 mm proximity height."""
        return cls()

    @property
    def x_range(self) -> tuple[float, float]:
        """(x_min, x_max) of the active area, metres."""
        return self._core.x_range

    @property
    def y_range(self) -> tuple[float, float]:
        """(y_min, y_max) of the active area, metres."""
        return self._core.y_range

    @property
    def corners(self) -> np.ndarray:
        """(4, 2) corners of the active area, anticlockwise from (x_min, y_min), metres."""
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])

    @property
    def area(self) -> float:
        """Active area, m²."""
        return self.width * self.height

    def contains(self, p: npt.ArrayLike) -> np.ndarray:
        """Whether each point of ``p`` (..., 2), metres, lies over the active area → bool (...)."""
        flat, lead = _points(p, "p")
        return self._core.contains(flat).reshape(lead)

    def read(self, pen: npt.ArrayLike, *, height: npt.ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The tablet's readings of pen tips at ``pen`` (..., 2), metres.

        ``height`` (...) or one number for all is the pen tip's height above the surface in metres
        (default 0: on the surface). Returns (reading (..., 2) quantised, NaN where there is none; in_proximity
        (...) bool). Raises ShapeError, NonFiniteError.
        """
        flat, lead = _points(pen, "pen")
        if height is None:
            lift = np.empty(0)
        else:
            h = real_array(height, "height")
            if h.shape not in ((), lead):
                raise ShapeError(f"height must be a number or have shape {lead}, got {h.shape}")
            if not np.all(np.isfinite(h)):
                raise NonFiniteError("height holds NaN or infinity")
            lift = np.ascontiguousarray(np.broadcast_to(h, lead)).reshape(-1)
        reading, near = self._core.read(flat, lift)
        return reading.reshape(lead + (2,)), near.reshape(lead)

    def to_dict(self) -> dict[str, float]:
        """The settings as a plain JSON-able dict."""
        return {name: getattr(self, name) for name in self._NAMES}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PenTablet:
        """The tablet :meth:`to_dict` described; missing keys take the defaults."""
        return cls(**_settings(cls, d, cls._NAMES))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.to_dict().items())
        return f"PenTablet({args})"


@dataclass(frozen=True)
class Execution:
    """What :meth:`NaoArm.execute` produced, one row per frame (T frames).

    Attributes:
        joints: (T, 2) actual (ShoulderRoll, ElbowRoll), radians.
        pen: (T, 2) true pen tip position in the tablet frame, metres.
        reading: (T, 2) the tablet's quantised reading, NaN where there is none.
        in_proximity: (T,) bool, whether the tablet sensed the pen (NaN reading exactly where False).
        pen_height: (T,) pen tip height above the tablet surface, metres.
    """

    joints: np.ndarray
    pen: np.ndarray
    reading: np.ndarray
    in_proximity: np.ndarray
    pen_height: np.ndarray

    def __len__(self) -> int:
        return int(self.joints.shape[0])


@dataclass(frozen=True)
class ArmFrame:
    """One frame of an :class:`ArmRun`: ``joints`` (2,) radians, ``pen`` (2,) the true pen tip
    (m, tablet frame), ``pen_height`` (m), ``reading`` (2,) the tablet's (NaN when none),
    ``in_proximity``."""

    joints: np.ndarray
    pen: np.ndarray
    pen_height: float
    reading: np.ndarray
    in_proximity: bool


def _frame(t: tuple[Any, ...]) -> ArmFrame:
    joints, pen, height, reading, near = t
    return ArmFrame(np.array(joints), np.array(pen), float(height), np.array(reading), bool(near))


class ArmRun:
    """The arm driven one joint target a frame (:meth:`NaoArm.run`): ``first`` is frame 0 (the
    start pose), each :meth:`step` sends a target and returns the next frame. The same physics as
    :meth:`NaoArm.execute`, which is a loop over it: the same seed gives the same frames."""

    def __init__(self, core: Any) -> None:
        self._core = core
        self.first = _frame(core.first())

    def step(self, target: npt.ArrayLike) -> ArmFrame:
        """Sends the joint target (2,) radians (clipped into the limits) for one frame."""
        return _frame(self._core.step(_pair(target, "target")))

    @property
    def n_steps(self) -> int:
        """Targets sent so far."""
        return int(self._core.n_steps)


class NaoArm:
    """One NAO arm with a pen, as a planar 2R arm (ShoulderRoll, ElbowRoll).

    Args:
        side: "right" or "left" (anything else raises ConfigError).
        pen_offset: (keyword) pen tip offset from the hand frame, metres: (along the forearm,
            sideways towards the body's midline when the arm points forward). The same offset on
            both arms gives mirror images.
        tablet_centre: (keyword) the tablet's active-area centre in the torso frame (x forward,
            y left), metres; default :data:`DEFAULT_TABLET_CENTRE` = (0.160, 0.0).
    """

    def __init__(
        self,
        side: str = "right",
        *,
        pen_offset: tuple[float, float] = (0.0, 0.0),
        tablet_centre: tuple[float, float] = DEFAULT_TABLET_CENTRE,
    ) -> None:
        if not isinstance(side, str):
            raise ConfigError(f'side must be "right" or "left", got {side!r}')
        self._core = _core.NaoArmCore(side, _pair(pen_offset, "pen_offset"), _pair(tablet_centre, "tablet_centre"))

    @property
    def side(self) -> str:
        """ "right" or "left"."""
        return self._core.side

    @property
    def joint_names(self) -> tuple[str, str]:
        """Aldebaran's joint names, e.g. ("RShoulderRoll", "RElbowRoll")."""
        shoulder, elbow = self._core.joint_names
        return (shoulder, elbow)

    @property
    def limits(self) -> np.ndarray:
        """(2, 2) joint limits, radians: rows (ShoulderRoll, ElbowRoll), columns (min, max)."""
        return np.array(self._core.limits, dtype=np.float64)

    @property
    def pen_offset(self) -> tuple[float, float]:
        """Pen tip offset from the hand frame (along the forearm, towards the midline), metres."""
        return _pair(self._core.pen_offset, "pen_offset")

    @property
    def tablet_centre(self) -> tuple[float, float]:
        """The tablet's active-area centre in the torso frame, metres."""
        return _pair(self._core.tablet_centre, "tablet_centre")

    @property
    def shoulder(self) -> np.ndarray:
        """(2,) shoulder joint centre in the tablet frame, metres."""
        return np.array(self._core.shoulder, dtype=np.float64)

    @property
    def reach(self) -> tuple[float, float]:
        """(nearest, farthest) shoulder–pen distance the links allow, ignoring limits, metres."""
        return self._core.reach

    def forward(self, q: npt.ArrayLike) -> np.ndarray:
        """Forward kinematics: joints ``q`` (..., 2), radians → pen tips (..., 2), metres."""
        flat, lead = _points(q, "q")
        return self._core.forward(flat).reshape(lead + (2,))

    def elbow(self, q: npt.ArrayLike) -> np.ndarray:
        """Elbow joint centres at joints ``q`` (..., 2), radians → (..., 2), metres."""
        flat, lead = _points(q, "q")
        return self._core.elbow(flat).reshape(lead + (2,))

    def inverse(self, p: npt.ArrayLike) -> np.ndarray:
        """Inverse kinematics: pen tips ``p`` (..., 2), metres → joints (..., 2), radians.

        Picks the elbow branch the joint limits allow. Raises UnreachableError (a ValueError)
        naming the first point out of reach or outside the limits, NonFiniteError for NaN.
        """
        flat, lead = _points(p, "p")
        return self._core.inverse(flat).reshape(lead + (2,))

    def jacobian(self, q: npt.ArrayLike) -> np.ndarray:
        """∂pen/∂q at ``q`` (..., 2) → (..., 2, 2), m/rad; ``J[..., i, j] = ∂p_i/∂q_j``."""
        flat, lead = _points(q, "q")
        return self._core.jacobian(flat).reshape(lead + (2, 2))

    def within_limits(self, q: npt.ArrayLike) -> np.ndarray:
        """Whether both joints of each ``q`` (..., 2) are within limits (edges included).

        Returns bool (...).
        """
        flat, lead = _points(q, "q")
        return self._core.within_limits(flat).reshape(lead)

    def clip(self, q: npt.ArrayLike) -> np.ndarray:
        """``q`` (..., 2) with each joint clipped into its limits, radians."""
        flat, lead = _points(q, "q")
        return self._core.clip(flat).reshape(lead + (2,))

    def reachable(self, p: npt.ArrayLike) -> np.ndarray:
        """Whether some joints within limits put the pen at each ``p`` (..., 2) → bool (...)."""
        flat, lead = _points(p, "p")
        return self._core.reachable(flat).reshape(lead)

    def reach_fraction(self, tablet: PenTablet | None = None, *, samples: int = 200) -> float:
        """Fraction of ``tablet``'s active area (default tablet) the pen reaches within limits,
        on a ``samples`` × ``samples`` grid of cell centres."""
        tablet = PenTablet.default() if tablet is None else _check_type(tablet, PenTablet, "tablet")
        n = integer(samples, "samples", low=1, high=_MAX_SAMPLES)
        return float(self._core.reach_fraction(tablet._core, n))

    def execute(
        self,
        targets: npt.ArrayLike,
        *,
        motor: MotorModel | None = None,
        tablet: PenTablet | None = None,
        seed: int = 0,
        start: npt.ArrayLike | None = None,
    ) -> Execution:
        """Drives the arm through joint targets and reads the pen on the tablet.

        Args:
            targets: (T, 2) joint targets, radians, one per frame at ``motor.fps``; targets
                outside the joint limits are clipped by the motor.
            motor: the motor model (default :class:`MotorModel()`).
            tablet: the tablet (default :meth:`PenTablet.default`).
            seed: seed of the motor noise; the same seed gives the same result.
            start: the pose at frame 0, radians (default: the first target), clipped into limits.

        Raises ShapeError (not (T, 2) or T = 0), NonFiniteError (NaN or inf).
        """
        a = real_array(targets, "targets")
        if a.ndim != 2 or a.shape[1] != 2 or a.shape[0] == 0:
            raise ShapeError(f"targets must have shape (T, 2) with T >= 1, got {a.shape}")
        # the targets' copy and the five outputs: joints, pen, reading (T, 2), height, proximity (T,)
        check_memory(f"an execution of {a.shape[0]} frames", a.shape[0] * 8 * 2 * 5)
        motor = MotorModel() if motor is None else _check_type(motor, MotorModel, "motor")
        tablet = PenTablet.default() if tablet is None else _check_type(tablet, PenTablet, "tablet")
        seed = integer(seed, "seed", high=2**64 - 1)
        joints, pen, height, reading, near = self._core.execute(
            np.ascontiguousarray(a),
            motor._core,
            tablet._core,
            int(seed),
            None if start is None else _pair(start, "start"),
        )
        return Execution(joints=joints, pen=pen, reading=reading, in_proximity=near, pen_height=height)

    def run(
        self,
        start: npt.ArrayLike,
        *,
        motor: MotorModel | None = None,
        tablet: PenTablet | None = None,
        seed: int = 0,
    ) -> ArmRun:
        """The arm at the pose ``start`` (radians, clipped into the limits), to be driven one
        target a frame (:class:`ArmRun`); ``motor``, ``tablet`` and ``seed`` as :meth:`execute`'s."""
        motor = MotorModel() if motor is None else _check_type(motor, MotorModel, "motor")
        tablet = PenTablet.default() if tablet is None else _check_type(tablet, PenTablet, "tablet")
        seed = integer(seed, "seed", high=2**64 - 1)
        return ArmRun(_core.ArmRunCore(self._core, motor._core, tablet._core, int(seed), _pair(start, "start")))

    def to_dict(self) -> dict[str, Any]:
        """The settings as a plain JSON-able dict."""
        return {
            "side": self.side,
            "pen_offset": list(self.pen_offset),
            "tablet_centre": list(self.tablet_centre),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> NaoArm:
        """The arm :meth:`to_dict` described; missing keys take the defaults."""
        s = _settings(cls, d, ("side", "pen_offset", "tablet_centre"))
        side = s.pop("side", "right")
        return cls(side, **s)

    def __repr__(self) -> str:
        return f"NaoArm({self.side!r}, pen_offset={self.pen_offset!r}, tablet_centre={self.tablet_centre!r})"
