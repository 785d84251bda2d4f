"""Streaming one cycle of paper 2's world to the rerun viewer (:class:`devdraw.viz.Viewer`).

Per step (timelines ``step`` and ``time``, seconds): the camera image, the ten joints, the phase,
the toy's centroid in the image, and a 3-D view of the room (table, toy, demonstrator, the
robot's arms) with the head camera's pinhole at its pose.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from devdraw import nao, viz
from devdraw.viewpoint.world import robot
from devdraw.viewpoint.world.render import Box, Capsule, Cylinder, Disk, Ellipsoid, Primitive
from devdraw.viewpoint.world.tasks import PHASES

if TYPE_CHECKING:  # physics imports pymunk: only a cycle's producer needs it
    from devdraw.viewpoint.world.physics import Cycle

__all__ = ["LAYOUT", "log_primitives", "log_cycle"]

LAYOUT: tuple[tuple[str, str, str], ...] = (
    ("3d", "world", "the room"),
    ("2d", "camera", "the robot's head camera"),
    ("series", "joints", "joints (rad)"),
    ("text", "phase", "phase"),
)
"""The viewer's panels for a cycle (:meth:`devdraw.viz.Viewer.layout`)."""

# rerun's pinhole looks along +z with x right and y down; the NAO camera frame is forward, left, up
_FLU_TO_RDF = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def _colors(prims: Sequence[Primitive]) -> np.ndarray:
    return np.array([p.color for p in prims])


def log_primitives(viewer: viz.Viewer, path: str, prims: Sequence[Primitive]) -> None:
    """Log renderer primitives under ``path``, one entity per kind (``ellipsoids``, ``boxes``,
    ``capsules``, ``cylinders``, ``discs``: a disc as a 2 cm thick cylinder below its top)."""
    ellipsoids = [p for p in prims if isinstance(p, Ellipsoid)]
    boxes = [p for p in prims if isinstance(p, Box)]
    capsules = [p for p in prims if isinstance(p, Capsule)]
    cylinders = [p for p in prims if isinstance(p, Cylinder)]
    discs = [p for p in prims if isinstance(p, Disk)]
    for name, solids in (("ellipsoids", ellipsoids), ("boxes", boxes)):
        if not solids:
            continue
        log = viewer.ellipsoids3d if name == "ellipsoids" else viewer.boxes3d
        log(
            f"{path}/{name}",
            centers=np.array([p.center for p in solids]),
            half_sizes=np.array([p.half_sizes for p in solids]),
            rotations=np.array([p.rotation for p in solids]),
            colors=_colors(solids),
        )
    if capsules:
        viewer.capsules3d(
            f"{path}/capsules",
            starts=np.array([p.a for p in capsules]),
            ends=np.array([p.b for p in capsules]),
            radii=np.array([p.radius for p in capsules]),
            colors=_colors(capsules),
        )
    if cylinders:
        viewer.cylinders3d(
            f"{path}/cylinders",
            starts=np.array([p.a for p in cylinders]),
            ends=np.array([p.b for p in cylinders]),
            radii=np.array([p.radius for p in cylinders]),
            colors=_colors(cylinders),
        )
    if discs:
        c = np.array([p.center for p in discs])
        viewer.cylinders3d(
            f"{path}/discs",
            starts=c - [0.0, 0.0, 0.02],
            ends=c,
            radii=np.array([p.radius for p in discs]),
            colors=_colors(discs),
        )


def log_cycle(viewer: viz.Viewer, cycle: Cycle) -> None:
    """Stream a cycle to ``viewer``: per step the camera image, the ten joints, the phase, and a
    3-D view of the room (table, toy, demonstrator, the robot's arms and camera). Renders the
    images if the cycle holds none. Does nothing when the viewer is off."""
    if not viewer.enabled:
        return
    w, h = nao.CAMERA_RESOLUTION
    fx = 0.5 * w / np.tan(0.5 * nao.CAMERA_HFOV)
    fy = 0.5 * h / np.tan(0.5 * nao.CAMERA_VFOV)
    images = cycle.images
    viewer.layout(LAYOUT)
    seconds = np.arange(len(cycle)) * cycle.config.step_seconds
    for name, series in zip(robot.JOINT_NAMES, np.asarray(cycle.joints).T, strict=True):
        viewer.scalar_columns(f"joints/{name}", series, seconds=seconds)  # the whole cycle at once
    last_phase = -1
    for k in range(len(cycle)):
        viewer.set_time("step", k)
        viewer.set_time("time", seconds=k * cycle.config.step_seconds)
        if cycle.phases[k] != last_phase:
            last_phase = int(cycle.phases[k])
            viewer.text("phase", f"{PHASES[last_phase]} (step {k})")
        log_primitives(viewer, "world/room", cycle.scene(k).primitives)
        cam = cycle.camera(k)
        viewer.pinhole(
            "world/camera",
            position=cam.position,
            rotation=cam.rotation @ _FLU_TO_RDF.T,
            width=int(w),
            height=int(h),
            focal_length=(float(fx), float(fy)),
        )
        img = images[k] if images is not None else cycle.render(k)
        viewer.image("world/camera/image", img)
        viewer.image("camera", img)
        viewer.points2d("camera/object_centroid", cycle.object_pixels[k][None], colors=[[255, 0, 255]], radii=[1.5])
        viewer.points3d("world/object_centre", cycle.object_positions[k][None], colors=[[255, 0, 255]], radii=[0.004])
