"""The names and numbers of paper 2's imitative interaction cycle (section 3.1): its actions,
phases, steps per phase, recording period and PID samples per step, the positional relations trained and held out, and
the parsers of a toy's, an action's and a relation's name."""

from __future__ import annotations

import numpy as np

from devdraw.errors import ConfigError
from devdraw.viewpoint.world.scene import OBJECTS

__all__ = [
    "ACTIONS",
    "PHASES",
    "PHASE_STEPS",
    "STEP_SECONDS",
    "SAMPLES_PER_STEP",
    "TRAINED_POSITIONS",
    "HELD_OUT_POSITIONS",
    "parse_object",
    "parse_action",
    "parse_position",
]

ACTIONS: tuple[str, ...] = ("move-side", "move-up")
"""The two actions: slide the toy along the table; lift it, hold it, put it down."""
PHASES: tuple[str, ...] = ("demonstration", "pass_to_robot", "imitation", "pass_back")
"""The four phases of a cycle, in order."""
PHASE_STEPS: tuple[int, int, int, int] = (160, 60, 160, 60)
"""Steps per phase in the paper (440 in all)."""
STEP_SECONDS = 0.4
"""Sampling period of joints and images, seconds (400 ms in the paper)."""
SAMPLES_PER_STEP = 4
"""The toy's pose is sampled (and the neck's PID runs) this many times per recorded step (10 Hz at
400 ms)."""
TRAINED_POSITIONS: tuple[float, ...] = (120.0, 150.0, 180.0, 210.0, 240.0)
"""The paper's positional relations, degrees (180 = face to face)."""
HELD_OUT_POSITIONS: tuple[float, ...] = (135.0, 165.0, 195.0, 225.0)
"""Relations between the trained ones, degrees, for generalization tests."""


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
