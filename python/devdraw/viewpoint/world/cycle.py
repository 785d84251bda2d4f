"""One recorded imitative interaction cycle of paper 2's world (:class:`Cycle`): its joints,
phases, toy, demonstrator's hands, grasps and camera images; the seed of each recording
(:func:`cycle_seed`); and what the robot's head camera sees of the room at a step
(:func:`room_scene`, :func:`head_camera`)."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal, overload

import numpy as np

from devdraw import nao
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.cycle_config import CycleConfig
from devdraw.viewpoint.world.demonstrator import FIXED_DEMONSTRATOR, Demonstrator
from devdraw.viewpoint.world.render import BlobShadow, Camera, Primitive, Scene, render
from devdraw.viewpoint.world.scene import (
    OBJECTS,
    TABLE_HEIGHT,
    ObjectModel,
    demonstrator_pose,
    demonstrator_primitives,
    object_model,
    object_primitives,
    robot_arm_primitives,
    table_primitive,
)

__all__ = [
    "GRASP_NONE",
    "GRASP_DEMONSTRATOR",
    "GRASP_ROBOT",
    "cycle_seed",
    "Cycle",
    "room_scene",
    "head_camera",
]

GRASP_NONE, GRASP_DEMONSTRATOR, GRASP_ROBOT = 0, 1, 2
"""Who holds the toy during a step."""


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
        return head_camera(self.joints[k, :2], self.config.camera)

    def scene(self, k: int) -> Scene:
        """Everything in the room at step ``k``, as renderer primitives."""
        stance = self.position + self.demonstrator.stance
        return room_scene(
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


def room_scene(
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


def head_camera(head: np.ndarray, camera: str) -> Camera:
    """The head camera with the head joints at ``head`` (2,) (yaw, pitch)."""
    pose = robot.camera_pose(float(head[0]), float(head[1]), camera=camera)
    w, h = nao.CAMERA_RESOLUTION
    return Camera(pose.position, pose.rotation, int(w), int(h), nao.CAMERA_HFOV, nao.CAMERA_VFOV)
