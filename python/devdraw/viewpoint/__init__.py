"""Paper 2's world: a NAO watches a demonstrator manipulate a toy from a positional relation,
receives it, imitates, and hands it back; its head camera records what it sees.

- :mod:`~devdraw.viewpoint.world.physics`: contact physics (pymunk) per action plane, the neck PID,
  :func:`simulate_cycle` for one 440-step imitative interaction cycle.
- :mod:`~devdraw.viewpoint.world.robot`: NAO arm and head kinematics and the camera pose.
- :mod:`~devdraw.viewpoint.world.render`: the software renderer.
- :mod:`~devdraw.viewpoint.world.scene`, :mod:`~devdraw.viewpoint.world.tasks`: the room, the toys, the
  phases and the designed motions.
- :mod:`~devdraw.viewpoint.world.dataset`: :func:`build_dataset` and :class:`ViewpointDataset`.
- :mod:`~devdraw.viewpoint.world.figures`: :func:`contact_sheet`.
"""

from __future__ import annotations

from devdraw.viewpoint.world.dataset import (
    FORMAT_NAME,
    FORMAT_VERSION,
    ViewpointDataset,
    ViewpointInstance,
    build_dataset,
    scale_images,
    unscale_images,
)
from devdraw.viewpoint.world.figures import contact_sheet
from devdraw.viewpoint.world.robot import JOINT_NAMES, scale_joints, unscale_joints
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import (
    ACTIONS,
    HELD_OUT_POSITIONS,
    PHASE_STEPS,
    PHASES,
    STEP_SECONDS,
    TRAINED_POSITIONS,
)
from devdraw.viewpoint.world.physics import Cycle, CycleConfig, PIDGains, simulate_cycle

__all__ = [
    "OBJECTS",
    "ACTIONS",
    "PHASES",
    "PHASE_STEPS",
    "STEP_SECONDS",
    "TRAINED_POSITIONS",
    "HELD_OUT_POSITIONS",
    "JOINT_NAMES",
    "scale_joints",
    "unscale_joints",
    "scale_images",
    "unscale_images",
    "CycleConfig",
    "PIDGains",
    "Cycle",
    "simulate_cycle",
    "build_dataset",
    "ViewpointDataset",
    "ViewpointInstance",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "contact_sheet",
]
