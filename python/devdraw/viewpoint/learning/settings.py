"""The training settings of paper 2's two networks: :class:`CAESettings` and :class:`MTRNNSettings`.

Plain data, no torch and no world: :mod:`~devdraw.viewpoint.learning.cae` takes its default
optimiser from here, :mod:`~devdraw.viewpoint.learning.training` trains with them and
:class:`~devdraw.viewpoint.learning.config.ViewpointConfig` holds one of each. Each gives its
optimiser as one :class:`devdraw.optim.OptimizerSettings` (:attr:`CAESettings.optimizer`,
:attr:`MTRNNSettings.optimizer`), built from its ``lr``, ``betas`` (and ``clip``) fields, which are
what a run folder's ``config.json`` records.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from devdraw.codec import Codec
from devdraw.errors import ConfigError
from devdraw.optim import OptimizerSettings

__all__ = ["CAESettings", "MTRNNSettings", "PRECISIONS"]

PRECISIONS: tuple[str, ...] = ("float32", "auto", "bfloat16")
"""The CAE's precision settings: ``"float32"`` (the default), ``"auto"`` (bfloat16 autocast of the
convolutions where the hardware runs it natively — a CPU with AMX or AVX-512-BF16, a CUDA device
with bf16 — else float32) and ``"bfloat16"``. float32 stays the default until a paper-scale run
shows that bf16 does not change paper 2's results: on the quick profile (seeds 0 and 1) bf16
reconstructed as well as float32 but the imitation's action accuracy fell by 0–25 points
(docs/deviations.md, D2.13)."""


@dataclass(frozen=True)
class CAESettings(Codec):
    """CAE training (section 3.3.1): ``n_updates`` Adam updates (7,500 in the paper) of
    ``batch_size`` images (200) in windows of ``window`` consecutive frames, rate ``lr``,
    ``betas``, slow-penalty strength ``eta`` (1e-5); ``checkpoint_every`` updates;
    ``precision`` of the convolutions (:data:`PRECISIONS`; resolved at run time by
    :func:`devdraw.viewpoint.learning.cae.resolve_precision`: the loss, the slow penalty, the
    weights and Adam's state are float32 in every case).

    ``lr`` defaults to 0.001, not the paper's 0.01: with α = 0.01 this network's ReLUs die within
    a few dozen updates and it only ever outputs the mean image (features constant); see the
    report of the run (``cae.lr_note`` in its results).
    """

    n_updates: int = 7500
    batch_size: int = 200
    window: int = 10
    lr: float = 0.001
    betas: tuple[float, float] = (0.9, 0.99)
    eta: float = 1e-5
    checkpoint_every: int = 250
    precision: str = "float32"

    def __post_init__(self) -> None:
        if self.precision not in PRECISIONS:
            raise ConfigError(f"the CAE's precision must be one of {', '.join(PRECISIONS)}, got {self.precision!r}")
        if int(self.n_updates) < 0 or int(self.batch_size) < 1 or int(self.window) < 1:
            raise ConfigError(f"bad CAE settings: {self}")
        if int(self.batch_size) % int(self.window):
            raise ConfigError(f"batch_size ({self.batch_size}) must be a multiple of window ({self.window})")
        if not (self.lr > 0 and math.isfinite(self.lr)) or self.eta < 0:
            raise ConfigError(f"lr must be > 0 and eta >= 0, got {self.lr}, {self.eta}")
        object.__setattr__(self, "betas", self.optimizer.betas)  # checked and made floats there

    @property
    def optimizer(self) -> OptimizerSettings:
        """Adam with ``lr`` and ``betas``, no clipping."""
        return OptimizerSettings(method="adam", lr=float(self.lr), betas=self.betas)


@dataclass(frozen=True)
class MTRNNSettings(Codec):
    """MTRNN training (section 3.3.2): the ``seq2seq`` preset with ``n_fast`` (180) units of
    ``tau_fast`` (2) and ``n_slow`` (20) of ``tau_slow`` (64); ``n_updates`` (10,000) full-batch
    Adam updates with ``betas`` (0.9, 0.99), rate ``lr``; ``clip`` a gradient-norm limit;
    ``closed_loop`` the training ratio r (the input is r·x + (1 − r)·y; 1 = teacher forcing);
    ``dtype`` of the Rust core; ``checkpoint_every`` updates.

    Defaults that differ from the paper, and why: the rate ``lr`` 0.002 and the gradient-norm
    clip 0.02 (the paper: α = 0.01, no clipping). They were chosen, with teacher forcing (r = 1,
    the paper's), on validation data: the closed-loop imitation of validation recordings the
    MTRNN did not train on, over r ∈ {1, 0.5} × α ∈ {0.01, 0.002} × clip ∈ {0.02, none}, medium
    profile, seed 100, never reported (``examples/paper2-settings.toml``, docs/deviations.md D2.9).
    The earlier default r = 0.5 was chosen on the reported accuracy (D2.9 gives its history); it
    ranked sixth of the eight cells. :meth:`paper` gives the paper's r = 1,
    α = 0.01, no clipping.
    """

    n_fast: int = 180
    n_slow: int = 20
    tau_fast: float = 2.0
    tau_slow: float = 64.0
    n_updates: int = 10000
    lr: float = 0.002
    betas: tuple[float, float] = (0.9, 0.99)
    clip: float | None = 0.02
    closed_loop: float = 1.0
    dtype: str = "float32"
    checkpoint_every: int = 500

    @classmethod
    def paper(cls, base: MTRNNSettings | None = None, **overrides: Any) -> MTRNNSettings:
        """Exactly section 3.3.2's training: teacher forcing, Adam α = 0.01, no clipping — the rest
        (sizes, number of updates, …) as in ``base`` (default the defaults), then ``overrides``."""
        return replace(base or cls(), **{"lr": 0.01, "clip": None, "closed_loop": 1.0, **overrides})

    def __post_init__(self) -> None:
        if int(self.n_updates) < 0 or int(self.checkpoint_every) < 1:
            raise ConfigError(f"bad MTRNN settings: {self}")
        if not 0.0 <= float(self.closed_loop) <= 1.0:
            raise ConfigError(f"closed_loop must lie in [0, 1], got {self.closed_loop}")
        object.__setattr__(self, "betas", self.optimizer.betas)  # lr, betas and clip checked there

    @property
    def optimizer(self) -> OptimizerSettings:
        """Adam with ``lr``, ``betas`` and ``clip`` (weights and initial states at one rate)."""
        return OptimizerSettings(method="adam", lr=float(self.lr), betas=self.betas, clip=self.clip)
