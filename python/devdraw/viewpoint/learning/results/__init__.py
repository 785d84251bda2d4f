"""The results of a paper-2 run, typed: what the evaluation computes and the report, the figures and
the viewer read.

Each class writes itself with ``to_dict()`` as the JSON of the run folder (``cae.json``,
``evaluation.json``, ``mtrnn.done``: the keys and values those files have always had) and reads
itself back with ``from_dict()``; a number JSON cannot hold (NaN) is written as ``null`` and read
back as NaN. One module per stage:

- :mod:`~.results.training`: :class:`ReconstructionStats`, :class:`CAEMetrics`, the CAE's
  reconstruction errors (``cae.json``); :class:`MTRNNTraining`, what the MTRNN's training took
  (``mtrnn.done``).
- :mod:`~.results.prediction`: :class:`PredictionStats`, :class:`SplitPrediction`, prediction
  errors per sequence split.
- :mod:`~.results.imitation`: :class:`ImitationRow`, :class:`ConditionSummary`, :class:`Imitation`,
  the imitation test.
- :mod:`~.results.states`: :class:`Separation`, :class:`Dispersion`, :class:`StateMeasures`, the
  internal states.
- :mod:`~.results.evaluation`: :func:`beats_controls`, the verdict of the real network against
  the controls; :class:`ImitationMode`, the imitation test and its controls in one observation
  mode; :class:`Evaluation`, all of the evaluation (``evaluation.json``), the controls' imitation
  included.

Every name of :data:`__all__` is importable from here.
"""

from __future__ import annotations

from devdraw.viewpoint.learning.results.evaluation import (
    VERDICT_MEASURES,
    Evaluation,
    ImitationMode,
    beats_controls,
    control_verdicts,
    verdict_value,
)
from devdraw.viewpoint.learning.results.imitation import (
    CONDITIONS,
    MODALITIES,
    UNDECIDED,
    WORLD_GRIPS,
    ConditionSummary,
    DecisionInfo,
    DecisionSummary,
    Imitation,
    ImitationRow,
    demonstration_interval,
)
from devdraw.viewpoint.learning.results.imitation import (
    demonstration_key as demonstration_key,  # importable here as before, not in __all__
)
from devdraw.viewpoint.learning.results.prediction import PredictionStats, SplitPrediction
from devdraw.viewpoint.learning.results.states import Dispersion, Separation, StateMeasures
from devdraw.viewpoint.learning.results.training import CAE_GROUPS, CAEMetrics, MTRNNTraining, ReconstructionStats

__all__ = [
    "demonstration_interval",
    "CONDITIONS",
    "CAE_GROUPS",
    "WORLD_GRIPS",
    "UNDECIDED",
    "MODALITIES",
    "ReconstructionStats",
    "CAEMetrics",
    "MTRNNTraining",
    "PredictionStats",
    "SplitPrediction",
    "ImitationRow",
    "DecisionSummary",
    "ConditionSummary",
    "DecisionInfo",
    "Imitation",
    "Separation",
    "Dispersion",
    "StateMeasures",
    "VERDICT_MEASURES",
    "verdict_value",
    "beats_controls",
    "control_verdicts",
    "ImitationMode",
    "Evaluation",
]
