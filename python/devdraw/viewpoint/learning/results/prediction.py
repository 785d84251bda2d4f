"""Prediction errors per sequence split (eq. 5–6): :class:`PredictionStats` summarises the
per-sequence errors, :class:`SplitPrediction` holds one split's, with r = 1 and the hold-last
baseline beside them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from devdraw.codec import Codec

__all__ = ["PredictionStats", "SplitPrediction"]


@dataclass(frozen=True)
class PredictionStats(Codec):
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


@dataclass(frozen=True)
class SplitPrediction(Codec):
    """One split's prediction errors: ``errors`` with the training's input mix r, ``one_step`` fed
    the recorded frames (r = 1), and the ``hold_last_baseline`` x̂_t = x_(t−1)."""

    errors: PredictionStats
    one_step: PredictionStats
    hold_last_baseline: PredictionStats

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # evaluation.json writes ``errors``' numbers at the split's top level, beside ``one_step``
        # and ``hold_last_baseline`` (every evaluation.json so far)
        rest = {k: v for k, v in d.items() if k in ("one_step", "hold_last_baseline")}
        return {"errors": {k: v for k, v in d.items() if k not in rest}, **rest}

    def _layout(self, d: dict[str, Any]) -> dict[str, Any]:
        # ``errors`` flattened into the split (see _upgrade)
        return {**d.pop("errors"), **d}
