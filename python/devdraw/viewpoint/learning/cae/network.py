"""The CAE's network in torch (section 2.3, Table 1): :class:`CAEConfig` (the architecture and its
derived paddings), :class:`CAENetwork` (camera images → 10 visual features → images) and the slow
penalty of eq. 3 (:func:`slow_penalty`). :class:`~.cae.autoencoder.CAE` trains and runs it.

Layers (Table 1, shapes as (height, width, channels))::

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
import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from devdraw._checks import integer
from devdraw.codec import Codec
from devdraw.errors import ConfigError

__all__ = ["CAEConfig", "CAENetwork", "slow_penalty"]


Pair = tuple[int, int]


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
class CAEConfig(Codec):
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

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # a checkpoint's architecture is read whole: every CAE checkpoint holds all seven entries, so
        # a missing one means the dict is not a CAE's (not the defaults)
        missing = [f.name for f in dataclasses.fields(cls) if f.name not in d]
        if missing:
            raise ConfigError(f"not a CAE architecture: missing {missing}")
        return d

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
