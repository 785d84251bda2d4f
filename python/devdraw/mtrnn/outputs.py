"""What an MTRNN returns: a forward pass (:class:`MTRNNOutput`), where a step-by-step run stands
(:class:`MTRNNState`), the gradients of :meth:`~devdraw.mtrnn.MTRNN.vjp` (:class:`VJP`) and the
initial states recognition infers (:class:`Recognition`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["MTRNNOutput", "MTRNNState", "VJP", "Recognition"]


@dataclass(frozen=True)
class MTRNNState:
    """Where a run stands after emitting y_t: the internal states u(t) of the io layer
    (``u_io`` (S, n_io); ``drawing`` only, (S, 0) in ``seq2seq``), the fast and slow context
    (``u_fast`` (S, n_fast), ``u_slow`` (S, n_slow)), the output ``y`` = y_t (S, n) and ``t``.
    :meth:`MTRNN.step` goes on from it."""

    u_io: np.ndarray
    u_fast: np.ndarray
    u_slow: np.ndarray
    y: np.ndarray
    t: int

    @property
    def n_sequences(self) -> int:
        return int(self.y.shape[0])


@dataclass(frozen=True)
class MTRNNOutput:
    """A forward pass: ``outputs`` (S, T, n) are y_0 … y_{T−1}; ``fast`` (S, T, n_fast) and
    ``slow`` (S, T, n_slow) the context activations c(t) of every step (for PCA); ``loss`` the
    masked loss against the observed targets (0 when nothing is observed); ``state`` where the
    run stands at t = T−1 (:meth:`MTRNN.step` goes on from it)."""

    outputs: np.ndarray
    fast: np.ndarray
    slow: np.ndarray
    loss: float
    state: MTRNNState | None = field(default=None, repr=False)


@dataclass(frozen=True)
class VJP:
    """:meth:`MTRNN.vjp`: the gradients of ``own`` × the masked loss + Σ upstream ⊙ y with
    respect to the frames (``x``, shaped like them), every parameter (``parameters``, keyed like
    :meth:`MTRNN.state_dict`) and the initial states the pass started from; ``loss`` the loss."""

    loss: float
    x: np.ndarray
    parameters: dict[str, np.ndarray]


@dataclass(frozen=True)
class Recognition:
    """Initial states inferred for new sequences: ``u0_fast`` (S, n_fast), ``u0_slow`` (S, n_slow),
    ``loss`` at those states, ``history_`` the loss before each iteration."""

    u0_fast: np.ndarray
    u0_slow: np.ndarray
    loss: float
    history_: np.ndarray = field(repr=False)
