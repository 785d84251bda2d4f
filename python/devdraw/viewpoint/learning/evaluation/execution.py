"""The imitation executed in the world: the arm joints driven with the contact physics of the
imitation phase (:func:`devdraw.viewpoint.world.physics.simulate_phase`) and how the toy moved.

- :func:`execute_imitation` (:class:`Execution`, :func:`motion_of`): one cycle's joints; the hands
  grip on the true plan's schedule (:data:`WORLD_GRIP`), independent of the decision.
- :func:`reference_executions`: the recorded joints of every cycle, what a perfect imitation gives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from devdraw.errors import DivergenceError, ShapeError
from devdraw.viewpoint.learning.evaluation.cycles import ARM_COLUMNS, EvaluationCycles, phase_bounds
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.physics import CycleConfig, simulate_phase
from devdraw.viewpoint.world.scene import TABLE_HEIGHT, object_model
from devdraw.viewpoint.world.tasks import HandTrack, Plane

__all__ = [
    "LIFT_THRESHOLD",
    "SLIDE_THRESHOLD",
    "WORLD_GRIP",
    "Execution",
    "motion_of",
    "execute_imitation",
    "reference_executions",
]


LIFT_THRESHOLD = 0.03
"""A toy raised more than this (m) during the imitation was lifted: move-up (designed: 6 cm)."""
SLIDE_THRESHOLD = 0.025
"""A toy displaced sideways more than this (m) without being lifted was slid: move-side (designed: 5 cm)."""

WORLD_GRIP = "true_plan"
"""Whose grip schedule the world check executes the generated joints with: the true plan's (the
demonstrated object and action), recorded in :attr:`~.results.Imitation.world_grip`. Files
written before this was recorded used the decided trajectory's (``"decided"``)."""


@dataclass(frozen=True)
class Execution:
    """The toy in the robot's hands during an executed imitation: ``lift`` (m) the most it rose,
    ``slide`` (m) its sideways displacement at the end (along the robot's left, +y), ``grasped``
    the fraction of steps the hands held it, ``motion`` the action this amounts to
    (``"move-up"``, ``"move-side"`` or ``"none"``), ``path`` (n·k + 1, 3) its (u, v, tilt) in the
    action plane (u along +y, v up, metres; tilt radians)."""

    lift: float
    slide: float
    grasped: float
    motion: str
    path: np.ndarray


def motion_of(lift: float, slide: float) -> str:
    """The action a toy's motion amounts to: lifted more than :data:`LIFT_THRESHOLD` → move-up;
    else slid more than :data:`SLIDE_THRESHOLD` → move-side; else none."""
    if lift > LIFT_THRESHOLD:
        return "move-up"
    if abs(slide) > SLIDE_THRESHOLD:
        return "move-side"
    return "none"


def execute_imitation(
    arm_joints: np.ndarray,
    *,
    object: str,
    start: np.ndarray,
    closed: np.ndarray,
    config: CycleConfig,
) -> Execution:
    """Drive the robot's arms along ``arm_joints`` ((n_imit + 1, 8) scaled to [−1, 1], at the
    step boundaries of the imitation phase) with the real toy ``object`` in the world, which starts
    at ``start`` (3,) metres (where the passing left it); the hands grip during the steps where
    ``closed`` (n_imit,) is True (the recorded channels hold no gripper, so the caller gives a
    grip schedule: :func:`imitation_rows` gives the true plan's, :data:`WORLD_GRIP`). Joints are
    clipped to their limits."""
    q_s = np.asarray(arm_joints, dtype=np.float64)
    n_imit = int(config.phase_steps[2])
    if q_s.shape != (n_imit + 1, 8):
        raise ShapeError(f"arm_joints must have shape ({n_imit + 1}, 8), got {q_s.shape}")
    cl = np.asarray(closed, dtype=bool)
    if cl.shape != (n_imit,):
        raise ShapeError(f"closed must have shape ({n_imit},), got {cl.shape}")
    full = np.zeros((len(q_s), len(robot.JOINT_NAMES)))
    full[:, ARM_COLUMNS] = np.clip(q_s, -1.0, 1.0)
    q = robot.unscale_joints(full)[:, ARM_COLUMNS]
    hands = [
        robot.arm_points(q[:, robot.ARM_JOINTS[s].start - 2 : robot.ARM_JOINTS[s].stop - 2], s)[:, 3]
        for s in ("left", "right")
    ]
    model = object_model(tasks.parse_object(object))
    p0 = np.asarray(start, dtype=np.float64)
    plane = Plane(origin=np.array([p0[0], p0[1], TABLE_HEIGHT]), e_u=np.array([0.0, 1.0, 0.0]))
    sil = tasks.silhouette(model, tasks.OBJECT_YAW_ROBOT, plane.e_u)
    uvw = plane.to_plane(p0)
    tracks = [HandTrack(h, cl, tasks.ROBOT_HAND_RADIUS) for h in hands]
    res = simulate_phase(
        silhouette=sil,
        mass=model.mass,
        plane=plane,
        start=(float(uvw[0]), max(float(uvw[1]), -sil.bottom), 0.0),
        hands=tracks,
        step_seconds=config.step_seconds,
        substeps=config.substeps,
    )
    path = res.poses
    lift = float(path[:, 1].max() - path[0, 1])
    slide = float(path[-1, 0] - path[0, 0])
    return Execution(lift, slide, float(np.mean(res.grasped)), motion_of(lift, slide), path)


def _execute_generated(
    arm_joints: np.ndarray, *, object: str, start: np.ndarray, closed: np.ndarray, config: CycleConfig
) -> Execution:
    """:func:`execute_imitation` of generated joints; a contact simulation that diverges (the toy
    flung more than a metre, or non-finite) is a failed imitation: motion ``"diverged"``, lift and
    slide NaN, an empty path. (Recorded joints never diverge, so their execution raises.)"""
    try:
        return execute_imitation(arm_joints, object=object, start=start, closed=closed, config=config)
    except DivergenceError:
        return Execution(math.nan, math.nan, math.nan, "diverged", np.empty((0, 3)))


def reference_executions(cycles: EvaluationCycles, config: CycleConfig) -> list[Execution]:
    """The recorded arm joints of every cycle's imitation executed in the world of ``config``
    with the true plan's grip: what the world check of a perfect imitation gives. It depends on
    the recordings alone, so one computation serves the network and every control."""
    nd, npass, ni, _ = phase_bounds(config.phase_steps)
    s0 = nd + npass
    return [
        execute_imitation(
            cycles.frames[i, s0 : s0 + ni + 1, ARM_COLUMNS],
            object=lab["object"],
            start=cycles.object_starts[i],
            closed=tasks.robot_plan(
                lab["object"], lab["action"], phase_bounds(config.phase_steps), config.handover
            ).closed,
            config=config,
        )
        for i, lab in enumerate(cycles.labels)
    ]
