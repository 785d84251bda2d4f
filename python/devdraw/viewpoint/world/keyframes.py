"""Keyframed motions: a path through keyframes over a phase (fractions of the phase, so shorter
phases give the same motions faster), blended with a minimum-jerk profile; when a hand is closed
during a phase; and one phase of a hand (:class:`HandTrack`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from devdraw.errors import ConfigError, ShapeError

__all__ = ["smooth", "Keyframes", "keyframe_path", "closed_flags", "HandTrack"]


def smooth(s: np.ndarray) -> np.ndarray:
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
        s = smooth((t - f0) / (f1 - f0))[:, None]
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
