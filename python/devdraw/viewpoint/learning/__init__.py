"""Paper 2's learning: the CAE (cae), the training sequences (sequences), the training settings
(settings) and training (training), the run's config (config), the evaluation (evaluation), the
internal-state analyses (analysis), the typed results (results), the report (report), the figures
(figures), the networks a run can train in the MTRNN's place (models, gated), and the staged,
resumable experiment that runs them (experiment); ``devdraw viewpoint`` (commands).

Only :mod:`~devdraw.viewpoint.learning.cae` and :mod:`~devdraw.viewpoint.learning.gated` (the
LSTM and GRU baselines) import torch (the ``viewpoint`` extra)."""

STAGES: tuple[str, ...] = (
    "dataset",
    "cae",
    "features",
    "sequences",
    "mtrnn",
    "mtrnn_shuffled",
    "evaluation",
    "figures",
)
"""The stages of a run, in order; redoing one redoes those after it. ``mtrnn_shuffled`` trains the
control network on demonstrations shuffled between cycles (nothing to do where the config's
``shuffled_control`` is off)."""

UPSTREAM_STAGES: tuple[str, ...] = ("dataset", "cae", "features")
"""The stages before the MTRNN: what they compute depends only on
:data:`~.config.UPSTREAM_KEYS`, so two runs that agree on those can share them
(:meth:`~.config.ViewpointConfig.upstream`)."""

RUNTIME_KEYS: tuple[str, ...] = ("device", "n_threads", "workers")
"""Settings that may change between invocations of one run (they do not change its numbers)."""

OBSERVE: tuple[str, ...] = ("fair", "demonstration", "pass_to_robot")
"""How the imitation test observes a cycle (:attr:`~.config.ViewpointConfig.observe`): ``fair``,
the head joints and vision through the passing and the robot's arm joints through the
demonstration (the robot sees the whole hand-over but never its own arms after the demonstration);
``demonstration``, every channel through the demonstration; ``pass_to_robot``, every channel
through the passing."""

OBSERVE_LABELS: dict[str, str] = {
    "fair": "head and vision through the passing, arms through the demonstration",
    "demonstration": "through the demonstration only",
    "pass_to_robot": "through the demonstration and the passing",
}
"""How the reports and the claims name each mode of :data:`OBSERVE`."""
