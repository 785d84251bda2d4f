"""Paper 2's contact physics (pymunk): one phase's toy, table and hands in the phase's action plane,
stepped one recorded step at a time.

This is the only module of devdraw that imports pymunk (the ``viewpoint`` extra: without it,
importing it raises a one-line :class:`~devdraw.MissingExtraError`). Each phase's contacts run in
a vertical plane (see :mod:`devdraw.viewpoint.world.tasks`): the table top is a static segment,
the toy a dynamic convex polygon (its silhouette in the plane) under gravity with friction, and
each hand a kinematic circle that follows its path. While a hand is closed and touches the toy, a
grasp holds it: a pivot joint and a gear joint (a weld, with a finite force so the table still
wins) between the toy and a kinematic grip that follows the hands. A hand off the plane (passing
around, |w| > 1.5 cm) does not collide.

:class:`PhaseContacts` is the one copy of these physics: :func:`simulate_phase` runs a whole phase
whose hand paths are known in advance, :class:`devdraw.viewpoint.world.physics.CycleRun` runs the
phases of a cycle step by step (the robot's hands known only one step ahead), and both give the
same toy, bit for bit, for the same hand paths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from devdraw.errors import ConfigError, DivergenceError
from devdraw.extras import require
from devdraw.viewpoint.world.names import SAMPLES_PER_STEP
from devdraw.viewpoint.world.scene import TABLE_CENTER, TABLE_RADIUS
from devdraw.viewpoint.world.tasks import HandTrack, Plane, Silhouette

try:
    import pymunk
except ModuleNotFoundError:
    require("pymunk", purpose="paper 2's world")  # raises the one-line MissingExtraError naming the extra
    raise

__all__ = ["SAMPLES_PER_STEP", "PhaseContacts", "PhaseResult", "simulate_phase", "substep_targets"]

_GRAVITY = 9.81
_W_TOLERANCE = 0.015  # a hand farther than this from the plane does not touch the toy
_GRASP_TOLERANCE = 0.005  # a closed hand this close to the toy's outline grips it
_GRASP_FORCE = 30.0  # N, the weld's strength (the toys weigh 40 g and 80 g)
_GRASP_TORQUE = 2.0  # N m
_REST_DEPTH = 1e-4  # m: how far a toy resting on the table sinks into it (half the collision slop)
_HAND_MASS = 1.0  # kg: a hand is much heavier than a toy
_HAND_FORCE = 40.0  # N: how hard a hand can be pulled along its path
_DIVERGED = 1.0  # m: a toy this far from where its phase began has left the table


def _without_gravity(body: pymunk.Body, gravity: pymunk.Vec2d, damping: float, dt: float) -> None:
    """A hand's velocity update: held up by its arm, it feels no gravity."""
    pymunk.Body.update_velocity(body, (0.0, 0.0), damping, dt)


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


def substep_targets(uvw: np.ndarray, substeps: int) -> np.ndarray:
    """A path (n + 1, 3) in plane coordinates at the step boundaries, linearly interpolated to the
    end of every physics step: (n * substeps, 3). Row by row, so the rows of one step are the same
    whether the path is given whole or one step (two boundaries) at a time."""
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


class PhaseContacts:
    """One phase's space, stepped one recorded step at a time: the toy starts at ``start``
    (u, v, tilt); the hands (of one actor: all must be closed and touching to grip) start at
    ``hands_uvw`` (one (3,) position in plane coordinates each) with contact radii ``radii``.
    Each :meth:`step` moves the hands' kinematic targets and the grip (the hands' mean) along
    that step's path, lets a hand off the plane stop touching, and welds the toy to the grip
    while the hands grip it."""

    def __init__(
        self,
        plane: Plane,
        silhouette: Silhouette,
        mass: float,
        start: tuple[float, float, float],
        hands_uvw: list[np.ndarray],
        radii: list[float],
        *,
        step_seconds: float,
        substeps: int,
        samples_per_step: int = SAMPLES_PER_STEP,
    ) -> None:
        if substeps % samples_per_step:
            raise ConfigError("substeps must be a multiple of samples_per_step")
        self.substeps, self.every = int(substeps), int(substeps) // int(samples_per_step)
        self.dt = step_seconds / substeps
        self.space = _space(plane)
        self.body, self.toy = _add_toy(self.space, silhouette, mass, start)
        self.hands = [_add_hand(self.space, r, c) for r, c in zip(radii, hands_uvw, strict=True)]
        self.grip = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        mean0 = np.mean([c[:2] for c in hands_uvw], axis=0)
        self.grip.position = (float(mean0[0]), float(mean0[1]))
        self.space.add(self.grip)
        self.filters: list[pymunk.ShapeFilter | None] = [None] * len(self.hands)
        self.weld: list[pymunk.Constraint] = []
        self.was_closed: bool | None = None  # None before the first step
        self.start = self.pose()

    def pose(self) -> tuple[float, float, float]:
        """The toy's (u, v, tilt), metres and radians."""
        return (self.body.position.x, self.body.position.y, self.body.angle)

    @property
    def grasped(self) -> bool:
        """Whether the hands hold the toy now."""
        return bool(self.weld)

    def step(self, targets: list[np.ndarray], closed: bool) -> np.ndarray:
        """One recorded step: the hands follow ``targets`` (one (substeps, 3) path each, plane
        coordinates at the end of every physics step: :func:`substep_targets`), gripping if
        ``closed``. Returns the toy's poses (samples_per_step, 3) sampled through the step (the
        last at its end). Raises :class:`~devdraw.DivergenceError` if the toy left the table."""
        first_closed = closed and not self.was_closed
        self.was_closed = bool(closed)
        if self.weld and not closed:
            self.release()
        grip_targets = np.mean(targets, axis=0)
        inv_dt = 1.0 / self.dt
        samples = np.empty((self.substeps // self.every, 3))
        for s in range(self.substeps):
            self._drive([t[s] for t in targets], grip_targets[s], inv_dt)
            if first_closed and not self.weld:
                self._grasp_if_touching([t[s] for t in targets])
            self.space.step(self.dt)
            if (s + 1) % self.every == 0:
                samples[s // self.every] = self.pose()
        if not np.all(np.isfinite(samples)) or np.any(np.abs(samples[:, :2] - np.array(self.start[:2])) > _DIVERGED):
            raise DivergenceError("the contact simulation diverged (the toy left the table)")
        return samples

    def _drive(self, targets: list[np.ndarray], grip_target: np.ndarray, inv_dt: float) -> None:
        """Aim the hands' targets and the grip at ``targets`` and ``grip_target`` (``inv_dt`` = 1 /
        the physics step, 1/s)."""
        for i, hand in enumerate(self.hands):
            tx, ty, tw = targets[i]
            p = hand.target.position
            hand.target.velocity = ((tx - p.x) * inv_dt, (ty - p.y) * inv_dt)
            want = _HELD if self.weld else (_FREE if abs(tw) < _W_TOLERANCE else _NO_TOUCH)
            if self.filters[i] is not want:
                hand.shape.filter = want
                self.filters[i] = want
        g = self.grip.position
        self.grip.velocity = ((grip_target[0] - g.x) * inv_dt, (grip_target[1] - g.y) * inv_dt)

    def _grasp_if_touching(self, targets: list[np.ndarray]) -> None:
        """Weld the toy to the grip if every hand is in the plane and on the toy's outline."""
        touching = all(
            abs(targets[i][2]) < _W_TOLERANCE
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
        """Let go of the toy."""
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
    samples_per_step: int = SAMPLES_PER_STEP,
) -> PhaseResult:
    """Simulate one phase's contacts in ``plane``, its hand paths known in advance.

    ``silhouette``: the toy's outline in the plane (its frame); ``mass`` kg; ``start`` (u, v,
    tilt) of the toy's origin, metres and radians; ``hands``: the hands of one actor (all must be
    closed and touching to grip); ``substeps`` physics steps per recorded step of
    ``step_seconds``, the toy's pose sampled ``samples_per_step`` times per step.
    """
    n = len(hands[0].closed)
    if any(len(h.closed) != n for h in hands):
        raise ConfigError("all hands of a phase need the same number of steps")
    uvw = [plane.to_plane(h.positions) for h in hands]  # hand paths in plane coordinates
    targets = [substep_targets(c, substeps) for c in uvw]
    contacts = PhaseContacts(
        plane,
        silhouette,
        mass,
        start,
        [c[0] for c in uvw],
        [h.radius for h in hands],
        step_seconds=step_seconds,
        substeps=substeps,
        samples_per_step=samples_per_step,
    )
    poses = np.empty((n * samples_per_step + 1, 3))
    poses[0] = contacts.pose()
    grasped = np.zeros(n, dtype=bool)
    for k in range(n):
        rows = slice(k * substeps, (k + 1) * substeps)
        closed = all(bool(h.closed[k]) for h in hands)
        poses[1 + k * samples_per_step : 1 + (k + 1) * samples_per_step] = contacts.step(
            [t[rows] for t in targets], closed
        )
        grasped[k] = contacts.grasped
    return PhaseResult(poses=poses, grasped=grasped)
