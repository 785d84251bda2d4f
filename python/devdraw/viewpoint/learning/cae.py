"""Paper 2's convolutional autoencoder (section 2.3, Table 1): camera images → 10 visual features → images.

The only module of devdraw that imports torch. Layers (Table 1, shapes as (height, width, channels))::

    1  conv    (120, 160, 3)  → (60, 80, 16)   kernel (4, 4)   stride (2, 2)
    2  conv    (60, 80, 16)   → (30, 40, 32)   kernel (4, 4)   stride (2, 2)
    3  conv    (30, 40, 32)   → (10, 10, 64)   kernel (6, 8)   stride (3, 4)
    4  conv    (10, 10, 64)   → (2, 2, 128)    kernel (10, 10) stride (5, 5)
    5  linear  512 → 250;  6  linear 250 → 10 (the features);  7  linear 10 → 250;  8  linear 250 → 512
    9–12 deconv: the mirror images of 4, 3, 2, 1

**Padding.** Table 1's padding column ((4, 4), (4, 4), (6, 8), (10, 10)) cannot give its shapes
(with those paddings layer 1 would output 63 × 83). The shapes are authoritative, so each layer's
padding is *derived* from them (:meth:`CAEConfig.paddings`): the total padding of a dimension is
``p = (out − 1)·s + k − in``, the smallest that gives ``out``, with which every input pixel is
covered exactly (no pixel dropped at the far edge); it is split ``(p // 2, p − p // 2)``, the odd
pixel at the bottom/right. For Table 1 this gives (top, bottom; left, right)::

    layer 1: (1, 1; 1, 1)   layer 2: (1, 1; 1, 1)   layer 3: (1, 2; 2, 2)   layer 4: (2, 3; 2, 3)

Each deconvolution (a transposed convolution, full output ``(in − 1)·s + k``) crops exactly the
padding of the convolution it mirrors, so decoder shapes mirror the encoder's.

**Activations** (Table 1 gives none): ReLU after every hidden convolution and linear layer; tanh on
the 10 features, so they lie in (−1, 1) like the joints the MTRNN's tanh outputs predict; tanh on
the reconstructed image, whose pixels are scaled to [−1, 1].

**Loss** (eq. 1–3): the mean squared error of eq. 1–2, averaged over the images of a mini-batch,
plus the slow penalty of eq. 3, ``η ‖(f_{t+2} − f_{t+1}) − (f_{t+1} − f_t)‖²``, averaged over every
triplet of consecutive frames in the batch (:func:`slow_penalty`). So that triplets exist, a
mini-batch is made of ``batch_size / window`` windows of ``window`` consecutive frames of one
recording each. Adam, β = (0.9, 0.99), batches of 200 as in the paper, but α = 0.001 by default
(:class:`~devdraw.viewpoint.learning.settings.CAESettings`: the paper's 0.01 kills this network's
ReLUs); any :class:`~devdraw.optim.OptimizerSettings` may be given.
"""

from __future__ import annotations

import contextlib
import copy
import math
import os
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from devdraw._checks import check_memory, integer, number, real_array
from devdraw.errors import ConfigError, DivergenceError, FormatError, NonFiniteError, ShapeError
from devdraw.extras import require
from devdraw.io import PathLike, atomic_write, remove_stale_temporaries
from devdraw.machine import cpu_flags
from devdraw.optim import OptimizerSettings
from devdraw.viewpoint.learning.settings import PRECISIONS, CAESettings

# A one-line MissingExtraError naming the extra, before the imports below fail.
require("torch", purpose="paper 2's CAE")

import torch  # noqa: E402
from torch import nn  # noqa: E402
from torch.nn import functional as F  # noqa: E402

__all__ = [
    "CAEConfig",
    "CAE",
    "CAENetwork",
    "slow_penalty",
    "pick_device",
    "PRECISIONS",
    "cpu_has_fast_bf16",
    "resolve_precision",
    "tune_allocator",
    "FORMAT",
    "FORMAT_VERSION",
]

FORMAT = "devdraw.viewpoint.cae"  # a file-format name, kept when the module moved: older checkpoints load
FORMAT_VERSION = 1

Pair = tuple[int, int]

_DEFAULTS = CAESettings()
"""The training defaults of :meth:`CAE.fit` (Adam α = 0.001: the paper's 0.01 collapses)."""


_MAX_THREADS = 1024


def _pair(v: Sequence[int], name: str) -> Pair:
    t = _ints(v, name)
    if len(t) != 2 or min(t) < 1:
        raise ConfigError(f"{name} must be two positive integers, got {v!r}")
    return (t[0], t[1])


def _ints(v: Any, name: str) -> tuple[int, ...]:
    """``v`` as a tuple of ints; a :class:`ConfigError` when it is not a sequence of integers."""
    if isinstance(v, (str, bytes)):
        raise ConfigError(f"{name} must be a sequence of integers, got {v!r}")
    try:
        return tuple(integer(x, name, low=-(2**63)) for x in v)
    except TypeError:
        raise ConfigError(f"{name} must be a sequence of integers, got {v!r}") from None


@dataclass(frozen=True)
class CAEConfig:
    """The autoencoder's architecture: Table 1 by default (:meth:`paper`).

    ``image_shape`` (height, width, channels) of the input; per convolution ``i``:
    ``conv_channels[i]`` output channels, ``conv_shapes[i]`` output (height, width),
    ``kernels[i]`` and ``strides[i]`` (height, width); ``hidden`` units of layers 5 and 7;
    ``n_features`` of the bottleneck (layer 6). Paddings follow from the shapes (module docstring).
    """

    image_shape: tuple[int, int, int] = (120, 160, 3)
    conv_channels: tuple[int, ...] = (16, 32, 64, 128)
    conv_shapes: tuple[Pair, ...] = ((60, 80), (30, 40), (10, 10), (2, 2))
    kernels: tuple[Pair, ...] = ((4, 4), (4, 4), (6, 8), (10, 10))
    strides: tuple[Pair, ...] = ((2, 2), (2, 2), (3, 4), (5, 5))
    hidden: int = 250
    n_features: int = 10

    def __post_init__(self) -> None:
        shape = _ints(self.image_shape, "image_shape")
        if len(shape) != 3 or min(shape) < 1:
            raise ConfigError(f"image_shape must be (height, width, channels), got {self.image_shape!r}")
        object.__setattr__(self, "image_shape", shape)
        n = len(self.conv_channels)
        if n < 1 or not (len(self.conv_shapes) == len(self.kernels) == len(self.strides) == n):
            raise ConfigError("conv_channels, conv_shapes, kernels and strides need one entry per convolution")
        object.__setattr__(self, "conv_channels", _ints(self.conv_channels, "conv_channels"))
        for name in ("conv_shapes", "kernels", "strides"):
            object.__setattr__(self, name, tuple(_pair(v, name) for v in getattr(self, name)))
        if min(self.conv_channels) < 1:
            raise ConfigError(f"conv_channels must be positive, got {self.conv_channels}")
        integer(self.hidden, "hidden", low=1)
        integer(self.n_features, "n_features", low=1)
        self.paddings()  # raises if a shape cannot be reached

    @classmethod
    def paper(cls) -> CAEConfig:
        """Table 1: 120×160×3 → … → 10 features → … → 120×160×3."""
        return cls()

    @classmethod
    def tiny(cls) -> CAEConfig:
        """A small net of the same form on 24×32 images (for tests): 24×32×3 → 12×16×4 → 6×8×8
        → 2×2×8 → 16 hidden → 4 features."""
        return cls(
            image_shape=(24, 32, 3),
            conv_channels=(4, 8, 8),
            conv_shapes=((12, 16), (6, 8), (2, 2)),
            kernels=((4, 4), (4, 4), (3, 4)),
            strides=((2, 2), (2, 2), (3, 4)),
            hidden=16,
            n_features=4,
        )

    @property
    def n_parameters(self) -> int:
        """Weights and biases of the network (convolutions, the four linear layers, deconvolutions)."""
        chans = [self.image_shape[2], *self.conv_channels]
        conv = sum(
            2 * chans[i] * chans[i + 1] * kh * kw + chans[i] + chans[i + 1] for i, (kh, kw) in enumerate(self.kernels)
        )
        f, hd, z = self.flat_size, self.hidden, self.n_features
        return conv + 2 * (f * hd + hd * z) + 2 * hd + z + f

    @property
    def flat_size(self) -> int:
        """Width of the last convolution's output, flattened (512 in Table 1)."""
        h, w = self.conv_shapes[-1]
        return h * w * self.conv_channels[-1]

    def paddings(self) -> list[tuple[Pair, Pair]]:
        """Per convolution ((top, bottom), (left, right)): the smallest padding giving the shapes."""
        out = []
        h, w = self.image_shape[:2]
        for (oh, ow), (kh, kw), (sh, sw) in zip(self.conv_shapes, self.kernels, self.strides, strict=True):
            pads = []
            for n_in, n_out, k, s in ((h, oh, kh, sh), (w, ow, kw, sw)):
                p = (n_out - 1) * s + k - n_in
                if p < 0:
                    raise ConfigError(
                        f"a {n_in}-pixel input cannot give {n_out} outputs with kernel {k} and stride {s} "
                        f"(even unpadded it gives {(n_in - k) // s + 1})"
                    )
                if p >= k:
                    raise ConfigError(
                        f"reaching {n_out} from {n_in} with kernel {k}, stride {s} needs padding {p} ≥ the kernel"
                    )
                pads.append((p // 2, p - p // 2))
            out.append((pads[0], pads[1]))
            h, w = oh, ow
        return out

    def layer_shapes(self) -> list[tuple[str, tuple[int, ...], tuple[int, ...]]]:
        """Table 1 as rows (processing, input shape, output shape); conv shapes are (H, W, C)."""
        rows: list[tuple[str, tuple[int, ...], tuple[int, ...]]] = []
        shapes = [self.image_shape] + [(*s, c) for s, c in zip(self.conv_shapes, self.conv_channels, strict=True)]
        for a, b in zip(shapes[:-1], shapes[1:], strict=True):
            rows.append(("conv", a, b))
        f, hd, z = self.flat_size, int(self.hidden), int(self.n_features)
        rows += [("linear", (f,), (hd,)), ("linear", (hd,), (z,)), ("linear", (z,), (hd,)), ("linear", (hd,), (f,))]
        for a, b in zip(shapes[::-1][:-1], shapes[::-1][1:], strict=True):
            rows.append(("deconv", a, b))
        return rows

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (lists for tuples)."""
        d = asdict(self)
        return {
            k: (
                list(map(list, v))
                if isinstance(v, tuple) and v and isinstance(v[0], tuple)
                else list(v)
                if isinstance(v, tuple)
                else v
            )
            for k, v in d.items()
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> CAEConfig:
        """Inverse of :meth:`to_dict`; a missing or ill-typed entry raises :class:`~devdraw.ConfigError`."""
        try:
            return cls(
                image_shape=d["image_shape"],
                conv_channels=d["conv_channels"],
                conv_shapes=tuple(_pair(x, "conv_shapes") for x in d["conv_shapes"]),
                kernels=tuple(_pair(x, "kernels") for x in d["kernels"]),
                strides=tuple(_pair(x, "strides") for x in d["strides"]),
                hidden=d["hidden"],
                n_features=d["n_features"],
            )
        except (KeyError, TypeError) as e:
            raise ConfigError(f"not a CAE architecture: {type(e).__name__} {e}") from None


class _Conv(nn.Module):
    """A convolution with explicit (possibly asymmetric) zero padding: symmetric padding is the
    convolution's own (no padded copy of the input), asymmetric padding an ``F.pad`` before it."""

    def __init__(self, c_in: int, c_out: int, kernel: Pair, stride: Pair, pad: tuple[Pair, Pair]) -> None:
        super().__init__()
        (t, b), (lft, r) = pad
        symmetric = t == b and lft == r
        self.pad: tuple[int, int, int, int] | None = (
            None if symmetric else (lft, r, t, b)
        )  # F.pad order: last dim first
        self.conv = nn.Conv2d(c_in, c_out, kernel, stride, padding=(t, lft) if symmetric else 0)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.conv(x if self.pad is None else F.pad(x, self.pad))


class _Deconv(nn.Module):
    """A transposed convolution whose full output is cropped by its mirror convolution's padding
    ``(t, b), (l, r)``: the symmetric part of the crop, ``min(t, b)`` and ``min(l, r)``, is the
    transposed convolution's own ``padding`` (those pixels are never computed, and no cropped copy
    is made, whose backward would zero-fill and copy the whole full-size gradient); the rest (the
    odd pixel at the bottom/right) is sliced off."""

    def __init__(self, c_in: int, c_out: int, kernel: Pair, stride: Pair, pad: tuple[Pair, Pair]) -> None:
        super().__init__()
        (t, b), (lft, r) = pad
        ph, pw = min(t, b), min(lft, r)
        self.crop: tuple[Pair, Pair] | None = None if (t, lft) == (b, r) else ((t - ph, b - ph), (lft - pw, r - pw))
        self.deconv = nn.ConvTranspose2d(c_in, c_out, kernel, stride, padding=(ph, pw))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = self.deconv(x)
        if self.crop is None:
            return y
        (t, b), (lft, r) = self.crop
        return y[:, :, t : y.shape[2] - b, lft : y.shape[3] - r]


class CAENetwork(nn.Module):
    """The torch module of a :class:`CAEConfig`: ``encode`` (B, C, H, W) → (B, n_features),
    ``decode`` (B, n_features) → (B, C, H, W); ``forward`` returns (reconstruction, features)."""

    def __init__(self, config: CAEConfig) -> None:
        super().__init__()
        c = config
        self.config = c
        pads = c.paddings()
        chans = [c.image_shape[2], *c.conv_channels]
        self.enc = nn.ModuleList(
            _Conv(chans[i], chans[i + 1], c.kernels[i], c.strides[i], pads[i]) for i in range(len(c.conv_channels))
        )
        self.fc = nn.ModuleList(
            [
                nn.Linear(c.flat_size, c.hidden),
                nn.Linear(c.hidden, c.n_features),
                nn.Linear(c.n_features, c.hidden),
                nn.Linear(c.hidden, c.flat_size),
            ]
        )
        n = len(c.conv_channels)
        self.dec = nn.ModuleList(
            _Deconv(chans[i + 1], chans[i], c.kernels[i], c.strides[i], pads[i]) for i in reversed(range(n))
        )
        self.conv_dtype: torch.dtype | None = None
        """The dtype the convolutions run in under autocast (None: float32, no autocast); see
        :meth:`set_conv_dtype`."""
        self._initialise()

    def set_conv_dtype(self, dtype: torch.dtype | None) -> None:
        """Run the convolutions (forward and backward) under autocast in ``dtype`` (e.g.
        ``torch.bfloat16``), or in float32 (None). The weights stay float32 (autocast casts a
        copy per forward), the linear layers, the features and the reconstruction's tanh run in
        float32, so a loss computed from the outputs is float32."""
        self.conv_dtype = dtype

    def _conv_precision(self) -> Any:
        dtype = self.conv_dtype
        if dtype is None:
            return contextlib.nullcontext()
        weight = next(self.parameters())
        return torch.autocast(device_type=weight.device.type, dtype=dtype)

    def _initialise(self) -> None:
        """He-normal weights before a ReLU, Glorot-normal before a tanh, zero biases. (torch's
        default, uniform ±1/√fan_in, shrinks the signal about 2.5× per ReLU layer: after four
        convolutions the features barely depend on the image and training collapses to the mean
        image.) A transposed convolution's fan-in is what one output pixel sums over:
        in_channels · kh·kw / (sh·sw)."""
        convs = [m.conv for m in self.enc if isinstance(m, _Conv)]
        linears = [m for m in self.fc if isinstance(m, nn.Linear)]
        deconvs = [m.deconv for m in self.dec if isinstance(m, _Deconv)]
        layers: list[tuple[nn.Conv2d | nn.Linear | nn.ConvTranspose2d, float, bool]] = [
            (conv, float(np.prod(conv.weight.shape[1:])), True) for conv in convs
        ]
        for i, lin in enumerate(linears):
            layers.append((lin, float(lin.in_features), i != 1))
        for i, deconv in enumerate(deconvs):
            w = deconv.weight  # (in, out, kh, kw)
            kh, kw = w.shape[2:]
            sh, sw = deconv.stride
            layers.append((deconv, w.shape[0] * kh * kw / (sh * sw), i != len(deconvs) - 1))
        with torch.no_grad():
            for module, fan_in, relu in layers:
                w = module.weight
                if relu:
                    std = math.sqrt(2.0 / fan_in)
                else:
                    fan_out = float(w.numel()) / fan_in if isinstance(module, nn.Linear) else fan_in
                    std = math.sqrt(2.0 / (fan_in + fan_out))
                w.normal_(0.0, std)
                if module.bias is not None:  # every layer here has one
                    module.bias.zero_()

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        with self._conv_precision():
            for layer in self.enc:
                x = F.relu(layer(x))
        x = F.relu(self.fc[0](x.float().flatten(1)))
        return torch.tanh(self.fc[1](x))

    def decode(self, f: torch.Tensor) -> torch.Tensor:
        c = self.config
        x = F.relu(self.fc[2](f))
        x = F.relu(self.fc[3](x)).reshape(-1, c.conv_channels[-1], *c.conv_shapes[-1])
        last = len(self.dec) - 1
        with self._conv_precision():
            for i, layer in enumerate(self.dec):
                x = layer(x)
                x = torch.tanh(x) if i == last else F.relu(x)
        return x.float()

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        f = self.encode(x)
        return self.decode(f), f

    def trace_shapes(self, x: torch.Tensor) -> list[tuple[str, tuple[int, ...], tuple[int, ...]]]:
        """Runs ``x`` (B, C, H, W) layer by layer and returns (processing, input, output) per layer,
        conv shapes as (H, W, C) and linear ones as (d,) — the form of :meth:`CAEConfig.layer_shapes`."""
        rows: list[tuple[str, tuple[int, ...], tuple[int, ...]]] = []

        def hwc(t: torch.Tensor) -> tuple[int, ...]:
            return (int(t.shape[2]), int(t.shape[3]), int(t.shape[1]))

        with torch.no_grad():
            for layer in self.enc:
                y = F.relu(layer(x))
                rows.append(("conv", hwc(x), hwc(y)))
                x = y
            v = x.flatten(1)
            for i, lin in enumerate(self.fc):
                w = lin(v)
                rows.append(("linear", (int(v.shape[1]),), (int(w.shape[1]),)))
                v = torch.tanh(w) if i == 1 else F.relu(w)
            c = self.config
            x = v.reshape(-1, c.conv_channels[-1], *c.conv_shapes[-1])
            for layer in self.dec:
                y = layer(x)
                rows.append(("deconv", hwc(x), hwc(y)))
                x = F.relu(y)
        return rows


def slow_penalty(features: torch.Tensor, *, window: int, eta: float) -> torch.Tensor:
    """Eq. 3 over a mini-batch: ``features`` (B, n) are ``B / window`` windows of ``window``
    consecutive frames each, in order; returns η times the mean over all triplets (t, t+1, t+2)
    inside a window of ‖(f_{t+2} − f_{t+1}) − (f_{t+1} − f_t)‖² (0 when windows are shorter than 3)."""
    b, n = features.shape
    if window < 1 or b % window:
        raise ConfigError(f"a batch of {b} frames does not split into windows of {window}")
    if window < 3:
        return features.new_zeros(())
    f = features.reshape(b // window, window, n)
    acc = f[:, 2:] - 2.0 * f[:, 1:-1] + f[:, :-2]
    return float(eta) * acc.pow(2).sum(-1).mean()


def pick_device(device: str) -> torch.device:
    """``"cpu"`` or ``"cuda"`` (raises :class:`~devdraw.ConfigError` when CUDA is not available)."""
    if device == "cpu":
        return torch.device("cpu")
    if device == "cuda":
        if not torch.cuda.is_available():
            raise ConfigError("device 'cuda' was asked for but torch sees no CUDA device")
        return torch.device("cuda")
    raise ConfigError(f"device must be 'cpu' or 'cuda', got {device!r}")


_FAST_BF16_FLAGS = ("amx_bf16", "amx_tile", "avx512_bf16")


def cpu_has_fast_bf16() -> bool:
    """True where the CPU computes in bfloat16 natively: AMX (``amx_bf16``/``amx_tile``) or
    AVX-512-BF16 (``avx512_bf16``). Asks torch's cpuinfo-based queries
    (``torch.cpu._is_amx_tile_supported``, ``torch.cpu._is_avx512_bf16_supported``; private, so
    guarded) and falls back to the flags of ``/proc/cpuinfo``. Not
    ``torch.ops.mkldnn._is_mkldnn_bf16_supported``: that is true on every AVX-512 CPU (it checks
    avx512bw/vl/dq only), also on those that emulate bfloat16 — where bf16 autocast halves the
    CAE's rate instead of doubling it."""
    try:
        return bool(torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported())
    except (AttributeError, RuntimeError):
        return bool(cpu_flags() & set(_FAST_BF16_FLAGS))


def resolve_precision(precision: str, device: torch.device) -> str:
    """``"float32"`` or ``"bfloat16"``: what ``precision`` (one of :data:`PRECISIONS`) means on
    ``device``. ``"auto"``: bfloat16 on a CPU with :func:`cpu_has_fast_bf16` and on a CUDA device
    that supports it (``torch.cuda.is_bf16_supported``), float32 elsewhere (no float16 autocast:
    it would need loss scaling). An explicit ``"bfloat16"`` is honoured on any CPU (slow where
    emulated); on a CUDA device without bfloat16 it raises :class:`~devdraw.ConfigError`."""
    if precision not in PRECISIONS:
        raise ConfigError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    if device.type == "cuda":
        bf16 = bool(torch.cuda.is_bf16_supported())
        if precision == "bfloat16" and not bf16:
            raise ConfigError("precision 'bfloat16' was asked for but this CUDA device does not support it")
    else:
        bf16 = cpu_has_fast_bf16()
    if precision == "auto":
        return "bfloat16" if bf16 else "float32"
    return precision


_DTYPES = {"float32": None, "bfloat16": torch.bfloat16}

_ALLOCATOR_TUNED = False
_PREFETCH_DEPTH = 2  # batches the worker may have ready ahead of the one training


def tune_allocator() -> bool:
    """Makes glibc's malloc keep freed memory for reuse instead of returning it to the kernel:
    ``mallopt(M_MMAP_MAX, 0)`` (no block of its own mapping, which glibc uses for every block of
    32 MiB or more — one CAE batch of 200 float32 images is 46 MB) and ``M_TRIM_THRESHOLD`` 1 GiB.
    Without it every large tensor of every update is mapped afresh and zero-filled page by page
    (about 230,000 page faults per 3 updates of 200 images); with it the CAE (and plain torch in
    the same process) trains 20–25 % faster on a 2-core CPU (bench/cae_vs_torch.py). Process-wide
    and once; glibc only (elsewhere, or with ``DEVDRAW_MALLOC_TUNING=0`` in the environment, it
    does nothing). Returns whether the setting is in force."""
    global _ALLOCATOR_TUNED
    if _ALLOCATOR_TUNED:
        return True
    if os.environ.get("DEVDRAW_MALLOC_TUNING", "1") == "0" or not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        libc.gnu_get_libc_version  # noqa: B018  # glibc, not musl
        m_trim_threshold, m_mmap_max = -1, -4
        _ALLOCATOR_TUNED = bool(libc.mallopt(m_trim_threshold, 1 << 30)) and bool(libc.mallopt(m_mmap_max, 0))
    except (OSError, AttributeError):
        return False
    return _ALLOCATOR_TUNED


class _DeferredInterrupt:
    """Ctrl-C while a CAE update runs: the handler only notes it, and :meth:`raise_pending`
    raises the KeyboardInterrupt between updates, so no update is left half applied and the
    history, the sampler state and the update count always agree. Installed only on the main
    thread (Python runs signal handlers nowhere else) and only over Python's own handlers (not
    over SIG_IGN, or one set outside Python); :meth:`restore` puts the old handler back."""

    _UNSET = object()

    def __init__(self) -> None:
        self._pending = False
        self._previous: Any = self._UNSET
        if threading.current_thread() is threading.main_thread():
            current = signal.getsignal(signal.SIGINT)
            if callable(current) or current is signal.SIG_DFL:
                self._previous = signal.signal(signal.SIGINT, self._note)

    def _note(self, signum: int, frame: Any) -> None:
        self._pending = True

    def raise_pending(self) -> None:
        if self._pending:
            self._pending = False
            raise KeyboardInterrupt

    def restore(self) -> None:
        if self._previous is not self._UNSET:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = self._UNSET


class _Prefetcher:
    """Makes up to ``n`` items with ``make()`` in a background thread, at most ``depth`` ahead of
    :meth:`get`. An exception in ``make`` is raised by the :meth:`get` that would have returned
    its item; :meth:`close` stops the thread (within one ``make``) and never blocks for long."""

    def __init__(self, make: Callable[[], Any], n: int, depth: int = 2) -> None:
        self._q: queue.Queue[tuple[bool, Any]] = queue.Queue(maxsize=max(1, int(depth)))
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(make, int(n)), daemon=True, name="devdraw-cae-batches")
        self._thread.start()

    def _put(self, item: tuple[bool, Any]) -> bool:
        while not self._stop.is_set():
            try:
                self._q.put(item, timeout=0.05)
                return True
            except queue.Full:
                continue
        return False

    def _run(self, make: Callable[[], Any], n: int) -> None:
        try:
            for _ in range(n):
                if self._stop.is_set() or not self._put((True, make())):
                    return
        except BaseException as e:  # handed to the consumer, raised there
            self._put((False, e))

    def get(self) -> Any:
        while True:
            try:
                ok, item = self._q.get(timeout=0.1)
            except queue.Empty:
                if not self._thread.is_alive() and self._q.empty():
                    raise RuntimeError("the CAE's batch worker stopped without a batch") from None
                continue
            if not ok:
                raise item
            return item

    def close(self) -> None:
        self._stop.set()
        while True:  # unblock a worker waiting on a full queue
            try:
                self._q.get_nowait()
            except queue.Empty:
                break
        self._thread.join(timeout=10.0)


class _Synchronous:
    """:class:`_Prefetcher`'s interface, each item made when asked for (the reference path)."""

    def __init__(self, make: Callable[[], Any]) -> None:
        self._make = make

    def get(self) -> Any:
        return self._make()

    def close(self) -> None:
        pass


class CAE:
    """Paper 2's convolutional autoencoder with numpy in and out.

    ``CAE(config=None, *, seed=0, device="cpu", n_threads=2, precision="float32")``: Table 1 by
    default; weights drawn from ``seed`` (He- and Glorot-normal, :meth:`CAENetwork._initialise`);
    ``n_threads`` caps torch's CPU threads; ``precision`` (:data:`PRECISIONS`) the convolutions'
    precision in training and inference, resolved by :func:`resolve_precision` into
    :attr:`precision` (``"float32"`` or ``"bfloat16"``: bf16 autocast of the convolutions; the
    weights, Adam's state, the linear layers, the features, the loss and the slow penalty stay
    float32). Images are (..., H, W, C), uint8 [0, 255] or float in [−1, 1] (paper 2's scaling).
    Learned attributes: ``history_`` (loss per update, the MSE and penalty parts in
    ``mse_history_`` / ``penalty_history_``), ``n_updates_``, ``seconds_`` (training wall time),
    ``data_wait_seconds_`` (of it, waiting for batches), ``train_precision_`` (the precisions
    training ran in, ``"+"``-joined if resumed in another); :attr:`stats` gathers them.
    """

    def __init__(
        self,
        config: CAEConfig | None = None,
        *,
        seed: int = 0,
        device: str = "cpu",
        n_threads: int = 2,
        precision: str = "float32",
    ) -> None:
        if config is not None and not isinstance(config, CAEConfig):
            raise ConfigError(f"config must be a CAEConfig, got {type(config).__name__}")
        self.seed = integer(seed, "seed", high=2**64 - 1)  # torch's seeds are 64-bit
        self.n_threads = integer(n_threads, "n_threads", low=1, high=_MAX_THREADS)
        self.config = config or CAEConfig.paper()
        _check_network_memory(self.config)
        self.device = pick_device(device)
        self.precision = resolve_precision(precision, self.device)
        torch.set_num_threads(self.n_threads)
        gen_state = torch.random.get_rng_state()
        torch.manual_seed(self.seed)
        try:
            self.network = CAENetwork(self.config).to(self.device).to(memory_format=torch.channels_last)
        finally:
            torch.random.set_rng_state(gen_state)
        self.network.set_conv_dtype(_DTYPES[self.precision])
        self.data_wait_seconds_ = 0.0
        self.train_precision_ = ""
        self.history_ = np.zeros(0)
        self.mse_history_ = np.zeros(0)
        self.penalty_history_ = np.zeros(0)
        self.n_updates_ = 0
        self.seconds_ = 0.0
        self._opt: torch.optim.Optimizer | None = None
        self._opt_settings: OptimizerSettings | None = None
        self._rng_state: Mapping[str, Any] | None = None  # the batch sampler's numpy bit-generator state

    # --------------------------------------------------------------------------- inputs

    def _check_images(self, images: np.ndarray, name: str = "images") -> np.ndarray:
        x = np.asarray(images) if not isinstance(images, np.memmap) else images
        shape = self.config.image_shape
        if x.ndim < 3 or tuple(x.shape[-3:]) != shape:
            raise ShapeError(f"{name} must end in {shape} (height, width, channels), got shape {x.shape}")
        if x.dtype != np.uint8 and not np.issubdtype(x.dtype, np.floating):
            raise ShapeError(f"{name} must be uint8 or float, got {x.dtype}")
        return x

    @staticmethod
    def _host_batch(batch: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Images (B, H, W, C) as a float32 array in [−1, 1] (written into ``out`` when it is
        a float32 array of that shape, else new): uint8 ``v`` becomes ``v · (1 / 127.5) − 1`` in
        float32 (numpy, single-threaded, GIL released: safe to run in the batch worker beside
        torch's threads)."""
        if batch.dtype == np.uint8:
            if out is None or out.shape != batch.shape or out.dtype != np.float32:
                out = np.empty(batch.shape, dtype=np.float32)
            np.multiply(batch, np.float32(1.0 / 127.5), out=out, dtype=np.float32)
            out -= np.float32(1.0)
            return out
        a = np.array(batch, dtype=np.float32, copy=True)
        if not np.all(np.isfinite(a)):
            raise NonFiniteError("images hold NaN or infinity")
        return a

    def _tensor(self, host: np.ndarray) -> torch.Tensor:
        """A :meth:`_host_batch` array as the network's input (B, C, H, W), without a copy on the
        CPU: (B, H, W, C) viewed as (B, C, H, W) is already channels-last in memory, the layout in
        which oneDNN's convolutions run about twice as fast on a CPU."""
        t = torch.from_numpy(host).to(self.device, non_blocking=True)
        return t.permute(0, 3, 1, 2).contiguous(memory_format=torch.channels_last)

    # --------------------------------------------------------------------------- training

    def fit(
        self,
        images: np.ndarray,
        *,
        instances: Sequence[int] | None = None,
        n_updates: int = _DEFAULTS.n_updates,
        batch_size: int = _DEFAULTS.batch_size,
        window: int = _DEFAULTS.window,
        optimizer: OptimizerSettings | None = None,
        eta: float = _DEFAULTS.eta,
        progress: bool = True,
        callback: Callable[[int, float], bool | None] | None = None,
        checkpoint: PathLike | None = None,
        checkpoint_every: int = _DEFAULTS.checkpoint_every,
        prefetch: bool = True,
    ) -> CAE:
        """Takes ``n_updates`` more updates (as :meth:`MTRNN.fit <devdraw.mtrnn.MTRNN.fit>` does) on
        recordings ``images`` (N, T, H, W, C) (uint8 or float; a memory map is read batch by batch),
        only the recordings listed in ``instances`` (default all). A loaded checkpoint resumes where
        it stopped, with the batches it would have drawn: ``k`` updates then ``n − k`` more give the
        ``n`` of one call. Each mini-batch holds ``batch_size / window`` windows of ``window``
        consecutive frames, drawn with the seed. ``optimizer`` (default
        :attr:`CAESettings().optimizer <devdraw.viewpoint.learning.settings.CAESettings.optimizer>`:
        Adam α = 0.001, β = (0.9, 0.99)): ``"adam"`` or ``"sgd"`` at rate ``lr``, ``clip`` the
        gradient's global norm; the CAE has no initial states, so ``lr_u0`` must be None. Loss
        eq. 1–2 + ``eta`` × eq. 3. ``callback(update, loss)`` after each update may return True to
        stop. With ``checkpoint`` the model (optimiser and sampler included) is saved there at
        every multiple of ``checkpoint_every`` updates and at the end. Raises
        :class:`~devdraw.DivergenceError` on a non-finite loss. Returns self.

        With ``prefetch`` (default) a background thread draws the next batches (at most two
        ahead), reads their frames (uint8 stay uint8 until then) and converts them while the
        current one trains; the batches, and so the results, are those of ``prefetch=False``,
        and the sampler state kept (and checkpointed) is the one after the last *trained* batch.
        The time spent waiting for a batch is added to ``data_wait_seconds_``. On a CPU the first
        call applies :func:`tune_allocator` (process-wide, once)."""
        x = self._check_images(images)
        window, batch_size = integer(window, "window", low=1), integer(batch_size, "batch_size", low=1)
        n_updates, eta = integer(n_updates, "n_updates"), number(eta, "eta")
        inst = self._check_fit(x, instances, n_updates, batch_size, window, eta, checkpoint_every)
        if checkpoint is not None:
            remove_stale_temporaries(Path(checkpoint).parent)
        settings = _DEFAULTS.optimizer if optimizer is None else optimizer
        opt = self._optimizer(settings)
        rng = np.random.default_rng(self.seed)
        if self._rng_state is not None:
            rng.bit_generator.state = self._rng_state
        torch.set_num_threads(self.n_threads)
        if self.device.type == "cpu":
            tune_allocator()
        target = self.n_updates_ + int(n_updates)
        bar = _progress_bar(int(n_updates), progress)
        losses: list[float] = []
        mses: list[float] = []
        pens: list[float] = []

        # the float32 batches live in a ring of buffers, reused: one being trained, up to two
        # queued, one being filled (a fresh 46 MB array per batch would be mapped and zero-filled
        # page by page wherever malloc returns large blocks to the kernel)
        ring: list[np.ndarray | None] = [None] * (_PREFETCH_DEPTH + 2)
        made = [0]

        def make() -> tuple[np.ndarray, Mapping[str, Any]]:
            slot = made[0] % len(ring)
            made[0] += 1
            host = self._host_batch(self._draw_batch(x, inst, rng, batch_size, window), out=ring[slot])
            ring[slot] = host
            return host, rng.bit_generator.state  # the sampler after this batch

        if int(n_updates) > 0 and self.precision not in self.train_precision_.split("+"):
            self.train_precision_ = "+".join(p for p in (self.train_precision_, self.precision) if p)
        batches: _Prefetcher | _Synchronous = (
            _Prefetcher(make, int(n_updates), depth=_PREFETCH_DEPTH) if prefetch else _Synchronous(make)
        )
        t_start = time.perf_counter()
        self.network.train()
        interrupt = _DeferredInterrupt()
        try:
            while self.n_updates_ < target:
                interrupt.raise_pending()  # a Ctrl-C during the last update stops here, between updates
                t_wait = time.perf_counter()
                host, state = batches.get()
                self.data_wait_seconds_ += time.perf_counter() - t_wait
                value, mse, pen = self._update(opt, host, window=window, eta=eta, clip=settings.clip)
                self._rng_state = state
                losses.append(value)
                mses.append(mse)
                pens.append(pen)
                if bar is not None:
                    bar.update(1)
                    if self.n_updates_ % 10 == 0:
                        bar.set_postfix(mse=f"{mse:.4f}")
                if checkpoint is not None and self.n_updates_ % int(checkpoint_every) == 0:
                    self._append(losses, mses, pens, time.perf_counter() - t_start)
                    losses, mses, pens, t_start = [], [], [], time.perf_counter()
                    self.save(checkpoint)
                if callback is not None and callback(self.n_updates_, value):
                    break
            interrupt.raise_pending()  # a Ctrl-C during the last update is not lost
        finally:
            interrupt.restore()
            batches.close()
            if bar is not None:
                bar.close()
            self._append(losses, mses, pens, time.perf_counter() - t_start)
            self.network.eval()
        if checkpoint is not None:
            self.save(checkpoint)
        return self

    def _check_fit(
        self,
        x: np.ndarray,
        instances: Sequence[int] | None,
        n_updates: int,
        batch_size: int,
        window: int,
        eta: float,
        checkpoint_every: int,
    ) -> np.ndarray:
        """The training arguments checked; returns the recordings to train on (indices)."""
        if x.ndim != 5:
            raise ShapeError(f"training images must be recordings (N, T, H, W, C), got shape {x.shape}")
        if window < 1 or batch_size < window or batch_size % window:
            raise ConfigError(f"batch_size ({batch_size}) must be a positive multiple of window ({window})")
        if window > x.shape[1]:
            raise ConfigError(f"window ({window}) is longer than the recordings ({x.shape[1]} frames)")
        if not (eta >= 0 and math.isfinite(eta)):
            raise ConfigError(f"eta must be a finite number >= 0, got {eta}")
        integer(checkpoint_every, "checkpoint_every", low=1)
        if instances is None:
            inst = np.arange(x.shape[0])
        else:
            inst = real_array(list(instances), "instances", dtype=None, allow_bool=False, error=ConfigError)
            if inst.size and inst.dtype.kind not in "iu":
                raise ConfigError(f"instances must be integer indices, got dtype {inst.dtype}")
        if inst.size == 0 or inst.min() < 0 or inst.max() >= x.shape[0]:
            raise ConfigError(f"instances must be non-empty indices into {x.shape[0]} recordings")
        return inst

    def _optimizer(self, settings: OptimizerSettings) -> torch.optim.Optimizer:
        """The torch optimiser for ``settings``: the existing one (moments kept, rates updated)
        when the method is unchanged, else a new one."""
        if not isinstance(settings, OptimizerSettings):
            raise ConfigError(f"optimizer must be an OptimizerSettings, got {type(settings).__name__}")
        if settings.lr <= 0:
            raise ConfigError(f"the CAE's lr must be > 0, got {settings.lr}")
        if settings.lr_u0 is not None:
            raise ConfigError("the CAE has no initial states: lr_u0 must be None")
        if self._opt is None or self._opt_settings is None or self._opt_settings.method != settings.method:
            self._opt = _torch_optimizer(self.network, settings)
        elif self._opt_settings != settings:
            for g in self._opt.param_groups:
                g["lr"] = settings.lr
                if settings.method == "adam":
                    g["betas"], g["eps"] = settings.betas, settings.eps
        self._opt_settings = settings
        return self._opt

    @staticmethod
    def _draw_batch(
        x: np.ndarray, inst: np.ndarray, rng: np.random.Generator, batch_size: int, window: int
    ) -> np.ndarray:
        """``batch_size / window`` windows of ``window`` consecutive frames (B, H, W, C), each from a
        random recording of ``inst`` at a random start."""
        n_windows = batch_size // window
        which = inst[rng.integers(0, len(inst), n_windows)]
        starts = rng.integers(0, x.shape[1] - window + 1, n_windows)
        return np.concatenate([x[i, s : s + window] for i, s in zip(which, starts, strict=True)])

    def _update(
        self, opt: torch.optim.Optimizer, host: np.ndarray, *, window: int, eta: float, clip: float | None
    ) -> tuple[float, float, float]:
        """One update on ``host`` (a :meth:`_host_batch`); returns (loss, its MSE part, its
        slow-penalty part). The network's outputs are float32 whatever :attr:`precision`, so
        the loss is too."""
        xb = self._tensor(host)
        recon, feats = self.network(xb)
        mse = F.mse_loss(recon, xb)
        pen = slow_penalty(feats, window=window, eta=eta)
        loss = mse + pen
        value = float(loss.detach())
        if not math.isfinite(value):
            raise DivergenceError(f"CAE training diverged at update {self.n_updates_ + 1} (loss {value})")
        opt.zero_grad(set_to_none=True)
        loss.backward()
        if clip is not None:
            nn.utils.clip_grad_norm_(self.network.parameters(), clip)
        opt.step()
        self.n_updates_ += 1
        return value, float(mse.detach()), float(pen.detach())

    def _append(self, losses: list[float], mses: list[float], pens: list[float], seconds: float) -> None:
        self.history_ = np.concatenate([self.history_, losses])
        self.mse_history_ = np.concatenate([self.mse_history_, mses])
        self.penalty_history_ = np.concatenate([self.penalty_history_, pens])
        self.seconds_ += seconds

    # --------------------------------------------------------------------------- inference

    def _batched(self, images: np.ndarray, fn: Callable[[torch.Tensor], torch.Tensor], batch_size: int) -> np.ndarray:
        x = self._check_images(images)
        batch_size = integer(batch_size, "batch_size", low=1)
        lead = x.shape[:-3]
        flat = x.reshape(-1, *self.config.image_shape)
        outs = []
        self.network.eval()
        torch.set_num_threads(self.n_threads)
        with torch.no_grad():
            for s in range(0, len(flat), int(batch_size)):
                outs.append(fn(self._tensor(self._host_batch(flat[s : s + int(batch_size)]))).cpu().numpy())
        if not outs:
            raise ShapeError("no images given")
        out = np.concatenate(outs)
        return out.reshape(*lead, *out.shape[1:])

    def encode(self, images: np.ndarray, *, batch_size: int = 500) -> np.ndarray:
        """Visual features (..., n_features) float32 in (−1, 1) of images (..., H, W, C)."""
        return self._batched(images, self.network.encode, batch_size)

    def decode(self, features: np.ndarray, *, batch_size: int = 500) -> np.ndarray:
        """Images (..., H, W, C) float32 in [−1, 1] from features (..., n_features)."""
        f = real_array(features, "features", dtype=np.float32)
        batch_size = integer(batch_size, "batch_size", low=1)
        n = self.config.n_features
        if f.ndim < 1 or f.shape[-1] != n:
            raise ShapeError(f"features must end in a dimension of {n}, got shape {f.shape}")
        if not np.all(np.isfinite(f)):
            raise NonFiniteError("features hold NaN or infinity")
        lead = f.shape[:-1]
        flat = f.reshape(-1, n)
        outs = []
        with torch.no_grad():
            for s in range(0, len(flat), int(batch_size)):
                y = self.network.decode(torch.from_numpy(flat[s : s + int(batch_size)]).to(self.device))
                outs.append(y.permute(0, 2, 3, 1).cpu().numpy())
        out = np.concatenate(outs) if outs else np.zeros((0, *self.config.image_shape), np.float32)
        return out.reshape(*lead, *self.config.image_shape)

    def reconstruct(self, images: np.ndarray, *, batch_size: int = 500) -> np.ndarray:
        """Reconstructed images (..., H, W, C) float32 in [−1, 1]."""
        return self._batched(images, lambda t: self.network(t)[0].permute(0, 2, 3, 1), batch_size)

    def reconstruction_mse(self, images: np.ndarray, *, batch_size: int = 500) -> np.ndarray:
        """Eq. 2 per image, (...,): the mean squared error over H·W·C in the [−1, 1] scale."""

        def per_image(t: torch.Tensor) -> torch.Tensor:
            return (self.network(t)[0] - t).pow(2).flatten(1).mean(1)

        return self._batched(images, per_image, batch_size)

    @property
    def stats(self) -> dict[str, Any]:
        """How the CAE trained and runs, JSON-ready: ``precision`` (now, inference included),
        ``train_precision``, ``train_seconds``, ``data_wait_seconds`` and ``data_wait_fraction``
        (of the training time spent waiting for batches), over all of its training (resumes
        included)."""
        return {
            "precision": self.precision,
            "train_precision": self.train_precision_,
            "n_updates": self.n_updates_,
            "train_seconds": self.seconds_,
            "data_wait_seconds": self.data_wait_seconds_,
            "data_wait_fraction": self.data_wait_seconds_ / self.seconds_ if self.seconds_ > 0 else 0.0,
        }

    # --------------------------------------------------------------------------- persistence

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume: config, seed, weights, optimiser, sampler, histories — a
        copy (training on does not change it), of torch tensors and plain Python values."""
        return {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "config": self.config.to_dict(),
            "seed": self.seed,
            "n_updates": self.n_updates_,
            "seconds": self.seconds_,
            "data_wait_seconds": self.data_wait_seconds_,
            "train_precision": self.train_precision_,
            "model": {k: v.detach().cpu().clone() for k, v in self.network.state_dict().items()},
            "optimizer": None if self._opt is None else copy.deepcopy(self._opt.state_dict()),
            "optimizer_settings": None if self._opt_settings is None else self._opt_settings.to_dict(),
            "sampler": copy.deepcopy(self._rng_state),
            "history": torch.tensor(np.asarray(self.history_, dtype=np.float64)),
            "mse_history": torch.tensor(np.asarray(self.mse_history_, dtype=np.float64)),
            "penalty_history": torch.tensor(np.asarray(self.penalty_history_, dtype=np.float64)),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Takes over a :meth:`state_dict` of a CAE of the same architecture: weights, seed,
        optimiser, sampler and histories (training then continues as the other one would have).
        Raises :class:`~devdraw.FormatError` for anything else."""
        if not isinstance(state, dict) or state.get("format") != FORMAT:
            raise FormatError("not a devdraw CAE state")
        if state.get("version") != FORMAT_VERSION:
            raise FormatError(
                f"CAE state of format version {state.get('version')}; this devdraw reads {FORMAT_VERSION}"
            )
        try:
            if CAEConfig.from_dict(state["config"]) != self.config:
                raise FormatError("the state is of a CAE of another architecture")
            if not all(torch.is_tensor(v) and bool(torch.isfinite(v).all()) for v in state["model"].values()):
                raise NonFiniteError("the weights hold NaN or infinity")
            if state["sampler"] is not None:
                np.random.default_rng().bit_generator.state = copy.deepcopy(state["sampler"])  # raises if it is not one
            self.network.load_state_dict(state["model"])
            self.seed = int(state["seed"])
            self.n_updates_ = int(state["n_updates"])
            self.seconds_ = float(state["seconds"])
            self.data_wait_seconds_ = float(state.get("data_wait_seconds", 0.0))  # absent in older files
            self.train_precision_ = str(state.get("train_precision", ""))
            self.history_ = state["history"].numpy().copy()
            self.mse_history_ = state["mse_history"].numpy().copy()
            self.penalty_history_ = state["penalty_history"].numpy().copy()
            self._rng_state = copy.deepcopy(state["sampler"])
            self._opt, self._opt_settings = None, None
            if state["optimizer"] is not None:
                settings = OptimizerSettings.from_dict(state["optimizer_settings"])
                self._opt = _torch_optimizer(self.network, settings)
                self._opt.load_state_dict(copy.deepcopy(state["optimizer"]))
                self._opt_settings = settings
        except (KeyError, TypeError, ValueError, RuntimeError, AttributeError) as e:
            # ValueError covers devdraw's ConfigError; torch reports mismatched weights as RuntimeError
            raise FormatError(f"not a consistent devdraw CAE state: {e}") from e
        self.network.eval()

    def save(self, target: PathLike | BinaryIO) -> None:
        """Writes :meth:`state_dict` (a torch file): to a path atomically (a crash never leaves half
        a file), or into an open binary file object."""
        state = self.state_dict()
        if isinstance(target, (str, os.PathLike)):
            atomic_write(target, lambda f: torch.save(state, f), binary=True)
        else:
            torch.save(state, target)

    @classmethod
    def load(
        cls, source: PathLike | BinaryIO, *, device: str = "cpu", n_threads: int = 2, precision: str = "float32"
    ) -> CAE:
        """Reads a file written by :meth:`save` (a path or an open binary file object): weights
        bit-identical, training resumes (in ``precision``, resolved on this machine: the file
        records the precisions it trained in, not one it must continue in). Raises
        :class:`~devdraw.FormatError` for anything else."""
        name = os.fspath(source) if isinstance(source, (str, os.PathLike)) else "the CAE file"
        try:
            d = torch.load(source, map_location="cpu", weights_only=True)
        except Exception as e:  # torch raises many kinds for a bad file, some with a page of advice
            first = next((line for line in str(e).splitlines() if line.strip()), type(e).__name__)
            raise FormatError(f"{name} is not a readable devdraw CAE file: {first.strip()}") from e
        if not isinstance(d, dict) or d.get("format") != FORMAT or not isinstance(d.get("config"), dict):
            raise FormatError(f"{name} is not a devdraw CAE file")
        try:
            config = CAEConfig.from_dict(d["config"])
            _check_network_memory(config)
        except (KeyError, TypeError, ValueError) as e:
            raise FormatError(f"{name} holds no valid CAE architecture: {e}") from e
        cae = cls(config, seed=0, device=device, n_threads=n_threads, precision=precision)
        try:
            cae.load_state_dict(d)
        except FormatError as e:
            raise FormatError(f"{name}: {e}") from e
        return cae

    def __repr__(self) -> str:
        c = self.config
        h, w, ch = c.image_shape
        return (
            f"CAE({h}×{w}×{ch} → {c.n_features} features; {self.n_updates_} updates; "
            f"{self.device.type}, {self.precision})"
        )


def _check_network_memory(config: CAEConfig) -> None:
    """A :class:`ConfigError` when the network of ``config`` would not fit in memory: its weights,
    their gradients and Adam's two moments, float32."""
    check_memory(f"a CAE of {config.n_parameters:,} parameters", 4 * 4 * config.n_parameters)


def _torch_optimizer(network: nn.Module, settings: OptimizerSettings) -> torch.optim.Optimizer:
    """A torch Adam or SGD over ``network``'s parameters with ``settings``' rate (and betas, eps)."""
    if settings.method == "adam":
        return torch.optim.Adam(network.parameters(), lr=settings.lr, betas=settings.betas, eps=settings.eps)
    return torch.optim.SGD(network.parameters(), lr=settings.lr)


def _progress_bar(total: int, enabled: bool) -> Any:
    """A tqdm bar over ``total`` updates, or None."""
    if not enabled or total <= 0:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="CAE", unit="upd", leave=False)
