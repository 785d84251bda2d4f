"""Paper 1: a NAO robot learns to draw by body babbling and incremental imitation.

Phases and pieces:

- :mod:`~devdraw.drawing.babbling` — Phase 1 data: random joint-space motion at 30 fps
  (:func:`babble`, :class:`BabblingConfig`);
- :mod:`~devdraw.drawing.shapes` — the six demonstrations (:data:`SHAPES`, :func:`demonstration`);
- :mod:`~devdraw.drawing.imitation` — the robot (:class:`DrawingAgent`: recognize, generate,
  execute, score any pen trajectory; save/load) and Steps 1–7 (:func:`incremental_imitation`);
- :mod:`~devdraw.drawing.selection` — the medial-error rule (:func:`select_medial`);
- :mod:`~devdraw.drawing.metrics` — roundness, corner sharpness, errors;
- :mod:`~devdraw.drawing.config` — what a run depends on (:class:`DrawingConfig`,
  :class:`RecognitionSettings`, :class:`RetrainSettings`);
- :mod:`~devdraw.drawing.experiment` — one run's phases (:class:`DrawingExperiment`);
- :mod:`~devdraw.drawing.analysis` — babbling's turning, the association check, Cs space;
- :mod:`~devdraw.drawing.results` — typed results (:class:`Score`, :class:`RoundRecord`,
  :class:`RunResult`, …);
- :mod:`~devdraw.drawing.runs` — many runs in a process pool (:func:`run_drawing`);
- :mod:`~devdraw.drawing.report` — Table II (:func:`table2`) and the run folder;
- :mod:`~devdraw.drawing.ablation` — the embodiment ablations (:data:`ABLATIONS`);
- :mod:`~devdraw.drawing.figures` — Figs. 4, 5, 7, 8 and Table II as PNG;
- :mod:`~devdraw.drawing.replay` — streaming runs to rerun; :mod:`~devdraw.drawing.commands` —
  ``devdraw drawing``.
"""

from __future__ import annotations

from devdraw.drawing.ablation import ABLATIONS
from devdraw.drawing.babbling import Babbling, BabblingConfig, babble
from devdraw.drawing.config import DrawingConfig, RecognitionSettings, RetrainSettings
from devdraw.drawing.experiment import DrawingExperiment
from devdraw.drawing.imitation import Attempt, DrawingAgent, RoundResult, incremental_imitation
from devdraw.drawing.metrics import chamfer, corner_sharpness, mse, roundness
from devdraw.drawing.normalize import Normalizer
from devdraw.drawing.report import PAPER_TABLE2, Table2Cell, format_table2, table2
from devdraw.drawing.results import AttemptArrays, RoundRecord, RunResult, Score
from devdraw.drawing.runs import run_drawing, run_many
from devdraw.drawing.selection import select_medial
from devdraw.drawing.shapes import SHAPES, demonstration, demonstrations, fit_to_arm

__all__ = [
    "ABLATIONS",
    "PAPER_TABLE2",
    "SHAPES",
    "Attempt",
    "AttemptArrays",
    "Babbling",
    "BabblingConfig",
    "DrawingAgent",
    "DrawingConfig",
    "DrawingExperiment",
    "Normalizer",
    "RecognitionSettings",
    "RetrainSettings",
    "RoundRecord",
    "RoundResult",
    "RunResult",
    "Score",
    "Table2Cell",
    "babble",
    "chamfer",
    "corner_sharpness",
    "demonstration",
    "demonstrations",
    "fit_to_arm",
    "format_table2",
    "incremental_imitation",
    "mse",
    "roundness",
    "run_drawing",
    "run_many",
    "select_medial",
    "table2",
]
