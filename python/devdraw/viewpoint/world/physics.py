"""Paper 2's world: contact physics (pymunk) in each phase's action plane, the neck PID, and one
imitative interaction cycle with the robot's camera images.

This is the only module of devdraw that imports pymunk (the ``viewpoint`` extra: without it,
importing this module raises a one-line :class:`~devdraw.MissingExtraError`). Each phase's
contacts run in a vertical plane (see :mod:`devdraw.viewpoint.world.tasks`): the table top is a
static segment, the toy a dynamic convex polygon (its silhouette in the plane) under gravity with
friction, and each hand a kinematic circle that follows its designed path. While a hand is closed
and touches the toy, a grasp holds it: a pivot joint and a gear joint (a weld, with a finite force
so the table still wins) between the toy and a kinematic grip that follows the hands. A hand off the
plane (passing around, |w| > 1.5 cm) does not collide.

The neck PID turns the head so the toy's centroid (the centre of its bounding box) stays at the
image centre: on the centroid's image offset, as horizontal and vertical angles, at 10 Hz,
within HeadYaw's limits and HeadPitch's yaw-dependent limits (no integration while saturated).
The world as a whole, its frames and its deviations from the paper: ``docs/world.md``.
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
from devdraw.errors import ConfigError, DivergenceError
from devdraw.extras import require
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.demonstrator import FIXED_DEMONSTRATOR, WORLD_NAMES, Demonstrator, DemonstratorVariation
from devdraw.viewpoint.world.render import BlobShadow, Camera, Primitive, Scene, render
from devdraw.viewpoint.world.scene import (
    OBJECTS,
    ROBOT_WORKSPOT,
    TABLE_CENTER,
    TABLE_HEIGHT,
    TABLE_RADIUS,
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
from devdraw.viewpoint.world.tasks import PHASE_STEPS, STEP_SECONDS, HandTrack, Plane, Silhouette

try:
    import pymunk
except ModuleNotFoundError:
    require("pymunk", purpose="paper 2's world")  # raises the one-line MissingExtraError naming the extra
    raise

__all__ = [
    "PIDGains",
    "WORLDS",
    "CycleConfig",
    "PhaseResult",
    "simulate_phase",
    "Cycle",
    "simulate_cycle",
    "cycle_seed",
    "GRASP_NONE",
    "GRASP_DEMONSTRATOR",
    "GRASP_ROBOT",
]

GRASP_NONE, GRASP_DEMONSTRATOR, GRASP_ROBOT = 0, 1, 2
"""Who holds the toy during a step."""

_GRAVITY = 9.81
_W_TOLERANCE = 0.015  # a hand farther than this from the plane does not touch the toy
_GRASP_TOLERANCE = 0.005  # a closed hand this close to the toy's outline grips it
_GRASP_FORCE = 30.0  # N, the weld's strength (the toys weigh 40 g and 80 g)
_GRASP_TORQUE = 2.0  # N m
_SAMPLES_PER_STEP = 4  # PID updates per recorded step (10 Hz at 400 ms)
_REST_DEPTH = 1e-4  # m: how far a toy resting on the table sinks into it (half the collision slop)
_HAND_MASS = 1.0  # kg: a hand is much heavier than a toy
_HAND_FORCE = 40.0  # N: how hard a hand can be pulled along its path
MIN_VARIED_PHASE_STEPS = 8
"""The shortest phase a varied demonstrator performs: a shifted, sped-up 4-step passing can leave
the hand no step to hold the toy (a dataset of such cycles diverged)."""


def _without_gravity(body: pymunk.Body, gravity: pymunk.Vec2d, damping: float, dt: float) -> None:
    """A hand's velocity update: held up by its arm, it feels no gravity."""
    pymunk.Body.update_velocity(body, (0.0, 0.0), damping, dt)


@dataclass(frozen=True)
class PIDGains:
    """Neck PID gains on the angular image offset: ``kp`` 1/s, ``ki`` 1/s^2, ``kd`` (dimensionless);
    ``max_speed`` rad/s limits each head joint's speed."""

    kp: float = 6.0
    ki: float = 2.0
    kd: float = 0.1
    max_speed: float = 2.0


@dataclass(frozen=True)
class CycleConfig:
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

    def __post_init__(self) -> None:
        steps = tuple(int(s) for s in self.phase_steps)
        if len(steps) != 4 or min(steps) < 4:
            raise ConfigError(f"phase_steps must be four counts of at least 4 steps, got {self.phase_steps}")
        object.__setattr__(self, "phase_steps", steps)
        if not (self.step_seconds > 0 and np.isfinite(self.step_seconds)):
            raise ConfigError(f"step_seconds must be positive, got {self.step_seconds}")
        if int(self.substeps) < _SAMPLES_PER_STEP or int(self.substeps) % _SAMPLES_PER_STEP:
            raise ConfigError(f"substeps must be a positive multiple of {_SAMPLES_PER_STEP}, got {self.substeps}")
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

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready description."""
        return {
            "phase_steps": list(self.phase_steps),
            "step_seconds": self.step_seconds,
            "substeps": self.substeps,
            "noise_variance": self.noise_variance,
            "camera": self.camera,
            "pid": {"kp": self.pid.kp, "ki": self.pid.ki, "kd": self.pid.kd, "max_speed": self.pid.max_speed},
            "demonstrator": None if self.demonstrator is None else self.demonstrator.to_dict(),
            "handover": self.handover,
            "pixel_noise": self.pixel_noise,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> CycleConfig:
        """Inverse of :meth:`to_dict`; a description without the world's keys (written before the
        demonstrator varied) is the fixed world."""
        demo = d.get("demonstrator")
        return cls(
            demonstrator=None if demo is None else DemonstratorVariation.from_dict(demo),
            handover=str(d.get("handover", "continuous")),
            pixel_noise=float(d.get("pixel_noise", 0.0)),
            phase_steps=tuple(d["phase_steps"]),  # checked and made ints by __post_init__
            step_seconds=float(d["step_seconds"]),
            substeps=int(d["substeps"]),
            noise_variance=float(d["noise_variance"]),
            camera=str(d["camera"]),
            pid=PIDGains(**d["pid"]),
        )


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


# --- contact physics in one plane -----------------------------------------------------------------


@dataclass(frozen=True)
class PhaseResult:
    """The toy through one phase: ``poses`` (n * k + 1, 3) its origin (u, v) in metres and its tilt
    in radians in the plane at every PID sample (k per step, the last is the phase's end);
    ``grasped`` (n,) bool, whether the hands held it at the end of each step."""

    poses: np.ndarray
    grasped: np.ndarray


def _table_span(plane: Plane) -> tuple[float, float]:
    """Where the plane's line crosses the round table, as (u_min, u_max)."""
    c = np.array([TABLE_CENTER[0], TABLE_CENTER[1]])
    o = plane.origin[:2] - c
    e = plane.e_u[:2]
    b = o @ e
    disc = b * b - (o @ o - TABLE_RADIUS**2)
    if disc <= 0:
        raise ConfigError("an action plane misses the table")
    s = math.sqrt(disc)
    return -b - s, -b + s


_NO_TOUCH = pymunk.ShapeFilter(mask=0)  # a hand off the plane
_FREE = pymunk.ShapeFilter()
_HELD = pymunk.ShapeFilter(group=1)  # the toy and the hands that hold it do not collide


def _space(plane: Plane) -> pymunk.Space:
    """An empty space under gravity holding the table top: a static segment where the plane's
    line crosses the table (v = 0 is the table's surface)."""
    space = pymunk.Space()
    space.gravity = (0.0, -_GRAVITY)
    space.iterations = 20
    space.collision_slop = 2e-4
    u0, u1 = _table_span(plane)
    table = pymunk.Segment(space.static_body, (u0, -0.005), (u1, -0.005), 0.005)
    table.friction = 0.8
    space.add(table)
    return space


def _add_toy(
    space: pymunk.Space, silhouette: Silhouette, mass: float, start: tuple[float, float, float]
) -> tuple[pymunk.Body, pymunk.Poly]:
    """The toy, a convex polygon of ``mass`` kg, at ``start`` (u, v, tilt); one starting on the
    table starts at its resting depth, not above it."""
    body = pymunk.Body()
    toy = pymunk.Poly(body, [(float(p[0]), float(p[1])) for p in silhouette.hull])
    toy.mass = mass
    toy.friction = 0.7
    v0 = float(start[1])
    if v0 < -silhouette.bottom + 1e-3:
        v0 = -silhouette.bottom - _REST_DEPTH
    body.position = (float(start[0]), v0)
    body.angle = float(start[2])
    space.add(body, toy)
    return body, toy


@dataclass(frozen=True)
class _Hand:
    """A hand in the plane: a heavy ``body`` without gravity and its contact circle ``shape``,
    pulled by a force-limited pivot to a kinematic ``target`` that moves along the hand's path
    (so a squeeze against the table or the other hand stays bounded)."""

    target: pymunk.Body
    body: pymunk.Body
    shape: pymunk.Circle


def _add_hand(space: pymunk.Space, radius: float, start_uv: np.ndarray) -> _Hand:
    target = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    target.position = (float(start_uv[0]), float(start_uv[1]))
    body = pymunk.Body(mass=_HAND_MASS, moment=float("inf"))
    body.position = target.position
    body.velocity_func = _without_gravity
    shape = pymunk.Circle(body, radius)
    shape.friction = 1.0
    drive = pymunk.PivotJoint(target, body, (0.0, 0.0), (0.0, 0.0))
    drive.max_force = _HAND_FORCE
    drive.max_bias = 1.0
    space.add(target, body, shape, drive)
    return _Hand(target, body, shape)


def _substep_targets(uvw: np.ndarray, substeps: int) -> np.ndarray:
    """A path (n + 1, 3) at the step boundaries, linearly interpolated to the end of every
    physics step: (n * substeps, 3)."""
    frac = (np.arange(substeps) + 1.0) / substeps
    seg = uvw[:-1, None, :] + frac[None, :, None] * (uvw[1:] - uvw[:-1])[:, None, :]
    return seg.reshape(-1, 3)


def _weld(space: pymunk.Space, grip: pymunk.Body, body: pymunk.Body) -> list[pymunk.Constraint]:
    """Hold the toy to the grip: a pivot and a gear joint with finite force and torque."""
    pivot = pymunk.PivotJoint(grip, body, body.position)
    gear = pymunk.GearJoint(grip, body, body.angle - grip.angle, 1.0)
    pivot.max_force = _GRASP_FORCE
    gear.max_force = _GRASP_TORQUE
    weld: list[pymunk.Constraint] = [pivot, gear]
    space.add(*weld)
    return weld


class _Contacts:
    """One phase's space and what changes in it while it runs: the hands' kinematic targets and
    the grip (the hands' mean) follow their paths, a hand off the plane stops touching, and a weld
    holds the toy while the hands grip it."""

    def __init__(
        self,
        plane: Plane,
        silhouette: Silhouette,
        mass: float,
        start: tuple[float, float, float],
        hands: list[HandTrack],
        substeps: int,
    ) -> None:
        self.space = _space(plane)
        self.body, self.toy = _add_toy(self.space, silhouette, mass, start)
        uvw = [plane.to_plane(h.positions) for h in hands]  # hand paths in plane coordinates
        self.targets = [_substep_targets(c, substeps) for c in uvw]
        self.hands = [_add_hand(self.space, h.radius, c[0]) for h, c in zip(hands, uvw, strict=True)]
        self.grip = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        mean0 = np.mean([c[0, :2] for c in uvw], axis=0)
        self.grip.position = (float(mean0[0]), float(mean0[1]))
        self.space.add(self.grip)
        self.grip_targets = np.mean(self.targets, axis=0)
        self.filters: list[pymunk.ShapeFilter | None] = [None] * len(hands)
        self.weld: list[pymunk.Constraint] = []

    def pose(self) -> tuple[float, float, float]:
        """The toy's (u, v, tilt), metres and radians."""
        return (self.body.position.x, self.body.position.y, self.body.angle)

    def drive(self, j: int, inv_dt: float) -> None:
        """Aim the hands' targets and the grip at where they are at the end of physics step ``j``
        (``inv_dt`` = 1 / its length, 1/s)."""
        for i, hand in enumerate(self.hands):
            tx, ty, tw = self.targets[i][j]
            p = hand.target.position
            hand.target.velocity = ((tx - p.x) * inv_dt, (ty - p.y) * inv_dt)
            want = _HELD if self.weld else (_FREE if abs(tw) < _W_TOLERANCE else _NO_TOUCH)
            if self.filters[i] is not want:
                hand.shape.filter = want
                self.filters[i] = want
        g = self.grip.position
        self.grip.velocity = ((self.grip_targets[j, 0] - g.x) * inv_dt, (self.grip_targets[j, 1] - g.y) * inv_dt)

    def grasp_if_touching(self, j: int) -> None:
        """Weld the toy to the grip if every hand is in the plane and on the toy's outline."""
        touching = all(
            abs(self.targets[i][j][2]) < _W_TOLERANCE
            and self.toy.point_query(hand.body.position).distance <= hand.shape.radius + _GRASP_TOLERANCE
            for i, hand in enumerate(self.hands)
        )
        if touching:
            self.weld = _weld(self.space, self.grip, self.body)
            self.toy.filter = _HELD
            for i, hand in enumerate(self.hands):
                hand.shape.filter = _HELD
                self.filters[i] = _HELD

    def release(self) -> None:
        self.space.remove(*self.weld)
        self.weld = []
        self.toy.filter = _FREE


def simulate_phase(
    *,
    silhouette: Silhouette,
    mass: float,
    plane: Plane,
    start: tuple[float, float, float],
    hands: list[HandTrack],
    step_seconds: float,
    substeps: int,
    samples_per_step: int = _SAMPLES_PER_STEP,
) -> PhaseResult:
    """Simulate one phase's contacts in ``plane``.

    ``silhouette``: the toy's outline in the plane (its frame); ``mass`` kg; ``start`` (u, v,
    tilt) of the toy's origin, metres and radians; ``hands``: the hands of one actor (all must be
    closed and touching to grip); ``substeps`` physics steps per recorded step of
    ``step_seconds``, the toy's pose sampled ``samples_per_step`` times per step.
    """
    n = len(hands[0].closed)
    if any(len(h.closed) != n for h in hands):
        raise ConfigError("all hands of a phase need the same number of steps")
    if substeps % samples_per_step:
        raise ConfigError("substeps must be a multiple of samples_per_step")
    dt = step_seconds / substeps
    contacts = _Contacts(plane, silhouette, mass, start, hands, substeps)
    poses = np.empty((n * samples_per_step + 1, 3))
    poses[0] = contacts.pose()
    grasped = np.zeros(n, dtype=bool)
    every = substeps // samples_per_step
    inv_dt = 1.0 / dt
    i_sample = 1
    for k in range(n):
        closed = all(bool(h.closed[k]) for h in hands)
        first_closed = closed and (k == 0 or not all(bool(h.closed[k - 1]) for h in hands))
        if contacts.weld and not closed:
            contacts.release()
        for s in range(substeps):
            j = k * substeps + s
            contacts.drive(j, inv_dt)
            if first_closed and not contacts.weld:
                contacts.grasp_if_touching(j)
            contacts.space.step(dt)
            if (s + 1) % every == 0:
                poses[i_sample] = contacts.pose()
                i_sample += 1
        grasped[k] = bool(contacts.weld)
    if not np.all(np.isfinite(poses)) or np.any(np.abs(poses[:, :2] - poses[0, :2]) > 1.0):
        raise DivergenceError("the contact simulation diverged (the toy left the table)")
    return PhaseResult(poses=poses, grasped=grasped)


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
        pose = robot.camera_pose(float(self.joints[k, 0]), float(self.joints[k, 1]), camera=self.config.camera)
        w, h = nao.CAMERA_RESOLUTION
        return Camera(pose.position, pose.rotation, int(w), int(h), nao.CAMERA_HFOV, nao.CAMERA_VFOV)

    def scene(self, k: int) -> Scene:
        """Everything in the room at step ``k``, as renderer primitives."""
        model = object_model(self.object)
        prims: list[Primitive] = [table_primitive()]
        prims += object_primitives(model, self.object_positions[k], self.object_rotations[k])
        stance = self.position + self.demonstrator.stance
        pose = demonstrator_pose(stance, self.demonstrator_hands[k, 0], self.demonstrator_hands[k, 1])
        prims += demonstrator_primitives(pose)
        prims += robot_arm_primitives(self.robot_arm_points[k])
        height = max(float(self.object_positions[k, 2]) - model.half_height - TABLE_HEIGHT, 0.0)
        shadow = BlobShadow(
            tuple(self.object_positions[k, :2]), 0.035 * (1.0 + 4.0 * height), 0.45 / (1.0 + 20.0 * height)
        )
        return Scene(primitives=prims, shadows=[shadow])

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


def _tilted(plane: Plane, tilt: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Rotations (N, 3, 3): a toy turned by ``yaw`` (N,) about the vertical, then tilted by
    ``tilt`` (N,) in the plane."""
    n = plane.normal
    return np.stack([rot_axis(n, float(t)) @ rot_z(float(y)) for t, y in zip(tilt, yaw, strict=True)])


def _blend_yaw(a: float, b: float, s: np.ndarray) -> np.ndarray:
    d = (b - a + np.pi) % (2.0 * np.pi) - np.pi  # the shorter way round
    return a + s * d


def _noisy_arms(plan: tasks.RobotPlan, noise_variance: float, rng: np.random.Generator) -> np.ndarray:
    """The designed arm joints (T + 1, 8) plus the augmentation noise, clipped into the joint
    limits; the state after the cycle (not recorded) stays as designed."""
    arms = plan.arms + rng.normal(0.0, math.sqrt(noise_variance), size=plan.arms.shape)
    lim = robot.joint_limits()[2:]
    arms = np.clip(arms, lim[:, 0], lim[:, 1])
    arms[-1] = plan.arms[-1]
    return arms


def _robot_hands(arms: np.ndarray) -> np.ndarray:
    """The robot's hand positions (T + 1, 2, 3) metres (left first) for arm joints (T + 1, 8)."""
    return np.stack(
        [
            robot.arm_points(arms[:, robot.ARM_JOINTS[s].start - 2 : robot.ARM_JOINTS[s].stop - 2], s)[:, 3]
            for s in ("left", "right")
        ],
        axis=1,
    )


class _ToyPath:
    """The toy through the phases of a cycle, phase after phase, at every PID sample: positions
    (metres), rotations and who holds it."""

    def __init__(self, model: ObjectModel, cfg: CycleConfig) -> None:
        self.model = model
        self.cfg = cfg
        self.positions: list[np.ndarray] = []
        self.rotations: list[np.ndarray] = []
        self.grasped: list[np.ndarray] = []

    def phase(
        self, plane: Plane, sil: Silhouette, start_xyz: np.ndarray, tracks: list[HandTrack], yaw: np.ndarray, who: int
    ) -> np.ndarray:
        """Simulate a phase from the toy at ``start_xyz`` (3,) with the hands ``tracks`` of
        ``who``, the toy turned by ``yaw`` (one per sample and the end); returns where it ends (3,)."""
        start = plane.to_plane(start_xyz)
        res = simulate_phase(
            silhouette=sil,
            mass=self.model.mass,
            plane=plane,
            start=(float(start[0]), max(float(start[1]), -sil.bottom), 0.0),
            hands=tracks,
            step_seconds=self.cfg.step_seconds,
            substeps=self.cfg.substeps,
        )
        self.positions.append(plane.to_world(res.poses[:-1, :2]))
        self.rotations.append(_tilted(plane, res.poses[:-1, 2], yaw[:-1]))
        self.grasped.append(np.where(res.grasped, who, GRASP_NONE).astype(np.int8))
        return plane.to_world(res.poses[-1, :2])


def _play_phases(
    path: _ToyPath,
    object_name: str,
    action: str,
    theta: float,
    plan: tasks.RobotPlan,
    hands_robot: np.ndarray,
    who: Demonstrator,
) -> np.ndarray:
    """Run the four phases of a cycle into ``path``, the demonstrator performing as ``who``
    (standing at ``theta`` + its stance); returns the demonstrator's right hand at every step
    (T, 3) metres."""
    model, cfg, k = path.model, path.cfg, _SAMPLES_PER_STEP
    n_demo, n_pass, n_imit, n_back = cfg.phase_steps
    stance = theta + who.stance
    rest_right, _ = tasks.demonstrator_rest(stance)
    yaw_designed = tasks.object_yaw_demonstration(stance)
    yaw_demo = yaw_designed + who.toy_turn
    yaw_robot = tasks.OBJECT_YAW_ROBOT
    right_hand = []

    # (i) demonstration
    plane, track = tasks.demonstration_track(
        model, action, stance, n_demo, performance=who.demonstration, toy_shift=who.toy_shift, toy_turn=who.toy_turn
    )
    sil = tasks.silhouette(model, yaw_demo, plane.e_u)
    start = plane.to_world(np.array([0.0, -sil.bottom]))
    end = path.phase(plane, sil, start, [track], np.full(n_demo * k + 1, yaw_demo), GRASP_DEMONSTRATOR)
    right_hand.append(track.positions[:-1])

    # (ii) the demonstrator passes the toy to the robot's spot: from where the demonstration left
    # it, or (the canonical hand-over) from the toy's designed start, whatever the demonstration did
    if cfg.handover == "canonical":
        designed = tasks.demonstration_plane(stance)
        sil0 = tasks.silhouette(model, yaw_designed, designed.e_u)
        end, yaw_start = designed.to_world(np.array([0.0, -sil0.bottom])), yaw_designed
    else:
        yaw_start = yaw_demo
    plane, track, carry = tasks.pass_track(
        model, end, ROBOT_WORKSPOT, yaw_start, rest_right, n_pass, performance=who.pass_to_robot
    )
    sil = tasks.silhouette(model, yaw_start, plane.e_u)
    yaw = _blend_yaw(yaw_start, yaw_robot, np.interp(np.arange(n_pass * k + 1) / k, np.arange(n_pass + 1), carry))
    end = path.phase(plane, sil, end, [track], yaw, GRASP_DEMONSTRATOR)
    right_hand.append(track.positions[:-1])

    # (iii) the robot imitates with both hands, in its own plane through the toy
    plane = Plane(origin=np.array([end[0], end[1], TABLE_HEIGHT]), e_u=np.array([0.0, 1.0, 0.0]))
    sil = tasks.silhouette(model, yaw_robot, plane.e_u)
    s0 = n_demo + n_pass
    robot_tracks = [
        HandTrack(hands_robot[s0 : s0 + n_imit + 1, i], plan.closed, tasks.ROBOT_HAND_RADIUS) for i in range(2)
    ]
    end = path.phase(plane, sil, end, robot_tracks, np.full(n_imit * k + 1, yaw_robot), GRASP_ROBOT)
    right_hand.append(np.repeat(rest_right[None], n_imit, axis=0))

    # (iv) the demonstrator takes it back to their spot
    spot = demonstrator_workspot(stance)
    plane, track, carry = tasks.pass_track(model, end, spot, yaw_robot, rest_right, n_back, performance=who.pass_back)
    sil = tasks.silhouette(model, yaw_robot, plane.e_u)
    yaw = _blend_yaw(yaw_robot, yaw_designed, np.interp(np.arange(n_back * k + 1) / k, np.arange(n_back + 1), carry))
    path.phase(plane, sil, end, [track], yaw, GRASP_DEMONSTRATOR)
    right_hand.append(track.positions[:-1])
    return np.concatenate(right_hand)


def _follow(cfg: CycleConfig, centroid: np.ndarray, *, settle_at: tuple[int, ...] = (0,)) -> tuple[np.ndarray, _Neck]:
    """The neck following the toy's centroid (T * k, 3), k PID samples a step, settled on the
    toy's position beforehand at each step of ``settle_at`` (the starts of separately recorded
    segments; the first is step 0): head joints (T, 2) radians at the start of every step, and
    the neck."""
    k = _SAMPLES_PER_STEP
    total = len(centroid) // k
    neck = _Neck(cfg.camera, cfg.pid, cfg.step_seconds / k)
    head = np.empty((total, 2))
    for i in range(total * k):
        if i % k == 0 and i // k in settle_at:  # a new segment: a neck that remembers nothing before it
            neck = _Neck(cfg.camera, cfg.pid, cfg.step_seconds / k)
            neck.settle(centroid[i])
        if i % k == 0:
            head[i // k] = (neck.yaw, neck.pitch)
        neck.update(centroid[i])
    return head, neck


def _image_points(neck: _Neck, head: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Where the world points (T, 3) appear in the image with the head at ``head`` (T, 2): (T, 2)
    pixels, u right and v down."""
    pixels = np.empty((len(points), 2))
    w, h = nao.CAMERA_RESOLUTION
    fx = 0.5 * w / math.tan(0.5 * nao.CAMERA_HFOV)
    fy = 0.5 * h / math.tan(0.5 * nao.CAMERA_VFOV)
    for i in range(len(points)):
        neck.yaw, neck.pitch = head[i]
        a_h, a_v = neck.angles(points[i])
        pixels[i] = (0.5 * w - fx * math.tan(a_h), 0.5 * h - fy * math.tan(a_v))
    return pixels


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
    and the neck settles on the toy at the start of each segment.
    """
    object_name = tasks.parse_object(object)
    action = tasks.parse_action(action)
    theta = tasks.parse_position(position)
    cfg = config if config is not None else CycleConfig()
    if int(recording) < 0:
        raise ConfigError(f"recording must be >= 0, got {recording}")
    seq = cycle_seed(seed, object_name, action, theta, int(recording))
    rng = np.random.default_rng(seq)
    demo_seq, pixel_seq = (np.random.SeedSequence(seq.entropy, spawn_key=(*seq.spawn_key, i)) for i in (1, 2))
    who = FIXED_DEMONSTRATOR if cfg.demonstrator is None else cfg.demonstrator.draw(np.random.default_rng(demo_seq))
    total, k = cfg.total_steps, _SAMPLES_PER_STEP

    plan = tasks.robot_plan(object_name, action, cfg.phase_steps, cfg.handover)
    arms = _noisy_arms(plan, cfg.noise_variance, rng)
    path = _ToyPath(object_model(object_name), cfg)
    right_hand = _play_phases(path, object_name, action, theta, plan, _robot_hands(arms), who)
    pos_samples = np.concatenate(path.positions)  # (T * k, 3)
    rot_samples = np.concatenate(path.rotations)
    segments = (0, cfg.phase_steps[0]) if cfg.handover == "canonical" else (0,)
    head, neck = _follow(cfg, pos_samples, settle_at=segments)  # the toy's origin is the centre of its bounding box
    obj_pos = pos_samples[::k]
    left = np.repeat(tasks.demonstrator_rest(theta + who.stance)[1][None], total, axis=0)
    cycle = Cycle(
        object=object_name,
        action=action,
        position=theta,
        recording=int(recording),
        seed=int(seed),
        config=cfg,
        joints=np.concatenate([head, arms[:total]], axis=1),
        phases=np.repeat(np.arange(4, dtype=np.int8), cfg.phase_steps),
        object_positions=obj_pos,
        object_rotations=rot_samples[::k],
        object_pixels=_image_points(neck, head, obj_pos),
        demonstrator_hands=np.stack([right_hand, left], axis=1),
        grasped=np.concatenate(path.grasped),
        images=None,
        demonstrator=who,
    )
    if render_images:
        w, h = nao.CAMERA_RESOLUTION
        images = np.empty((total, int(h), int(w), 3), dtype=np.uint8)
        noise = np.random.default_rng(pixel_seq)
        for i in range(total):
            images[i] = cycle.render(i)
            if cfg.pixel_noise > 0:
                noisy = images[i] + noise.normal(0.0, cfg.pixel_noise, size=images[i].shape)
                images[i] = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
        cycle = dataclasses.replace(cycle, images=images)
    return cycle
