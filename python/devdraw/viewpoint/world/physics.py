"""Paper 2's world: one imitative interaction cycle, stepped one recorded step at a time, with the
neck PID and the robot's camera images.

:class:`CycleRun` runs a cycle's four phases (:mod:`~devdraw.viewpoint.world.contacts` simulates
each phase's contacts): the demonstrator scripted by the combination and the recording, the
robot's arms given one step ahead. :func:`simulate_cycle` is that loop fed the recording's arms,
and the Gymnasium environment ``devdraw/Viewpoint-v0`` is the same loop fed an agent's actions.

The neck PID turns the head so the toy's centroid (the centre of its bounding box) stays at the
image centre: on the centroid's image offset, as horizontal and vertical angles, at 10 Hz,
within HeadYaw's limits and HeadPitch's yaw-dependent limits (no integration while saturated).
Importing this module needs pymunk (the ``viewpoint`` extra: without it, a one-line
:class:`~devdraw.MissingExtraError`). The world as a whole, its frames and its deviations from
the paper: ``docs/world.md``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, overload

import numpy as np

from devdraw import nao
from devdraw.codec import Codec
from devdraw.errors import ConfigError, NonFiniteError, ShapeError, StageError
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.contacts import (
    SAMPLES_PER_STEP,
    PhaseContacts,
    PhaseResult,
    simulate_phase,
    substep_targets,
)
from devdraw.viewpoint.world.demonstrator import FIXED_DEMONSTRATOR, WORLD_NAMES, Demonstrator, DemonstratorVariation
from devdraw.viewpoint.world.render import BlobShadow, Camera, Primitive, Scene, render
from devdraw.viewpoint.world.scene import (
    OBJECTS,
    ROBOT_WORKSPOT,
    TABLE_HEIGHT,
    ObjectModel,
    demonstrator_pose,
    demonstrator_primitives,
    demonstrator_workspot,
    object_model,
    object_primitives,
    robot_arm_primitives,
    rot_axis,
    rot_z,
    table_primitive,
)
from devdraw.viewpoint.world.tasks import PHASE_STEPS, STEP_SECONDS, HandTrack, Plane

__all__ = [
    "PIDGains",
    "WORLDS",
    "CycleConfig",
    "PhaseResult",
    "simulate_phase",
    "Cycle",
    "CycleRun",
    "simulate_cycle",
    "cycle_seed",
    "GRASP_NONE",
    "GRASP_DEMONSTRATOR",
    "GRASP_ROBOT",
]

GRASP_NONE, GRASP_DEMONSTRATOR, GRASP_ROBOT = 0, 1, 2
"""Who holds the toy during a step."""

MIN_VARIED_PHASE_STEPS = 8
"""The shortest phase a varied demonstrator performs: a shifted, sped-up 4-step passing can leave
the hand no step to hold the toy (a dataset of such cycles diverged)."""


@dataclass(frozen=True)
class PIDGains(Codec):
    """Neck PID gains on the angular image offset: ``kp`` 1/s, ``ki`` 1/s^2, ``kd`` (dimensionless);
    ``max_speed`` rad/s limits each head joint's speed."""

    kp: float = 6.0
    ki: float = 2.0
    kd: float = 0.1
    max_speed: float = 2.0


@dataclass(frozen=True)
class CycleConfig(Codec):
    """How a cycle is simulated.

    ``phase_steps``: steps of (demonstration, pass_to_robot, imitation, pass_back);
    ``step_seconds``: the recording period; ``substeps``: physics steps per recorded step;
    ``noise_variance``: variance (rad^2) of the Gaussian noise added to every planned arm joint
    at every step (the paper's augmentation, 1e-4); ``camera``: ``"bottom"`` (the mouth camera,
    as in the paper) or ``"top"``; ``pid``: the neck's gains; ``demonstrator``: how each
    recording's demonstrator varies (:class:`~devdraw.viewpoint.world.demonstrator.DemonstratorVariation`),
    or None for a demonstrator who performs every recording as designed; ``handover``: how the
    demonstration joins the passing (:data:`~devdraw.viewpoint.world.tasks.HANDOVERS`);
    ``pixel_noise``: the standard deviation of the camera's Gaussian pixel noise, grey levels of
    255. The defaults are the varied world; :data:`WORLDS` names it and the fixed world of the
    earlier runs (which a config file without these keys describes).
    """

    phase_steps: tuple[int, int, int, int] = PHASE_STEPS
    step_seconds: float = STEP_SECONDS
    substeps: int = 20
    noise_variance: float = 1e-4
    camera: str = "bottom"
    pid: PIDGains = field(default_factory=PIDGains)
    demonstrator: DemonstratorVariation | None = field(default_factory=DemonstratorVariation)
    handover: str = "canonical"
    pixel_noise: float = 2.0

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # config.json of runs made before the demonstrator varied has none of the world's keys: it
        # describes the fixed world (results/viewpoint-full/before-issue-10 and older)
        return {**WORLDS["fixed"], **d}

    def __post_init__(self) -> None:
        steps = tuple(int(s) for s in self.phase_steps)
        if len(steps) != 4 or min(steps) < 4:
            raise ConfigError(f"phase_steps must be four counts of at least 4 steps, got {self.phase_steps}")
        object.__setattr__(self, "phase_steps", steps)
        if not (self.step_seconds > 0 and np.isfinite(self.step_seconds)):
            raise ConfigError(f"step_seconds must be positive, got {self.step_seconds}")
        if int(self.substeps) < SAMPLES_PER_STEP or int(self.substeps) % SAMPLES_PER_STEP:
            raise ConfigError(f"substeps must be a positive multiple of {SAMPLES_PER_STEP}, got {self.substeps}")
        if not (self.noise_variance >= 0 and np.isfinite(self.noise_variance)):
            raise ConfigError(f"noise_variance must be >= 0, got {self.noise_variance}")
        if self.camera not in robot.CAMERAS:
            raise ConfigError(f"unknown camera {self.camera!r}; expected one of {robot.CAMERAS}")
        if self.demonstrator is not None and min(steps) < MIN_VARIED_PHASE_STEPS:
            raise ConfigError(
                f"a varied demonstrator needs phases of at least {MIN_VARIED_PHASE_STEPS} steps (its timing varies by "
                f"fractions of a phase), got {steps}; use demonstrator=None for shorter cycles"
            )
        if self.handover not in tasks.HANDOVERS:
            raise ConfigError(f"handover must be one of {', '.join(tasks.HANDOVERS)}, got {self.handover!r}")
        if not (np.isfinite(self.pixel_noise) and 0.0 <= self.pixel_noise <= 64.0):
            raise ConfigError(f"pixel_noise must lie in [0, 64] grey levels, got {self.pixel_noise}")

    @classmethod
    def of_world(cls, world: str, **overrides: Any) -> CycleConfig:
        """The cycle of a named world (:data:`WORLDS`), with ``overrides``."""
        if world not in WORLDS:
            raise ConfigError(f"unknown world {world!r}; expected one of {', '.join(WORLDS)}")
        return dataclasses.replace(cls(**WORLDS[world]), **overrides)

    @property
    def world(self) -> str:
        """The name of this cycle's world (:data:`WORLDS`), or ``"custom"``."""
        for name, fields in WORLDS.items():
            if all(
                getattr(self, k) == getattr(CycleConfig(**fields), k)
                for k in ("demonstrator", "handover", "pixel_noise")
            ):
                return name
        return "custom"

    @classmethod
    def quick(cls, **overrides: Any) -> CycleConfig:
        """A short cycle (40 + 15 + 40 + 15 steps, the same motions four times faster) for tests;
        ``overrides`` set other fields (e.g. ``camera="top"``)."""
        return dataclasses.replace(cls(phase_steps=(40, 15, 40, 15)), **overrides)

    def quick_of(self) -> CycleConfig:
        """This cycle's world with the quick phases (:meth:`quick`)."""
        return dataclasses.replace(self, phase_steps=CycleConfig.quick().phase_steps)

    @property
    def total_steps(self) -> int:
        """Steps in one cycle."""
        return sum(self.phase_steps)


WORLDS: Mapping[str, Mapping[str, Any]] = {
    "varied": {},
    "fixed": {"demonstrator": None, "handover": "continuous", "pixel_noise": 0.0},
}
"""The named worlds, as the :class:`CycleConfig` fields that differ from its defaults: ``varied``
(the default: a demonstrator who varies from recording to recording, the canonical hand-over,
pixel noise) and ``fixed`` (one designed demonstration replayed by every recording, the passing
continuing from where the demonstration left the toy, no pixel noise: the world of the committed
runs that predate the varied world)."""
assert tuple(WORLDS) == WORLD_NAMES, "demonstrator.WORLD_NAMES names the worlds defined here"


# --- the neck PID -----------------------------------------------------------------------------------


class _Neck:
    """Projects a point into the head camera and runs the PID, with plain floats (it runs often)."""

    def __init__(self, camera: str, gains: PIDGains, dt: float) -> None:
        offset = nao.BOTTOM_CAMERA_POSITION if camera == "bottom" else nao.TOP_CAMERA_POSITION
        self.offset = tuple(float(x) for x in offset)
        self.cam_pitch = float(nao.BOTTOM_CAMERA_PITCH if camera == "bottom" else nao.TOP_CAMERA_PITCH)
        self.gains = gains
        self.dt = dt
        self.yaw = 0.0
        self.pitch = 0.0
        self.integral = [0.0, 0.0]
        self.previous: list[float] | None = None

    def angles(self, p: np.ndarray) -> tuple[float, float]:
        """Horizontal and vertical angles (left and up positive) of a world point in the camera."""
        x, y, z = float(p[0]), float(p[1]), float(p[2]) - nao.NECK_OFFSET_Z
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        x, y = cy * x + sy * y, -sy * x + cy * y  # undo HeadYaw
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        x, z = cp * x - sp * z, sp * x + cp * z  # undo HeadPitch (about y)
        x, y, z = x - self.offset[0], y - self.offset[1], z - self.offset[2]
        cc, sc = math.cos(self.cam_pitch), math.sin(self.cam_pitch)
        x, z = cc * x - sc * z, sc * x + cc * z  # undo the camera's pitch
        return math.atan2(y, x), math.atan2(z, x)

    def pixel(self, p: np.ndarray) -> tuple[float, float]:
        """Where the world point ``p`` (3,) appears in the image with the head as it is now: (u
        right, v down) pixels."""
        w, h = nao.CAMERA_RESOLUTION
        fx = 0.5 * w / math.tan(0.5 * nao.CAMERA_HFOV)
        fy = 0.5 * h / math.tan(0.5 * nao.CAMERA_VFOV)
        a_h, a_v = self.angles(p)
        return (0.5 * w - fx * math.tan(a_h), 0.5 * h - fy * math.tan(a_v))

    def update(self, target: np.ndarray) -> None:
        """One PID step towards centring ``target`` (3,)."""
        g = self.gains
        e = self.angles(target)
        d = [0.0, 0.0] if self.previous is None else [(e[i] - self.previous[i]) / self.dt for i in range(2)]
        self.previous = [e[0], e[1]]
        rate = []
        for i in range(2):
            r = g.kp * e[i] + g.ki * (self.integral[i] + e[i] * self.dt) + g.kd * d[i]
            rate.append(max(-g.max_speed, min(g.max_speed, r)))
        yaw = self.yaw + rate[0] * self.dt
        pitch = self.pitch - rate[1] * self.dt  # the object above the centre: look up (pitch down)
        cy, cp = robot.clamp_head(yaw, pitch)
        if cy == yaw:
            self.integral[0] += e[0] * self.dt
        if cp == pitch:
            self.integral[1] += e[1] * self.dt
        self.yaw, self.pitch = cy, cp

    def settle(self, target: np.ndarray, iterations: int = 200) -> None:
        """Run the PID on a still target until it has settled; then forget its history."""
        for _ in range(iterations):
            self.update(target)
        self.integral = [0.0, 0.0]
        self.previous = None


# --- one cycle -------------------------------------------------------------------------------------


def cycle_seed(seed: int, object_name: str, action: str, position: float, recording: int) -> np.random.SeedSequence:
    """The seed sequence of one recording: it depends on the combination, not on what else is built."""
    return np.random.SeedSequence(
        [
            int(seed),
            OBJECTS.index(object_name),
            tasks.ACTIONS.index(action),
            int(round(position * 1000)),
            int(recording),
        ]
    )


@dataclass(frozen=True)
class Cycle:
    """One simulated imitative interaction cycle (T steps).

    ``joints`` (T, 10) float64 radians in :data:`~devdraw.viewpoint.world.robot.JOINT_NAMES` order;
    ``phases`` (T,) int8 index into :data:`~devdraw.viewpoint.world.tasks.PHASES`; ``images`` (T, 120,
    160, 3) uint8 RGB from the head camera, or None if not rendered; ``object_positions`` (T, 3)
    and ``object_rotations`` (T, 3, 3): the toy's origin (metres) and orientation;
    ``object_pixels`` (T, 2): where its centroid appears in the image (u right, v down, pixels);
    ``demonstrator_hands`` (T, 2, 3): the demonstrator's right and left hands (metres);
    ``grasped`` (T,) int8: GRASP_NONE, GRASP_DEMONSTRATOR or GRASP_ROBOT; ``demonstrator``: how
    this recording's demonstrator performed (its stance is where the body is drawn).
    """

    object: str
    action: str
    position: float
    recording: int
    seed: int
    config: CycleConfig
    joints: np.ndarray
    phases: np.ndarray
    object_positions: np.ndarray
    object_rotations: np.ndarray
    object_pixels: np.ndarray
    demonstrator_hands: np.ndarray
    grasped: np.ndarray
    images: np.ndarray | None
    demonstrator: Demonstrator = FIXED_DEMONSTRATOR

    def __len__(self) -> int:
        return len(self.joints)

    def camera(self, k: int) -> Camera:
        """The head camera at step ``k``."""
        return _camera(self.joints[k, :2], self.config.camera)

    def scene(self, k: int) -> Scene:
        """Everything in the room at step ``k``, as renderer primitives."""
        stance = self.position + self.demonstrator.stance
        return _scene(
            object_model(self.object),
            self.object_positions[k],
            self.object_rotations[k],
            stance,
            self.demonstrator_hands[k],
            self.robot_arm_points[k],
        )

    @functools.cached_property
    def robot_arm_points(self) -> np.ndarray:
        """The robot's shoulders, elbows, wrists and hands, (T, 2, 4, 3) metres (left arm first)."""
        return np.stack([robot.arm_points(self.joints[:, robot.ARM_JOINTS[s]], s) for s in ("left", "right")], axis=1)

    @overload
    def render(self, k: int, *, return_labels: Literal[False] = False) -> np.ndarray: ...
    @overload
    def render(self, k: int, *, return_labels: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...
    def render(self, k: int, *, return_labels: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Render step ``k``: the image (120, 160, 3) uint8, with ``return_labels`` also the labels
        (120, 160) int16 (see :func:`devdraw.viewpoint.world.render.render`)."""
        if return_labels:
            return render(self.scene(k), self.camera(k), return_labels=True)
        return render(self.scene(k), self.camera(k))


def _tilted(plane: Plane, tilt: float, yaw: float) -> np.ndarray:
    """The rotation (3, 3) of a toy turned by ``yaw`` about the vertical, then tilted by ``tilt``
    in the plane."""
    return rot_axis(plane.normal, float(tilt)) @ rot_z(float(yaw))


def _blend_yaw(a: float, b: float, s: np.ndarray) -> np.ndarray:
    d = (b - a + np.pi) % (2.0 * np.pi) - np.pi  # the shorter way round
    return a + s * d


def _robot_hands(arms: np.ndarray) -> np.ndarray:
    """The robot's hand positions (N, 2, 3) metres (left first) for arm joints (N, 8)."""
    return np.stack(
        [
            robot.arm_points(arms[:, robot.ARM_JOINTS[s].start - 2 : robot.ARM_JOINTS[s].stop - 2], s)[:, 3]
            for s in ("left", "right")
        ],
        axis=1,
    )


def _scene(
    model: ObjectModel, position: np.ndarray, rotation: np.ndarray, stance: float, hands: np.ndarray, arms: np.ndarray
) -> Scene:
    """Everything in the room: the toy at ``position`` (3,) turned by ``rotation`` (3, 3), the
    demonstrator standing at ``stance`` degrees with its right and left hands at ``hands`` (2, 3),
    the robot's arms at ``arms`` (2, 4, 3) (shoulders, elbows, wrists and hands, left arm first)."""
    prims: list[Primitive] = [table_primitive()]
    prims += object_primitives(model, position, rotation)
    prims += demonstrator_primitives(demonstrator_pose(stance, hands[0], hands[1]))
    prims += robot_arm_primitives(arms)
    height = max(float(position[2]) - model.half_height - TABLE_HEIGHT, 0.0)
    shadow = BlobShadow(tuple(position[:2]), 0.035 * (1.0 + 4.0 * height), 0.45 / (1.0 + 20.0 * height))
    return Scene(primitives=prims, shadows=[shadow])


def _camera(head: np.ndarray, camera: str) -> Camera:
    """The head camera with the head joints at ``head`` (2,) (yaw, pitch)."""
    pose = robot.camera_pose(float(head[0]), float(head[1]), camera=camera)
    w, h = nao.CAMERA_RESOLUTION
    return Camera(pose.position, pose.rotation, int(w), int(h), nao.CAMERA_HFOV, nao.CAMERA_VFOV)


@dataclass
class _Phase:
    """The phase under way: its plane, its contacts, the toy's yaw at every PID sample, the
    scripted hand's path (None in the robot's phase), and who holds the toy when it is held."""

    index: int
    plane: Plane
    contacts: PhaseContacts
    yaw: np.ndarray
    track: HandTrack | None
    targets: np.ndarray | None
    holder: int


class CycleRun:
    """One imitative interaction cycle stepped one recorded step (400 ms) at a time: the
    demonstrator scripted by the combination (``object``, ``action``, ``position``) and the
    recording's demonstrator, the robot's arms given step by step.

    After construction and after each :meth:`step`, :attr:`joints` (10,) and :attr:`image`
    (120, 160, 3) uint8 (None without ``render_images``) are what the robot senses at the start of
    step :attr:`k`; :meth:`step` takes the robot's eight arm joints at the end of that step
    (radians, clipped into their limits) and whether its hands grip (it matters only in the
    imitation phase, the one phase in which the robot's hands touch the toy). After
    :attr:`total` steps :attr:`done` is True and :meth:`cycle` gives the recording.
    :func:`simulate_cycle` is this loop fed :meth:`recording_arms` and the plan's grip, so a run
    given the same arms and grip records the same cycle, bit for bit. The arguments are
    :func:`simulate_cycle`'s; ``arms`` (8,) are the arm joints at the start (default: the
    recording's, :meth:`recording_arms` ``[0]``); with ``final_frame`` the last step also senses
    the state after the cycle (not part of the recording). :attr:`imitation_path` is the toy's
    (u, v, tilt) in the robot's plane at every PID sample of the imitation phase so far.
    """

    def __init__(
        self,
        object: str,
        action: str,
        position: float,
        *,
        recording: int = 0,
        seed: int = 0,
        config: CycleConfig | None = None,
        render_images: bool = True,
        arms: np.ndarray | None = None,
        final_frame: bool = False,
    ) -> None:
        self.object, self.action = tasks.parse_object(object), tasks.parse_action(action)
        self.position = tasks.parse_position(position)
        self.config = cfg = config if config is not None else CycleConfig()
        if int(recording) < 0:
            raise ConfigError(f"recording must be >= 0, got {recording}")
        self.recording, self.seed = int(recording), int(seed)
        self._seq = cycle_seed(self.seed, self.object, self.action, self.position, self.recording)
        demo_seq, pixel_seq = (
            np.random.SeedSequence(self._seq.entropy, spawn_key=(*self._seq.spawn_key, i)) for i in (1, 2)
        )
        rng = np.random.default_rng(demo_seq)
        self.demonstrator = FIXED_DEMONSTRATOR if cfg.demonstrator is None else cfg.demonstrator.draw(rng)
        self._pixel_rng = np.random.default_rng(pixel_seq)
        self.plan = tasks.robot_plan(self.object, self.action, cfg.phase_steps, cfg.handover)
        self.render_images, self.final_frame = bool(render_images), bool(final_frame)
        self.imitation_path: list[tuple[float, float, float]] = []
        self.model = object_model(self.object)
        self.stance = self.position + self.demonstrator.stance
        self._rest_right, self._rest_left = tasks.demonstrator_rest(self.stance)
        self._yaw_designed = tasks.object_yaw_demonstration(self.stance)
        self._settle_at = (0, cfg.phase_steps[0]) if cfg.handover == "canonical" else (0,)
        self._limits = robot.joint_limits()[2:]
        self.total = cfg.total_steps
        self.k = 0
        self._arms = self.recording_arms()[0] if arms is None else self._clip(arms)
        self._record: dict[str, list[np.ndarray]] = {
            name: []
            for name in (
                "joints",
                "object_positions",
                "object_rotations",
                "object_pixels",
                "hands",
                "grasped",
                "images",
            )
        }
        self._phase = self._begin(0, np.zeros(3))
        self._observe()

    def recording_arms(self) -> np.ndarray:
        """The robot's arms in this cycle's recording (T + 1, 8) radians at every step boundary: the
        plan's joints plus the augmentation noise (variance ``config.noise_variance``, from the
        recording's own stream), clipped into the joint limits; the state after the cycle (not
        recorded) stays as designed."""
        rng = np.random.default_rng(self._seq)
        plan = self.plan
        arms = plan.arms + rng.normal(0.0, math.sqrt(self.config.noise_variance), size=plan.arms.shape)
        arms = np.clip(arms, self._limits[:, 0], self._limits[:, 1])
        arms[-1] = plan.arms[-1]
        return arms

    def recording_grip(self) -> np.ndarray:
        """Whether the robot's hands grip during each step of this cycle's recording (T,) bool:
        the plan's grip in the imitation phase, open elsewhere."""
        n_demo, n_pass, n_imit, _ = self.config.phase_steps
        grip = np.zeros(self.total, dtype=bool)
        grip[n_demo + n_pass : n_demo + n_pass + n_imit] = self.plan.closed
        return grip

    @property
    def done(self) -> bool:
        """Whether every step of the cycle has been taken."""
        return self.k >= self.total

    @property
    def phase(self) -> int:
        """The phase of step :attr:`k` (an index into :data:`~devdraw.viewpoint.world.tasks.PHASES`)."""
        return self._phase.index

    def _clip(self, arms: np.ndarray) -> np.ndarray:
        a = np.asarray(arms, dtype=np.float64)
        if a.shape != (8,):
            raise ShapeError(f"the robot's arms are eight joints, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise NonFiniteError("the robot's arm joints must be finite")
        return np.clip(a, self._limits[:, 0], self._limits[:, 1])

    def _begin(self, index: int, start_xyz: np.ndarray) -> _Phase:
        """Start phase ``index`` with the toy at ``start_xyz`` (3,) (ignored by the demonstration,
        which starts at the toy's designed spot, and by the canonical hand-over)."""
        cfg, model, who, k = self.config, self.model, self.demonstrator, SAMPLES_PER_STEP
        n = cfg.phase_steps[index]
        yaw_robot = tasks.OBJECT_YAW_ROBOT
        track: HandTrack | None
        if index == 0:  # (i) the demonstration
            yaw_demo = self._yaw_designed + who.toy_turn
            plane, track = tasks.demonstration_track(
                model,
                self.action,
                self.stance,
                n,
                performance=who.demonstration,
                toy_shift=who.toy_shift,
                toy_turn=who.toy_turn,
            )
            sil = tasks.silhouette(model, yaw_demo, plane.e_u)
            start_xyz = plane.to_world(np.array([0.0, -sil.bottom]))
            yaw = np.full(n * k + 1, yaw_demo)
        elif index in (1, 3):  # (ii) passed to the robot's spot, (iv) taken back to the demonstrator's
            if (
                index == 1 and cfg.handover == "canonical"
            ):  # from the toy's designed start, whatever the demonstration did
                designed = tasks.demonstration_plane(self.stance)
                sil0 = tasks.silhouette(model, self._yaw_designed, designed.e_u)
                start_xyz, yaw_from = designed.to_world(np.array([0.0, -sil0.bottom])), self._yaw_designed
            elif index == 1:
                yaw_from = self._yaw_designed + who.toy_turn
            else:
                yaw_from = yaw_robot
            spot, yaw_to = (
                (ROBOT_WORKSPOT, yaw_robot) if index == 1 else (demonstrator_workspot(self.stance), self._yaw_designed)
            )
            performance = who.pass_to_robot if index == 1 else who.pass_back
            plane, track, carry = tasks.pass_track(
                model, start_xyz, spot, yaw_from, self._rest_right, n, performance=performance
            )
            sil = tasks.silhouette(model, yaw_from, plane.e_u)
            yaw = _blend_yaw(yaw_from, yaw_to, np.interp(np.arange(n * k + 1) / k, np.arange(n + 1), carry))
        else:  # (iii) the robot imitates with both hands, in its own plane through the toy
            plane = Plane(origin=np.array([start_xyz[0], start_xyz[1], TABLE_HEIGHT]), e_u=np.array([0.0, 1.0, 0.0]))
            sil = tasks.silhouette(model, yaw_robot, plane.e_u)
            track, yaw = None, np.full(n * k + 1, yaw_robot)
        start = plane.to_plane(start_xyz)
        toy = (float(start[0]), max(float(start[1]), -sil.bottom), 0.0)
        if track is not None:
            uvw = plane.to_plane(track.positions)
            targets, hands, radii = substep_targets(uvw, cfg.substeps), [uvw[0]], [track.radius]
        else:  # the robot's hands from its arms now (as a pair of rows, as in every later step)
            pair = _robot_hands(np.stack([self._arms, self._arms]))
            targets, hands, radii = (
                None,
                [plane.to_plane(pair[:, i])[0] for i in range(2)],
                [tasks.ROBOT_HAND_RADIUS] * 2,
            )
        contacts = PhaseContacts(
            plane, sil, model.mass, toy, hands, radii, step_seconds=cfg.step_seconds, substeps=cfg.substeps
        )
        if track is None:
            self.imitation_path.append(contacts.pose())
        self._toy(plane, contacts.pose(), yaw[0])
        holder = GRASP_ROBOT if track is None else GRASP_DEMONSTRATOR
        return _Phase(index, plane, contacts, yaw, track, targets, holder)

    def _toy(self, plane: Plane, pose: tuple[float, float, float] | np.ndarray, yaw: float) -> None:
        """The toy now, from its pose in ``plane`` and its yaw."""
        self._toy_position = plane.to_world(np.asarray(pose[:2], dtype=np.float64))
        self._toy_rotation = _tilted(plane, pose[2], yaw)

    def _observe(self) -> None:
        """Record what the robot senses at the start of step :attr:`k`."""
        if self.k in self._settle_at:  # a new segment: a neck that remembers nothing before it
            self._neck = _Neck(self.config.camera, self.config.pid, self.config.step_seconds / SAMPLES_PER_STEP)
            self._neck.settle(self._toy_position)
        head = np.array([self._neck.yaw, self._neck.pitch])
        self.joints = np.concatenate([head, self._arms])
        ph = self._phase
        j = self.k - sum(self.config.phase_steps[: ph.index])
        right = ph.track.positions[j] if ph.track is not None else self._rest_right
        hands = np.stack([right, self._rest_left])
        rec = self._record
        rec["joints"].append(self.joints)
        rec["object_positions"].append(self._toy_position)
        rec["object_rotations"].append(self._toy_rotation)
        rec["object_pixels"].append(np.array(self._neck.pixel(self._toy_position)))
        rec["hands"].append(hands)
        self.image: np.ndarray | None = None
        if self.render_images:
            arm_points = np.stack(
                [
                    robot.arm_points(self._arms[robot.ARM_JOINTS[s].start - 2 : robot.ARM_JOINTS[s].stop - 2], s)
                    for s in ("left", "right")
                ]
            )
            image = render(
                _scene(self.model, self._toy_position, self._toy_rotation, self.stance, hands, arm_points),
                _camera(head, self.config.camera),
            )
            if self.config.pixel_noise > 0:
                noisy = image + self._pixel_rng.normal(0.0, self.config.pixel_noise, size=image.shape)
                image = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
            self.image = image
            rec["images"].append(image)

    def step(self, arms: np.ndarray, grip: bool = False) -> None:
        """Take step :attr:`k`: the robot's arms move to ``arms`` (8,) radians by its end, its hands
        gripping if ``grip``; the toy, the demonstrator and the neck move with them."""
        if self.done:
            raise StageError(f"the cycle is over after {self.total} steps: start a new CycleRun")
        nxt = self._clip(arms)
        ph, cfg = self._phase, self.config
        first = sum(cfg.phase_steps[: ph.index])
        j = self.k - first
        if ph.targets is not None:
            rows = slice(j * cfg.substeps, (j + 1) * cfg.substeps)
            targets, closed = [ph.targets[rows]], bool(ph.track.closed[j])  # type: ignore[union-attr]
        else:
            pair = _robot_hands(np.stack([self._arms, nxt]))
            targets = [substep_targets(ph.plane.to_plane(pair[:, i]), cfg.substeps) for i in range(2)]
            closed = bool(grip)
        self._neck.update(self._toy_position)
        samples = ph.contacts.step(targets, closed)
        if ph.track is None:
            self.imitation_path += [(float(p[0]), float(p[1]), float(p[2])) for p in samples]
        for s in samples[:-1]:
            self._neck.update(ph.plane.to_world(s[:2]))
        self._record["grasped"].append(np.array(ph.holder if ph.contacts.grasped else GRASP_NONE, dtype=np.int8))
        self._arms, self.k = nxt, self.k + 1
        end = samples[-1]
        if j + 1 == cfg.phase_steps[ph.index] and ph.index < 3:
            self._phase = self._begin(ph.index + 1, ph.plane.to_world(end[:2]))
        else:
            self._toy(ph.plane, end, ph.yaw[(j + 1) * SAMPLES_PER_STEP])
        if not self.done or self.final_frame:
            self._observe()

    def cycle(self) -> Cycle:
        """The recording of the whole cycle (:class:`Cycle`), once :attr:`done`."""
        if not self.done:
            raise StageError(f"the cycle has {self.total - self.k} steps to go: call step() until done")
        rec = {name: rows[: self.total] for name, rows in self._record.items()}
        return Cycle(
            object=self.object,
            action=self.action,
            position=self.position,
            recording=self.recording,
            seed=self.seed,
            config=self.config,
            joints=np.stack(rec["joints"]),
            phases=np.repeat(np.arange(4, dtype=np.int8), self.config.phase_steps),
            object_positions=np.stack(rec["object_positions"]),
            object_rotations=np.stack(rec["object_rotations"]),
            object_pixels=np.stack(rec["object_pixels"]),
            demonstrator_hands=np.stack(rec["hands"]),
            grasped=np.array(rec["grasped"], dtype=np.int8),
            images=np.stack(rec["images"]) if self.render_images else None,
            demonstrator=self.demonstrator,
        )


def simulate_cycle(
    object: str,
    action: str,
    position: float,
    *,
    recording: int = 0,
    seed: int = 0,
    config: CycleConfig | None = None,
    render_images: bool = True,
) -> Cycle:
    """Simulate one imitative interaction cycle.

    ``object`` ("chick" | "watering-can"), ``action`` ("move-side" | "move-up"), ``position``:
    the positional relation in degrees, [0, 360); ``recording``: which of the repeated recordings
    (each draws its own arm noise, and in the varied world its own demonstrator and pixel
    noise); ``seed``: the base seed (with the combination and the recording it keys the cycle's
    random streams, :func:`cycle_seed`: the arm noise from the stream itself, the demonstrator
    and the pixel noise from two streams spawned from it). Same arguments, same cycle, bit for
    bit. ``render_images=False`` skips the camera images (``images`` is None).

    With the canonical hand-over the demonstration and the rest of the cycle are recorded as two
    segments, as the paper recorded its phases: the passing starts from the toy's designed start,
    and the neck settles on the toy at the start of each segment. The cycle is stepped by
    :class:`CycleRun`, the robot's arms its recording's (:meth:`CycleRun.recording_arms`).
    """
    run = CycleRun(object, action, position, recording=recording, seed=seed, config=config, render_images=render_images)
    arms, grip = run.recording_arms(), run.recording_grip()
    for k in range(run.total):
        run.step(arms[k + 1], bool(grip[k]))
    return run.cycle()
