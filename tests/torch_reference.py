"""An independent PyTorch autograd reference of devdraw's MTRNN (both presets).

Written from the equations of docs/mtrnn.md alone, as a researcher would write it: a plain Python
loop over time steps, and autograd for the gradients. It exists to check devdraw's Rust forward
pass and BPTT (tests/test_mtrnn_parity.py) and to time devdraw against (bench/mtrnn_vs_torch.py).

Indexing (docs/mtrnn.md): a sequence holds frames x_0 ... x_{T-1}. At step t = 1 ... T-1 the network
consumes the closed-loop input x~_{t-1} and emits y_t, a prediction of x_t; y_0 is the output of
the initial state (``drawing``: sigmoid(u_io(0)) = sigmoid(0) = 0.5; ``seq2seq``:
tanh(W_out_fast c_fast(0) + b_out)). Closed loop with ratio r (scalar or per dimension) and
observation mask m (per dimension (n,), or per frame (S, T, n)):

    x~_0     = m_0 * x_0 + (1 - m_0) * y_0
    x~_{t-1} = m_{t-1} * (r * x_{t-1} + (1 - r) * y_{t-1}) + (1 - m_{t-1}) * y_{t-1}    (t >= 2)

Every layer integrates leakily with its time constant tau:
u(t) = (1 - 1/tau) u(t-1) + (1/tau) drive(t). The loss is

    L = (1/S) sum_s [ sum_{t=1}^{T-1} sum_i m (y - x)^2 / sum_{t=1}^{T-1} sum_i m ]

and a sequence without any observed entry at t >= 1 contributes 0.

Parameters use docs/mtrnn.md's canonical names; matrices are (to, from), biases (n,), initial states
u0_* (S, n) with one row per sequence. Units: everything is dimensionless; time is in steps.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import torch
import torch.nn.functional as F

__all__ = [
    "PRESETS",
    "PARAM_NAMES",
    "DEFAULT_TAUS",
    "param_shapes",
    "mtrnn_forward",
    "mtrnn_loss",
    "reference_forward",
    "reference_loss_and_gradients",
    "TorchMTRNN",
]

PRESETS = ("drawing", "seq2seq")

#: The canonical parameter names each preset uses (the keys of devdraw's ``state_dict()``).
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

#: docs/mtrnn.md's default time constants (in steps) per preset.
DEFAULT_TAUS: dict[str, dict[str, float]] = {
    "drawing": {"io": 2.0, "fast": 5.0, "slow": 70.0},
    "seq2seq": {"fast": 2.0, "slow": 64.0},
}


def param_shapes(preset: str, n_io: int, n_fast: int, n_slow: int, n_sequences: int) -> dict[str, tuple[int, ...]]:
    """Shapes of a preset's parameters: matrices (to, from), biases (n,), u0_* (n_sequences, n).

    ``n_io`` is the io layer size (``drawing``) or the input/output size (``seq2seq``).
    """
    _check_preset(preset)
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


def _check_preset(preset: str) -> None:
    if preset not in PRESETS:
        raise ValueError(f"unknown preset {preset!r}; expected one of {PRESETS}")


def _taus(preset: str, taus: Mapping[str, float] | None) -> dict[str, float]:
    merged = dict(DEFAULT_TAUS[preset])
    if taus is not None:
        unknown = set(taus) - set(merged)
        if unknown:
            raise ValueError(f"unknown time constants {sorted(unknown)} for preset {preset!r}")
        merged.update({k: float(v) for k, v in taus.items()})
    return merged


def _is_teacher_forcing(closed_loop: float | np.ndarray | torch.Tensor, mask: object) -> bool:
    """r = 1 everywhere and nothing masked: then x~_{t-1} = x_{t-1} exactly."""
    return mask is None and isinstance(closed_loop, (int, float)) and float(closed_loop) == 1.0


def _as_ratio(closed_loop: float | np.ndarray | torch.Tensor, n: int, like: torch.Tensor) -> torch.Tensor:
    """The closed-loop ratio r as a tensor broadcastable to (S, n): a scalar or shape (n,)."""
    r = torch.as_tensor(closed_loop, dtype=like.dtype, device=like.device)
    if r.ndim == 0 or r.shape == (n,):
        return r
    raise ValueError(f"closed_loop must be a scalar or have shape ({n},), got {tuple(r.shape)}")


def _as_mask(mask: np.ndarray | torch.Tensor | None, x: torch.Tensor) -> torch.Tensor:
    """The observation mask as an (S, T, n) tensor of 0/1: None = all observed, (n,) or (S, T, n)."""
    s, t, n = x.shape
    if mask is None:
        return torch.ones_like(x)
    m = torch.as_tensor(mask, device=x.device).to(x.dtype)
    if m.shape == (n,):
        return m.expand(s, t, n)
    if m.shape == (s, t, n):
        return m
    raise ValueError(f"mask must have shape ({n},) or {(s, t, n)}, got {tuple(m.shape)}")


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
    """Run the MTRNN over whole sequences, differentiably.

    Args:
        preset: ``"drawing"`` or ``"seq2seq"``.
        p: parameters by canonical name (tensors); u0_* have one row per sequence.
        x: frames, shape (S, T, n).
        taus: time constants in steps (keys ``io``/``fast``/``slow``); missing ones take the defaults.
        closed_loop: ratio r, a scalar or shape (n,); 1 = teacher forcing, 0 = free generation.
        mask: observation mask, None (all observed), shape (n,) or (S, T, n), values 0 or 1.
        io_start: ``drawing`` only: ``"zero"`` (u_io(0) = 0) or ``"observed"`` (u_io(0) =
            log(x_0 / (1 - x_0)) where frame 0 is observed, x_0 clipped to [1e-6, 1 - 1e-6]; 0 elsewhere).

    Returns:
        outputs y (S, T, n) with y_0 included, fast context activations c_fast (S, T, n_fast) and
        slow context activations c_slow (S, T, n_slow), each including t = 0.
    """
    _check_preset(preset)
    tau = _taus(preset, taus)
    s, t_len, n = x.shape
    teacher = _is_teacher_forcing(closed_loop, mask)
    if not teacher:
        r = _as_ratio(closed_loop, n, x)
        m = _as_mask(mask, x)
    act = torch.sigmoid if preset == "drawing" else torch.tanh
    w_in = p["w_fast_io"] if preset == "drawing" else p["w_fast_in"]
    keep_f, keep_s = 1.0 - 1.0 / tau["fast"], 1.0 - 1.0 / tau["slow"]

    u_fast, u_slow = p["u0_fast"], p["u0_slow"]
    c_fast, c_slow = act(u_fast), act(u_slow)
    if preset == "drawing":
        keep_io = 1.0 - 1.0 / tau["io"]
        u_io = torch.zeros_like(x[:, 0])
        if io_start == "observed":
            m0 = _as_mask(mask, x)[:, 0]
            x0 = x[:, 0].clamp(1e-6, 1 - 1e-6)
            u_io = torch.where(m0 > 0, torch.log(x0 / (1 - x0)), u_io)
        elif io_start != "zero":
            raise ValueError(f"unknown io_start {io_start!r}")
        y = torch.sigmoid(u_io)
    else:
        y = torch.tanh(F.linear(c_fast, p["w_out_fast"], p["b_out"]))

    ys, fasts, slows = [y], [c_fast], [c_slow]
    for t in range(1, t_len):
        x_prev = x[:, t - 1]
        if teacher:
            x_in = x_prev
        elif t == 1:
            x_in = m[:, 0] * x_prev + (1 - m[:, 0]) * y
        else:
            m_prev = m[:, t - 1]
            x_in = m_prev * (r * x_prev + (1 - r) * y) + (1 - m_prev) * y

        if preset == "drawing":
            # The io layer is driven by the fast context of the previous step.
            drive_io = F.linear(c_fast, p["w_io_fast"], p["b_io"])
            u_io = keep_io * u_io + drive_io / tau["io"]
        drive_fast = (
            F.linear(x_in, w_in, p["b_fast"]) + F.linear(c_fast, p["w_fast_fast"]) + F.linear(c_slow, p["w_fast_slow"])
        )
        drive_slow = F.linear(c_fast, p["w_slow_fast"], p["b_slow"]) + F.linear(c_slow, p["w_slow_slow"])
        u_fast = keep_f * u_fast + drive_fast / tau["fast"]
        u_slow = keep_s * u_slow + drive_slow / tau["slow"]
        c_fast, c_slow = act(u_fast), act(u_slow)
        if preset == "drawing":
            y = torch.sigmoid(u_io)
        else:
            y = torch.tanh(F.linear(c_fast, p["w_out_fast"], p["b_out"]))
        ys.append(y)
        fasts.append(c_fast)
        slows.append(c_slow)
    return torch.stack(ys, 1), torch.stack(fasts, 1), torch.stack(slows, 1)


def mtrnn_loss(y: torch.Tensor, x: torch.Tensor, mask: np.ndarray | torch.Tensor | None = None) -> torch.Tensor:
    """docs/mtrnn.md's masked loss of outputs y against frames x, both (S, T, n); frame 0 is not scored.

    Each sequence's squared error is averaged over its observed entries at t >= 1, then the mean is
    taken over sequences; a sequence without observed entries contributes 0.
    """
    if mask is None:  # every sequence has the same count, so this equals the general form below
        return ((y[:, 1:] - x[:, 1:]) ** 2).mean()
    m = _as_mask(mask, x)[:, 1:]
    sq = m * (y[:, 1:] - x[:, 1:]) ** 2
    num, den = sq.sum(dim=(1, 2)), m.sum(dim=(1, 2))
    observed = den > 0
    per_seq = torch.where(observed, num / torch.where(observed, den, torch.ones_like(den)), torch.zeros_like(num))
    return per_seq.mean()


def _to_tensors(params: Mapping[str, np.ndarray], dtype: torch.dtype, grad: bool) -> dict[str, torch.Tensor]:
    return {k: torch.tensor(np.asarray(v), dtype=dtype, requires_grad=grad) for k, v in params.items()}


def _check_params(preset: str, params: Mapping[str, np.ndarray], x: np.ndarray) -> None:
    _check_preset(preset)
    missing = set(PARAM_NAMES[preset]) - set(params)
    if missing:
        raise ValueError(f"missing parameters for preset {preset!r}: {sorted(missing)}")
    if np.ndim(x) != 3:
        raise ValueError(f"x must have shape (S, T, n), got {np.shape(x)}")
    s, _, n = np.shape(x)
    nf, ns = np.shape(params["w_fast_fast"])[0], np.shape(params["w_slow_slow"])[0]
    expected = param_shapes(preset, n, nf, ns, s)
    for name, shape in expected.items():
        if np.shape(params[name]) != shape:
            raise ValueError(f"{name} must have shape {shape}, got {np.shape(params[name])}")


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
    """Numpy in, numpy out: outputs (S, T, n), fast (S, T, n_fast), slow (S, T, n_slow) activations."""
    _check_params(preset, params, x)
    p = _to_tensors(params, dtype, grad=False)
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
    """Loss and its gradient with respect to every parameter of the preset (autograd BPTT).

    Args and shapes as :func:`mtrnn_forward`; ``params`` are numpy arrays by canonical name.
    Returns the loss (a float) and gradients keyed and shaped like ``params`` (preset subset only).
    """
    _check_params(preset, params, x)
    p = _to_tensors({k: params[k] for k in PARAM_NAMES[preset]}, dtype, grad=True)
    xt = torch.tensor(np.asarray(x), dtype=dtype)
    y, _, _ = mtrnn_forward(preset, p, xt, taus=taus, closed_loop=closed_loop, mask=mask, io_start=io_start)
    loss = mtrnn_loss(y, xt, mask)
    # Short sequences leave some parameters unused (e.g. T = 2); their gradient is exactly zero.
    grads = torch.autograd.grad(loss, list(p.values()), allow_unused=True, materialize_grads=True)
    return float(loss.detach()), {k: g.numpy() for k, g in zip(p, grads, strict=True)}


class TorchMTRNN(torch.nn.Module):
    """The reference MTRNN as a ``torch.nn.Module`` holding its parameters (for training loops).

    Attributes are ``torch.nn.Parameter`` named canonically (``w_fast_fast``, ``u0_fast``, ...).

    Args:
        preset: ``"drawing"`` or ``"seq2seq"``.
        n_io: io layer size (``drawing``) or input/output size (``seq2seq``).
        n_fast, n_slow: context layer sizes.
        n_sequences: rows of u0_fast / u0_slow.
        taus: time constants in steps; defaults per preset.
        seed: seed of the (uniform +-1/sqrt(fan_in)) weight initialisation; biases and u0 start at 0.
        dtype: torch dtype of the parameters.
    """

    def __init__(
        self,
        preset: str,
        n_io: int,
        n_fast: int,
        n_slow: int,
        n_sequences: int,
        *,
        taus: Mapping[str, float] | None = None,
        seed: int = 0,
        dtype: torch.dtype = torch.float32,
    ) -> None:
        super().__init__()
        _check_preset(preset)
        self.preset = preset
        self.taus = _taus(preset, taus)
        gen = torch.Generator().manual_seed(seed)
        for name, shape in param_shapes(preset, n_io, n_fast, n_slow, n_sequences).items():
            if name.startswith("w_"):
                bound = 1.0 / np.sqrt(shape[1])
                value = (torch.rand(shape, generator=gen, dtype=torch.float64) * 2 - 1) * bound
            else:
                value = torch.zeros(shape, dtype=torch.float64)
            setattr(self, name, torch.nn.Parameter(value.to(dtype)))

    @classmethod
    def from_numpy(
        cls,
        preset: str,
        params: Mapping[str, np.ndarray],
        *,
        taus: Mapping[str, float] | None = None,
        dtype: torch.dtype = torch.float32,
    ) -> TorchMTRNN:
        """A module holding copies of ``params`` (numpy arrays by canonical name, e.g. devdraw's state_dict())."""
        n_fast, n_slow = np.shape(params["w_fast_fast"])[0], np.shape(params["w_slow_slow"])[0]
        n_io = np.shape(params["b_io" if preset == "drawing" else "b_out"])[0]
        n_seq = np.shape(params["u0_fast"])[0]
        net = cls(preset, n_io, n_fast, n_slow, n_seq, taus=taus, dtype=dtype)
        with torch.no_grad():
            for name in PARAM_NAMES[preset]:
                getattr(net, name).copy_(torch.as_tensor(np.asarray(params[name])))
        return net

    def params(self) -> dict[str, torch.Tensor]:
        """The parameters by canonical name."""
        return {name: getattr(self, name) for name in PARAM_NAMES[self.preset]}

    def forward(
        self,
        x: torch.Tensor,
        mask: np.ndarray | torch.Tensor | None = None,
        closed_loop: float | np.ndarray | torch.Tensor = 1.0,
        u0_fast: torch.Tensor | None = None,
        u0_slow: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Outputs (S, T, n), fast (S, T, n_fast) and slow (S, T, n_slow) activations for x (S, T, n).

        ``u0_fast`` / ``u0_slow`` (S, n) replace the module's initial states when given (recognition).
        """
        p = self.params()
        if u0_fast is not None:
            p["u0_fast"] = u0_fast
        if u0_slow is not None:
            p["u0_slow"] = u0_slow
        return mtrnn_forward(self.preset, p, x, taus=self.taus, closed_loop=closed_loop, mask=mask)

    def loss(
        self,
        x: torch.Tensor,
        mask: np.ndarray | torch.Tensor | None = None,
        closed_loop: float | np.ndarray | torch.Tensor = 1.0,
        u0_fast: torch.Tensor | None = None,
        u0_slow: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """The scalar masked loss (a 0-d tensor) of the module on frames x (S, T, n)."""
        y, _, _ = self.forward(x, mask, closed_loop, u0_fast, u0_slow)
        return mtrnn_loss(y, x, mask)
