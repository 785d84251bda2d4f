"""What a run of paper 2 depends on: :class:`ViewpointConfig` and its three profiles.

:meth:`ViewpointConfig.full` is the paper (440-step cycles, 5 recordings, CAE 7,500 updates of
200 images, MTRNN 100 sequences and 10,000 updates; about 2 h 11 min on two idle cores, measured,
and the MTRNN's time once more, about 1 h at the 0.34–0.36 s per update measured there, for the
shuffled-demonstration control network);
:meth:`ViewpointConfig.medium` keeps the paper's cycles, recordings and sequences with a fifth of
the updates (CAE 1,500, MTRNN 2,000; 31 min measured for one seed, and about 12 min more for the
control network, the real network's measured training time, for several seeds);
:meth:`ViewpointConfig.quick` is a small version that runs in 3–6 minutes on two cores (110-step
cycles, 2 recordings, 160 CAE updates of 40 images, 24 sequences, 2,000 MTRNN updates) through the
same code. A run folder's ``config.json`` is :meth:`ViewpointConfig.to_dict`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from devdraw.codec import Codec
from devdraw.errors import ConfigError
from devdraw.viewpoint.learning import OBSERVE, RUNTIME_KEYS, UPSTREAM_STAGES
from devdraw.viewpoint.learning.models import MODELS
from devdraw.viewpoint.learning.settings import CAESettings, MTRNNSettings
from devdraw.viewpoint.world.cycle_config import CycleConfig
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import ACTIONS, HELD_OUT_POSITIONS, TRAINED_POSITIONS

__all__ = ["ViewpointConfig", "PROFILES", "RUNTIME_KEYS", "OBSERVE", "UPSTREAM_KEYS", "UPSTREAM_STAGES"]

PROFILES: tuple[str, ...] = ("quick", "medium", "full", "custom")
"""The profile names a config can carry: the three presets and ``custom`` (anything else)."""

QUICK_TIME_SCALE = sum(CycleConfig.quick().phase_steps) / sum(CycleConfig().phase_steps)
"""The quick profile's cycle length over the paper's (:meth:`CycleConfig.quick`: 110 / 440)."""

_NETWORK = MTRNNSettings().network  # the paper's network, which the quick profile rescales

UPSTREAM_KEYS: tuple[str, ...] = (
    "seed",
    "cycle",
    "recordings",
    "positions",
    "heldout_recordings",
    "heldout_positions",
    "cae",
    "feature_stride",
)
"""The settings the recordings, the CAE and the features depend on."""


@dataclass(frozen=True)
class ViewpointConfig(Codec):
    """Everything a run depends on.

    ``cycle``: the world's cycle (phase lengths, noise); ``recordings`` per (object, action,
    relation) at the trained ``positions`` (degrees; default all five), ``heldout_recordings`` at
    the ``heldout_positions`` (default 135°, 165°, 195°, 225°); ``cae``,
    ``mtrnn``: training settings; ``n_sequences`` training sequences of ``tasks_per_sequence``
    cycles joined by holds of ``hold`` steps, and ``n_test_sequences`` per test split;
    ``observe``: the imitation test's main observation mode (:data:`~devdraw.viewpoint.learning.OBSERVE`):
    ``"fair"`` (the default) observes the head joints and vision through the passing and the
    robot's arm joints through the demonstration, and generates the arms from there;
    ``"demonstration"`` and ``"pass_to_robot"`` observe every channel through the end of that phase;
    the rest is generated closed loop;
    ``feature_stride``: every how many frames the CAE's reconstruction error is measured;
    ``visual_stride``: every how many steps of the robot's imitation the visual decision decodes
    and compares (4 by default, 40 images of the full profile's 160-step imitation; 1 in the quick
    profile, whose motions run 4× faster: the same 40 images);
    ``mtrnn_recordings``: which recordings of the trained combinations the MTRNN trains on
    (:func:`~devdraw.viewpoint.learning.training.mtrnn_split`): ``"split"`` (default) all but the
    last two, the second last kept back for validation and the last for the test's new recordings;
    ``"all"`` every recording (runs from before the split: their config.json has no such key);
    ``model``: the recurrent network trained on the sequences (:data:`~.models.MODELS`:
    ``"mtrnn"``, the paper's, by default; ``"ctrnn"``, ``"lstm"`` or ``"gru"``, the networks its
    section 5 names, with ``mtrnn``'s optimiser settings and the same evaluation; ``"nearest"``,
    the nearest-neighbour recaller of the training cycles, :mod:`~.nearest`);
    ``shuffled_control``: also train the control network of the ``demonstration_shuffled``
    control, on the same training sequences with their demonstrations shuffled between cycles
    (:func:`~devdraw.viewpoint.learning.sequences.shuffle_demonstrations`; a second MTRNN training,
    as long as the first);
    ``device`` for the CAE (``"cpu"`` | ``"cuda"``); ``n_threads`` for torch and the MTRNN;
    ``workers`` processes building the datasets.
    """

    profile: str = "full"
    seed: int = 0
    cycle: CycleConfig = field(default_factory=CycleConfig)
    recordings: int = 5
    positions: tuple[float, ...] = TRAINED_POSITIONS
    heldout_recordings: int = 2
    heldout_positions: tuple[float, ...] = HELD_OUT_POSITIONS
    cae: CAESettings = field(default_factory=CAESettings)
    mtrnn: MTRNNSettings = field(default_factory=MTRNNSettings)
    model: str = "mtrnn"
    n_sequences: int = 100
    n_test_sequences: int = 20
    tasks_per_sequence: int = 4
    hold: tuple[int, int] = (5, 30)
    observe: str = "fair"
    feature_stride: int = 4
    visual_stride: int = 4
    mtrnn_recordings: str = "split"
    shuffled_control: bool = True
    device: str = "cpu"
    n_threads: int = 2
    workers: int = 1

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # config.json of runs made before the recording split has no ``mtrnn_recordings``: their
        # MTRNN trained on every recording ("all"; results/viewpoint-full/before-issue-10 and older)
        return {"mtrnn_recordings": "all", **d}

    def __post_init__(self) -> None:
        if self.profile not in PROFILES:
            raise ConfigError(f"profile must be one of {', '.join(PROFILES)}, got {self.profile!r}")
        if self.observe not in OBSERVE:
            raise ConfigError(f"observe must be one of {', '.join(OBSERVE)}, got {self.observe!r}")
        if isinstance(self.seed, bool) or int(self.seed) < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {self.seed!r}")
        for name in (
            "recordings",
            "heldout_recordings",
            "n_sequences",
            "n_test_sequences",
            "tasks_per_sequence",
            "feature_stride",
            "visual_stride",
            "n_threads",
            "workers",
        ):
            if int(getattr(self, name)) < 1:
                raise ConfigError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.model not in MODELS:
            raise ConfigError(f"model must be one of {', '.join(MODELS)}, got {self.model!r}")
        if self.mtrnn_recordings not in ("split", "all"):
            raise ConfigError(f"mtrnn_recordings must be 'split' or 'all', got {self.mtrnn_recordings!r}")
        if not isinstance(self.shuffled_control, bool):
            raise ConfigError(f"shuffled_control must be true or false, got {self.shuffled_control!r}")
        if self.device not in ("cpu", "cuda"):
            raise ConfigError(f"device must be 'cpu' or 'cuda', got {self.device!r}")
        lo, hi = (int(h) for h in self.hold)
        object.__setattr__(self, "hold", (lo, hi))
        object.__setattr__(self, "heldout_positions", tuple(float(p) for p in self.heldout_positions))
        object.__setattr__(self, "positions", tuple(float(p) for p in self.positions))
        if not self.positions or not set(self.positions) <= set(TRAINED_POSITIONS):
            raise ConfigError(
                f"positions must be some of the trained relations {TRAINED_POSITIONS}, got {self.positions}"
            )
        if not self.heldout_positions or set(self.heldout_positions) & set(TRAINED_POSITIONS):
            raise ConfigError(
                f"heldout_positions must be a non-empty set of untrained relations, got {self.heldout_positions}"
            )

    @classmethod
    def full(cls, **overrides: Any) -> ViewpointConfig:
        """The paper's sizes (section 3)."""
        return replace(cls(), **overrides)

    @classmethod
    def medium(cls, **overrides: Any) -> ViewpointConfig:
        """The paper's cycles, recordings and sequences (the full profile's :class:`CycleConfig`,
        5 + 2 recordings, 100 training and 20 test sequences, CAE batches of 200) with fewer
        updates: CAE 1,500 and MTRNN 2,000, a fifth of the paper's. Not the paper's experiment
        (the networks are trained less), but the same data and structure, for several seeds.

        How the sizes were chosen (an estimate, not a measured medium run): the full profile's
        seed-0 run on the 2-core AMX machine took dataset 102 s, CAE 4,312 s for 7,500 updates
        (0.575 s per update at float32), features 49 s, MTRNN 3,287 s for 10,000 updates
        (0.329 s per update) and evaluation 11 s (``results/viewpoint-full/before-issue-10/timings.json``,
        ``first_invocation.json``). Only the two trainings scale with the updates: 1,500 × 0.575 s
        ≈ 14 min and 2,000 × 0.329 s ≈ 11 min, plus ≈ 3.5 min for the dataset, features, figures
        and the evaluation (≈ 1 min with its controls: 132 cycles × 2 world executions × 4
        imitation tests at 57 ms an execution, measured): ≈ 29 min per seed, within 20–30 min;
        more where the machine is shared."""
        base = cls(
            profile="medium",
            cae=replace(CAESettings(), n_updates=1500),
            mtrnn=replace(MTRNNSettings(), n_updates=2000),
        )
        return replace(base, **overrides)

    @classmethod
    def quick(cls, **overrides: Any) -> ViewpointConfig:
        """Minutes on two cores, a smoke test of the code paths (its numbers are never set beside
        the paper's): 110-step cycles (the same motions 4× faster), the slow context's time
        constant scaled with them (τ_slow 64 × 110 / 440 = 16, so that it relaxes as far per phase
        as in the paper's cycle; τ_fast stays 2, a time constant cannot go below 1), 2 recordings,
        CAE 160 updates of 40 images, MTRNN 24 sequences × 2,000 updates."""
        base = cls(
            profile="quick",
            cycle=CycleConfig.quick(),
            recordings=2,
            heldout_recordings=1,
            cae=CAESettings(n_updates=160, batch_size=40, window=10, checkpoint_every=40),
            mtrnn=MTRNNSettings(
                network=replace(_NETWORK, tau_slow=_NETWORK.tau_slow * QUICK_TIME_SCALE),
                n_updates=2000,
                checkpoint_every=250,
            ),
            n_sequences=24,
            n_test_sequences=12,
            feature_stride=2,
            visual_stride=1,
        )
        return replace(base, **overrides)

    @property
    def n_cycles(self) -> tuple[int, int]:
        """Recordings (cycles) of the two datasets: (at the trained relations, at the held-out ones)."""
        combinations = len(OBJECTS) * len(ACTIONS)
        return (
            combinations * len(self.positions) * int(self.recordings),
            combinations * len(self.heldout_positions) * int(self.heldout_recordings),
        )

    @property
    def observe_steps(self) -> int:
        """Steps of a cycle whose arm joints the imitation test observes (in the run's mode, ``observe``)."""
        return self.observe_steps_for(self.observe)

    def observe_steps_for(self, observe: str) -> int:
        """Steps of a cycle whose arm joints the imitation test observes in the mode ``observe``
        (:data:`OBSERVE`): the demonstration's (``"demonstration"``, ``"fair"``), or the
        demonstration's and the hand-over's (``"pass_to_robot"``)."""
        return self.observation_for(observe)[0]

    def observation_for(self, observe: str) -> tuple[int, int | None]:
        """(arm steps, sensor steps) of the mode ``observe``: how many steps of a cycle the arm
        joints are observed, and the head joints and vision where that differs (None: as long as
        the arms)."""
        if observe not in OBSERVE:
            raise ConfigError(f"observe must be one of {', '.join(OBSERVE)}, got {observe!r}")
        ps = self.cycle.phase_steps
        if observe == "fair":
            return ps[0], ps[0] + ps[1]
        return (ps[0] if observe == "demonstration" else ps[0] + ps[1]), None

    def upstream(self) -> dict[str, Any]:
        """The part of :meth:`to_dict` that :data:`UPSTREAM_STAGES` depend on (:data:`UPSTREAM_KEYS`):
        runs equal here compute the same recordings, CAE and features."""
        d = self.to_dict()
        return {k: d[k] for k in UPSTREAM_KEYS}

    def runtime_free(self) -> dict[str, Any]:
        """:meth:`to_dict` without :data:`RUNTIME_KEYS`: what two invocations of one run share."""
        return {k: v for k, v in self.to_dict().items() if k not in RUNTIME_KEYS}
