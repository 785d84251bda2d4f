"""Paper 2: a NAO imitates a demonstrator seen from any positional relation. Two layers:

- :mod:`devdraw.viewpoint.world`: the simulated world (the room and toys, the renderer, the
  designed motions, NAO's kinematics and camera, contact physics and the neck PID, one 440-step
  imitative interaction cycle) and the recorded dataset; ``docs/world.md`` describes it.
- :mod:`devdraw.viewpoint.learning`: what the robot learns from the recordings (the CAE's image
  features, the seq2seq MTRNN, the imitation and its evaluation).

The names below are the world's public API, imported from their modules on first use, so that
``import devdraw.viewpoint`` (which every command module of paper 2 triggers, also for
``devdraw --help``) costs nothing. Paper 2's world needs pymunk, part of the ``viewpoint`` extra
(``pip install 'devdraw[viewpoint]'``): without it, ``from devdraw.viewpoint import
simulate_cycle`` (and any name that needs the simulation) raises a one-line
:class:`~devdraw.MissingExtraError` naming the extra.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from devdraw.viewpoint.world.cycle_config import CycleConfig, PIDGains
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
    from devdraw.viewpoint.world.physics import Cycle, CycleRun, simulate_cycle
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

_NAMES: dict[str, tuple[str, ...]] = {
    "scene": ("OBJECTS",),
    "tasks": ("ACTIONS", "PHASES", "PHASE_STEPS", "STEP_SECONDS", "TRAINED_POSITIONS", "HELD_OUT_POSITIONS"),
    "robot": ("JOINT_NAMES", "scale_joints", "unscale_joints"),
    "cycle_config": ("CycleConfig", "PIDGains"),
    "physics": ("Cycle", "CycleRun", "simulate_cycle"),
    "dataset": (
        "scale_images",
        "unscale_images",
        "build_dataset",
        "ViewpointDataset",
        "ViewpointInstance",
        "FORMAT_NAME",
        "FORMAT_VERSION",
    ),
    "figures": ("contact_sheet",),
}
_HOMES = {name: f"devdraw.viewpoint.world.{module}" for module, names in _NAMES.items() for name in names}
"""The module each public name lives in."""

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
    "CycleRun",
    "simulate_cycle",
    "build_dataset",
    "ViewpointDataset",
    "ViewpointInstance",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "contact_sheet",
]


def __getattr__(name: str) -> Any:
    """Import a public name from its module on first use (PEP 562)."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
