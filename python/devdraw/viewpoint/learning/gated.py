"""The gated recurrent baselines paper 2 names in its section 5 (an LSTM "will yield similar
results"), in torch, with the MTRNN's face: :class:`GatedRNN`.

Everything but the recurrent cell is the MTRNN's (docs/mtrnn.md, preset ``seq2seq``): one learned
initial state per training sequence (the test starts from their mean), the read-out
y_t = tanh(W_out h_t + b_out) with y_0 read from the initial state, the input
x̃_{t−1} = m ⊙ (r x_{t−1} + (1 − r) y_{t−1}) + (1 − m) ⊙ y_{t−1} (observation mask m, ratio r),
the masked loss of eq. 5–6, Adam with the same settings (:class:`~devdraw.optim.OptimizerSettings`:
rates, betas, eps, the global gradient-norm clip) and the same checkpoints and resume. So the
evaluation, its controls and the probes run on it unchanged: :meth:`GatedRNN.forward` returns an
:class:`~devdraw.mtrnn.MTRNNOutput` whose ``fast`` is the hidden state h and whose ``slow`` is the
LSTM's cell state c (the GRU has one state: both are h), and :meth:`GatedRNN.state_dict` holds the
initial states as ``u0_fast`` (h) and ``u0_slow`` (c; the GRU's h again).

:func:`hidden_for_weights` sizes the cell so that its weights and biases number about the MTRNN's
(:attr:`~devdraw.mtrnn.MTRNNConfig.n_weights`): 97 LSTM or 113 GRU units for paper 2's 180 + 20.

Training with teacher forcing (r = 1) on sequences padded at their end — paper 2's — runs torch's
fused ``nn.LSTM`` / ``nn.GRU`` over the whole sequence (exact: a padded step comes after every
observed one of its sequence, so what it is fed never reaches the loss); anything else runs the
recursion step by step (:class:`torch.nn.LSTMCell` sharing the same weights), as the evaluation's
closed loop does.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from devdraw.extras import require

require("torch", purpose="paper 2's LSTM and GRU baselines")

import torch  # noqa: E402
from torch import nn  # noqa: E402

from devdraw.codec import Codec  # noqa: E402
from devdraw.errors import ConfigError, DivergenceError, FormatError, NonFiniteError, ShapeError  # noqa: E402
from devdraw.io import PathLike, load_versioned_npz, remove_stale_temporaries, save_versioned_npz  # noqa: E402
from devdraw.mtrnn import MTRNNOutput  # noqa: E402
from devdraw.optim import OptimizerSettings  # noqa: E402

__all__ = ["GATED", "GatedConfig", "GatedRNN", "hidden_for_weights", "FORMAT", "FORMAT_VERSION"]

GATED: tuple[str, ...] = ("lstm", "gru")
"""The gated cells: ``"lstm"`` (torch's LSTM, four gates) and ``"gru"`` (three)."""

FORMAT = "devdraw.gated"
FORMAT_VERSION = 1
_GATES = {"lstm": 4, "gru": 3}


@dataclass(frozen=True)
class GatedConfig(Codec):
    """A gated network: ``kind`` (:data:`GATED`), ``n_in`` inputs (= outputs) and ``n_hidden`` units."""

    kind: str
    n_in: int
    n_hidden: int

    def __post_init__(self) -> None:
        if self.kind not in GATED:
            raise ConfigError(f"a gated network's kind must be one of {', '.join(GATED)}, got {self.kind!r}")
        if int(self.n_in) < 1 or int(self.n_hidden) < 1:
            raise ConfigError(f"a gated network needs n_in >= 1 and n_hidden >= 1, got {self.n_in}, {self.n_hidden}")

    @property
    def n_weights(self) -> int:
        """Weights and biases, initial states not counted: torch's cell (two bias vectors per
        gate, as torch keeps them) and the read-out."""
        g, h, n = _GATES[self.kind], int(self.n_hidden), int(self.n_in)
        return g * h * (n + h + 2) + n * (h + 1)


def hidden_for_weights(kind: str, n_in: int, n_weights: int) -> int:
    """The number of units whose :attr:`GatedConfig.n_weights` is nearest ``n_weights``."""
    g = _GATES[GatedConfig(kind, n_in, 1).kind]
    # g h² + (g (n + 2) + n) h + n = target: the positive root, then the nearer of its neighbours
    b = g * (n_in + 2) + n_in
    root = (-b + math.sqrt(b * b + 4 * g * max(n_weights - n_in, 0))) / (2 * g)
    candidates = {max(1, math.floor(root)), max(1, math.ceil(root))}
    return min(sorted(candidates), key=lambda h: abs(GatedConfig(kind, n_in, h).n_weights - n_weights))


class GatedRNN:
    """An LSTM or GRU with one learned initial state per training sequence and the MTRNN's
    read-out, loss, optimiser and file conventions (see the module's text).

    ``GatedRNN(config, n_sequences, *, seed=0, n_threads=2, device="cpu")``: torch's default
    initialisation of the cell and the read-out (uniform in ±1/√n_hidden) drawn from ``seed``,
    initial states 0 (the MTRNN's). float32."""

    def __init__(
        self, config: GatedConfig, n_sequences: int, *, seed: int = 0, n_threads: int = 2, device: str = "cpu"
    ) -> None:
        if int(n_sequences) < 1:
            raise ConfigError(f"n_sequences must be >= 1, got {n_sequences}")
        self.config = config
        self.seed = int(seed)
        self.n_threads = int(n_threads)
        self.device = torch.device(device)
        torch.set_num_threads(self.n_threads)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.seed)
            rnn_type = nn.LSTM if config.kind == "lstm" else nn.GRU
            self._rnn = rnn_type(config.n_in, config.n_hidden, batch_first=True)
            self._readout = nn.Linear(config.n_hidden, config.n_in)
        cell_type = nn.LSTMCell if config.kind == "lstm" else nn.GRUCell
        self._cell = cell_type(config.n_in, config.n_hidden)
        for name in ("weight_ih", "weight_hh", "bias_ih", "bias_hh"):  # the step-by-step cell shares the weights
            setattr(self._cell, name, getattr(self._rnn, f"{name}_l0"))
        self._rnn.to(self.device)
        self._readout.to(self.device)
        shape, dev = (int(n_sequences), config.n_hidden), self.device
        self._h0 = nn.Parameter(torch.zeros(shape, device=dev))
        self._c0 = nn.Parameter(torch.zeros(shape, device=dev)) if config.kind == "lstm" else None
        self._opt: torch.optim.Optimizer | None = None
        self._opt_settings: OptimizerSettings | None = None
        self._history: list[float] = []

    # --- what the evaluation reads ----------------------------------------------------------------

    @property
    def n_sequences(self) -> int:
        return int(self._h0.shape[0])

    @property
    def n_updates_(self) -> int:
        """Updates taken so far."""
        return len(self._history)

    @property
    def history_(self) -> np.ndarray:
        """The loss before each update."""
        return np.asarray(self._history, dtype=np.float64)

    def _weights(self) -> list[nn.Parameter]:
        return [*self._rnn.parameters(), *self._readout.parameters()]

    def _initial(self) -> list[nn.Parameter]:
        return [self._h0] if self._c0 is None else [self._h0, self._c0]

    def state_dict(self) -> dict[str, np.ndarray]:
        """The parameters as numpy copies: torch's names for the cell and the read-out
        (``rnn.*``, ``readout.*``) and the initial states ``u0_fast`` (h, (S, n_hidden)) and
        ``u0_slow`` (the LSTM's c; the GRU's h)."""
        out = {f"rnn.{k}": v.detach().cpu().numpy().copy() for k, v in self._rnn.state_dict().items()}
        out.update({f"readout.{k}": v.detach().cpu().numpy().copy() for k, v in self._readout.state_dict().items()})
        out["u0_fast"] = self._h0.detach().cpu().numpy().copy()
        out["u0_slow"] = (self._h0 if self._c0 is None else self._c0).detach().cpu().numpy().copy()
        return out

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Sets every parameter from ``state`` (the keys and shapes of :meth:`state_dict`)."""
        with torch.no_grad():
            for prefix, module in (("rnn.", self._rnn), ("readout.", self._readout)):
                for k, v in module.state_dict().items():
                    got = np.asarray(state[prefix + k])
                    if got.shape != tuple(v.shape):
                        raise ShapeError(f"{prefix + k} must have shape {tuple(v.shape)}, got {got.shape}")
                    v.copy_(torch.from_numpy(got.astype(np.float32)))
            for name, p in (("u0_fast", self._h0), ("u0_slow", self._c0)):
                if p is None:
                    continue
                got = np.asarray(state[name])
                if got.shape != tuple(p.shape):
                    raise ShapeError(f"{name} must have shape {tuple(p.shape)}, got {got.shape}")
                p.copy_(torch.from_numpy(got.astype(np.float32)))

    # --- the recursion ----------------------------------------------------------------------------

    def _tensor(self, a: np.ndarray | float, shape: tuple[int, ...], name: str) -> torch.Tensor:
        arr = np.asarray(a, dtype=np.float32)
        try:
            arr = np.broadcast_to(arr, shape)
        except ValueError:
            raise ShapeError(f"{name} of shape {arr.shape} does not fit frames of shape {shape}") from None
        return torch.from_numpy(np.array(arr, dtype=np.float32)).to(self.device)  # a copy: writable, contiguous

    def _inputs(
        self, x: np.ndarray, mask: np.ndarray | None, closed_loop: float | np.ndarray
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        xa = np.asarray(x)
        if xa.ndim != 3 or xa.shape[2] != self.config.n_in:
            raise ShapeError(f"x must be (sequences, steps, {self.config.n_in}), got shape {xa.shape}")
        if not np.all(np.isfinite(xa)):
            raise NonFiniteError("x holds NaN or infinity")
        r = np.asarray(closed_loop, dtype=np.float32)
        if np.any(r < 0) or np.any(r > 1):
            raise ConfigError(f"closed_loop must lie in [0, 1], got {closed_loop!r}")
        shape = tuple(xa.shape)
        xt = self._tensor(xa, shape, "x")
        mt = self._tensor(1.0 if mask is None else mask, shape, "mask")
        rt = self._tensor(r, shape[2:], "closed_loop")
        return xt, mt, rt

    def _start(self, n: int, u0_fast: np.ndarray | None, u0_slow: np.ndarray | None) -> tuple[Any, torch.Tensor]:
        """(the cell's state at t = 0, h_0): the learned states (n = S), or the given ones."""
        h_given = u0_fast is not None
        if h_given != (u0_slow is not None):
            raise ConfigError("give both u0_fast and u0_slow, or neither")
        if h_given:
            hid = self.config.n_hidden
            h = self._tensor(u0_fast, (n, hid), "u0_fast")  # type: ignore[arg-type]
            c = self._tensor(u0_slow, (n, hid), "u0_slow") if self._c0 is not None else None  # type: ignore[arg-type]
        else:
            if n != self.n_sequences:
                raise ShapeError(f"{n} sequences for a network with {self.n_sequences} initial states")
            h = self._h0.expand(n, -1)
            c = None if self._c0 is None else self._c0.expand(n, -1)
        return (h if c is None else (h, c)), h

    def _run(self, x: torch.Tensor, m: torch.Tensor, r: torch.Tensor, state: Any, h0: torch.Tensor) -> tuple[Any, ...]:
        """The recursion step by step: (y (S, T, n), h (S, T, H), c (S, T, H))."""
        y = torch.tanh(self._readout(h0))
        ys, hs, cs = [y], [h0], [state[1] if isinstance(state, tuple) else h0]
        for t in range(1, x.shape[1]):
            prev = x[:, t - 1]
            observed = prev if t == 1 else r * prev + (1 - r) * y
            xin = m[:, t - 1] * observed + (1 - m[:, t - 1]) * y
            state = self._cell(xin, state)
            h = state[0] if isinstance(state, tuple) else state
            y = torch.tanh(self._readout(h))
            ys.append(y)
            hs.append(h)
            cs.append(state[1] if isinstance(state, tuple) else h)
        return torch.stack(ys, 1), torch.stack(hs, 1), torch.stack(cs, 1)

    def _fused(self, x: torch.Tensor, state: Any, h0: torch.Tensor) -> torch.Tensor:
        """Teacher forcing over whole sequences with torch's fused cell: y (S, T, n)."""
        st = (
            (state[0].unsqueeze(0).contiguous(), state[1].unsqueeze(0).contiguous())
            if isinstance(state, tuple)
            else state.unsqueeze(0).contiguous()
        )
        h, _ = self._rnn(x[:, :-1], st)
        return torch.tanh(self._readout(torch.cat([h0.unsqueeze(1), h], 1)))

    @staticmethod
    def _loss(y: torch.Tensor, x: torch.Tensor, m: torch.Tensor) -> torch.Tensor:
        """Eq. 5–6 with the mask (docs/mtrnn.md): per sequence the masked squared error over its
        observed t ≥ 1, then the mean over sequences."""
        w = m[:, 1:]
        per = ((y[:, 1:] - x[:, 1:]) ** 2 * w).sum(dim=(1, 2)) / w.sum(dim=(1, 2)).clamp(min=1.0)
        return per.mean()

    def forward(
        self,
        x: np.ndarray,
        *,
        closed_loop: float | np.ndarray = 1.0,
        mask: np.ndarray | None = None,
        u0_fast: np.ndarray | None = None,
        u0_slow: np.ndarray | None = None,
    ) -> MTRNNOutput:
        """Runs over ``x`` (S, T, n) from the learned initial states, or from given ``u0_fast`` and
        ``u0_slow`` (S, n_hidden; the GRU ignores ``u0_slow``); as :meth:`devdraw.MTRNN.forward`."""
        torch.set_num_threads(self.n_threads)
        xt, mt, rt = self._inputs(x, mask, closed_loop)
        with torch.no_grad():
            state, h0 = self._start(xt.shape[0], u0_fast, u0_slow)
            y, h, c = self._run(xt, mt, rt, state, h0)
            loss = float(self._loss(y, xt, mt)) if float(mt[:, 1:].sum()) > 0 else 0.0
        return MTRNNOutput(outputs=y.cpu().numpy(), fast=h.cpu().numpy(), slow=c.cpu().numpy(), loss=loss)

    # --- training ---------------------------------------------------------------------------------

    def _optimizer(self, settings: OptimizerSettings) -> torch.optim.Optimizer:
        if self._opt is not None and self._opt_settings == settings:
            return self._opt
        groups = [
            {"params": self._weights(), "lr": settings.lr},
            {"params": self._initial(), "lr": settings.initial_state_lr},
        ]
        opt: torch.optim.Optimizer
        if settings.method == "adam":
            opt = torch.optim.Adam(groups, lr=settings.lr, betas=settings.betas, eps=settings.eps)
        else:
            opt = torch.optim.SGD(groups, lr=settings.lr)
        if self._opt is not None:  # new settings, the same moments (as the MTRNN's core keeps them)
            opt.load_state_dict({**self._opt.state_dict(), "param_groups": opt.state_dict()["param_groups"]})
        self._opt, self._opt_settings = opt, settings
        return opt

    def fit(
        self,
        x: np.ndarray,
        *,
        mask: np.ndarray | None = None,
        closed_loop: float | np.ndarray = 1.0,
        n_updates: int = 1000,
        optimizer: OptimizerSettings | None = None,
        progress: bool = True,
        callback: Callable[[int, float], bool | None] | None = None,
        checkpoint: PathLike | None = None,
        checkpoint_every: int = 1000,
        shared_initial_state: bool = False,
    ) -> GatedRNN:
        """Trains weights and initial states on ``x`` (S, T, n), S = ``n_sequences``, for
        ``n_updates`` more full-batch updates of ``optimizer`` (default
        :class:`~devdraw.optim.OptimizerSettings`'s Adam), as :meth:`devdraw.MTRNN.fit` does (the
        loss before each update in ``history_``; checkpoints at ``checkpoint`` every
        ``checkpoint_every`` updates and at the end; a NaN or infinite loss raises
        :class:`devdraw.DivergenceError` with the last finite parameters kept).
        ``shared_initial_state`` (one state for every sequence, as the MTRNN can train) is not
        built for the gated networks and raises :class:`devdraw.ConfigError`."""
        if shared_initial_state:
            raise ConfigError("the gated networks train one initial state per sequence (no shared_initial_state)")
        if isinstance(n_updates, bool) or int(n_updates) < 0:
            raise ConfigError(f"n_updates must be a non-negative integer, got {n_updates!r}")
        if int(checkpoint_every) < 1:
            raise ConfigError(f"checkpoint_every must be >= 1, got {checkpoint_every}")
        settings = optimizer or OptimizerSettings()
        torch.set_num_threads(self.n_threads)
        xt, mt, rt = self._inputs(x, mask, closed_loop)
        if self.n_sequences != xt.shape[0]:
            raise ShapeError(f"{xt.shape[0]} sequences for a network with {self.n_sequences} initial states")
        fused = bool(torch.all(rt == 1)) and _padded_at_end(mt)
        opt = self._optimizer(settings)
        params = [*self._weights(), *self._initial()]
        if checkpoint:
            remove_stale_temporaries(Path(checkpoint).parent)
        bar = None
        if progress and n_updates > 0:
            from tqdm.auto import tqdm

            bar = tqdm(total=int(n_updates), desc=f"{self.config.kind} training", unit="upd", leave=False)
        since = 0
        last = [p.detach().clone() for p in params]
        try:
            for _ in range(int(n_updates)):
                state, h0 = self._start(xt.shape[0], None, None)
                y = self._fused(xt, state, h0) if fused else self._run(xt, mt, rt, state, h0)[0]
                loss = self._loss(y, xt, mt)
                value = float(loss.detach())
                if not math.isfinite(value):
                    with torch.no_grad():  # back to the last parameters with a finite loss
                        for p, keep in zip(params, last, strict=True):
                            p.copy_(keep)
                    raise DivergenceError(
                        f"the {self.config.kind} diverged after {self.n_updates_} updates (loss {value})"
                    )
                opt.zero_grad(set_to_none=True)
                loss.backward()
                if settings.clip is not None:
                    nn.utils.clip_grad_norm_(params, float(settings.clip))
                last = [p.detach().clone() for p in params]
                opt.step()
                self._history.append(value)
                since += 1
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(loss=f"{value:.3g}")
                if checkpoint and since >= int(checkpoint_every):
                    self.save(checkpoint)
                    since = 0
                if callback is not None and callback(self.n_updates_, value):
                    break
        finally:
            if bar is not None:
                bar.close()
        if checkpoint:
            self.save(checkpoint)
        return self

    # --- files ------------------------------------------------------------------------------------

    def save(self, target: PathLike | BinaryIO) -> None:
        """Writes the network (config, seed, parameters, the optimiser's moments, history) as a
        versioned ``.npz`` (format ``devdraw.gated``, version 1), to a path atomically."""
        arrays = {f"param/{k}": v for k, v in self.state_dict().items()}
        meta: dict[str, Any] = {"config": self.config.to_dict(), "seed": self.seed, "n_threads": self.n_threads}
        if self._opt is not None and self._opt_settings is not None:
            sd = self._opt.state_dict()
            meta["optimizer"] = self._opt_settings.to_dict()
            for i, st in sd["state"].items():
                for k, v in st.items():
                    arrays[f"opt/{i}/{k}"] = np.asarray(v.detach().cpu().numpy() if torch.is_tensor(v) else v)
        arrays["history"] = self.history_
        save_versioned_npz(target, arrays, format=FORMAT, version=FORMAT_VERSION, meta=meta)

    @classmethod
    def load(cls, source: PathLike | BinaryIO, *, n_threads: int | None = None, device: str = "cpu") -> GatedRNN:
        """Reads a network written by :meth:`save`; a missing, corrupt or foreign file, or one whose
        contents do not fit together, raises :class:`devdraw.FormatError`."""
        data, meta = load_versioned_npz(source, format=FORMAT, version=FORMAT_VERSION)
        name = os.fspath(source) if isinstance(source, (str, os.PathLike)) else "the gated network's file"
        try:
            config = GatedConfig.from_dict(meta["config"])
            net = cls(
                config,
                int(data["param/u0_fast"].shape[0]),
                seed=int(meta["seed"]),
                n_threads=int(n_threads or meta.get("n_threads") or 2),
                device=device,
            )
            net.load_state_dict({k.removeprefix("param/"): v for k, v in data.items() if k.startswith("param/")})
            net._history = [float(v) for v in np.asarray(data["history"], dtype=np.float64).ravel()]
            if "optimizer" in meta:
                settings = OptimizerSettings.from_dict(meta["optimizer"])
                opt = net._optimizer(settings)
                sd = opt.state_dict()
                state: dict[int, dict[str, torch.Tensor]] = {}
                for k, v in data.items():
                    if k.startswith("opt/"):
                        _, i, field = k.split("/")
                        state.setdefault(int(i), {})[field] = torch.from_numpy(np.array(v))
                opt.load_state_dict({"state": state, "param_groups": sd["param_groups"]})
        except (KeyError, TypeError, ValueError, IndexError) as e:
            raise FormatError(f"{name} is not a consistent devdraw gated-network file: {e}") from e
        return net

    def __repr__(self) -> str:
        c = self.config
        return (
            f"GatedRNN({c.kind}, {c.n_in} in, {c.n_hidden} units, {c.n_weights:,} weights, "
            f"{self.n_sequences} initial states, {self.n_updates_} updates)"
        )


def _padded_at_end(m: torch.Tensor) -> bool:
    """Whether the mask (S, T, n) only pads sequences at their end: every frame all observed or all
    not, and no observed frame after an unobserved one."""
    frame = m[..., 0]
    if not bool(torch.all(m == frame.unsqueeze(-1))) or not bool(torch.all((frame == 0) | (frame == 1))):
        return False
    return bool(torch.all(frame[:, 1:] <= frame[:, :-1]))
