"""Scaling of the MTRNN's io channels (2 joints + 2 pen coordinates) into the sigmoid's range.

The drawing MTRNN's outputs are sigmoids, so its data must lie inside (0, 1); each channel i is
mapped linearly from its physical range [low_i, high_i] (radians for joints, metres for the pen) to
[target_low, target_high] (default [0.1, 0.9], leaving headroom at the sigmoid's flat ends).
Values outside the range map outside the target range (they are not clipped); NaN stays NaN.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from devdraw._checks import number, real_array
from devdraw.errors import ConfigError, FormatError, NonFiniteError, ShapeError

__all__ = ["Normalizer"]


@dataclass(frozen=True, eq=False)
class Normalizer:
    """Affine per-channel map physical ↔ network units; ``low``/``high`` are (n,) physical bounds."""

    low: np.ndarray
    high: np.ndarray
    target_low: float = 0.1
    target_high: float = 0.9

    def __post_init__(self) -> None:
        lo = real_array(self.low, "low").reshape(-1)
        hi = real_array(self.high, "high").reshape(-1)
        if lo.shape != hi.shape or lo.size == 0:
            raise ShapeError(f"low {lo.shape} and high {hi.shape} must be non-empty and alike")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise NonFiniteError("normalizer bounds must be finite")
        if np.any(hi <= lo):
            raise ConfigError(f"every high must exceed its low: low={lo}, high={hi}")
        t_lo, t_hi = number(self.target_low, "target_low"), number(self.target_high, "target_high")
        if not (0.0 < t_lo < t_hi < 1.0):
            raise ConfigError("need 0 < target_low < target_high < 1 (the sigmoid's open range)")
        object.__setattr__(self, "target_low", t_lo)
        object.__setattr__(self, "target_high", t_hi)
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Normalizer):
            return NotImplemented
        return (
            np.array_equal(self.low, other.low)
            and np.array_equal(self.high, other.high)
            and self.target_low == other.target_low
            and self.target_high == other.target_high
        )

    __hash__ = None  # type: ignore[assignment]  # equality compares arrays: unhashable, like ndarray

    @classmethod
    def for_arm(
        cls, joint_limits: npt.ArrayLike, pen_low: npt.ArrayLike, pen_high: npt.ArrayLike, **kw: float
    ) -> Normalizer:
        """Joints scaled by their limits (2, 2) and the pen by the box [pen_low, pen_high] (2,) m."""
        lim = np.asarray(joint_limits, dtype=np.float64)
        if lim.shape != (2, 2):
            raise ShapeError(f"joint_limits must be (2, 2) [[min, max] per joint], got {lim.shape}")
        low = np.concatenate([lim[:, 0], np.asarray(pen_low, dtype=np.float64).reshape(2)])
        high = np.concatenate([lim[:, 1], np.asarray(pen_high, dtype=np.float64).reshape(2)])
        return cls(low, high, **kw)

    @property
    def n_channels(self) -> int:
        """n, the number of channels."""
        return int(self.low.size)

    def _check(self, x: npt.ArrayLike) -> np.ndarray:
        a = real_array(x, "values to normalize")
        if a.ndim == 0 or a.shape[-1] != self.n_channels:
            raise ShapeError(f"last axis must have {self.n_channels} channels, got shape {a.shape}")
        return a

    def _scale(self) -> np.ndarray:
        return (self.target_high - self.target_low) / (self.high - self.low)

    def transform(self, x: npt.ArrayLike) -> np.ndarray:
        """Physical (..., n) → network units (..., n)."""
        a = self._check(x)
        return self.target_low + (a - self.low) * self._scale()

    def inverse(self, y: npt.ArrayLike) -> np.ndarray:
        """Network units (..., n) → physical (..., n)."""
        b = self._check(y)
        return self.low + (b - self.target_low) / self._scale()

    def channels(self, sl: slice) -> Normalizer:
        """The normalizer of a subset of channels, e.g. ``channels(slice(2, 4))`` for the pen."""
        return Normalizer(self.low[sl], self.high[sl], self.target_low, self.target_high)

    def to_dict(self) -> dict[str, Any]:
        """The bounds and target range as plain data."""
        return {
            "low": [float(v) for v in self.low],
            "high": [float(v) for v in self.high],
            "target_low": float(self.target_low),
            "target_high": float(self.target_high),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Normalizer:
        """The normalizer :meth:`to_dict` wrote; a missing key raises :class:`~devdraw.FormatError`."""
        if not isinstance(d, Mapping):
            raise FormatError(f"a normalizer must be described by a mapping, got {type(d).__name__}")
        try:
            return cls(d["low"], d["high"], d["target_low"], d["target_high"])
        except KeyError as e:
            raise FormatError(f"normalizer dict lacks {e}") from None
