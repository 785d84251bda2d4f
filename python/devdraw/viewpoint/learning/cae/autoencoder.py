"""The CAE with numpy in and out (:class:`CAE`): training on recordings (eq. 1–3, mini-batches of
windows of consecutive frames, prefetched), inference (features, decoding, reconstruction) and its
checkpoint file (:data:`FORMAT`, :data:`FORMAT_VERSION`). The network is
:mod:`~.cae.network`'s; the device, the precision and the training loop's helpers are
:mod:`~.cae.runtime`'s.
"""

from __future__ import annotations

import copy
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from devdraw._checks import check_memory, integer, number, real_array
from devdraw.errors import ConfigError, DivergenceError, FormatError, NonFiniteError, ShapeError
from devdraw.io import PathLike, atomic_write, remove_stale_temporaries
from devdraw.optim import OptimizerSettings
from devdraw.viewpoint.learning.cae.network import CAEConfig, CAENetwork, slow_penalty
from devdraw.viewpoint.learning.cae.runtime import (
    _DTYPES,
    _PREFETCH_DEPTH,
    _DeferredInterrupt,
    _Prefetcher,
    _Synchronous,
    pick_device,
    resolve_precision,
    tune_allocator,
)
from devdraw.viewpoint.learning.settings import CAESettings

__all__ = ["CAE", "FORMAT", "FORMAT_VERSION"]


FORMAT = "devdraw.viewpoint.cae"  # a file-format name, kept when the module moved: older checkpoints load
FORMAT_VERSION = 1


_DEFAULTS = CAESettings()
"""The training defaults of :meth:`CAE.fit` (Adam α = 0.001: the paper's 0.01 collapses)."""


_MAX_THREADS = 1024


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
