"""The training settings of paper 2's two networks: :class:`CAESettings` and :class:`MTRNNSettings`.

Plain data, no torch and no world: :mod:`~devdraw.viewpoint.learning.cae` takes its default
optimiser from here, :mod:`~devdraw.viewpoint.learning.training` trains with them and
:class:`~devdraw.viewpoint.learning.config.ViewpointConfig` holds one of each. Each holds its
optimiser as one :class:`devdraw.optim.OptimizerSettings` (``optimizer``), and the MTRNN's its
network as one :class:`devdraw.mtrnn.MTRNNConfig` (``network``): the one config tree a run
folder's ``config.json`` records (older files, with these settings flat, still load).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from devdraw.codec import Codec
from devdraw.errors import ConfigError
from devdraw.mtrnn.config import MTRNNConfig
from devdraw.optim import OptimizerSettings

__all__ = ["CAESettings", "MTRNNSettings", "PRECISIONS", "FRAME_WIDTH"]

PRECISIONS: tuple[str, ...] = ("float32", "auto", "bfloat16")
"""The CAE's precision settings: ``"float32"`` (the default), ``"auto"`` (bfloat16 autocast of the
convolutions where the hardware runs it natively — a CPU with AMX or AVX-512-BF16, a CUDA device
with bf16 — else float32) and ``"bfloat16"``. float32 stays the default until a paper-scale run
shows that bf16 does not change paper 2's results: on the quick profile (seeds 0 and 1) bf16
reconstructed as well as float32 but the imitation's action accuracy fell by 0–25 points
(docs/deviations.md, D2.13)."""


FRAME_WIDTH = 20
"""The width of the MTRNN's frames: the robot's ten joints and the CAE's ten visual features
(:func:`~devdraw.viewpoint.learning.training.sensorimotor_frames`; a test checks it against the
world's joints and :meth:`CAEConfig.paper`'s features)."""


def _old_groups(cls: type, d: dict[str, Any], *, network: bool) -> dict[str, Any]:
    """A settings dict written before the config tree (flat ``lr``, ``betas``, ``clip`` and, for
    the MTRNN, flat sizes and time constants) in the tree's layout: the flat keys gathered into
    ``optimizer`` (and ``network``), a key the old file lacks taking the value the old default had,
    which is the tree's default."""
    out = dict(d)
    defaults = cls()
    flat_opt = {k: out.pop(k) for k in ("lr", "betas", "clip") if k in out}
    if flat_opt and "optimizer" not in out:
        out["optimizer"] = {**defaults.optimizer.to_dict(), **flat_opt}
    if network:
        flat_net = {k: out.pop(k) for k in ("n_fast", "n_slow", "tau_fast", "tau_slow") if k in out}
        if flat_net and "network" not in out:
            out["network"] = {**defaults.network.to_dict(), **flat_net}
    return out


@dataclass(frozen=True)
class CAESettings(Codec):
    """CAE training (section 3.3.1): ``n_updates`` updates of ``optimizer`` (Adam) on
    ``batch_size`` images (200) in windows of ``window`` consecutive frames, slow-penalty strength
    ``eta`` (1e-5); ``checkpoint_every`` updates; ``precision`` of the convolutions
    (:data:`PRECISIONS`; resolved at run time by
    :func:`devdraw.viewpoint.learning.cae.resolve_precision`: the loss, the slow penalty, the
    weights and Adam's state are float32 in every case).

    The optimiser's rate defaults to 0.001, not the paper's 0.01: with α = 0.01 this network's
    ReLUs die within a few dozen updates and it only ever outputs the mean image (features
    constant); see the report of the run (``cae.lr_note`` in its results).
    """

    n_updates: int = 7500
    batch_size: int = 200
    window: int = 10
    optimizer: OptimizerSettings = OptimizerSettings(lr=0.001)
    eta: float = 1e-5
    checkpoint_every: int = 250
    precision: str = "float32"

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # config.json written before the config tree: flat lr and betas
        return _old_groups(cls, d, network=False)

    def __post_init__(self) -> None:
        if self.precision not in PRECISIONS:
            raise ConfigError(f"the CAE's precision must be one of {', '.join(PRECISIONS)}, got {self.precision!r}")
        if int(self.n_updates) < 0 or int(self.batch_size) < 1 or int(self.window) < 1:
            raise ConfigError(f"bad CAE settings: {self}")
        if int(self.batch_size) % int(self.window):
            raise ConfigError(f"batch_size ({self.batch_size}) must be a multiple of window ({self.window})")
        if not isinstance(self.optimizer, OptimizerSettings):
            raise ConfigError(f"the CAE's optimizer must be an OptimizerSettings, got {type(self.optimizer).__name__}")
        if not self.optimizer.lr > 0 or self.eta < 0:
            raise ConfigError(f"the CAE's lr must be > 0 and eta >= 0, got {self.optimizer.lr}, {self.eta}")


@dataclass(frozen=True)
class MTRNNSettings(Codec):
    """MTRNN training (section 3.3.2): the ``network`` (the ``seq2seq`` preset: :data:`FRAME_WIDTH`
    inputs, 180 fast units of time constant 2 and 20 slow of 64), trained by ``n_updates``
    (10,000) full-batch updates of ``optimizer`` (Adam, β = (0.9, 0.99)); ``closed_loop`` the
    training ratio r (the input is r·x + (1 − r)·y; 1 = teacher forcing); ``dtype`` of the Rust
    core; ``checkpoint_every`` updates.

    Defaults that differ from the paper, and why: the optimiser's rate 0.002 and its gradient-norm
    clip 0.02 (the paper: α = 0.01, no clipping). They were chosen, with teacher forcing (r = 1,
    the paper's), on validation data: the closed-loop imitation of validation recordings the
    MTRNN did not train on, over r ∈ {1, 0.5} × α ∈ {0.01, 0.002} × clip ∈ {0.02, none}, medium
    profile, seed 100, never reported (``examples/paper2-settings.toml``, docs/deviations.md D2.9),
    and chosen again in the varied world with the fair mode (``examples/paper2-settings-varied.toml``).
    The earlier default r = 0.5 was chosen on the reported accuracy (D2.9 gives its history); it
    ranked sixth of the eight cells. :meth:`paper` gives the paper's r = 1, α = 0.01, no clipping.
    """

    network: MTRNNConfig = MTRNNConfig.seq2seq(FRAME_WIDTH, 180, 20)
    optimizer: OptimizerSettings = OptimizerSettings(lr=0.002, clip=0.02)
    n_updates: int = 10000
    closed_loop: float = 1.0
    dtype: str = "float32"
    checkpoint_every: int = 500

    @classmethod
    def paper(cls, base: MTRNNSettings | None = None, **overrides: Any) -> MTRNNSettings:
        """Exactly section 3.3.2's training: teacher forcing, Adam α = 0.01, no clipping (the
        optimiser's defaults, :class:`~devdraw.optim.OptimizerSettings`), the rest (the network,
        the number of updates, …) as in ``base`` (default the defaults), then ``overrides``."""
        return replace(base or cls(), **{"optimizer": OptimizerSettings(), "closed_loop": 1.0, **overrides})

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # config.json written before the config tree: flat sizes, time constants, lr, betas, clip
        return _old_groups(cls, d, network=True)

    def __post_init__(self) -> None:
        if int(self.n_updates) < 0 or int(self.checkpoint_every) < 1:
            raise ConfigError(f"bad MTRNN settings: {self}")
        if not 0.0 <= float(self.closed_loop) <= 1.0:
            raise ConfigError(f"closed_loop must lie in [0, 1], got {self.closed_loop}")
        if not isinstance(self.network, MTRNNConfig) or self.network.preset != "seq2seq":
            raise ConfigError(f"paper 2's network must be a seq2seq MTRNNConfig, got {self.network!r}")
        if not isinstance(self.optimizer, OptimizerSettings):
            raise ConfigError(
                f"the MTRNN's optimizer must be an OptimizerSettings, got {type(self.optimizer).__name__}"
            )
