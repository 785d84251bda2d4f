"""Which recurrent network a paper-2 run trains (``ViewpointConfig.model``, ``devdraw viewpoint
--model``): the MTRNN, or one of the networks the paper's section 5 sets beside it, on the same
sequences, with the same optimiser settings, evaluation and controls.

- ``"mtrnn"``: the paper's network (:class:`~devdraw.MTRNN`, preset ``seq2seq``: 180 fast units of
  τ 2, 20 slow of τ 64).
- ``"ctrnn"``: the same network with one timescale, every unit τ_fast (the slow group's τ set to
  the fast one's): a 200-unit CTRNN (the paper: it "sometimes failed to generate untrained
  imitative patterns") whose connections are the MTRNN's, so its parameters number exactly the
  MTRNN's. The Rust core runs it.
- ``"lstm"``, ``"gru"``: :class:`~devdraw.viewpoint.learning.gated.GatedRNN` in torch (the paper:
  an LSTM "will yield similar results"), sized to the MTRNN's weights (97 and 113 units for paper
  2's network; :func:`~devdraw.viewpoint.learning.gated.hidden_for_weights`).
- ``"nearest"``: :class:`~devdraw.viewpoint.learning.nearest.NearestRecall`, no network: the
  training cycle nearest to the observed frames, generated whole (a prototype recaller).
  It is made from the training cycles, not trained (:data:`TRAINED`), and has no internal state.

:class:`SequenceNetwork` is what the evaluation asks of any of them; :func:`new_network` and
:func:`load_network` make and read one. Only the gated networks need torch (imported when one is
made or read).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from devdraw.errors import ConfigError
from devdraw.io import PathLike
from devdraw.mtrnn import MTRNN, MTRNNOutput
from devdraw.optim import OptimizerSettings
from devdraw.viewpoint.learning.settings import MTRNNSettings

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.gated import GatedConfig

__all__ = [
    "MODELS",
    "TRAINED",
    "MODEL_LABELS",
    "SequenceNetwork",
    "network_config",
    "gated_config",
    "new_network",
    "load_network",
]

MODELS: tuple[str, ...] = ("mtrnn", "ctrnn", "lstm", "gru", "nearest")
"""The models a run can put in the MTRNN's place (see the module's text)."""

TRAINED: tuple[str, ...] = ("mtrnn", "ctrnn", "lstm", "gru")
"""The models that are networks trained on the sequences (``"nearest"`` is made from the cycles)."""

MODEL_LABELS: dict[str, str] = {
    "mtrnn": "MTRNN",
    "ctrnn": "CTRNN",
    "lstm": "LSTM",
    "gru": "GRU",
    "nearest": "nearest neighbour",
}
"""How reports name each model."""


class SequenceNetwork(Protocol):
    """What the evaluation, its controls and the probes use of a trained network: a forward pass
    from given (or the learned) initial states, the learned initial states (``state_dict()``'s
    ``u0_fast`` and ``u0_slow``), how many there are, its config (``config.n_in``), the training
    record and a file."""

    @property
    def config(self) -> Any: ...

    @property
    def n_sequences(self) -> int: ...

    @property
    def n_updates_(self) -> int: ...

    @property
    def history_(self) -> np.ndarray: ...

    def state_dict(self) -> dict[str, np.ndarray]: ...

    def forward(
        self,
        x: np.ndarray,
        *,
        closed_loop: float | np.ndarray = 1.0,
        mask: np.ndarray | None = None,
        u0_fast: np.ndarray | None = None,
        u0_slow: np.ndarray | None = None,
    ) -> MTRNNOutput: ...

    def fit(
        self,
        x: np.ndarray,
        *,
        mask: np.ndarray | None = None,
        closed_loop: float | np.ndarray = 1.0,
        n_updates: int = 1000,
        optimizer: OptimizerSettings = ...,
        progress: bool = True,
        checkpoint: PathLike | None = None,
        checkpoint_every: int = 1000,
        shared_initial_state: bool = False,
    ) -> Any: ...

    def save(self, target: PathLike) -> None: ...


def _check(model: str) -> str:
    if model not in MODELS:
        raise ConfigError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    return model


def network_config(model: str, settings: MTRNNSettings) -> MTRNNSettings:
    """``settings`` for ``model``'s Rust network: as given for the MTRNN; for the CTRNN the slow
    units' time constant set to the fast ones'."""
    if _check(model) == "ctrnn":
        net = settings.network
        return replace(settings, network=replace(net, tau_slow=net.tau_fast))
    return settings


def gated_config(model: str, settings: MTRNNSettings) -> GatedConfig:
    """The LSTM or GRU for ``settings``' frames, with about as many weights as its MTRNN."""
    from devdraw.viewpoint.learning.gated import GatedConfig, hidden_for_weights

    n_in = settings.network.n_in
    return GatedConfig(model, n_in, hidden_for_weights(model, n_in, settings.network.n_weights))


def new_network(
    model: str,
    n_sequences: int,
    settings: MTRNNSettings | None = None,
    *,
    seed: int = 0,
    n_threads: int = 2,
    device: str = "cpu",
) -> SequenceNetwork:
    """An untrained ``model`` (:data:`TRAINED`) for ``settings`` (default :class:`MTRNNSettings`'s)
    with ``n_sequences`` initial states, its weights drawn from ``seed``. ``device``: where a
    gated network runs (``"cpu"`` | ``"cuda"``; the Rust networks run on the CPU). ``"nearest"``
    has no untrained form (:class:`~devdraw.ConfigError`)."""
    s = settings or MTRNNSettings()
    if _check(model) == "nearest":
        raise ConfigError("the nearest-neighbour recaller has no untrained form: it is made from the training cycles")
    if model in ("mtrnn", "ctrnn"):
        ns = network_config(model, s)
        return MTRNN(ns.network, int(n_sequences), seed=seed, dtype=ns.dtype, n_threads=n_threads)
    from devdraw.viewpoint.learning.gated import GatedRNN

    return GatedRNN(gated_config(model, s), int(n_sequences), seed=seed, n_threads=n_threads, device=device)


def load_network(model: str, path: PathLike, *, n_threads: int = 2, device: str = "cpu") -> SequenceNetwork:
    """The ``model`` saved at ``path`` (a file of another kind is a :class:`~devdraw.FormatError`)."""
    if _check(model) in ("mtrnn", "ctrnn"):
        return MTRNN.load(path, n_threads=n_threads)
    if model == "nearest":
        from devdraw.viewpoint.learning.nearest import NearestRecall

        return NearestRecall.load(path)
    from devdraw.viewpoint.learning.gated import GatedRNN

    return GatedRNN.load(path, n_threads=n_threads, device=device)
