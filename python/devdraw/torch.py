"""devdraw's MTRNN inside torch (needs torch: ``pip install 'devdraw[torch]'``).

Two ways in, with the same parameters under docs/mtrnn.md's canonical names:

- :class:`MTRNNModule`, an ``nn.Module`` that computes the core's equations in torch ops (both
  presets, every closed-loop ratio and mask, the observed io start), so it runs on a GPU and trains
  with any torch optimiser, inside any larger model. f64 parity with the Rust core is tested.
- :class:`CoreMTRNN`, an ``nn.Module`` whose forward and backward are the Rust core's (its
  vector-Jacobian product, :meth:`devdraw.mtrnn.MTRNN.vjp`): on a CPU the core's speed inside a
  torch graph, e.g. trained jointly with an encoder, gradients flowing into the frames.

:func:`to_module` and :func:`to_mtrnn` convert between :class:`devdraw.mtrnn.MTRNN` and
:class:`MTRNNModule` (the optimiser state stays behind). A network built with the same config,
number of sequences and seed starts from the same weights either way.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from devdraw.errors import ConfigError, ShapeError
from devdraw.mtrnn import MTRNN, MTRNNConfig

__all__ = [
    "PARAM_NAMES",
    "param_names",
    "MTRNNModule",
    "CoreMTRNN",
    "mtrnn_forward",
    "mtrnn_loss",
    "to_module",
    "to_mtrnn",
]

#: The canonical parameter names of each preset (the keys of ``MTRNN.state_dict()``).
PARAM_NAMES: dict[str, tuple[str, ...]] = {
    "drawing": (
        "w_io_fast",
        "w_fast_io",
        "w_fast_fast",
        "w_fast_slow",
        "w_slow_fast",
        "w_slow_slow",
        "b_io",
        "b_fast",
        "b_slow",
        "u0_fast",
        "u0_slow",
    ),
    "seq2seq": (
        "w_fast_in",
        "w_fast_fast",
        "w_fast_slow",
        "w_slow_fast",
        "w_slow_slow",
        "w_out_fast",
        "b_fast",
        "b_slow",
        "b_out",
        "u0_fast",
        "u0_slow",
    ),
}


def param_names(config: MTRNNConfig) -> tuple[str, ...]:
    """The canonical parameter names of ``config`` (:data:`PARAM_NAMES`, and ``w_io_in`` with the
    io layer driven by the input)."""
    return PARAM_NAMES[config.preset] + (("w_io_in",) if config.io_input else ())


_Ratio = float | np.ndarray | torch.Tensor
_Mask = np.ndarray | torch.Tensor | None


def _mask(mask: _Mask, x: torch.Tensor) -> torch.Tensor:
    """The observation mask as (S, T, n) 0/1 values: None = all observed, (n,) or (S, T, n)."""
    s, t, n = x.shape
    if mask is None:
        return torch.ones_like(x)
    m = torch.as_tensor(mask, device=x.device).to(x.dtype)
    if m.shape == (n,):
        return m.expand(s, t, n)
    if m.shape == (s, t, n):
        return m
    raise ShapeError(f"mask must have shape ({n},) or {(s, t, n)}, got {tuple(m.shape)}")


def mtrnn_forward(
    config: MTRNNConfig,
    p: Mapping[str, torch.Tensor],
    x: torch.Tensor,
    *,
    closed_loop: _Ratio = 1.0,
    mask: _Mask = None,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """docs/mtrnn.md's forward pass in torch ops over frames ``x`` (S, T, n), differentiable in
    everything: the parameters ``p`` (canonical names; ``u0_*`` one row per sequence), ``x`` and
    the ratio. Returns the outputs y_0 … y_{T−1} (S, T, n) and the fast and slow context
    activations (S, T, ·), t = 0 included."""
    s, t_len, n = x.shape
    if n != config.n_io:
        raise ShapeError(f"frames must have {config.n_io} dimensions, got shape {tuple(x.shape)}")
    teacher = mask is None and isinstance(closed_loop, (int, float)) and float(closed_loop) == 1.0
    m = _mask(mask, x)
    r = torch.as_tensor(closed_loop, dtype=x.dtype, device=x.device)
    if r.ndim != 0 and tuple(r.shape) != (n,):
        raise ShapeError(f"closed_loop must be a scalar or have shape ({n},), got {tuple(r.shape)}")
    drawing = config.preset == "drawing"
    act = torch.sigmoid if drawing else torch.tanh
    w_in = p["w_fast_io"] if drawing else p["w_fast_in"]
    keep_f, keep_s = 1.0 - 1.0 / config.tau_fast, 1.0 - 1.0 / config.tau_slow
    u_fast, u_slow = p["u0_fast"], p["u0_slow"]
    c_fast, c_slow = act(u_fast), act(u_slow)
    if drawing:
        keep_io = 1.0 - 1.0 / config.tau_io
        u_io = torch.zeros_like(x[:, 0])
        if config.io_start == "observed":
            x0 = x[:, 0].clamp(1e-6, 1 - 1e-6)
            u_io = torch.where(m[:, 0] > 0, torch.log(x0 / (1 - x0)), u_io)
        y = torch.sigmoid(u_io)
    else:
        y = torch.tanh(F.linear(c_fast, p["w_out_fast"], p["b_out"]))
    ys, fasts, slows = [y], [c_fast], [c_slow]
    for t in range(1, t_len):
        x_prev = x[:, t - 1]
        if teacher:
            x_in = x_prev
        else:
            fed = m[:, 0] if t == 1 else m[:, t - 1] * r
            x_in = y + fed * (x_prev - y)
        if drawing:
            drive_io = F.linear(c_fast, p["w_io_fast"], p["b_io"])
            if config.io_input:
                drive_io = drive_io + F.linear(x_in, p["w_io_in"])
            u_io = keep_io * u_io + drive_io / config.tau_io
        drive_fast = (
            F.linear(x_in, w_in, p["b_fast"]) + F.linear(c_fast, p["w_fast_fast"]) + F.linear(c_slow, p["w_fast_slow"])
        )
        drive_slow = F.linear(c_fast, p["w_slow_fast"], p["b_slow"]) + F.linear(c_slow, p["w_slow_slow"])
        u_fast = keep_f * u_fast + drive_fast / config.tau_fast
        u_slow = keep_s * u_slow + drive_slow / config.tau_slow
        c_fast, c_slow = act(u_fast), act(u_slow)
        y = torch.sigmoid(u_io) if drawing else torch.tanh(F.linear(c_fast, p["w_out_fast"], p["b_out"]))
        ys.append(y)
        fasts.append(c_fast)
        slows.append(c_slow)
    return torch.stack(ys, 1), torch.stack(fasts, 1), torch.stack(slows, 1)


def mtrnn_loss(y: torch.Tensor, x: torch.Tensor, mask: _Mask = None) -> torch.Tensor:
    """docs/mtrnn.md's masked loss of outputs ``y`` against frames ``x`` (S, T, n): each
    sequence's mean squared error over its observed targets in frames 1 … T−1, averaged over
    sequences (a sequence with none observed counts 0)."""
    m = _mask(mask, x)[:, 1:]
    num = (m * (y[:, 1:] - x[:, 1:]) ** 2).sum(dim=(1, 2))
    den = m.sum(dim=(1, 2))
    seen = den > 0
    return torch.where(seen, num / torch.where(seen, den, torch.ones_like(den)), torch.zeros_like(num)).mean()


class _Parameters(torch.nn.Module):
    """Canonically named parameters of a preset; biases of a config without them are zero buffers."""

    config: MTRNNConfig

    def _install(self, config: MTRNNConfig, values: Mapping[str, np.ndarray], dtype: torch.dtype) -> None:
        if not isinstance(config, MTRNNConfig):
            raise ConfigError(f"config must be an MTRNNConfig, got {type(config).__name__}")
        self.config = config
        for name in param_names(config):
            v = torch.tensor(np.asarray(values[name], dtype=np.float64), dtype=dtype)
            if name.startswith("b_") and not config.bias:
                self.register_buffer(name, v)
            else:
                self.register_parameter(name, torch.nn.Parameter(v))

    def params(self) -> dict[str, torch.Tensor]:
        """The parameters (and bias buffers) by canonical name."""
        return {name: getattr(self, name) for name in param_names(self.config)}

    def _with_u0(self, u0_fast: torch.Tensor | None, u0_slow: torch.Tensor | None) -> dict[str, torch.Tensor]:
        p = self.params()
        if (u0_fast is None) != (u0_slow is None):
            raise ConfigError("give both u0_fast and u0_slow, or neither")
        if u0_fast is not None and u0_slow is not None:
            p["u0_fast"], p["u0_slow"] = u0_fast, u0_slow
        return p


class MTRNNModule(_Parameters):
    """The MTRNN in torch ops: ``MTRNNModule(config, n_sequences, seed=0, dtype=torch.float32)``
    starts from the weights ``MTRNN(config, n_sequences, seed=seed)`` draws. ``forward(x, *,
    closed_loop=1.0, mask=None, u0_fast=None, u0_slow=None)`` returns (outputs, fast, slow) as
    :meth:`devdraw.mtrnn.MTRNN.forward` does; :meth:`loss` the masked loss."""

    def __init__(
        self, config: MTRNNConfig, n_sequences: int, *, seed: int = 0, dtype: torch.dtype = torch.float32
    ) -> None:
        super().__init__()
        self._install(config, MTRNN(config, n_sequences, seed=seed).state_dict(), dtype)

    def forward(
        self,
        x: torch.Tensor,
        *,
        closed_loop: _Ratio = 1.0,
        mask: _Mask = None,
        u0_fast: torch.Tensor | None = None,
        u0_slow: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        return mtrnn_forward(self.config, self._with_u0(u0_fast, u0_slow), x, closed_loop=closed_loop, mask=mask)

    def loss(self, x: torch.Tensor, *, mask: _Mask = None, **kwargs: Any) -> torch.Tensor:
        """The masked loss (0-d) of the outputs on frames ``x``; ``kwargs`` as :meth:`forward`'s."""
        y, _, _ = self.forward(x, mask=mask, **kwargs)
        return mtrnn_loss(y, x, mask)


def to_module(net: MTRNN, *, dtype: torch.dtype | None = None) -> MTRNNModule:
    """An :class:`MTRNNModule` holding copies of ``net``'s parameters (in ``dtype``, default the
    network's own)."""
    module = MTRNNModule.__new__(MTRNNModule)
    torch.nn.Module.__init__(module)
    dt = dtype if dtype is not None else (torch.float64 if net.dtype == np.float64 else torch.float32)
    module._install(net.config, net.state_dict(), dt)
    return module


def to_mtrnn(module: MTRNNModule | CoreMTRNN, *, dtype: str = "float64", n_threads: int | None = None) -> MTRNN:
    """A :class:`devdraw.mtrnn.MTRNN` holding copies of ``module``'s parameters (a fresh
    optimiser: save the torch optimiser's state where training goes on in torch)."""
    state = {k: v.detach().cpu().to(torch.float64).numpy() for k, v in module.params().items()}
    net = MTRNN(module.config, state["u0_fast"].shape[0], dtype=dtype, n_threads=n_threads)
    net.load_state_dict(state)
    return net


class _CoreFunction(torch.autograd.Function):
    """y = the core's forward pass; the backward is the core's vector-Jacobian product."""

    @staticmethod
    def forward(
        ctx: Any,
        net: MTRNN,
        names: tuple[str, ...],
        options: dict[str, Any],
        x: torch.Tensor,
        *values: torch.Tensor,
    ) -> torch.Tensor:
        arrays = {n: v.detach().cpu().numpy() for n, v in zip(names, values, strict=True)}
        _load(net, arrays)
        xs = x.detach().cpu().numpy()
        out = net.forward(xs, u0_fast=arrays["u0_fast"], u0_slow=arrays["u0_slow"], **options)
        ctx.net, ctx.names, ctx.options, ctx.arrays, ctx.x = net, names, options, arrays, xs
        return torch.from_numpy(out.outputs.copy()).to(device=x.device, dtype=x.dtype)

    @staticmethod
    def backward(ctx: Any, grad_y: torch.Tensor) -> tuple[Any, ...]:
        net, arrays = ctx.net, ctx.arrays
        _load(net, arrays)  # another forward may have run since
        v = net.vjp(
            ctx.x,
            grad_y.detach().cpu().numpy(),
            own=0.0,
            u0_fast=arrays["u0_fast"],
            u0_slow=arrays["u0_slow"],
            **ctx.options,
        )

        def back(a: np.ndarray, like: torch.Tensor) -> torch.Tensor:
            return torch.from_numpy(np.ascontiguousarray(a)).to(device=like.device, dtype=like.dtype)

        grads = [back(v.parameters[n], grad_y) for n in ctx.names]
        return (None, None, None, back(v.x, grad_y), *grads)


def _load(net: MTRNN, arrays: Mapping[str, np.ndarray]) -> None:
    for name, a in arrays.items():
        if name not in ("u0_fast", "u0_slow"):
            net._set(name, a)


class CoreMTRNN(_Parameters):
    """The Rust core inside a torch graph: ``CoreMTRNN(config, n_sequences, seed=0,
    n_threads=None)`` holds float64 torch parameters (the weights ``MTRNN(config, n_sequences,
    seed=seed)`` draws) and ``forward(x, *, closed_loop=1.0, mask=None, u0_fast=None,
    u0_slow=None)`` returns the outputs y (S, T, n), computed by the core on the CPU, with
    gradients for the parameters, the frames and given initial states from the core's exact
    BPTT. The context activations are not differentiable here: use :class:`MTRNNModule` for
    losses on them. Tensors on another device or dtype are copied to float64 on the CPU and
    the results back."""

    def __init__(self, config: MTRNNConfig, n_sequences: int, *, seed: int = 0, n_threads: int | None = None) -> None:
        super().__init__()
        self._net = MTRNN(config, n_sequences, seed=seed, n_threads=n_threads)
        self._install(config, self._net.state_dict(), torch.float64)

    @classmethod
    def from_mtrnn(cls, net: MTRNN, *, n_threads: int | None = None) -> CoreMTRNN:
        """A module holding copies of ``net``'s parameters."""
        m = cls.__new__(cls)
        torch.nn.Module.__init__(m)
        m._net = MTRNN(net.config, net.n_sequences, n_threads=n_threads)
        m._install(net.config, net.state_dict(), torch.float64)
        return m

    def forward(
        self,
        x: torch.Tensor,
        *,
        closed_loop: float | np.ndarray = 1.0,
        mask: np.ndarray | None = None,
        u0_fast: torch.Tensor | None = None,
        u0_slow: torch.Tensor | None = None,
    ) -> torch.Tensor:
        p = self._with_u0(u0_fast, u0_slow)
        names = tuple(p)
        options = {"closed_loop": closed_loop, "mask": None if mask is None else np.asarray(mask)}
        return _CoreFunction.apply(self._net, names, options, x, *p.values())

    def loss(self, x: torch.Tensor, *, mask: np.ndarray | None = None, **kwargs: Any) -> torch.Tensor:
        """The masked loss (0-d) of the outputs on frames ``x``; ``kwargs`` as :meth:`forward`'s."""
        return mtrnn_loss(self.forward(x, mask=mask, **kwargs), x, mask)
