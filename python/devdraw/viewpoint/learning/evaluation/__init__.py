"""Paper 2's claims, measured (sections 4.1–4.2): reconstruction, prediction error, imitation.

One module per idea, the data flowing down this list:

- :mod:`~.evaluation.cycles`: the cycles the imitation test runs on (:class:`EvaluationCycles`,
  their conditions), a frame's channels (:data:`ARM_COLUMNS`, :data:`HEAD_COLUMNS`,
  :data:`VISION_COLUMNS`) and a cycle's phases (:func:`phase_bounds`).
- :mod:`~.evaluation.prediction`: eq. 5–6 per sequence (one-step prediction, inputs observed), the
  paper's "worst case" being the maximum over sequences (:func:`prediction_errors`);
  :func:`hold_last_errors` the same for the trivial predictor x̂_t = x_{t−1}, as a yardstick;
  :func:`evaluate_prediction` both for every split (:class:`~.results.SplitPrediction`).
- :mod:`~.evaluation.decisions`: which (object, action) the generated arm joints of the imitation
  perform, by the nearest pre-designed robot trajectory (:func:`designed_trajectories`,
  :func:`classify_robot_action`), and decisions with a margin (:func:`decide_with_margin`,
  :data:`DECISION_RATIO` fixed a priori: a factor is decided only when its nearest candidate is at
  least twice as near, in MSE, as the nearest with another value of that factor, else
  :data:`UNDECIDED`) from the generated arm joints (:func:`joint_decision`) and both modalities
  combined (:func:`combine_decisions`: the common answer, else undecided).
- :mod:`~.evaluation.visual`: the decision from the generated visual features decoded through the
  CAE and compared with the mean recorded images of each (object, action) over the CAE's training
  cycles (:class:`VisualTemplates`, :class:`VisualDecider`; a decided cycle is left out of its own
  template).
- :mod:`~.evaluation.execution`: the generated arm joints driven in the world (contact physics of
  the imitation phase, :func:`devdraw.viewpoint.world.physics.simulate_phase`) and how the toy
  moved (:func:`execute_imitation`); the hands grip on the true plan's schedule
  (:data:`WORLD_GRIP`), independent of the decision.
- :mod:`~.evaluation.imitation`: a cycle the network never saw is observed up to a step (by
  default the end of the passing: the whole demonstration and the hand-over), then the network
  runs closed loop — every channel, joints and vision, is its own prediction — through the robot's
  imitation (:func:`imitate`); :func:`imitation_rows`, :func:`evaluate_imitation` score all of the
  above per evaluated cycle and per condition (:class:`~.results.Imitation`).
- :mod:`~.evaluation.controls`: the same imitation test for the controls (:data:`CONTROLS`) —
  vision removed and head joints removed while observed (:func:`control_frames`: the channels
  replaced by their mean over the training sequences, :func:`training_mean`), an untrained
  network and a network trained on demonstrations shuffled between cycles
  (:func:`control_imitation_rows`) — whose summaries :meth:`~.results.Evaluation.control_verdicts`
  sets against the real network's.
- :mod:`~.evaluation.reconstruction`: eq. 2 over the CAE's training images, the recordings it
  kept back and the held-out relations, beside the mean-image predictor (:func:`cae_metrics`,
  :class:`~.results.CAEMetrics`), and Fig. 4's examples.

Every name of :data:`__all__` is importable from here. The internal states (section 4.3) are
:mod:`devdraw.viewpoint.learning.analysis`'s. Step indexing: ``outputs[:, t]`` predicts frame t,
having consumed frames 0 … t − 1.
"""

from __future__ import annotations

from devdraw.viewpoint.learning.evaluation.controls import (
    CONTROLS,
    INPUT_CONTROLS,
    control_frames,
    control_imitation_rows,
    remove_channels,
    training_mean,
)
from devdraw.viewpoint.learning.evaluation.cycles import (
    ARM_COLUMNS,
    HEAD_COLUMNS,
    VISION_COLUMNS,
    EvaluationCycles,
    conditions_of,
    cycle_id,
    phase_bounds,
)
from devdraw.viewpoint.learning.evaluation.decisions import (
    CHANCE,
    DECISION_RATIO,
    MarginDecision,
    RobotDecision,
    classify_robot_action,
    combine_decisions,
    decide_with_margin,
    designed_separation,
    designed_trajectories,
    joint_decision,
)
from devdraw.viewpoint.learning.evaluation.execution import (
    LIFT_THRESHOLD as LIFT_THRESHOLD,  # importable here as before, not in __all__
)
from devdraw.viewpoint.learning.evaluation.execution import SLIDE_THRESHOLD as SLIDE_THRESHOLD
from devdraw.viewpoint.learning.evaluation.execution import (
    WORLD_GRIP,
    Execution,
    execute_imitation,
    motion_of,
    reference_executions,
)
from devdraw.viewpoint.learning.evaluation.imitation import (
    condition_summaries,
    evaluate_imitation,
    imitate,
    imitation_rows,
    observation_mask,
)
from devdraw.viewpoint.learning.evaluation.prediction import (
    evaluate_prediction,
    hold_last_errors,
    mean_initial_state,
    prediction_errors,
)
from devdraw.viewpoint.learning.evaluation.reconstruction import cae_metrics, reconstruction_examples
from devdraw.viewpoint.learning.evaluation.visual import Decoder, VisualDecider, VisualTemplates, visual_steps
from devdraw.viewpoint.learning.results import MODALITIES, UNDECIDED

__all__ = [
    "ARM_COLUMNS",
    "CHANCE",
    "WORLD_GRIP",
    "phase_bounds",
    "mean_initial_state",
    "prediction_errors",
    "hold_last_errors",
    "evaluate_prediction",
    "observation_mask",
    "imitate",
    "designed_trajectories",
    "designed_separation",
    "RobotDecision",
    "classify_robot_action",
    "UNDECIDED",
    "DECISION_RATIO",
    "MODALITIES",
    "MarginDecision",
    "decide_with_margin",
    "joint_decision",
    "combine_decisions",
    "Decoder",
    "cycle_id",
    "visual_steps",
    "VisualTemplates",
    "VisualDecider",
    "Execution",
    "execute_imitation",
    "motion_of",
    "conditions_of",
    "EvaluationCycles",
    "reference_executions",
    "imitation_rows",
    "condition_summaries",
    "evaluate_imitation",
    "HEAD_COLUMNS",
    "VISION_COLUMNS",
    "INPUT_CONTROLS",
    "CONTROLS",
    "training_mean",
    "remove_channels",
    "control_frames",
    "control_imitation_rows",
    "cae_metrics",
    "reconstruction_examples",
]
