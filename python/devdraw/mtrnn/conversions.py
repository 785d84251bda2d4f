"""The checked conversions between numpy arrays and MTRNN's Rust core, in the base class of
:class:`~devdraw.mtrnn.MTRNN` (:class:`CoreConversions`): parameters as flat vectors in the
network's dtype, batches of sequences with their mask and closed-loop ratio (within the memory
they need), one frame per sequence, initial-state tables, thread counts, and the core's
parameters, states and outputs back as arrays, :class:`~devdraw.mtrnn.outputs.MTRNNState` and
:class:`~devdraw.mtrnn.outputs.MTRNNOutput`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from devdraw import _core
from devdraw._checks import check_memory, integer, real_array
from devdraw.errors import ConfigError, NonFiniteError, ShapeError
from devdraw.mtrnn.config import MTRNNConfig
from devdraw.mtrnn.outputs import MTRNNOutput, MTRNNState

__all__ = ["CoreConversions", "thread_count", "unflatten"]

_MAX_THREADS = 1024  # the core's limit (crates/mtrnn, MAX_THREADS)


class CoreConversions:
    """The base of :class:`~devdraw.mtrnn.MTRNN`: the network the core holds (``_net``), its
    ``config`` and ``dtype``, and the conversions that every method of the network goes through."""

    config: MTRNNConfig
    dtype: np.dtype[Any]
    _net: _core.NetworkF64 | _core.NetworkF32

    def _set(self, name: str, v: np.ndarray) -> None:
        v2 = v.reshape(-1, 1) if v.ndim == 1 else v
        self._net.set(name, self._flat(v2), (v2.shape[0], v2.shape[1]))

    def _flat(self, a: np.ndarray) -> np.ndarray:
        src = np.asarray(a)
        with np.errstate(over="ignore"):  # float64 beyond float32's range: checked below
            flat = np.ascontiguousarray(src, dtype=self.dtype).reshape(-1)
        if src.dtype.kind == "f" and src.dtype.itemsize > flat.dtype.itemsize:
            inf = np.isinf(flat)
            if inf.any() and np.isfinite(src.reshape(-1)[inf]).any():
                top = np.finfo(np.float32 if self.dtype == np.float32 else np.float64).max
                raise NonFiniteError(f"values beyond ±{top:.3g} would be infinite in this {self.dtype} network")
        return flat

    def _sequences(self, x: np.ndarray) -> np.ndarray:
        x = real_array(x, "sequences", dtype=None, allow_bool=False)
        if x.ndim != 3:
            raise ShapeError(f"sequences must be an array of shape (S, T, n), got {x.ndim} dimensions {x.shape}")
        if x.shape[2] != self.config.n_io:
            raise ShapeError(f"frames must have {self.config.n_io} dimensions, got shape {x.shape}")
        if 0 in x.shape:
            raise ShapeError(f"sequences must not be empty, got shape {x.shape}")
        return x

    def _batch(
        self, x: np.ndarray, mask: np.ndarray | None, closed_loop: float | np.ndarray
    ) -> _core.BatchF64 | _core.BatchF32:
        x = self._sequences(x)
        n = x.shape[2]
        flat_mask = None
        if mask is not None:
            m = real_array(mask, "mask", dtype=None)
            if m.shape not in ((n,), x.shape):
                raise ShapeError(f"mask must have shape ({n},) or {x.shape}, got {m.shape}")
            flat_mask = self._flat(m)
        r = real_array(closed_loop, "closed_loop (a number in [0, 1], or one per dimension)", error=ConfigError)
        if r.shape not in ((), (n,)):
            raise ShapeError(f"closed_loop must be a scalar or have shape ({n},), got {r.shape}")
        self._check_batch_memory(x.shape)
        cls = _core.BatchF64 if self.dtype == np.float64 else _core.BatchF32
        return cls(self._flat(x), x.shape, flat_mask, self._flat(r))

    def _check_batch_memory(self, shape: tuple[int, ...]) -> None:
        """A :class:`ConfigError` when the core's buffers for a pass over a batch of ``shape``
        (inputs, outputs, errors and states of every step) would not fit in memory."""
        c = self.config
        per_step = 2 * (c.n_io + c.n_context) + c.n_io + (c.n_io if c.preset == "drawing" else 0) + c.n_context
        check_memory(
            f"a batch of shape {shape}", int(np.prod(shape[:2], dtype=object)) * per_step * self.dtype.itemsize
        )

    def _given_u0(self, u0_fast: np.ndarray | None, u0_slow: np.ndarray | None, n: int) -> np.ndarray | None:
        """Given initial states for ``n`` sequences as the core's flat (S · n_ctx) vector, or None
        (the network's own) when neither is given."""
        if u0_fast is None and u0_slow is None:
            return None
        if u0_fast is None or u0_slow is None:
            raise ConfigError("give both u0_fast and u0_slow, or neither")
        return self._flat(self._u0(u0_fast, u0_slow, n=n))

    def _u0(self, u0_fast: np.ndarray, u0_slow: np.ndarray, n: int | None = None) -> np.ndarray:
        c = self.config
        f, s = real_array(u0_fast, "u0_fast"), real_array(u0_slow, "u0_slow")
        if f.ndim != 2 or f.shape[1] != c.n_fast:
            raise ShapeError(f"u0_fast must have shape (S, {c.n_fast}), got {f.shape}")
        if s.ndim != 2 or s.shape[1] != c.n_slow:
            raise ShapeError(f"u0_slow must have shape (S, {c.n_slow}), got {s.shape}")
        if f.shape[0] != s.shape[0] or f.shape[0] == 0:
            raise ShapeError(f"u0_fast and u0_slow need the same, non-zero number of rows: {f.shape}, {s.shape}")
        if n is not None and f.shape[0] != n:
            raise ShapeError(f"initial states have {f.shape[0]} rows for {n} sequences")
        check_memory(f"{f.shape[0]} initial states", 2 * f.shape[0] * c.n_context * 8)
        return np.concatenate([f, s], axis=1)

    def _output(self, batch: _core.BatchF64 | _core.BatchF32, u0: np.ndarray | None) -> MTRNNOutput:
        loss, y, fast, slow, u = self._net.forward(batch, u0)
        s, t, n = batch.shape
        c = self.config
        outputs = np.asarray(y).reshape(s, t, n)
        return MTRNNOutput(
            outputs,
            np.asarray(fast).reshape(s, t, c.n_fast),
            np.asarray(slow).reshape(s, t, c.n_slow),
            float(loss),
            self._state(u, outputs[:, -1].copy(), s, t - 1),
        )

    def _frame(
        self, x: np.ndarray | None, n: int, mask: np.ndarray | None, closed_loop: float | np.ndarray
    ) -> _core.BatchF64 | _core.BatchF32:
        """One frame per sequence as a batch of one step (zeros, unobserved, when ``x`` is None)."""
        w = self.config.n_io
        if x is None:
            return self._batch(np.zeros((n, 1, w)), np.zeros(w) if mask is None else mask, closed_loop)
        f = real_array(x, "frame", dtype=None, allow_bool=False)
        if f.shape != (n, w):
            raise ShapeError(f"the frame must have shape ({n}, {w}), got {f.shape}")
        m = None
        if mask is not None:
            m = real_array(mask, "mask", dtype=None)
            if m.shape not in ((w,), (n, w)):
                raise ShapeError(f"mask must have shape ({w},) or ({n}, {w}), got {m.shape}")
            m = m if m.ndim == 1 else m[:, None, :]
        return self._batch(f[:, None, :], m, closed_loop)

    def _state(self, u: np.ndarray, y: np.ndarray, n: int, t: int) -> MTRNNState:
        c = self.config
        nio = c.n_io if c.preset == "drawing" else 0
        u = np.asarray(u).reshape(n, nio + c.n_context)
        return MTRNNState(
            u[:, :nio].copy(),
            u[:, nio : nio + c.n_fast].copy(),
            u[:, nio + c.n_fast :].copy(),
            np.asarray(y).reshape(n, c.n_io),
            t,
        )


def thread_count(n: Any) -> int:
    """A thread count checked the way the core will (an integer from 1 to its limit)."""
    return integer(n, "n_threads", low=1, high=_MAX_THREADS)


def unflatten(named: Mapping[str, tuple[np.ndarray, tuple[int, int]]]) -> dict[str, np.ndarray]:
    """The core's ``{name: (flat values, (rows, cols))}`` as arrays: biases (rows,), others (rows, cols)."""
    out = {}
    for name, (values, (r, c)) in named.items():
        a = np.asarray(values)
        out[name] = a.reshape(r) if name.startswith("b_") else a.reshape(r, c)
    return out
