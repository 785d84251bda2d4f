"""The network (:class:`MTRNN`): the Rust core's network behind numpy in and out — parameters,
forward, vjp, step by step, generation, training, recognition — and its file (format
``devdraw.mtrnn``, version 1). The checked conversions between numpy and the core that every method
goes through are its base class's (:class:`~devdraw.mtrnn.conversions.CoreConversions`)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from devdraw import _core
from devdraw._checks import check_memory, integer, number, real_array
from devdraw.errors import ConfigError, DevdrawError, FormatError, NonFiniteError, ShapeError
from devdraw.io import PathLike, load_versioned_npz, remove_stale_temporaries, save_versioned_npz
from devdraw.mtrnn.config import MTRNNConfig, _n_weights
from devdraw.mtrnn.conversions import CoreConversions, thread_count, unflatten
from devdraw.mtrnn.outputs import VJP, MTRNNOutput, MTRNNState, Recognition
from devdraw.optim import OptimizerSettings
from devdraw.pool import default_workers

__all__ = ["MTRNN", "FORMAT", "FORMAT_VERSION"]

FORMAT = "devdraw.mtrnn"
FORMAT_VERSION = 1
_DTYPES = {"float64": np.float64, "float32": np.float32}
_MAX_SEED = 2**64 - 1  # the core's seeds are u64
_MAX_ITERATIONS = 2**63 - 1
RECOGNITION_LR = 0.05
""":meth:`MTRNN.recognize`'s rate when it is given a method name without ``lr`` (the initial
states only, so a larger step than training's default)."""


class MTRNN(CoreConversions):
    """A Multiple Timescales RNN with one learnable initial state per training sequence.

    ``MTRNN(config, n_sequences, *, seed=0, dtype="float64", n_threads=None)`` initialises the
    weights from ``seed`` (each weight of a unit uniform in ±1/√k, k its connected inputs; biases
    and initial states 0). ``n_threads`` (default: all cores) splits the sequences of a batch
    between threads; results are deterministic for a given seed and thread count.
    """

    def __init__(
        self,
        config: MTRNNConfig,
        n_sequences: int,
        *,
        seed: int = 0,
        dtype: str = "float64",
        n_threads: int | None = None,
    ) -> None:
        if not isinstance(config, MTRNNConfig):
            raise ConfigError(f"config must be an MTRNNConfig, got {type(config).__name__}")
        if str(dtype) not in _DTYPES:
            raise ConfigError(f"dtype must be 'float64' or 'float32', got {dtype!r}")
        if isinstance(n_sequences, bool) or not isinstance(n_sequences, (int, np.integer)) or n_sequences < 1:
            raise ConfigError(f"n_sequences must be a positive integer, got {n_sequences!r}")
        self.config = config
        self.seed = integer(seed, "seed", high=_MAX_SEED)
        self.dtype = np.dtype(_DTYPES[str(dtype)])
        threads = default_workers() if n_threads is None else thread_count(n_threads)
        check_memory(
            f"a {config.preset} network of {config.n_io}/{config.n_fast}/{config.n_slow} units "
            f"and {n_sequences} sequences",
            # weights and initial states, their gradients and Adam's two moments
            4 * (_n_weights(config) + config.n_context * int(n_sequences)) * self.dtype.itemsize,
        )
        cls = _core.NetworkF64 if self.dtype == np.float64 else _core.NetworkF32
        self._net: _core.NetworkF64 | _core.NetworkF32 = cls(config, int(n_sequences), self.seed, threads)

    # ----------------------------------------------------------------- parameters

    @property
    def n_sequences(self) -> int:
        """Rows of the initial-state table."""
        return self._net.n_sequences

    @property
    def n_threads(self) -> int:
        return self._net.n_threads

    @n_threads.setter
    def n_threads(self, n: int) -> None:
        self._net.n_threads = thread_count(n)

    @property
    def n_updates_(self) -> int:
        """Optimiser updates taken so far (survives save/load, so training can resume)."""
        return self._net.n_updates

    @property
    def history_(self) -> np.ndarray:
        """The loss before each update taken so far: one entry per update, even after a
        divergence or a Ctrl-C (kept with the parameters in the core)."""
        return self._net.history

    @history_.setter
    def history_(self, history: np.ndarray) -> None:
        self._net.history = np.ascontiguousarray(real_array(history, "history")).reshape(-1)

    def state_dict(self) -> dict[str, np.ndarray]:
        """Parameters keyed by docs/mtrnn.md's canonical names (this preset's subset): matrices
        (to, from), biases (n,), ``u0_fast`` (S, n_fast) and ``u0_slow`` (S, n_slow), row s
        belonging to sequence s. Returns copies."""
        return unflatten(self._net.state())

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Sets every parameter from ``state`` (the keys of :meth:`state_dict`, exact shapes).
        Initial states with a different number of rows replace the table (and reset the
        optimiser, whose moments belonged to the old table)."""
        names = list(self._net.names())
        missing, unknown = set(names) - set(state), set(state) - set(names)
        if missing or unknown:
            raise ConfigError(
                f"state_dict keys do not match the {self.config.preset} preset: "
                f"missing {sorted(missing)}, unknown {sorted(unknown)}"
            )
        # Everything is checked before anything changes: a failed load leaves the network as it was.
        current = self.state_dict()
        u0f = np.asarray(state["u0_fast"])
        n_seq = u0f.shape[0] if u0f.ndim == 2 and u0f.shape[0] > 0 else self.n_sequences
        values = {}
        for name in names:
            v = np.asarray(state[name])
            shape = (n_seq, current[name].shape[1]) if name in ("u0_fast", "u0_slow") else current[name].shape
            if v.shape != shape:
                raise ShapeError(f"{name} must have shape {shape}, got {v.shape}")
            if not (np.issubdtype(v.dtype, np.floating) or np.issubdtype(v.dtype, np.integer)):
                raise ShapeError(f"{name} must hold real numbers, got dtype {v.dtype}")
            if not np.all(np.isfinite(v)):
                raise NonFiniteError(f"{name} holds NaN or infinite values")
            self._flat(v)  # in this network's dtype too (a float64 value beyond float32's range)
            values[name] = v
        if n_seq != self.n_sequences:
            self._u0(values["u0_fast"], values["u0_slow"])  # what set_initial_states checks
        weights = [n for n in names if n not in ("u0_fast", "u0_slow")]
        try:
            for name in weights:
                self._set(name, values[name])
            if n_seq != self.n_sequences:
                self.set_initial_states(values["u0_fast"], values["u0_slow"])
            else:
                self._set("u0_fast", values["u0_fast"])
                self._set("u0_slow", values["u0_slow"])
        except DevdrawError:
            for name in weights:
                self._set(name, current[name])
            if n_seq == self.n_sequences:
                self._set("u0_fast", current["u0_fast"])
                self._set("u0_slow", current["u0_slow"])
            raise

    def set_initial_states(self, u0_fast: np.ndarray, u0_slow: np.ndarray) -> None:
        """Replaces the per-sequence initial states with ``u0_fast`` (S, n_fast) and ``u0_slow``
        (S, n_slow) for any S, e.g. to retrain on more sequences. Resets the optimiser state."""
        u0 = self._u0(u0_fast, u0_slow)
        self._net.set_initial_states(self._flat(u0), u0.shape[0])

    # ----------------------------------------------------------------- computation

    def loss_and_gradients(
        self, x: np.ndarray, *, closed_loop: float | np.ndarray = 1.0, mask: np.ndarray | None = None
    ) -> tuple[float, dict[str, np.ndarray]]:
        """docs/mtrnn.md's masked loss of ``x`` (S, T, n), S = ``n_sequences``, and its exact gradient
        (BPTT through the closed loop) keyed like :meth:`state_dict`."""
        loss, grads = self._net.loss_and_gradients(self._batch(x, mask, closed_loop))
        return loss, unflatten(grads)

    def forward(
        self,
        x: np.ndarray,
        *,
        closed_loop: float | np.ndarray = 1.0,
        mask: np.ndarray | None = None,
        u0_fast: np.ndarray | None = None,
        u0_slow: np.ndarray | None = None,
    ) -> MTRNNOutput:
        """Runs over ``x`` (S, T, n) from the network's own initial states, or from given
        ``u0_fast`` (S, n_fast) and ``u0_slow`` (S, n_slow)."""
        batch = self._batch(x, mask, closed_loop)
        u0 = self._given_u0(u0_fast, u0_slow, batch.shape[0])
        return self._output(batch, u0)

    def vjp(
        self,
        x: np.ndarray,
        upstream: np.ndarray | None = None,
        *,
        own: float = 1.0,
        closed_loop: float | np.ndarray = 1.0,
        mask: np.ndarray | None = None,
        u0_fast: np.ndarray | None = None,
        u0_slow: np.ndarray | None = None,
    ) -> VJP:
        """The exact gradients (BPTT) of ``own`` × the masked loss + Σ ``upstream`` ⊙ y, where y
        (S, T, n) are the outputs of :meth:`forward` with the same arguments and ``upstream``
        (S, T, n) is the gradient of some outer objective with respect to them (None: 0). The
        frames ``x`` are differentiated on every path: as targets, as inputs, and (io start
        ``observed``) through u_io(0). ``parameters["u0_fast"]``/``["u0_slow"]`` are the gradients
        with respect to the initial states used: the network's own or the given ones. This is
        what :mod:`devdraw.torch` calls to put the core inside a torch graph."""
        batch = self._batch(x, mask, closed_loop)
        u0 = self._given_u0(u0_fast, u0_slow, batch.shape[0])
        up = None
        if upstream is not None:
            g = real_array(upstream, "upstream")
            if g.shape != batch.shape:
                raise ShapeError(f"upstream must have the outputs' shape {batch.shape}, got {g.shape}")
            up = self._flat(g)
        weight = number(own, "own")
        loss, grads, gx = self._net.vjp(batch, u0, weight, up)
        return VJP(float(loss), np.asarray(gx).reshape(batch.shape), unflatten(grads))

    def initial_state(
        self,
        u0_fast: np.ndarray | None = None,
        u0_slow: np.ndarray | None = None,
        *,
        x0: np.ndarray | None = None,
        mask: np.ndarray | None = None,
    ) -> MTRNNState:
        """The state at t = 0 of a step-by-step run (an online control loop), from the
        network's own initial states (every sequence) or given ones (S, n_fast), (S, n_slow),
        with y_0 in ``state.y``. ``x0`` (S, n), and its ``mask``, matter only with io start
        ``observed`` (u_io(0) = logit(x_0) where observed)."""
        n = self.n_sequences if u0_fast is None else np.shape(u0_fast)[0]
        u0 = self._given_u0(u0_fast, u0_slow, n)
        frame = self._frame(x0, n, mask, 1.0)
        u, y = self._net.start(frame, u0)
        return self._state(u, y, n, 0)

    def step(
        self,
        x: np.ndarray | None,
        state: MTRNNState,
        *,
        closed_loop: float | np.ndarray = 1.0,
        mask: np.ndarray | None = None,
    ) -> tuple[np.ndarray, MTRNNState]:
        """One step from ``state`` (at t): the input x̃_t mixes the frame ``x`` (S, n) = x_t with
        the network's own y_t as :meth:`forward` does (``closed_loop`` r, ``mask`` (n,) or (S, n);
        ``x=None``: free generation), and the network emits y_{t+1}. Returns ``(y_{t+1},
        state at t + 1)``. ``initial_state`` then T−1 steps over frames x_0 … x_{T−2} give
        :meth:`forward`'s outputs byte for byte (with the same ``n_threads``)."""
        if not isinstance(state, MTRNNState):
            raise ConfigError(f"state must be an MTRNNState, got {type(state).__name__}")
        n = state.n_sequences
        if x is None:
            if mask is not None:
                raise ConfigError("a mask needs the frame x it applies to")
            mask = np.zeros(self.config.n_io)
        frame = self._frame(x, n, mask, closed_loop)
        c = self.config
        u = np.concatenate([state.u_io, state.u_fast, state.u_slow], axis=1)
        n_rec = (c.n_io if c.preset == "drawing" else 0) + c.n_context
        if u.shape != (n, n_rec) or np.shape(state.y) != (n, c.n_io):
            raise ShapeError(f"the state does not fit this network: u {u.shape}, y {np.shape(state.y)}")
        u2, y2 = self._net.step(self._flat(u), self._flat(state.y), int(state.t), frame)
        new = self._state(u2, y2, n, int(state.t) + 1)
        return new.y, new

    def generate(
        self,
        u0_fast: np.ndarray,
        u0_slow: np.ndarray,
        n_steps: int,
        *,
        x: np.ndarray | None = None,
        mask: np.ndarray | None = None,
        closed_loop: float | np.ndarray = 1.0,
    ) -> MTRNNOutput:
        """Generation: runs ``n_steps`` closed loop from initial states ``u0_fast`` (S, n_fast),
        ``u0_slow`` (S, n_slow). With ``x`` (S, n_steps, n) and a ``mask`` this is association:
        the observed channels are fed (with ratio ``closed_loop``), the others generated."""
        u0 = self._u0(u0_fast, u0_slow)
        s = u0.shape[0]
        if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
            raise ConfigError(f"n_steps must be a positive integer, got {n_steps!r}")
        if x is None:
            if mask is not None:
                raise ConfigError("a mask needs the observations x it applies to")
            self._check_batch_memory((s, int(n_steps), self.config.n_io))
            x = np.zeros((s, int(n_steps), self.config.n_io), dtype=self.dtype)
            mask = np.zeros(self.config.n_io)
        elif mask is None:
            raise ConfigError("association needs a mask saying which channels of x are observed")
        x = self._sequences(x)
        if x.shape[:2] != (s, n_steps):
            raise ShapeError(f"x must have shape ({s}, {n_steps}, {self.config.n_io}), got {x.shape}")
        return self._output(self._batch(x, mask, closed_loop), self._flat(u0))

    def fit(
        self,
        x: np.ndarray,
        *,
        mask: np.ndarray | None = None,
        closed_loop: float | np.ndarray = 1.0,
        n_updates: int = 1000,
        optimizer: str | OptimizerSettings = "adam",
        lr: float | None = None,
        lr_u0: float | None = None,
        betas: tuple[float, float] | None = None,
        eps: float | None = None,
        clip: float | None = None,
        progress: bool = True,
        callback: Callable[[int, float], bool | None] | None = None,
        checkpoint: PathLike | None = None,
        checkpoint_every: int = 1000,
        shared_initial_state: bool = False,
    ) -> MTRNN:
        """Trains weights and initial states on ``x`` (S, T, n), S = ``n_sequences``, for
        ``n_updates`` MORE full-batch updates (on top of the :attr:`n_updates_` already taken;
        optimiser moments carry over, so ``fit(k)`` twice equals ``fit(2k)`` once).
        ``optimizer`` is an :class:`~devdraw.optim.OptimizerSettings`, or a method name
        (``"adam"``: paper 2, or ``"sgd"``: paper 1 eq. 4–5) completed by the keywords ``lr``
        (weights), ``lr_u0`` (initial states; default ``lr``), ``betas``, ``eps`` and ``clip``
        (global gradient-norm cap), each defaulting to :class:`~devdraw.optim.OptimizerSettings`'s
        (0.01, ``lr``, (0.9, 0.99), 1e-8, none);
        giving those keywords with an ``OptimizerSettings`` is a :class:`devdraw.ConfigError`.
        ``callback(update, loss)`` runs after every update; returning True stops early. With
        ``checkpoint`` the network is saved there atomically every ``checkpoint_every`` updates and
        at the end; ``MTRNN.load`` then resumes (optimiser moments included). Appends the loss
        before each update to ``history_``. Raises :class:`devdraw.DivergenceError` on NaN/inf,
        with the parameters of the last finite update kept. With ``shared_initial_state`` every
        sequence starts from one initial state, trained as one parameter (its gradient the sum of
        the sequences'; it starts at the mean of the sequences' states). Returns self."""
        if isinstance(n_updates, bool) or not isinstance(n_updates, (int, np.integer)) or n_updates < 0:
            raise ConfigError(f"n_updates must be a non-negative integer, got {n_updates!r}")
        integer(checkpoint_every, "checkpoint_every", low=1)
        batch = self._batch(x, mask, closed_loop)
        settings = _optimizer_settings(optimizer, lr=lr, lr_u0=lr_u0, betas=betas, eps=eps, clip=clip)
        if checkpoint:
            remove_stale_temporaries(Path(checkpoint).parent)
        bar = _progress(n_updates, "training", progress)
        chunk, done, since_ckpt = 1, 0, 0
        try:
            while done < n_updates:
                k = min(chunk, n_updates - done, checkpoint_every - since_ckpt if checkpoint else n_updates)
                t0 = time.perf_counter()
                got = self._net.train(batch, k, settings, bool(shared_initial_state))  # the history grows in the core
                elapsed = time.perf_counter() - t0
                done, since_ckpt = done + k, since_ckpt + k
                # Aim for a progress refresh (and a chance to interrupt) about every 0.2 s.
                if callback is None:
                    chunk = max(1, min(1000, int(0.2 * k / max(elapsed, 1e-9))))
                if bar is not None:
                    bar.update(k)
                    bar.set_postfix(loss=f"{got[-1]:.3g}")
                if checkpoint and since_ckpt >= checkpoint_every:
                    self.save(checkpoint)
                    since_ckpt = 0
                if callback is not None and callback(self.n_updates_, got[-1]):
                    break
        finally:
            if bar is not None:
                bar.close()
        if checkpoint:
            self.save(checkpoint)
        return self

    def recognize(
        self,
        x: np.ndarray,
        *,
        mask: np.ndarray | None = None,
        closed_loop: float | np.ndarray = 1.0,
        n_iterations: int = 1000,
        lr: float | None = None,
        optimizer: str | OptimizerSettings = "adam",
        betas: tuple[float, float] | None = None,
        eps: float | None = None,
        clip: float | None = None,
        infer: str = "both",
        u0_fast: np.ndarray | None = None,
        u0_slow: np.ndarray | None = None,
        progress: bool = False,
    ) -> Recognition:
        """Recognition (paper 1): infers initial states for new sequences ``x`` (S, T, n), any S,
        from their observed entries (``mask``; e.g. the pen channels only), weights frozen.
        ``infer``: ``"both"`` (fast and slow) or ``"slow"`` (fast kept at ``u0_fast``). Starts from
        ``u0_fast``/``u0_slow`` (default zeros) and runs ``n_iterations`` updates of the
        optimiser: an :class:`~devdraw.optim.OptimizerSettings` (whose ``initial_state_lr`` is the
        rate), or a method name completed by ``lr`` (default ``RECOGNITION_LR``, 0.05), ``betas``, ``eps`` and
        ``clip`` as in :meth:`fit`. Recognition is one call into the core with an optimiser state
        of its own (so Adam's moments persist across iterations and the network's are untouched);
        with ``progress`` the bar completes when that call returns."""
        integer(n_iterations, "n_iterations", high=_MAX_ITERATIONS)
        batch = self._batch(x, mask, closed_loop)
        s = batch.shape[0]
        c = self.config
        f0 = np.zeros((s, c.n_fast)) if u0_fast is None else u0_fast
        s0 = np.zeros((s, c.n_slow)) if u0_slow is None else u0_slow
        u0 = self._flat(self._u0(f0, s0, n=s))
        settings = _optimizer_settings(
            optimizer, lr=lr, lr_u0=None, betas=betas, eps=eps, clip=clip, default_lr=RECOGNITION_LR
        )
        # One call: Adam's moments live in the core for the whole recognition.
        bar = _progress(n_iterations, "recognition", progress)
        try:
            u0, history, loss = self._net.recognize(batch, u0, settings, int(n_iterations), str(infer))
        finally:
            if bar is not None:
                bar.update(n_iterations)
                bar.close()
        u0 = np.asarray(u0).reshape(s, c.n_context)
        return Recognition(u0[:, : c.n_fast].copy(), u0[:, c.n_fast :].copy(), float(loss), np.asarray(history))

    # ----------------------------------------------------------------- persistence

    def save(self, target: PathLike | BinaryIO) -> None:
        """Writes the network (config, dtype, seed, parameters, optimiser state, history) as a
        versioned ``.npz`` (format ``devdraw.mtrnn``, version 1): to a path atomically (a crash
        never leaves a half-written file), or into an open binary file object (e.g. ``io.BytesIO``)."""
        step, m_w, v_w, m_u0, v_u0 = self._net.optimizer_state()
        meta = {
            "config": self.config.to_dict(),
            "dtype": self.dtype.name,
            "seed": self.seed,
            "n_threads": self.n_threads,
            "optimizer_step": int(step),
        }
        arrays = {f"param/{k}": v for k, v in self.state_dict().items()}
        arrays.update({"opt/m_w": m_w, "opt/v_w": v_w, "opt/m_u0": m_u0, "opt/v_u0": v_u0})
        arrays["history"] = self.history_
        save_versioned_npz(target, arrays, format=FORMAT, version=FORMAT_VERSION, meta=meta)

    @classmethod
    def load(cls, source: PathLike | BinaryIO, *, n_threads: int | None = None) -> MTRNN:
        """Reads a network written by :meth:`save` from a path or an open binary file object; the
        round trip is bit-identical. A missing, corrupt, truncated or foreign file, or one whose
        contents do not fit together, raises :class:`devdraw.FormatError`."""
        data, meta = load_versioned_npz(source, format=FORMAT, version=FORMAT_VERSION)
        name = (
            os.fspath(source) if isinstance(source, (str, os.PathLike)) else getattr(source, "name", "the MTRNN file")
        )
        try:
            state = {k.removeprefix("param/"): v for k, v in data.items() if k.startswith("param/")}
            net = cls(
                MTRNNConfig.from_dict(meta["config"]),
                state["u0_fast"].shape[0],
                seed=meta["seed"],
                dtype=meta["dtype"],
                n_threads=n_threads or meta.get("n_threads"),
            )
            net.load_state_dict(state)
            moments = []
            for k in ("opt/m_w", "opt/v_w", "opt/m_u0", "opt/v_u0"):
                m = real_array(data[k], k, dtype=None, allow_bool=False)
                if m.ndim != 1:
                    raise ShapeError(f"{k} must be 1-D, got shape {m.shape}")
                if not np.all(np.isfinite(m)):
                    raise NonFiniteError(f"{k} holds NaN or infinite values")
                moments.append(m)
            step = integer(meta["optimizer_step"], "optimizer_step", high=2**64 - 1)
            net._net.set_optimizer_state(step, *moments)
            if np.ndim(data["history"]) != 1:
                raise ShapeError(f"history must be 1-D, got shape {np.shape(data['history'])}")
            net.history_ = data["history"]
        except (KeyError, TypeError, IndexError, AttributeError, OverflowError, ValueError) as e:
            # ValueError covers devdraw's ConfigError and ShapeError: contents that do not fit.
            raise FormatError(f"{name} is not a consistent devdraw MTRNN file: {e}") from e
        return net

    def __repr__(self) -> str:
        c = self.config
        return (
            f"MTRNN({c.preset}: io {c.n_io}, fast {c.n_fast} (τ {c.tau_fast:g}), slow {c.n_slow} "
            f"(τ {c.tau_slow:g}); {self.n_sequences} sequences; {self.dtype.name}; {self.n_updates_} updates)"
        )


def _optimizer_settings(
    optimizer: str | OptimizerSettings,
    *,
    lr: float | None,
    lr_u0: float | None,
    betas: tuple[float, float] | None,
    eps: float | None,
    clip: float | None,
    default_lr: float | None = None,
) -> OptimizerSettings:
    """``optimizer`` itself, or the settings named by a method and the keywords (None: the
    :class:`~devdraw.optim.OptimizerSettings` defaults; ``default_lr`` replaces its rate's)."""
    given: dict[str, Any] = {
        k: v for k, v in dict(lr=lr, lr_u0=lr_u0, betas=betas, eps=eps, clip=clip).items() if v is not None
    }
    if isinstance(optimizer, OptimizerSettings):
        if given:
            raise ConfigError(f"give either OptimizerSettings or the keywords {sorted(given)}, not both")
        return optimizer
    if not isinstance(optimizer, str):
        raise ConfigError(f"optimizer must be a method name or an OptimizerSettings, got {type(optimizer).__name__}")
    base = OptimizerSettings(optimizer) if default_lr is None else OptimizerSettings(optimizer, lr=default_lr)
    return base.with_(**given)


def _progress(total: int, desc: str, enabled: bool) -> Any:
    """A tqdm bar over ``total`` updates, or None when disabled or empty (tqdm is imported lazily:
    it is slow to import)."""
    if not enabled or total <= 0:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="upd", leave=False)
