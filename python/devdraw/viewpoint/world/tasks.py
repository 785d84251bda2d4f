"""The imitative interaction cycle of paper 2 (section 3.1): phases, names, and the designed motions.

One cycle: (i) the demonstrator shows an action on a toy (``demonstration``), (ii) hands the toy
to the robot (``pass_to_robot``), (iii) the robot performs the same action (``imitation``), and
(iv) the demonstrator takes the toy back (``pass_back``): 160 + 60 + 160 + 60 = 440 steps of
400 ms. Actions: ``move-side`` slides the toy along the table; ``move-up`` lifts it, holds it and
puts it down.

Every motion is designed here as keyframes over a phase (fractions of the phase, so shorter
phases give the same motions faster), for the demonstrator's right hand and for the robot's two
hands; the robot's joint trajectories come from inverse kinematics of its hand keyframes and do
not depend on the positional relation (the paper's pre-designed arm trajectories). The contact
physics of each phase runs in :mod:`devdraw.viewpoint.world.physics`.

Action planes: each phase's contacts happen in one vertical plane, with a horizontal unit vector
``e_u`` and the vertical; a point (u, v, w) of a plane is ``origin + u e_u + v z + w n`` with
``n = e_u x z``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Literal

import numpy as np
import numpy.typing as npt

from devdraw import nao
from devdraw.errors import ConfigError, ShapeError
from devdraw.viewpoint.world import robot
from devdraw.viewpoint.world.demonstrator import NOMINAL, Performance
from devdraw.viewpoint.world.scene import (
    OBJECTS,
    ROBOT_WORKSPOT,
    TABLE_HEIGHT,
    ObjectModel,
    demonstrator_frame,
    demonstrator_workspot,
    object_model,
    rot_z,
)

__all__ = [
    "OBJECTS",
    "ACTIONS",
    "PHASES",
    "PHASE_STEPS",
    "STEP_SECONDS",
    "TRAINED_POSITIONS",
    "HELD_OUT_POSITIONS",
    "DEMONSTRATOR_HAND_RADIUS",
    "ROBOT_HAND_RADIUS",
    "parse_object",
    "parse_action",
    "parse_position",
    "Plane",
    "HandTrack",
    "silhouette",
    "keyframe_path",
    "closed_flags",
    "demonstration_track",
    "pass_track",
    "demonstrator_rest",
    "Grasp",
    "GRASPS",
    "grip_hands",
    "RobotPlan",
    "HANDOVERS",
    "robot_plan",
]

ACTIONS: tuple[str, ...] = ("move-side", "move-up")
"""The two actions: slide the toy along the table; lift it, hold it, put it down."""
PHASES: tuple[str, ...] = ("demonstration", "pass_to_robot", "imitation", "pass_back")
"""The four phases of a cycle, in order."""
PHASE_STEPS: tuple[int, int, int, int] = (160, 60, 160, 60)
"""Steps per phase in the paper (440 in all)."""
STEP_SECONDS = 0.4
"""Sampling period of joints and images, seconds (400 ms in the paper)."""
TRAINED_POSITIONS: tuple[float, ...] = (120.0, 150.0, 180.0, 210.0, 240.0)
"""The paper's positional relations, degrees (180 = face to face)."""
HELD_OUT_POSITIONS: tuple[float, ...] = (135.0, 165.0, 195.0, 225.0)
"""Relations between the trained ones, degrees, for generalization tests."""

DEMONSTRATOR_HAND_RADIUS = 0.02
"""Half the thickness of the demonstrator's flat hand: its contact circle in a plane, metres."""
ROBOT_HAND_RADIUS = nao.HAND_CONTACT_RADIUS
"""Radius of the NAO hand's contact circle (the grey hand capsule), metres: devdraw's own value,
defined once with the NAO constants (``devdraw.nao.HAND_CONTACT_RADIUS``)."""

_SIDE_DISTANCE_DEMONSTRATOR = 0.08
_SIDE_DISTANCE_ROBOT = 0.05
_LIFT_DEMONSTRATOR = 0.07
_LIFT_ROBOT = 0.06
_HOVER = 0.05
_CARRY_LIFT = 0.04
_READY_GAP = 0.035
_GRIP_GAP = 0.001


def parse_object(name: str) -> str:
    """The canonical name of a toy (``"chick"`` or ``"watering-can"``; ``_`` works for ``-``)."""
    key = str(name).strip().lower().replace("_", "-").replace(" ", "-")
    if key not in OBJECTS:
        raise ConfigError(f"unknown object {name!r}; expected one of {', '.join(OBJECTS)}")
    return key


def parse_action(name: str) -> str:
    """The canonical name of an action (``"move-side"`` or ``"move-up"``; ``_`` works for ``-``)."""
    key = str(name).strip().lower().replace("_", "-").replace(" ", "-")
    if key not in ACTIONS:
        raise ConfigError(f"unknown action {name!r}; expected one of {', '.join(ACTIONS)}")
    return key


def parse_position(theta_deg: float) -> float:
    """A positional relation in degrees, checked to be a finite number in [0, 360)."""
    try:
        theta = float(theta_deg)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"positional relation must be a number of degrees, got {theta_deg!r}") from exc
    if not np.isfinite(theta) or not (0.0 <= theta < 360.0):
        raise ConfigError(f"positional relation must lie in [0, 360) degrees, got {theta_deg!r}")
    return theta


@dataclass(frozen=True)
class Plane:
    """A vertical action plane: ``origin`` (3,) on the table top, horizontal unit ``e_u`` (3,)."""

    origin: np.ndarray
    e_u: np.ndarray

    @property
    def normal(self) -> np.ndarray:
        """The plane's normal n = e_u x z (3,)."""
        return np.cross(self.e_u, [0.0, 0.0, 1.0])

    def to_plane(self, points: np.ndarray) -> np.ndarray:
        """World points (..., 3) to plane coordinates (..., 3): (u, v, w)."""
        d = np.asarray(points, dtype=np.float64) - self.origin
        return np.stack([d @ self.e_u, d[..., 2], d @ self.normal], axis=-1)

    def to_world(self, uvw: np.ndarray) -> np.ndarray:
        """Plane coordinates (..., 2) or (..., 3) (u, v[, w]) to world points (..., 3)."""
        c = np.asarray(uvw, dtype=np.float64)
        w = c[..., 2:3] if c.shape[-1] == 3 else 0.0
        return self.origin + c[..., 0:1] * self.e_u + c[..., 1:2] * np.array([0.0, 0.0, 1.0]) + w * self.normal


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (K, 2) of 2-D points, counterclockwise (Andrew's monotone chain)."""
    pts = np.unique(np.round(np.asarray(points, dtype=np.float64), 9), axis=0)
    if len(pts) < 3:
        return pts

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[np.ndarray] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[np.ndarray] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


@dataclass(frozen=True)
class Silhouette:
    """A toy's outline in an action plane, in its own frame (origin = the toy's origin).

    ``hull`` (K, 2) counterclockwise (u, v) metres; ``bottom`` the lowest v (negative).
    """

    hull: np.ndarray
    bottom: float

    def top_at(self, u: float) -> float:
        """The highest v of the outline above ``u``."""
        return self._span_v(u)[1]

    def width_at(self, v: float) -> tuple[float, float]:
        """(u_min, u_max) of the outline at height ``v``."""
        h = self.hull
        hits = []
        for a, b in zip(h, np.roll(h, -1, axis=0), strict=True):
            if (a[1] - v) * (b[1] - v) <= 0 and a[1] != b[1]:
                s = (v - a[1]) / (b[1] - a[1])
                hits.append(a[0] + s * (b[0] - a[0]))
        if not hits:
            raise ConfigError(f"height {v} m is outside the toy's outline")
        return min(hits), max(hits)

    def distance(self, point: npt.ArrayLike) -> float:
        """How far a point (u, v) outside the outline lies from it, metres (0 inside)."""
        p = np.asarray(point, dtype=np.float64)
        a = self.hull
        ab = np.roll(a, -1, axis=0) - a
        if np.all(ab[:, 0] * (p[1] - a[:, 1]) - ab[:, 1] * (p[0] - a[:, 0]) >= 0):  # left of every edge
            return 0.0
        s = np.clip(np.sum((p - a) * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
        return float(np.min(np.linalg.norm(a + s[:, None] * ab - p, axis=1)))

    def beside(self, v: float, distance: float) -> tuple[float, float]:
        """(u_min, u_max): where points at height ``v`` lie ``distance`` metres from the outline,
        on either side of it (the centres of circles of that radius touching it from the sides)."""
        out = []
        for sign, edge in zip((-1.0, 1.0), self.width_at(v), strict=True):
            lo, hi = 0.0, float(distance)  # how far out from the outline's edge at v
            while self.distance((edge + sign * hi, v)) < distance:  # where the outline slants away
                lo, hi = hi, 2.0 * hi
            for _ in range(60):  # the distance grows outwards (a convex outline): bisection
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if self.distance((edge + sign * mid, v)) < distance else (lo, mid)
            out.append(edge + sign * hi)
        return out[0], out[1]

    def _span_v(self, u: float) -> tuple[float, float]:
        h = self.hull
        hits = []
        for a, b in zip(h, np.roll(h, -1, axis=0), strict=True):
            if (a[0] - u) * (b[0] - u) <= 0 and a[0] != b[0]:
                s = (u - a[0]) / (b[0] - a[0])
                hits.append(a[1] + s * (b[1] - a[1]))
        if not hits:
            raise ConfigError(f"u = {u} m is outside the toy's outline")
        return min(hits), max(hits)


def silhouette(model: ObjectModel, yaw: float, e_u: np.ndarray) -> Silhouette:
    """The outline of ``model`` turned by ``yaw`` radians about the vertical, seen in a plane
    whose horizontal axis is ``e_u`` (3,)."""
    pts = model.surface @ rot_z(yaw).T
    uv = np.stack([pts @ np.asarray(e_u, dtype=np.float64), pts[:, 2]], axis=1)
    hull = _convex_hull(uv)
    return Silhouette(hull=hull, bottom=float(hull[:, 1].min()))


# --- keyframes ----------------------------------------------------------------------------------


def _smooth(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk blend 0 -> 1."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


Keyframes = Sequence[tuple[float, npt.ArrayLike]]
"""(fraction of a phase in [0, 1], position (D,)) pairs, in increasing order of the fraction."""


def keyframe_path(n_steps: int, keys: Keyframes) -> np.ndarray:
    """Positions at the step boundaries 0..n_steps of a phase, (n_steps + 1, D).

    ``keys``: (fraction of the phase in [0, 1], position (D,)) in increasing order; between two
    keys the path blends with a minimum-jerk profile, before the first and after the last it holds.
    """
    if n_steps < 1:
        raise ConfigError(f"a phase needs at least one step, got {n_steps}")
    if not keys:
        raise ConfigError("a path needs at least one keyframe")
    fr = np.array([k[0] for k in keys], dtype=np.float64)
    if np.any(np.diff(fr) < 0):
        raise ConfigError("keyframe fractions must increase")
    pos = np.array([np.asarray(k[1], dtype=np.float64) for k in keys])
    t = np.arange(n_steps + 1) / n_steps
    out = np.repeat(pos[:1], n_steps + 1, axis=0)
    for i in range(len(keys) - 1):
        f0, f1 = fr[i], fr[i + 1]
        if f1 <= f0:
            out[t >= f1] = pos[i + 1]
            continue
        s = _smooth((t - f0) / (f1 - f0))[:, None]
        inside = t >= f0
        out[inside] = (pos[i] + s * (pos[i + 1] - pos[i]))[inside]
    return out


def closed_flags(n_steps: int, close: float, open_: float) -> np.ndarray:
    """Whether the hand is closed during each step interval k -> k+1, (n_steps,) bool: from the
    fraction ``close`` of the phase until the fraction ``open_``."""
    t = (np.arange(n_steps) + 0.5) / n_steps
    return (t >= close) & (t < open_)


@dataclass(frozen=True)
class HandTrack:
    """One phase of a hand: ``positions`` (n + 1, 3) world metres at the step boundaries,
    ``closed`` (n,) bool per step interval, ``radius`` of its contact circle in metres."""

    positions: np.ndarray
    closed: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        if self.positions.ndim != 2 or self.positions.shape[1] != 3:
            raise ShapeError(f"hand positions must be (n + 1, 3), got {self.positions.shape}")
        if self.closed.shape != (len(self.positions) - 1,):
            raise ShapeError(f"closed flags must be ({len(self.positions) - 1},), got {self.closed.shape}")


def object_yaw_demonstration(theta_deg: float) -> float:
    """Yaw (radians) of the toy at the demonstrator's spot: it faces the demonstrator."""
    return float(np.deg2rad(theta_deg) + np.pi)


OBJECT_YAW_ROBOT = float(np.pi)
"""Yaw of the toy at the robot's spot: it faces the robot."""


def demonstration_plane(theta_deg: float) -> Plane:
    """The plane of the demonstration: through the demonstrator's spot, along their right."""
    _, _, right = demonstrator_frame(theta_deg)
    spot = demonstrator_workspot(theta_deg)
    return Plane(origin=np.array([spot[0], spot[1], TABLE_HEIGHT]), e_u=right)


def demonstrator_rest(theta_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Resting positions (3,) of the demonstrator's right and left hands, on the table."""
    plane = demonstration_plane(theta_deg)
    hip, facing, right = demonstrator_frame(theta_deg)
    r = DEMONSTRATOR_HAND_RADIUS
    right_hand = plane.to_world(np.array([0.15, r, 0.0]))
    left_hand = plane.origin - 0.16 * right - 0.07 * facing + np.array([0.0, 0.0, r])
    return right_hand, left_hand


def _performed(keys: Keyframes, free: Sequence[int], performance: Performance, floor: Sequence[float]) -> Keyframes:
    """``keys`` as ``performance`` performs them: every fraction warped (:meth:`Performance.warp`),
    and the free via-points (indices ``free`` into ``keys``) moved by the performance's offsets in
    (u, v), each kept at least at its ``floor`` height (v)."""
    out: list[tuple[float, npt.ArrayLike]] = []
    for i, (f, p) in enumerate(keys):
        q = np.array(p, dtype=np.float64)
        if i in free:
            j = list(free).index(i)
            q[:2] += performance.offset(j)
            q[1] = max(q[1], floor[j])
        out.append((performance.warp(f), q))
    return out


def demonstration_track(
    model: ObjectModel,
    action: str,
    theta_deg: float,
    n_steps: int,
    *,
    performance: Performance = NOMINAL,
    toy_shift: tuple[float, float] = (0.0, 0.0),
    toy_turn: float = 0.0,
) -> tuple[Plane, HandTrack]:
    """The demonstrator's right hand during the demonstration, in its plane.

    The hand rests on the table to the right of the toy, rises, comes down on the toy's top,
    closes, then slides it 8 cm to the demonstrator's left (``move-side``) or lifts it 7 cm, holds
    it and puts it down (``move-up``), opens, and goes back to rest: as designed, or as a
    :class:`~devdraw.viewpoint.world.demonstrator.Performance` performs it (its timing, the
    distance slid or lifted times its amplitude, its free via-points moved). The toy starts
    ``toy_shift`` metres along the demonstrator's right and towards the table centre from its
    spot, turned by ``toy_turn`` radians (the plane goes through it, so the hand follows it).
    """
    base = demonstration_plane(theta_deg)
    _, facing, right = demonstrator_frame(theta_deg)
    plane = Plane(origin=base.origin + toy_shift[0] * right + toy_shift[1] * facing, e_u=base.e_u)
    sil = silhouette(model, object_yaw_demonstration(theta_deg) + toy_turn, plane.e_u)
    r = DEMONSTRATOR_HAND_RADIUS
    v_obj = -sil.bottom  # the toy's origin above the table while it rests
    touch = v_obj + sil.top_at(0.0) + r + 0.0005
    hover = touch + _HOVER
    rest = plane.to_plane(demonstrator_rest(theta_deg)[0])[:2]
    raised = [rest[0], hover]  # hands go up before they go over, and come down where they land
    keys: list[tuple[float, npt.ArrayLike]] = [
        (0.0, rest),
        (0.10, rest),
        (0.17, raised),
        (0.27, [0.0, hover]),
        (0.35, [0.0, touch]),
    ]
    amp = performance.amplitude
    if action == "move-side":
        d = -_SIDE_DISTANCE_DEMONSTRATOR * amp
        keys += [
            (0.45, [0.0, touch]),
            (0.70, [d, touch]),
            (0.76, [d, touch]),
            (0.82, [d, hover]),
            (0.90, raised),
            (0.97, rest),
        ]
        close, open_ = 0.37, 0.74
        free = (2, 3, 8, 9)
    else:
        lift = touch + _LIFT_DEMONSTRATOR * amp
        keys += [
            (0.42, [0.0, touch]),
            (0.55, [0.0, lift]),
            (0.65, [0.0, lift]),
            (0.78, [0.0, touch + 0.001]),
            (0.82, [0.0, touch + 0.001]),
            (0.86, [0.0, hover]),
            (0.92, raised),
            (0.98, rest),
        ]
        close, open_ = 0.37, 0.80
        free = (2, 3, 10, 11)
    floor = [touch + 0.6 * _HOVER] * len(free)  # a moved via-point stays well above the toy
    uv = keyframe_path(n_steps, _performed(keys, free, performance, floor))
    pos = plane.to_world(uv)
    flags = closed_flags(n_steps, performance.warp(close), performance.warp(open_))
    return plane, HandTrack(pos, flags, r)


def pass_track(
    model: ObjectModel,
    start: np.ndarray,
    goal: np.ndarray,
    start_yaw: float,
    rest: np.ndarray,
    n_steps: int,
    *,
    performance: Performance = NOMINAL,
) -> tuple[Plane, HandTrack, np.ndarray]:
    """The demonstrator's right hand carrying the toy from ``start`` to ``goal`` ((2,) or (3,) on
    the table, metres), from and back to the resting position ``rest`` (3,), as designed or as
    ``performance`` performs it (its timing and its free via-points; the toy is set down at
    ``goal`` whatever the performance).

    Returns (plane, track, carry): ``carry`` (n + 1,) in [0, 1] is how far the toy's turn from its
    start yaw to its goal yaw has gone at each step boundary (the hand turns it while carrying).
    """
    p0 = np.array([start[0], start[1], TABLE_HEIGHT])
    p1 = np.array([goal[0], goal[1], TABLE_HEIGHT])
    along = p1 - p0
    dist = float(np.linalg.norm(along))
    e_u = along / dist if dist > 1e-9 else np.array([1.0, 0.0, 0.0])
    plane = Plane(origin=p0, e_u=e_u)
    sil = silhouette(model, start_yaw, e_u)
    r = DEMONSTRATOR_HAND_RADIUS
    v_obj = -sil.bottom
    touch = v_obj + sil.top_at(0.0) + r + 0.0005
    hover, carry_v = touch + _HOVER, touch + _CARRY_LIFT
    rest_uvw = plane.to_plane(rest)
    raised = [rest_uvw[0], hover, rest_uvw[2]]  # up before over, and down only where it lands
    keys: Keyframes = [
        (0.0, rest_uvw),
        (0.04, rest_uvw),
        (0.10, raised),
        (0.17, [0.0, hover, 0.0]),
        (0.25, [0.0, touch, 0.0]),
        (0.29, [0.0, touch, 0.0]),
        (0.35, [0.0, carry_v, 0.0]),
        (0.62, [dist, carry_v, 0.0]),
        (0.69, [dist, touch + 0.001, 0.0]),
        (0.73, [dist, touch + 0.001, 0.0]),
        (0.79, [dist, hover, 0.0]),
        (0.87, raised),
        (0.94, rest_uvw),
    ]
    floor = [touch + 0.6 * _HOVER] * 4  # a moved via-point stays well above the toy
    uvw = keyframe_path(n_steps, _performed(keys, (2, 3, 10, 11), performance, floor))
    t = np.arange(n_steps + 1) / n_steps
    w = performance.warp
    carry = _smooth((t - w(0.35)) / (w(0.62) - w(0.35)))
    return plane, HandTrack(plane.to_world(uvw), closed_flags(n_steps, w(0.27), w(0.71)), r), carry


# --- the robot's pre-designed arm trajectories --------------------------------------------------

_REST_HANDS = (np.array([0.15, 0.13, 0.025]), np.array([0.15, -0.13, 0.025]))
_POSTURE = {"left": np.array([0.6, 0.1, -0.5, -1.0]), "right": np.array([0.6, -0.1, 0.5, 1.0])}


def robot_plane() -> Plane:
    """The plane of the robot's action: through its spot, along its left (+y)."""
    return Plane(origin=np.array([ROBOT_WORKSPOT[0], ROBOT_WORKSPOT[1], TABLE_HEIGHT]), e_u=np.array([0.0, 1.0, 0.0]))


@dataclass(frozen=True)
class Grasp:
    """How the robot's two hands hold a toy in its imitation plane (:func:`robot_plane`).

    The hands close on either side of the toy's outline in the plane at ``height`` (v, metres
    above the toy's origin, the centre of its bounding box; negative is below it). ``approach``:
    ``"side"``, the hands wait at the grip height beside the toy and close in sideways;
    ``"above"``, they wait ``approach_height`` metres above the grip, come down beside the toy,
    then close in (and go back up after letting go). ``holds`` says in words what they hold.
    """

    height: float
    approach: Literal["side", "above"]
    approach_height: float
    holds: str

    def __post_init__(self) -> None:
        if self.approach not in ("side", "above"):
            raise ConfigError(f"a grasp approaches from the 'side' or from 'above', got {self.approach!r}")
        if not all(np.isfinite([self.height, self.approach_height])):
            raise ConfigError("a grasp's height and approach height must be finite")
        if self.approach_height < 0 or (self.approach == "side" and self.approach_height != 0):
            raise ConfigError(
                f"approach_height must be >= 0 (and 0 for a side approach), "
                f"got {self.approach_height} for {self.approach!r}"
            )


GRASPS: Mapping[str, Grasp] = MappingProxyType(
    {
        "chick": Grasp(
            height=-0.0111,
            approach="side",
            approach_height=0.0,
            holds="its round body 1.1 cm below its centre, where it is widest (6.5 cm across)",
        ),
        "watering-can": Grasp(
            height=0.028,
            approach="above",
            approach_height=0.04,
            holds=(
                "its top at the handle's height, 3 mm above the lid: the hands meet its body's top rim under the handle"
            ),
        ),
    }
)
"""Each toy's grasp, by object name: the chick around its body, low and from the sides; the
watering can high, at its handle, from above (a handle cannot be hooked in the planar contact
model, so the hands close at the handle's height on the can's top rim: see ``docs/world.md``)."""


def grip_hands(
    object_name: str, gap: float = _GRIP_GAP, du: float = 0.0, dv: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """World positions (3,) of the robot's left and right hands around the toy resting at its spot,
    by the toy's grasp (:data:`GRASPS`): ``gap`` metres between each hand's contact circle and the
    toy's outline (1 mm when gripping; the circles' centres at the grasp's height), shifted by
    ``du`` along the robot's left and ``dv`` up."""
    name = parse_object(object_name)
    height = GRASPS[name].height
    plane = robot_plane()
    sil = silhouette(object_model(name), OBJECT_YAW_ROBOT, plane.e_u)
    u_min, u_max = sil.beside(height, ROBOT_HAND_RADIUS + gap)
    v = -sil.bottom + height
    left = plane.to_world(np.array([u_max + du, v + dv]))
    right = plane.to_world(np.array([u_min + du, v + dv]))
    return left, right


@dataclass(frozen=True)
class RobotPlan:
    """The robot's planned arms for a whole cycle (without noise).

    ``arms`` (T + 1, 8) radians: the eight arm joints (JOINT_NAMES[2:]) at every step boundary of
    the cycle; ``closed`` (phase_steps[2],) bool: whether the hands grip during each step of the
    imitation.
    """

    arms: np.ndarray
    closed: np.ndarray


HandKeys = list[tuple[float, tuple[np.ndarray, np.ndarray]]]
"""Keyframes of both robot hands: (fraction of the phase, (left hand (3,), right hand (3,)) metres)."""


def _ik_path(
    keys_left: Keyframes, keys_right: Keyframes, n_steps: int, start: dict[str, np.ndarray]
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Joint angles (n + 1, 8) for both hands' keyframe paths, solved keyframe by keyframe (each
    warm-started from the last, from the postures ``start`` by side) and then along the whole
    path from the joint-space blend; and the last posture of each side."""
    cols = []
    end = {}
    for side, keys in (("left", keys_left), ("right", keys_right)):
        q_prev = start[side]
        q_keys = []
        for _, target in keys:
            q_prev = robot.arm_ik(np.asarray(target, dtype=np.float64)[None], side, rest=q_prev)[0]
            q_keys.append(q_prev)
        guess = keyframe_path(n_steps, [(f, q) for (f, _), q in zip(keys, q_keys, strict=True)])
        targets = keyframe_path(n_steps, keys)
        q = robot.arm_ik(targets, side, rest=guess)
        cols.append(q)
        end[side] = q[-1]
    return np.concatenate(cols, axis=1), end


HANDOVERS: tuple[str, ...] = ("canonical", "continuous")
"""How the demonstration joins the passing (:attr:`~devdraw.viewpoint.world.physics.CycleConfig.handover`):
``"canonical"``, the passing starts from the toy's designed start whatever the demonstration did,
and the robot waits for the toy in one receiving pose for both toys (the paper recorded the phases
separately); ``"continuous"``, the passing starts where the demonstration left the toy and the
robot's hands wait in each toy's own ready pose (the fixed world)."""


def _receiving_pose(ready: dict[str, tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """One pose of both hands that waits for every toy: each hand as far out as the farthest of
    the toys' ready poses (along the robot's left for the left hand, right for the right) and as
    high as the highest, so it can come down and in to any toy's ready pose."""
    lefts = np.array([p[0] for p in ready.values()])
    rights = np.array([p[1] for p in ready.values()])
    left = np.array([lefts[:, 0].mean(), lefts[:, 1].max(), lefts[:, 2].max()])
    right = np.array([rights[:, 0].mean(), rights[:, 1].min(), rights[:, 2].max()])
    return left, right


@lru_cache(maxsize=64)
def robot_plan(
    object_name: str, action: str, phase_steps: tuple[int, int, int, int] = PHASE_STEPS, handover: str = "canonical"
) -> RobotPlan:
    """The robot's pre-designed arm trajectories for a toy and an action (the same at every
    positional relation), by the toy's grasp (:data:`GRASPS`).

    Rest: hands on the table near its edge. While the toy is passed, the hands come to the pose
    they wait in: with the ``"canonical"`` handover (:data:`HANDOVERS`) one receiving pose for
    every toy (:func:`_receiving_pose`), from which the imitation first brings them to this toy's
    ready pose; with ``"continuous"`` this toy's ready pose itself: 3.5 cm out from either side of
    the toy at the grasp's height (a side approach) or also ``approach_height`` above it (from
    above). In the imitation they come down (from above) and close in on the toy, grip it
    (closed), slide it 5 cm to the robot's right (``move-side``) or lift it 6 cm, hold it and put
    it down (``move-up``), let go and open out (and go back up); while it is taken back they
    return to rest.
    """
    name = parse_object(object_name)
    action = parse_action(action)
    if handover not in HANDOVERS:
        raise ConfigError(f"handover must be one of {', '.join(HANDOVERS)}, got {handover!r}")
    grasp = GRASPS[name]
    n_demo, n_pass, n_imit, n_back = phase_steps
    above = grasp.approach_height

    def hands(gap: float, du: float = 0.0, dv: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        return grip_hands(name, gap, du, dv)

    ready = hands(_READY_GAP, 0.0, above)  # where the hands wait: beside the toy, or above that
    beside = hands(_READY_GAP)  # out from the toy at the grip's height
    grip = hands(_GRIP_GAP)
    rest = _REST_HANDS
    start = {}
    for i, side in enumerate(("left", "right")):
        start[side] = robot.arm_ik(rest[i][None], side, rest=_POSTURE[side])[0]
    demo = np.repeat(np.concatenate([start["left"], start["right"]])[None], n_demo, axis=0)

    def split(keys: HandKeys) -> tuple[Keyframes, Keyframes]:
        return [(f, p[0]) for f, p in keys], [(f, p[1]) for f, p in keys]

    if handover == "canonical":
        wait = _receiving_pose({o: grip_hands(o, _READY_GAP, 0.0, GRASPS[o].approach_height) for o in OBJECTS})
    else:
        wait = ready
    keys_pass: HandKeys = [(0.0, rest), (0.35, rest), (0.75, wait), (1.0, wait)]
    q_pass, end = _ik_path(*split(keys_pass), n_pass, start)
    # the approach: from above the hands first come down beside the toy, then close in
    approach: HandKeys = (
        [(0.0, wait), (0.08, ready)] + ([(0.16, beside)] if above > 0 else []) + [(0.22, grip), (0.30, grip)]
    )
    if action == "move-side":
        d = -_SIDE_DISTANCE_ROBOT
        keys_imit: HandKeys = approach + [
            (0.62, hands(_GRIP_GAP, d)),
            (0.68, hands(_GRIP_GAP, d)),
            (0.76, hands(_READY_GAP, d)),
        ]
        if above > 0:
            keys_imit += [(0.84, hands(_READY_GAP, d, above))]
        keys_imit += [(1.0, keys_imit[-1][1])]
        close, open_ = 0.24, 0.66
    else:
        up = _LIFT_ROBOT
        keys_imit = approach + [
            (0.45, hands(_GRIP_GAP, 0.0, up)),
            (0.58, hands(_GRIP_GAP, 0.0, up)),
            (0.72, hands(_GRIP_GAP, 0.0, 0.001)),
            (0.76, hands(_GRIP_GAP, 0.0, 0.001)),
        ]
        if above > 0:
            keys_imit += [(0.80, beside)]
        keys_imit += [(0.84 if above == 0 else 0.88, ready), (1.0, ready)]
        close, open_ = 0.24, 0.75
    q_imit, end = _ik_path(*split(keys_imit), n_imit, end)
    last = keys_imit[-1][1]
    keys_back: HandKeys = [(0.0, last), (0.10, last), (0.45, rest), (1.0, rest)]
    q_back, _ = _ik_path(*split(keys_back), n_back, end)
    arms = np.concatenate([demo, q_pass[:-1], q_imit[:-1], q_back], axis=0)
    arms.setflags(write=False)
    closed = closed_flags(n_imit, close, open_)
    closed.setflags(write=False)
    return RobotPlan(arms=arms, closed=closed)
