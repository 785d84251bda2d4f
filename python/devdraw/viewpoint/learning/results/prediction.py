"""Prediction errors per sequence split (eq. 5–6): :class:`PredictionStats` summarises the
per-sequence errors, :class:`SplitPrediction` holds one split's, with r = 1 and the hold-last
baseline beside them."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from devdraw.viewpoint.learning.results._json import _num

__all__ = ["PredictionStats", "SplitPrediction"]


@dataclass(frozen=True)
class PredictionStats:
    """Per-sequence errors summarised: ``mean``, ``worst`` (the paper's measure), ``best``, ``n``."""

    mean: float
    worst: float
    best: float
    n: int

    @classmethod
    def of(cls, errors: np.ndarray) -> PredictionStats:
        """The summary of per-sequence errors ``errors`` (S,)."""
        a = np.asarray(errors, dtype=np.float64)
        return cls(float(a.mean()), float(a.max()), float(a.min()), int(a.size))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PredictionStats:
        return cls(_num(d["mean"]), _num(d["worst"]), _num(d["best"]), int(d["n"]))


@dataclass(frozen=True)
class SplitPrediction:
    """One split's prediction errors: ``errors`` with the training's input mix r, ``one_step`` fed
    the recorded frames (r = 1), and the ``hold_last_baseline`` x̂_t = x_(t−1)."""

    errors: PredictionStats
    one_step: PredictionStats
    hold_last_baseline: PredictionStats

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.errors.to_dict(),
            "one_step": self.one_step.to_dict(),
            "hold_last_baseline": self.hold_last_baseline.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SplitPrediction:
        return cls(
            PredictionStats.from_dict(d),
            PredictionStats.from_dict(d["one_step"]),
            PredictionStats.from_dict(d["hold_last_baseline"]),
        )
