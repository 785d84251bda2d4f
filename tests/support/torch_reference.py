"""Numpy-in, numpy-out adapters over :mod:`devdraw.torch` for the parity tests.

``devdraw.torch.mtrnn_forward`` computes docs/mtrnn.md's equations in torch ops, a plain Python
loop over time steps, with autograd for the gradients: an implementation independent of the Rust
core's forward pass and BPTT, which tests/core/test_mtrnn_parity.py checks against each other. These
helpers name a network by preset, sizes and time constants (a dict ``{"io", "fast", "slow"}``) as
the tests do, and take and return numpy arrays keyed by docs/mtrnn.md's canonical names.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import torch
from devdraw.mtrnn import MTRNNConfig
from devdraw.torch import PARAM_NAMES, mtrnn_loss
from devdraw.torch import mtrnn_forward as _forward

__all__ = [
    "PRESETS",
    "PARAM_NAMES",
    "DEFAULT_TAUS",
    "param_shapes",
    "mtrnn_forward",
    "mtrnn_loss",
    "reference_forward",
    "reference_loss_and_gradients",
]

PRESETS = ("drawing", "seq2seq")

#: docs/mtrnn.md's default time constants (in steps) per preset.
DEFAULT_TAUS: dict[str, dict[str, float]] = {
    "drawing": {"io": 2.0, "fast": 5.0, "slow": 70.0},
    "seq2seq": {"fast": 2.0, "slow": 64.0},
}


def param_shapes(preset: str, n_io: int, n_fast: int, n_slow: int, n_sequences: int) -> dict[str, tuple[int, ...]]:
    """Shapes of a preset's parameters: matrices (to, from), biases (n,), u0_* (n_sequences, n)."""
    n, nf, ns, s = n_io, n_fast, n_slow, n_sequences
    shapes = {
        "w_fast_fast": (nf, nf),
        "w_fast_slow": (nf, ns),
        "w_slow_fast": (ns, nf),
        "w_slow_slow": (ns, ns),
        "b_fast": (nf,),
        "b_slow": (ns,),
        "u0_fast": (s, nf),
        "u0_slow": (s, ns),
    }
    if preset == "drawing":
        shapes.update({"w_io_fast": (n, nf), "w_fast_io": (nf, n), "b_io": (n,)})
    else:
        shapes.update({"w_fast_in": (nf, n), "w_out_fast": (n, nf), "b_out": (n,)})
    return {name: shapes[name] for name in PARAM_NAMES[preset]}


def _config(preset: str, params: Mapping[str, object], taus: Mapping[str, float] | None, io_start: str) -> MTRNNConfig:
    tau = {**DEFAULT_TAUS[preset], **(taus or {})}
    nf, ns = np.shape(params["w_fast_fast"])[0], np.shape(params["w_slow_slow"])[0]
    n = np.shape(params["b_io" if preset == "drawing" else "b_out"])[0]
    if preset == "drawing":
        return MTRNNConfig.drawing(n, nf, ns, tau["io"], tau["fast"], tau["slow"], io_start=io_start)
    return MTRNNConfig.seq2seq(n, nf, ns, tau["fast"], tau["slow"])


def mtrnn_forward(
    preset: str,
    p: Mapping[str, torch.Tensor],
    x: torch.Tensor,
    *,
    taus: Mapping[str, float] | None = None,
    closed_loop: float | np.ndarray | torch.Tensor = 1.0,
    mask: np.ndarray | torch.Tensor | None = None,
    io_start: str = "zero",
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """``devdraw.torch.mtrnn_forward`` for a preset and time constants."""
    return _forward(_config(preset, p, taus, io_start), p, x, closed_loop=closed_loop, mask=mask)


def _tensors(
    params: Mapping[str, np.ndarray], names: tuple[str, ...], dtype: torch.dtype, grad: bool
) -> dict[str, torch.Tensor]:
    return {k: torch.tensor(np.asarray(params[k]), dtype=dtype, requires_grad=grad) for k in names}


def reference_forward(
    preset: str,
    params: Mapping[str, np.ndarray],
    x: np.ndarray,
    *,
    taus: Mapping[str, float] | None = None,
    closed_loop: float | np.ndarray = 1.0,
    mask: np.ndarray | None = None,
    dtype: torch.dtype = torch.float64,
    io_start: str = "zero",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Outputs (S, T, n), fast (S, T, n_fast) and slow (S, T, n_slow) activations."""
    p = _tensors(params, PARAM_NAMES[preset], dtype, grad=False)
    with torch.no_grad():
        y, cf, cs = mtrnn_forward(
            preset,
            p,
            torch.tensor(np.asarray(x), dtype=dtype),
            taus=taus,
            closed_loop=closed_loop,
            mask=mask,
            io_start=io_start,
        )
    return y.numpy(), cf.numpy(), cs.numpy()


def reference_loss_and_gradients(
    preset: str,
    params: Mapping[str, np.ndarray],
    x: np.ndarray,
    *,
    taus: Mapping[str, float] | None = None,
    closed_loop: float | np.ndarray = 1.0,
    mask: np.ndarray | None = None,
    dtype: torch.dtype = torch.float64,
    io_start: str = "zero",
) -> tuple[float, dict[str, np.ndarray]]:
    """The loss and its gradient (autograd BPTT) with respect to every parameter of the preset."""
    p = _tensors(params, PARAM_NAMES[preset], dtype, grad=True)
    xt = torch.tensor(np.asarray(x), dtype=dtype)
    y, _, _ = mtrnn_forward(preset, p, xt, taus=taus, closed_loop=closed_loop, mask=mask, io_start=io_start)
    loss = mtrnn_loss(y, xt, mask)
    # Short sequences leave some parameters unused (e.g. T = 2); their gradient is exactly zero.
    grads = torch.autograd.grad(loss, list(p.values()), allow_unused=True, materialize_grads=True)
    return float(loss.detach()), {k: g.numpy() for k, g in zip(p, grads, strict=True)}
