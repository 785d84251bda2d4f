"""Paper 2's learning (section 3.3): the CAE on camera images, its features, the MTRNN on joints + features.

- :func:`cae_split`: which recordings train the CAE (all but the last recording of every
  combination; the last one is its "untrained images").
- :func:`train_cae`: :class:`~devdraw.viewpoint.learning.cae.CAE` training with checkpoints and resume.
- :func:`extract_features`: the 10 features of every frame of a dataset, (N, T, 10).
- :func:`sensorimotor_frames`: joints scaled to [−1, 1] beside the features, (N, T, 20).
- :func:`train_mtrnn`: the Rust MTRNN's ``seq2seq`` preset (fast 180, τ 2; slow 20, τ 64) on
  joined sequences, Adam α = 0.01, β = (0.9, 0.99), with checkpoints and resume.

Only :mod:`devdraw.viewpoint.learning.cae` imports torch; this module reaches it through that class.
"""

from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from devdraw.errors import ConfigError, FormatError, NonFiniteError, ShapeError
from devdraw.mtrnn import MTRNN, MTRNNConfig
from devdraw.viewpoint.world.dataset import ViewpointDataset
from devdraw.viewpoint.world.robot import JOINT_NAMES
from devdraw.viewpoint.learning.sequences import SequenceSet

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.cae import CAE

__all__ = [
    "CAESettings",
    "MTRNNSettings",
    "cae_split",
    "train_cae",
    "extract_features",
    "sensorimotor_frames",
    "new_mtrnn",
    "train_mtrnn",
]

N_JOINTS = len(JOINT_NAMES)


@dataclass(frozen=True)
class CAESettings:
    """CAE training (section 3.3.1): ``n_updates`` Adam updates (7,500 in the paper) of
    ``batch_size`` images (200) in windows of ``window`` consecutive frames, rate ``lr``,
    ``betas``, slow-penalty strength ``eta`` (1e-5); ``checkpoint_every`` updates.

    ``lr`` defaults to 0.001, not the paper's 0.01: with α = 0.01 this network's ReLUs die within
    a few dozen updates and it only ever outputs the mean image (features constant); see the
    report of the run (``cae.lr_note`` in its results).
    """

    n_updates: int = 7500
    batch_size: int = 200
    window: int = 10
    lr: float = 0.001
    betas: tuple[float, float] = (0.9, 0.99)
    eta: float = 1e-5
    checkpoint_every: int = 250

    def __post_init__(self) -> None:
        if int(self.n_updates) < 0 or int(self.batch_size) < 1 or int(self.window) < 1:
            raise ConfigError(f"bad CAE settings: {self}")
        if int(self.batch_size) % int(self.window):
            raise ConfigError(f"batch_size ({self.batch_size}) must be a multiple of window ({self.window})")
        if not (self.lr > 0 and math.isfinite(self.lr)) or self.eta < 0:
            raise ConfigError(f"lr must be > 0 and eta >= 0, got {self.lr}, {self.eta}")
        object.__setattr__(self, "betas", tuple(float(b) for b in self.betas))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["betas"] = list(self.betas)
        return d


@dataclass(frozen=True)
class MTRNNSettings:
    """MTRNN training (section 3.3.2): the ``seq2seq`` preset with ``n_fast`` (180) units of
    ``tau_fast`` (2) and ``n_slow`` (20) of ``tau_slow`` (64); ``n_updates`` (10,000) full-batch
    Adam updates with ``betas`` (0.9, 0.99), rate ``lr``; ``clip`` a gradient-norm limit;
    ``closed_loop`` the training ratio r (the input is r·x + (1 − r)·y; 1 = teacher forcing);
    ``dtype`` of the Rust core; ``checkpoint_every`` updates.

    Defaults that differ from the paper, and why (measured on the quick profile, see the run
    report): with teacher forcing (r = 1) and the paper's α = 0.01 the loss falls, but the
    network cannot run on its own predictions — generated imitations are at chance. Training
    with r = 0.5 teaches it to; with α = 0.01 that training blew up (loss 0.0015 → 0.3 after
    1,000–2,000 updates, with or without clipping), with α = 0.002 and norm clipping at 0.02 it
    is stable. ``MTRNNSettings.paper()`` gives the paper's r = 1, α = 0.01, no clipping.
    """

    n_fast: int = 180
    n_slow: int = 20
    tau_fast: float = 2.0
    tau_slow: float = 64.0
    n_updates: int = 10000
    lr: float = 0.002
    betas: tuple[float, float] = (0.9, 0.99)
    clip: float | None = 0.02
    closed_loop: float = 0.5
    dtype: str = "float32"
    checkpoint_every: int = 500

    @classmethod
    def paper(cls, **overrides: Any) -> MTRNNSettings:
        """Exactly section 3.3.2: teacher forcing, Adam α = 0.01, no clipping."""
        return cls(**{"lr": 0.01, "clip": None, "closed_loop": 1.0, **overrides})

    def __post_init__(self) -> None:
        if int(self.n_updates) < 0 or int(self.checkpoint_every) < 1:
            raise ConfigError(f"bad MTRNN settings: {self}")
        if not 0.0 <= float(self.closed_loop) <= 1.0:
            raise ConfigError(f"closed_loop must lie in [0, 1], got {self.closed_loop}")
        object.__setattr__(self, "betas", tuple(float(b) for b in self.betas))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["betas"] = list(self.betas)
        return d


def cae_split(dataset: ViewpointDataset) -> tuple[list[int], list[int]]:
    """(training, untrained) instance indices for the CAE: every recording but the highest-numbered
    one of each combination trains it; that last recording is kept back as untrained images. With
    one recording per combination everything trains it (untrained images then come from
    elsewhere, e.g. the held-out relations)."""
    last = max(int(lab["recording"]) for lab in dataset.labels)
    if last == 0:
        return list(range(len(dataset))), []
    train = [i for i, lab in enumerate(dataset.labels) if int(lab["recording"]) < last]
    held = [i for i, lab in enumerate(dataset.labels) if int(lab["recording"]) == last]
    return train, held


def train_cae(
    dataset: ViewpointDataset,
    *,
    instances: list[int] | None = None,
    settings: CAESettings | None = None,
    seed: int = 0,
    device: str = "cpu",
    n_threads: int = 2,
    checkpoint: str | os.PathLike[str] | None = None,
    progress: bool = True,
    cae_config: Any = None,
) -> CAE:
    """Trains (or, from ``checkpoint`` if it exists, resumes training) the CAE on the images of
    ``instances`` of ``dataset`` (default :func:`cae_split`'s training part) up to
    ``settings.n_updates`` updates. ``cae_config``: a :class:`~devdraw.viewpoint.learning.cae.CAEConfig`
    (default Table 1). Returns the CAE, saved at ``checkpoint`` when given."""
    from devdraw.viewpoint.learning.cae import CAE

    s = settings or CAESettings()
    inst = cae_split(dataset)[0] if instances is None else list(instances)
    if checkpoint is not None and Path(checkpoint).exists():
        cae = CAE.load(checkpoint, device=device, n_threads=n_threads)
        if cae_config is not None and cae.config != cae_config:
            raise FormatError(f"{checkpoint} holds a CAE of another architecture")
    else:
        cae = CAE(cae_config, seed=seed, device=device, n_threads=n_threads)
    cae.fit(dataset.images, instances=inst, n_updates=int(s.n_updates), batch_size=int(s.batch_size),
            window=int(s.window), lr=float(s.lr), betas=s.betas, eta=float(s.eta), progress=progress,
            checkpoint=checkpoint, checkpoint_every=int(s.checkpoint_every))  # fmt: skip
    return cae


def extract_features(cae: CAE, dataset: ViewpointDataset, *, batch_size: int = 440, progress: bool = False) -> np.ndarray:
    """The CAE's features of every frame, (N, T, n_features) float32 in (−1, 1), read one
    recording at a time."""
    n, t = len(dataset), len(dataset.phases)
    out = np.empty((n, t, cae.config.n_features), dtype=np.float32)
    it = range(n)
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc="features", unit="cycle", leave=False)
    for i in it:
        out[i] = cae.encode(dataset.images[i], batch_size=batch_size)
    return out


def sensorimotor_frames(dataset: ViewpointDataset, features: np.ndarray, *, n_features: int | None = None) -> np.ndarray:
    """The MTRNN's frames (N, T, 10 + F) float32: the ten joints scaled to [−1, 1] by their limits,
    then the visual ``features`` (N, T, F). ``n_features`` (if given) is the width the MTRNN
    expects; a different width raises :class:`~devdraw.ShapeError`."""
    f = np.asarray(features)
    n, t = len(dataset), len(dataset.phases)
    if f.ndim != 3 or f.shape[:2] != (n, t):
        raise ShapeError(f"features must have shape ({n}, {t}, F) for this dataset, got {f.shape}")
    if n_features is not None and f.shape[2] != int(n_features):
        raise ShapeError(f"features must have width {n_features} (the MTRNN's visual inputs), got {f.shape[2]}")
    if not np.all(np.isfinite(f)):
        raise NonFiniteError("features hold NaN or infinity")
    joints = dataset.joints(scaled=True)
    return np.concatenate([joints, f.astype(np.float32)], axis=2)


def new_mtrnn(n_in: int, n_sequences: int, settings: MTRNNSettings | None = None, *, seed: int = 0, n_threads: int = 2) -> MTRNN:
    """An untrained ``seq2seq`` MTRNN of ``settings``' sizes for frames of width ``n_in``."""
    s = settings or MTRNNSettings()
    cfg = MTRNNConfig.seq2seq(int(n_in), int(s.n_fast), int(s.n_slow), tau_fast=float(s.tau_fast), tau_slow=float(s.tau_slow))
    return MTRNN(cfg, int(n_sequences), seed=seed, dtype=s.dtype, n_threads=n_threads)


def train_mtrnn(
    sequences: SequenceSet,
    *,
    settings: MTRNNSettings | None = None,
    seed: int = 0,
    n_threads: int = 2,
    checkpoint: str | os.PathLike[str] | None = None,
    progress: bool = True,
    n_in: int | None = None,
) -> MTRNN:
    """Trains (or resumes from ``checkpoint``) the MTRNN on ``sequences`` (their frames and
    per-frame padding mask) up to ``settings.n_updates`` updates. ``n_in``, if given, is the
    frame width expected (10 joints + the features); other widths raise
    :class:`~devdraw.ShapeError`. Returns the network, saved at ``checkpoint`` when given."""
    s = settings or MTRNNSettings()
    width = sequences.x.shape[2]
    if n_in is not None and width != int(n_in):
        raise ShapeError(f"sequence frames have width {width}, expected {n_in} (10 joints + features)")
    if width <= N_JOINTS:
        raise ShapeError(f"frames must hold the {N_JOINTS} joints and at least one visual feature, got width {width}")
    if checkpoint is not None and Path(checkpoint).exists():
        net = MTRNN.load(checkpoint, n_threads=n_threads)
        if net.config.n_in != width or net.n_sequences != len(sequences):
            raise FormatError(f"{checkpoint} holds an MTRNN for other sequences ({net.config.n_in} wide, {net.n_sequences} sequences)")
    else:
        net = new_mtrnn(width, len(sequences), s, seed=seed, n_threads=n_threads)
    todo = int(s.n_updates) - net.n_updates_
    if todo > 0:
        net.fit(sequences.x, mask=sequences.mask, closed_loop=float(s.closed_loop), n_updates=todo,
                optimizer="adam", lr=float(s.lr), betas=s.betas, clip=s.clip, progress=progress,
                checkpoint=checkpoint, checkpoint_every=int(s.checkpoint_every))  # fmt: skip
    elif checkpoint is not None and not Path(checkpoint).exists():
        net.save(checkpoint)
    return net
