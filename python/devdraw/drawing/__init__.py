"""Paper 1: a NAO robot learns to draw by body babbling and incremental imitation.

Phases and pieces:

- :mod:`~devdraw.drawing.babbling` — Phase 1 data: random joint-space motion at 30 fps
  (:func:`babble`, :class:`BabblingConfig`);
- :mod:`~devdraw.drawing.shapes` — the six demonstrations (:data:`SHAPES`, :func:`demonstration`);
- :mod:`~devdraw.drawing.imitation` — the robot (:class:`DrawingAgent`: recognize, generate,
  execute, score any pen trajectory; save/load) and Steps 1–7 (:func:`incremental_imitation`);
- :mod:`~devdraw.drawing.selection` — the medial-error rule (:func:`select_medial`);
- :mod:`~devdraw.drawing.metrics` — roundness, corner sharpness, errors;
- :mod:`~devdraw.drawing.experiment` — one run (:class:`DrawingExperiment`) and many
  (:func:`run_drawing`), Table II, ablations;
- :mod:`~devdraw.drawing.figures` — Figs. 4, 5, 7, 8 and Table II as PNG;
- :mod:`~devdraw.drawing.replay` — streaming runs to rerun; :mod:`~devdraw.drawing.commands` —
  ``devdraw drawing``.
"""

from __future__ import annotations

from devdraw.drawing.babbling import Babbling, BabblingConfig, babble
from devdraw.drawing.experiment import (
    ABLATIONS,
    PAPER_TABLE2,
    DrawingConfig,
    DrawingExperiment,
    RunResult,
    run_drawing,
    table2,
)
from devdraw.drawing.imitation import (
    Attempt,
    DrawingAgent,
    RecognitionSettings,
    RetrainSettings,
    RoundResult,
    incremental_imitation,
)
from devdraw.drawing.metrics import chamfer, corner_sharpness, mse, roundness
from devdraw.drawing.normalize import Normalizer
from devdraw.drawing.selection import select_medial
from devdraw.drawing.shapes import SHAPES, demonstration, demonstrations, fit_to_arm

__all__ = [
    "ABLATIONS",
    "PAPER_TABLE2",
    "SHAPES",
    "Attempt",
    "Babbling",
    "BabblingConfig",
    "DrawingAgent",
    "DrawingConfig",
    "DrawingExperiment",
    "Normalizer",
    "RecognitionSettings",
    "RetrainSettings",
    "RoundResult",
    "RunResult",
    "babble",
    "chamfer",
    "corner_sharpness",
    "demonstration",
    "demonstrations",
    "fit_to_arm",
    "incremental_imitation",
    "mse",
    "roundness",
    "run_drawing",
    "select_medial",
    "table2",
]
