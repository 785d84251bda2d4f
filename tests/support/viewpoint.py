"""Paper 2's hand-made inputs and typed results, shared by the tests of its world, dataset, CAE,
evaluation, controls, decisions, claims, command line and sweeps: short cycles, the settings of a
tiny run, tiny recordings, and results whose numbers are known.

Plain data: importing this module needs neither pymunk nor torch (running what it describes does).
"""

from __future__ import annotations

import numpy as np
from devdraw.viewpoint.learning.results import (
    CAEMetrics,
    ConditionSummary,
    DecisionSummary,
    Dispersion,
    PredictionStats,
    ReconstructionStats,
    Separation,
    SplitPrediction,
    StateMeasures,
)
from devdraw.viewpoint.world.cycle_config import CycleConfig

__all__ = [
    "SHORT_CYCLE",
    "TINY_CYCLE",
    "TINY_RUN_TOML",
    "cae_metrics",
    "condition_summary",
    "prediction",
    "state_measures",
    "tiny_recordings",
]

#: 48 steps: the paper's motions, fast (the world's and the dataset's quick whole cycles).
SHORT_CYCLE = CycleConfig(phase_steps=(16, 8, 16, 8))

#: 24 steps, too short for a varied demonstrator: the paper's motions, fast, without pixel noise
#: (the learning tests' cycles; the imitation is steps 12-19).
TINY_CYCLE = CycleConfig(phase_steps=(8, 4, 8, 4), demonstrator=None, pixel_noise=0.0)

#: A whole viewpoint run in seconds, as the body of a TOML table (a ``--config`` file, a sweep
#: spec's ``[base]``): 24-step cycles, two trained relations and one held out, a few updates.
TINY_RUN_TOML = """\
profile = "custom"
cycle = { phase_steps = [8, 4, 8, 4], demonstrator = "none" }
recordings = 1
positions = [120.0, 150.0]
heldout_recordings = 1
heldout_positions = [165.0]
cae = { n_updates = 6, batch_size = 8, window = 4, checkpoint_every = 3 }
mtrnn = { network = { n_fast = 30, n_slow = 6, tau_slow = 16.0 }, n_updates = 100, checkpoint_every = 50 }
n_sequences = 8
n_test_sequences = 3
hold = [2, 6]
feature_stride = 3
"""


def tiny_recordings(n: int = 3, t: int = 20, seed: int = 0) -> np.ndarray:
    """Recordings (n, t, 24, 32, 3) uint8 for the CAE: a bright square drifting across a dark field."""
    rng = np.random.default_rng(seed)
    x = np.full((n, t, 24, 32, 3), 30, dtype=np.uint8)
    for i in range(n):
        r0, c0 = rng.integers(0, 14), rng.integers(0, 10)
        for k in range(t):
            r, c = r0 + (k * (i + 1)) % 10, c0 + k % 14
            x[i, k, r : r + 6, c : c + 8] = (220, 180 - 40 * i, 60 + 60 * i)
    return x


def condition_summary(
    action: float,
    object: float,
    n: int = 20,
    world: float = 0.5,
    decisions: dict[str, DecisionSummary] | None = None,
) -> ConditionSummary:
    """One condition's imitation summary with these accuracies over ``n`` cycles (the recorded
    joints always right, both = action × object), with ``decisions`` (a margin's) where given."""
    return ConditionSummary(
        n=n,
        action_accuracy=action,
        object_accuracy=object,
        both_accuracy=action * object,
        world_success=world,
        reference_world_success=1.0,
        recorded_action_accuracy=1.0,
        recorded_object_accuracy=1.0,
        imitation_mse=0.01,
        decisions=decisions or {},
    )


def state_measures() -> StateMeasures:
    """Internal-state measures with every separation the same (0.5 between, 1.0 within)."""
    sep = Separation(0.5, 1.0, 0.25, 40.0)
    return StateMeasures(sep, 0.5, sep, sep, sep, sep, sep, sep, sep, sep, sep, Dispersion(1.0, 2.0, 3.0, 4.0, 2.0))


def prediction() -> dict[str, SplitPrediction]:
    """The same prediction errors on every split."""
    p = PredictionStats(0.002, 0.003, 0.001, 20)
    return {k: SplitPrediction(p, p, p) for k in ("train", "test_trained", "test_untrained", "test_heldout")}


def cae_metrics(groups: dict[str, ReconstructionStats] | None = None) -> CAEMetrics:
    """A medium-sized CAE's training record (1,500 updates), with ``groups`` its reconstruction per
    group (default the same in every group)."""
    g = ReconstructionStats(0.01, 0.02, 0.015, 100, 0.12)
    return CAEMetrics(
        n_updates=1500,
        train_seconds=900.0,
        train_images_per_s=300.0,
        lr=0.001,
        lr_note="x",
        final_train_mse=0.01,
        frame_stride=4,
        groups=groups if groups is not None else {"trained": g, "untrained_recording": g, "heldout_relation": g},
        encode_images_per_s=1000.0,
    )
