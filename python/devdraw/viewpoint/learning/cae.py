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
recording each. Adam with the paper's α = 0.01, β = (0.9, 0.99), batches of 200.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from devdraw.errors import ConfigError, DivergenceError, FormatError, NonFiniteError, ShapeError

__all__ = [
    "CAEConfig",
    "CAE",
    "CAENetwork",
    "slow_penalty",
    "pick_device",
    "FORMAT",
    "FORMAT_VERSION",
]

FORMAT = "devdraw.viewpoint.learning.cae"
FORMAT_VERSION = 1

Pair = tuple[int, int]


def _pair(v: Sequence[int], name: str) -> Pair:
    t = tuple(int(x) for x in v)
    if len(t) != 2 or min(t) < 1:
        raise ConfigError(f"{name} must be two positive integers, got {v!r}")
    return t  # type: ignore[return-value]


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
        shape = tuple(int(x) for x in self.image_shape)
        if len(shape) != 3 or min(shape) < 1:
            raise ConfigError(f"image_shape must be (height, width, channels), got {self.image_shape!r}")
        object.__setattr__(self, "image_shape", shape)
        n = len(self.conv_channels)
        if n < 1 or not (len(self.conv_shapes) == len(self.kernels) == len(self.strides) == n):
            raise ConfigError("conv_channels, conv_shapes, kernels and strides need one entry per convolution")
        object.__setattr__(self, "conv_channels", tuple(int(c) for c in self.conv_channels))
        for name in ("conv_shapes", "kernels", "strides"):
            object.__setattr__(self, name, tuple(_pair(v, name) for v in getattr(self, name)))
        if min(self.conv_channels) < 1 or int(self.hidden) < 1 or int(self.n_features) < 1:
            raise ConfigError("channels, hidden and n_features must be positive")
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
                    raise ConfigError(f"reaching {n_out} from {n_in} with kernel {k}, stride {s} needs padding {p} ≥ the kernel")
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

    def to_dict(self) -> dict:
        """JSON-ready (lists for tuples)."""
        d = asdict(self)
        return {k: (list(map(list, v)) if isinstance(v, tuple) and v and isinstance(v[0], tuple) else list(v) if isinstance(v, tuple) else v)
                for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict) -> CAEConfig:
        """Inverse of :meth:`to_dict`."""
        return cls(
            image_shape=tuple(d["image_shape"]),  # type: ignore[arg-type]
            conv_channels=tuple(d["conv_channels"]),
            conv_shapes=tuple(tuple(x) for x in d["conv_shapes"]),  # type: ignore[arg-type]
            kernels=tuple(tuple(x) for x in d["kernels"]),  # type: ignore[arg-type]
            strides=tuple(tuple(x) for x in d["strides"]),  # type: ignore[arg-type]
            hidden=int(d["hidden"]),
            n_features=int(d["n_features"]),
        )


class _Conv(nn.Module):
    """A convolution with explicit (possibly asymmetric) zero padding."""

    def __init__(self, c_in: int, c_out: int, kernel: Pair, stride: Pair, pad: tuple[Pair, Pair]) -> None:
        super().__init__()
        (t, b), (lft, r) = pad
        self.pad = (lft, r, t, b)  # F.pad order: last dim first
        self.conv = nn.Conv2d(c_in, c_out, kernel, stride)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.conv(F.pad(x, self.pad))


class _Deconv(nn.Module):
    """A transposed convolution whose full output is cropped by its mirror convolution's padding."""

    def __init__(self, c_in: int, c_out: int, kernel: Pair, stride: Pair, pad: tuple[Pair, Pair]) -> None:
        super().__init__()
        self.crop = pad
        self.deconv = nn.ConvTranspose2d(c_in, c_out, kernel, stride)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = self.deconv(x)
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
            [nn.Linear(c.flat_size, c.hidden), nn.Linear(c.hidden, c.n_features),
             nn.Linear(c.n_features, c.hidden), nn.Linear(c.hidden, c.flat_size)]
        )  # fmt: skip
        n = len(c.conv_channels)
        self.dec = nn.ModuleList(
            _Deconv(chans[i + 1], chans[i], c.kernels[i], c.strides[i], pads[i]) for i in reversed(range(n))
        )
        self._initialise()

    def _initialise(self) -> None:
        """He-normal weights before a ReLU, Glorot-normal before a tanh, zero biases. (torch's
        default, uniform ±1/√fan_in, shrinks the signal about 2.5× per ReLU layer: after four
        convolutions the features barely depend on the image and training collapses to the mean
        image.) A transposed convolution's fan-in is what one output pixel sums over:
        in_channels · kh·kw / (sh·sw)."""
        last_dec = len(self.dec) - 1
        layers: list[tuple[nn.Module, float, bool]] = [(m.conv, float(np.prod(m.conv.weight.shape[1:])), True) for m in self.enc]
        for i, lin in enumerate(self.fc):
            layers.append((lin, float(lin.in_features), i != 1))
        for i, m in enumerate(self.dec):
            w = m.deconv.weight  # (in, out, kh, kw)
            kh, kw = w.shape[2:]
            sh, sw = m.deconv.stride
            layers.append((m.deconv, w.shape[0] * kh * kw / (sh * sw), i != last_dec))
        with torch.no_grad():
            for module, fan_in, relu in layers:
                w = module.weight
                if relu:
                    std = math.sqrt(2.0 / fan_in)
                else:
                    fan_out = float(w.numel()) / fan_in if isinstance(module, nn.Linear) else fan_in
                    std = math.sqrt(2.0 / (fan_in + fan_out))
                w.normal_(0.0, std)
                module.bias.zero_()

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self.enc:
            x = F.relu(layer(x))
        x = F.relu(self.fc[0](x.flatten(1)))
        return torch.tanh(self.fc[1](x))

    def decode(self, f: torch.Tensor) -> torch.Tensor:
        c = self.config
        x = F.relu(self.fc[2](f))
        x = F.relu(self.fc[3](x)).reshape(-1, c.conv_channels[-1], *c.conv_shapes[-1])
        for i, layer in enumerate(self.dec):
            x = layer(x)
            x = torch.tanh(x) if i == len(self.dec) - 1 else F.relu(x)
        return x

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


class CAE:
    """Paper 2's convolutional autoencoder with numpy in and out.

    ``CAE(config=None, *, seed=0, device="cpu", n_threads=2)``: Table 1 by default; weights drawn
    from ``seed`` (torch's default initialisation); ``n_threads`` caps torch's CPU threads.
    Images are (..., H, W, C), uint8 [0, 255] or float in [−1, 1] (paper 2's scaling).
    Learned attributes: ``history_`` (loss per update, the MSE and penalty parts in
    ``mse_history_`` / ``penalty_history_``), ``n_updates_``, ``seconds_`` (training wall time).
    """

    def __init__(self, config: CAEConfig | None = None, *, seed: int = 0, device: str = "cpu", n_threads: int = 2) -> None:
        if config is not None and not isinstance(config, CAEConfig):
            raise ConfigError(f"config must be a CAEConfig, got {type(config).__name__}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
        if int(n_threads) < 1:
            raise ConfigError(f"n_threads must be >= 1, got {n_threads}")
        self.config = config or CAEConfig.paper()
        self.seed = int(seed)
        self.device = pick_device(device)
        self.n_threads = int(n_threads)
        torch.set_num_threads(self.n_threads)
        gen_state = torch.random.get_rng_state()
        torch.manual_seed(self.seed)
        try:
            self.network = CAENetwork(self.config).to(self.device, memory_format=torch.channels_last)
        finally:
            torch.random.set_rng_state(gen_state)
        self.history_ = np.zeros(0)
        self.mse_history_ = np.zeros(0)
        self.penalty_history_ = np.zeros(0)
        self.n_updates_ = 0
        self.seconds_ = 0.0
        self._opt: torch.optim.Optimizer | None = None
        self._opt_settings: dict | None = None
        self._rng_state: dict | None = None

    # --------------------------------------------------------------------------- inputs

    def _check_images(self, images: np.ndarray, name: str = "images") -> np.ndarray:
        x = np.asarray(images) if not isinstance(images, np.memmap) else images
        shape = self.config.image_shape
        if x.ndim < 3 or tuple(x.shape[-3:]) != shape:
            raise ShapeError(f"{name} must end in {shape} (height, width, channels), got shape {x.shape}")
        if x.dtype != np.uint8 and not np.issubdtype(x.dtype, np.floating):
            raise ShapeError(f"{name} must be uint8 or float, got {x.dtype}")
        return x

    def _tensor(self, batch: np.ndarray) -> torch.Tensor:
        if batch.dtype == np.uint8:
            t = torch.from_numpy(np.array(batch, copy=True)).to(self.device).float().mul_(1.0 / 127.5).sub_(1.0)
        else:
            a = np.asarray(batch, dtype=np.float32)
            if not np.all(np.isfinite(a)):
                raise NonFiniteError("images hold NaN or infinity")
            t = torch.from_numpy(np.array(a, copy=True)).to(self.device)
        # (B, H, W, C) viewed as (B, C, H, W) is already channels-last in memory, the layout in
        # which oneDNN's convolutions run about twice as fast on a CPU.
        return t.permute(0, 3, 1, 2).contiguous(memory_format=torch.channels_last)

    # --------------------------------------------------------------------------- training

    def fit(
        self,
        images: np.ndarray,
        *,
        instances: Sequence[int] | None = None,
        n_updates: int = 7500,
        batch_size: int = 200,
        window: int = 10,
        lr: float = 0.01,
        betas: tuple[float, float] = (0.9, 0.99),
        eta: float = 1e-5,
        progress: bool = True,
        callback: Callable[[int, float], bool | None] | None = None,
        checkpoint: str | os.PathLike[str] | None = None,
        checkpoint_every: int = 250,
    ) -> CAE:
        """Trains on recordings ``images`` (N, T, H, W, C) (uint8 or float; a memory map is read
        batch by batch) — only the recordings listed in ``instances`` (default all) — until
        ``n_updates`` updates have been taken in total (a loaded checkpoint resumes where it
        stopped, with the same batches it would have drawn). Each mini-batch holds
        ``batch_size / window`` windows of ``window`` consecutive frames, drawn with the seed.
        Adam (``lr``, ``betas``), loss eq. 1–2 + ``eta`` × eq. 3. ``callback(update, loss)`` after
        each update may return True to stop. With ``checkpoint`` the model (optimiser and sampler
        included) is saved there every ``checkpoint_every`` updates and at the end. Raises
        :class:`~devdraw.DivergenceError` on a non-finite loss. Returns self."""
        x = self._check_images(images)
        if x.ndim != 5:
            raise ShapeError(f"training images must be recordings (N, T, H, W, C), got shape {x.shape}")
        if isinstance(n_updates, bool) or int(n_updates) < 0:
            raise ConfigError(f"n_updates must be a non-negative integer, got {n_updates!r}")
        window, batch_size = int(window), int(batch_size)
        if window < 1 or batch_size < window or batch_size % window:
            raise ConfigError(f"batch_size ({batch_size}) must be a positive multiple of window ({window})")
        if window > x.shape[1]:
            raise ConfigError(f"window ({window}) is longer than the recordings ({x.shape[1]} frames)")
        if not (lr > 0 and math.isfinite(lr)) or not (eta >= 0 and math.isfinite(eta)):
            raise ConfigError(f"lr must be > 0 and eta >= 0, got lr={lr}, eta={eta}")
        if int(checkpoint_every) < 1:
            raise ConfigError(f"checkpoint_every must be >= 1, got {checkpoint_every}")
        inst = np.arange(x.shape[0]) if instances is None else np.asarray(list(instances), dtype=np.int64)
        if inst.size == 0 or inst.min() < 0 or inst.max() >= x.shape[0]:
            raise ConfigError(f"instances must be non-empty indices into {x.shape[0]} recordings")
        settings = {"lr": float(lr), "betas": [float(b) for b in betas]}
        if self._opt is None:
            self._opt = torch.optim.Adam(self.network.parameters(), lr=float(lr), betas=tuple(settings["betas"]))
        elif self._opt_settings != settings:
            for g in self._opt.param_groups:
                g["lr"], g["betas"] = float(lr), tuple(settings["betas"])
        self._opt_settings = settings
        rng = np.random.default_rng(self.seed)
        if self._rng_state is not None:
            rng.bit_generator.state = self._rng_state
        torch.set_num_threads(self.n_threads)
        n_windows = batch_size // window
        t_len = x.shape[1]
        todo = int(n_updates) - self.n_updates_
        bar = None
        if progress and todo > 0:
            from tqdm.auto import tqdm

            bar = tqdm(total=todo, desc="CAE", unit="upd", leave=False)
        losses, mses, pens = [], [], []
        t_start = time.perf_counter()
        self.network.train()
        try:
            while self.n_updates_ < int(n_updates):
                which = inst[rng.integers(0, len(inst), n_windows)]
                starts = rng.integers(0, t_len - window + 1, n_windows)
                batch = np.concatenate([x[i, s : s + window] for i, s in zip(which, starts, strict=True)])
                xb = self._tensor(batch)
                recon, feats = self.network(xb)
                mse = (recon - xb).pow(2).mean()
                pen = slow_penalty(feats, window=window, eta=eta)
                loss = mse + pen
                value = float(loss.detach())
                if not math.isfinite(value):
                    raise DivergenceError(f"CAE training diverged at update {self.n_updates_ + 1} (loss {value})")
                self._opt.zero_grad(set_to_none=True)
                loss.backward()
                self._opt.step()
                self.n_updates_ += 1
                losses.append(value)
                mses.append(float(mse.detach()))
                pens.append(float(pen.detach()))
                if bar is not None:
                    bar.update(1)
                    if self.n_updates_ % 10 == 0:
                        bar.set_postfix(mse=f"{mses[-1]:.4f}")
                if checkpoint is not None and self.n_updates_ % int(checkpoint_every) == 0:
                    self._rng_state = rng.bit_generator.state
                    self._append(losses, mses, pens, time.perf_counter() - t_start)
                    losses, mses, pens, t_start = [], [], [], time.perf_counter()
                    self.save(checkpoint)
                if callback is not None and callback(self.n_updates_, value):
                    break
        finally:
            if bar is not None:
                bar.close()
            self._rng_state = rng.bit_generator.state
            self._append(losses, mses, pens, time.perf_counter() - t_start)
            self.network.eval()
        if checkpoint is not None:
            self.save(checkpoint)
        return self

    def _append(self, losses: list[float], mses: list[float], pens: list[float], seconds: float) -> None:
        self.history_ = np.concatenate([self.history_, losses])
        self.mse_history_ = np.concatenate([self.mse_history_, mses])
        self.penalty_history_ = np.concatenate([self.penalty_history_, pens])
        self.seconds_ += seconds

    # --------------------------------------------------------------------------- inference

    def _batched(self, images: np.ndarray, fn: Callable[[torch.Tensor], torch.Tensor], batch_size: int) -> np.ndarray:
        x = self._check_images(images)
        lead = x.shape[:-3]
        flat = x.reshape(-1, *self.config.image_shape)
        outs = []
        self.network.eval()
        torch.set_num_threads(self.n_threads)
        with torch.no_grad():
            for s in range(0, len(flat), int(batch_size)):
                outs.append(fn(self._tensor(flat[s : s + int(batch_size)])).cpu().numpy())
        if not outs:
            raise ShapeError("no images given")
        out = np.concatenate(outs)
        return out.reshape(*lead, *out.shape[1:])

    def encode(self, images: np.ndarray, *, batch_size: int = 500) -> np.ndarray:
        """Visual features (..., n_features) float32 in (−1, 1) of images (..., H, W, C)."""
        return self._batched(images, self.network.encode, batch_size)

    def decode(self, features: np.ndarray, *, batch_size: int = 500) -> np.ndarray:
        """Images (..., H, W, C) float32 in [−1, 1] from features (..., n_features)."""
        f = np.asarray(features, dtype=np.float32)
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

    # --------------------------------------------------------------------------- persistence

    def state_dict(self) -> dict:
        """Everything needed to resume: config, seed, weights, optimiser, sampler, histories."""
        return {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "config": self.config.to_dict(),
            "seed": self.seed,
            "n_updates": self.n_updates_,
            "seconds": self.seconds_,
            "model": {k: v.detach().cpu() for k, v in self.network.state_dict().items()},
            "optimizer": None if self._opt is None else self._opt.state_dict(),
            "optimizer_settings": self._opt_settings,
            "sampler": self._rng_state,
            "history": torch.from_numpy(np.asarray(self.history_, dtype=np.float64)),
            "mse_history": torch.from_numpy(np.asarray(self.mse_history_, dtype=np.float64)),
            "penalty_history": torch.from_numpy(np.asarray(self.penalty_history_, dtype=np.float64)),
        }

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes :meth:`state_dict` to ``path`` atomically (a crash never leaves half a file)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as f:
                torch.save(self.state_dict(), f)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path

    @classmethod
    def load(cls, path: str | os.PathLike[str], *, device: str = "cpu", n_threads: int = 2) -> CAE:
        """Reads a file written by :meth:`save` (weights bit-identical; training resumes)."""
        path = Path(path)
        try:
            d = torch.load(path, map_location="cpu", weights_only=True)
        except Exception as e:  # torch raises many kinds for a bad file
            raise FormatError(f"{path} is not a readable devdraw CAE file: {e}") from e
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise FormatError(f"{path} is not a devdraw CAE file")
        if d.get("version") != FORMAT_VERSION:
            raise FormatError(f"{path} has format version {d.get('version')}, this devdraw reads {FORMAT_VERSION}")
        cae = cls(CAEConfig.from_dict(d["config"]), seed=int(d["seed"]), device=device, n_threads=n_threads)
        cae.network.load_state_dict(d["model"])
        cae.n_updates_ = int(d["n_updates"])
        cae.seconds_ = float(d["seconds"])
        cae.history_ = d["history"].numpy().copy()
        cae.mse_history_ = d["mse_history"].numpy().copy()
        cae.penalty_history_ = d["penalty_history"].numpy().copy()
        cae._rng_state = d["sampler"]
        if d["optimizer"] is not None:
            s = d["optimizer_settings"]
            cae._opt = torch.optim.Adam(cae.network.parameters(), lr=s["lr"], betas=tuple(s["betas"]))
            cae._opt.load_state_dict(d["optimizer"])
            cae._opt_settings = s
        cae.network.eval()
        return cae

    def __repr__(self) -> str:
        c = self.config
        h, w, ch = c.image_shape
        return f"CAE({h}×{w}×{ch} → {c.n_features} features; {self.n_updates_} updates; {self.device.type})"
