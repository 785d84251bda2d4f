"""The nearest-neighbour baseline of paper 2's networks (``devdraw viewpoint --model nearest``): a
prototype recaller that holds the training cycles and, given a cycle's observed frames, generates
the whole training cycle nearest to them.

It answers one question: if it imitates as the MTRNN does, the MTRNN may be recalling its training
prototypes rather than composing what it saw. It has the evaluation's interface
(:class:`~.models.SequenceNetwork`'s forward pass, initial states, file) and no internal state,
so a run of it is judged on the imitation test and its input controls; the prediction error and
the claims about the network's states are not measured for it (``not testable here`` in
``devdraw claims``), and it has no untrained form (no untrained-network control).

:meth:`NearestRecall.forward` over cycles ``x`` (B, T, n) with ``mask`` (what is observed: 1, as
:func:`~.evaluation.observation_mask` gives it): for each cycle the stored cycle k that minimises
the mean squared difference over the observed entries,

    d(b, k) = Σ_{t,i} m[b,t,i] (x[b,t,i] − M[k,t,i])² / Σ_{t,i} m[b,t,i],

and as outputs that cycle's frames M[k, :T] (the output at t stands for the frame at t, as the
networks' y_t predicts x_t). Ties go to the lowest k. The closed-loop ratio and given initial
states change nothing: the recaller reads only the observed frames.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, BinaryIO, NoReturn

import numpy as np

from devdraw._checks import real_array
from devdraw.errors import ConfigError, FormatError, NonFiniteError, ShapeError
from devdraw.io import PathLike, load_versioned_npz, save_versioned_npz
from devdraw.mtrnn import MTRNNOutput

__all__ = ["NearestConfig", "NearestRecall"]

FORMAT = "devdraw.nearest"
FORMAT_VERSION = 1


@dataclass(frozen=True)
class NearestConfig:
    """The recaller's shape: frames of ``n_in`` channels, stored cycles of ``n_steps`` steps."""

    n_in: int
    n_steps: int


class NearestRecall:
    """A nearest-neighbour recaller of the cycles ``memory`` (K, L, n), K ≥ 1 (see the module's text)."""

    def __init__(self, memory: np.ndarray) -> None:
        m = real_array(memory, "memory", dtype=np.float32)
        if m.ndim != 3 or 0 in m.shape:
            raise ShapeError(f"memory must be (cycles, steps, width) and non-empty, got shape {m.shape}")
        if not np.all(np.isfinite(m)):
            raise NonFiniteError("memory holds NaN or infinity")
        self._memory = np.ascontiguousarray(m)

    @property
    def memory(self) -> np.ndarray:
        """The stored cycles (K, L, n), float32 (a read-only view)."""
        v = self._memory.view()
        v.flags.writeable = False
        return v

    @property
    def config(self) -> NearestConfig:
        return NearestConfig(int(self._memory.shape[2]), int(self._memory.shape[1]))

    @property
    def n_sequences(self) -> int:
        """How many cycles it holds."""
        return int(len(self._memory))

    @property
    def n_updates_(self) -> int:
        """0: nothing is trained."""
        return 0

    @property
    def history_(self) -> np.ndarray:
        """Empty: nothing is trained."""
        return np.zeros(0)

    def state_dict(self) -> dict[str, np.ndarray]:
        """The memory, and initial states of width 0 (it has no internal state)."""
        k = self.n_sequences
        return {"memory": self._memory.copy(), "u0_fast": np.zeros((k, 0)), "u0_slow": np.zeros((k, 0))}

    def recall(self, x: np.ndarray, mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """For cycles ``x`` (B, T, n), T ≤ the stored cycles' length, observed where ``mask``
        (broadcastable to x; None: everything) is non-zero: (the index of the nearest stored cycle
        (B,), the distances d (B, K))."""
        return self._nearest(*self._checked(x, mask))

    def forward(
        self,
        x: np.ndarray,
        *,
        closed_loop: float | np.ndarray = 1.0,
        mask: np.ndarray | None = None,
        u0_fast: np.ndarray | None = None,
        u0_slow: np.ndarray | None = None,
    ) -> MTRNNOutput:
        """The nearest stored cycle's frames for each cycle of ``x`` (B, T, n) observed where
        ``mask`` is non-zero (``outputs`` (B, T, n); ``fast`` and ``slow`` of width 0; ``loss``
        the mean squared difference to ``x`` over the observed entries of steps t ≥ 1)."""
        xa, m = self._checked(x, mask)
        idx, _ = self._nearest(xa, m)
        b, t = xa.shape[:2]
        y = self._memory[idx, :t]
        err = float((m[:, 1:] * (y[:, 1:] - xa[:, 1:]) ** 2).sum() / max(float(m[:, 1:].sum()), 1.0))
        empty = np.zeros((b, t, 0), dtype=np.float32)
        return MTRNNOutput(outputs=y, fast=empty, slow=empty.copy(), loss=err)

    def _checked(self, x: np.ndarray, mask: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """``x`` as float64 cycles this recaller can compare, and ``mask`` broadcast to them."""
        xa = real_array(x, "cycles")
        c = self.config
        if xa.ndim != 3 or xa.shape[2] != c.n_in or not 1 <= xa.shape[1] <= c.n_steps:
            raise ShapeError(
                f"cycles must be (B, T, {c.n_in}) with 1 <= T <= {c.n_steps} (the stored cycles' steps), "
                f"got shape {xa.shape}"
            )
        if not np.all(np.isfinite(xa)):
            raise NonFiniteError("cycles hold NaN or infinity")
        if mask is None:
            return xa, np.ones(xa.shape)
        m = real_array(mask, "mask")
        try:
            return xa, np.broadcast_to(m, xa.shape)
        except ValueError:
            raise ShapeError(f"mask of shape {m.shape} does not fit cycles of shape {xa.shape}") from None

    def _nearest(self, xa: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`recall` on checked cycles ``xa`` and their broadcast mask ``m``."""
        b, t = xa.shape[:2]
        mem = self._memory[:, :t].reshape(self.n_sequences, -1).astype(np.float64)
        flat_m = m.reshape(b, -1)
        flat_mx = (xa * m).reshape(b, -1)
        # Σ m (x − M)² = Σ m x² − 2 Σ (m x) M + Σ m M², as products over the stored cycles
        sq = (flat_mx * xa.reshape(b, -1)).sum(axis=1, keepdims=True) - 2.0 * flat_mx @ mem.T + flat_m @ (mem**2).T
        d = np.maximum(sq, 0.0) / np.maximum(flat_m.sum(axis=1, keepdims=True), 1.0)
        return np.argmin(d, axis=1), d

    def fit(self, x: np.ndarray, **kwargs: Any) -> NoReturn:
        """Not available: a recaller is made from its cycles (``NearestRecall(memory)``), not trained."""
        raise ConfigError("the nearest-neighbour recaller is not trained: it is made from its cycles")

    def save(self, target: PathLike | BinaryIO) -> None:
        """Writes the memory as a versioned ``.npz`` (format ``devdraw.nearest``, version 1), to a
        path atomically."""
        save_versioned_npz(target, {"memory": self._memory}, format=FORMAT, version=FORMAT_VERSION)

    @classmethod
    def load(cls, source: PathLike | BinaryIO) -> NearestRecall:
        """Reads a recaller written by :meth:`save`; a missing, corrupt or foreign file raises
        :class:`devdraw.FormatError`."""
        data, _ = load_versioned_npz(source, format=FORMAT, version=FORMAT_VERSION)
        name = os.fspath(source) if isinstance(source, (str, os.PathLike)) else "the recaller's file"
        if "memory" not in data:
            raise FormatError(f"{name} holds no memory")
        try:
            return cls(data["memory"])
        except (ShapeError, NonFiniteError) as e:
            raise FormatError(f"{name}: {e}") from None
