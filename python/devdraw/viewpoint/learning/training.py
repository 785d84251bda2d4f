"""Paper 2's learning (section 3.3): the CAE on camera images, its features, the MTRNN on joints + features.

- :func:`cae_split`: which recordings train the CAE (all but the last recording of every
  combination; the last one is its "untrained images").
- :func:`train_cae`: :class:`~devdraw.viewpoint.learning.cae.CAE` training with checkpoints and resume.
- :func:`extract_features`: the 10 features of every frame of a dataset, (N, T, 10).
- :func:`sensorimotor_frames`: joints scaled to [−1, 1] beside the features, (N, T, 20).
- :func:`train_mtrnn`: the Rust MTRNN's ``seq2seq`` preset (fast 180, τ 2; slow 20, τ 64) on
  joined sequences, Adam (:class:`~devdraw.viewpoint.learning.settings.MTRNNSettings`), with
  checkpoints and resume; or, with ``model``, one of the networks :mod:`~.models` sets beside it.

The settings (:class:`CAESettings`, :class:`MTRNNSettings`) live in
:mod:`devdraw.viewpoint.learning.settings` and are re-exported here. Only
:mod:`devdraw.viewpoint.learning.cae` and :mod:`~devdraw.viewpoint.learning.gated` import torch;
this module reaches them through their classes (a missing torch is a one-line
:class:`~devdraw.MissingExtraError` there).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from devdraw.errors import ConfigError, FormatError, NonFiniteError, ShapeError
from devdraw.io import PathLike
from devdraw.mtrnn import MTRNN
from devdraw.viewpoint.learning.models import SequenceNetwork, load_network, new_network
from devdraw.viewpoint.learning.sequences import SequenceSet, combination_key, is_trained
from devdraw.viewpoint.learning.settings import CAESettings, MTRNNSettings
from devdraw.viewpoint.world.dataset import ViewpointDataset
from devdraw.viewpoint.world.robot import JOINT_NAMES

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.cae import CAE, CAEConfig

__all__ = [
    "CAESettings",
    "MTRNNSettings",
    "cae_split",
    "MTRNN_RECORDINGS",
    "mtrnn_split",
    "train_cae",
    "extract_features",
    "sensorimotor_frames",
    "new_mtrnn",
    "train_mtrnn",
]

N_JOINTS = len(JOINT_NAMES)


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


MTRNN_RECORDINGS: tuple[str, ...] = ("split", "all")
"""Which recordings of the trained combinations the MTRNN trains on (:func:`mtrnn_split`)."""


def mtrnn_split(dataset: ViewpointDataset, *, policy: str = "split") -> dict[str, list[int]]:
    """The recordings of the trained combinations (at the trained relations) by their role for the
    MTRNN, as instance indices of ``dataset``: ``"train"`` (its training sequences), ``"validation"``
    (kept back for choosing settings), ``"test"`` (kept back for the imitation test's "trained
    combination, new recordings" and the trained test sequences), ``"untrained"`` (the untrained
    combinations' recordings, never trained on).

    ``policy`` ``"split"``: with R ≥ 3 recordings per combination, recordings 0 … R−3 train, R−2
    validates and R−1 (the CAE's untrained recording, :func:`cae_split`) tests; with R = 2, 0
    trains and 1 tests (no validation); with R = 1 the one recording trains *and* tests (nothing
    can be kept back; the report says so). ``"all"``: every recording trains and tests (runs from
    before this split)."""
    if policy not in MTRNN_RECORDINGS:
        raise ConfigError(f"mtrnn_recordings must be one of {', '.join(MTRNN_RECORDINGS)}, got {policy!r}")
    last = max(int(lab["recording"]) for lab in dataset.labels)
    train_r: set[int]
    val_r: set[int]
    test_r: set[int]
    if policy == "all" or last == 0:
        train_r, val_r, test_r = set(range(last + 1)), set(), set(range(last + 1))
    elif last == 1:
        train_r, val_r, test_r = {0}, set(), {1}
    else:
        train_r, val_r, test_r = set(range(last - 1)), {last - 1}, {last}
    out: dict[str, list[int]] = {"train": [], "validation": [], "test": [], "untrained": []}
    for i, lab in enumerate(dataset.labels):
        if not is_trained(*combination_key(lab)):
            out["untrained"].append(i)
            continue
        r = int(lab["recording"])
        for role, recs in (("train", train_r), ("validation", val_r), ("test", test_r)):
            if r in recs:
                out[role].append(i)
    return out


def train_cae(
    dataset: ViewpointDataset,
    *,
    instances: list[int] | None = None,
    settings: CAESettings | None = None,
    seed: int = 0,
    device: str = "cpu",
    n_threads: int = 2,
    checkpoint: PathLike | None = None,
    progress: bool = True,
    cae_config: CAEConfig | None = None,
) -> CAE:
    """Trains (or, from ``checkpoint`` if it exists, resumes training) the CAE on the images of
    ``instances`` of ``dataset`` (default :func:`cae_split`'s training part) until it has taken
    ``settings.n_updates`` updates in all. ``cae_config``: a :class:`~devdraw.viewpoint.learning.cae.CAEConfig`
    (default Table 1). The convolutions run in ``settings.precision``, resolved on this machine
    (a resumed run may continue in another precision than it began in; ``CAE.train_precision_``
    records which ones it used). Returns the CAE, saved at ``checkpoint`` when given; its
    :attr:`~devdraw.viewpoint.learning.cae.CAE.stats` hold the precision and the fraction of the
    training time spent waiting for batches."""
    from devdraw.viewpoint.learning.cae import CAE

    s = settings or CAESettings()
    inst = cae_split(dataset)[0] if instances is None else list(instances)
    if checkpoint is not None and Path(checkpoint).exists():
        cae = CAE.load(checkpoint, device=device, n_threads=n_threads, precision=s.precision)
        if cae_config is not None and cae.config != cae_config:
            raise FormatError(f"{checkpoint} holds a CAE of another architecture")
    else:
        cae = CAE(cae_config, seed=seed, device=device, n_threads=n_threads, precision=s.precision)
    todo = int(s.n_updates) - cae.n_updates_  # CAE.fit takes that many more
    if todo > 0:
        cae.fit(
            dataset.images,
            instances=inst,
            n_updates=todo,
            batch_size=int(s.batch_size),
            window=int(s.window),
            optimizer=s.optimizer,
            eta=float(s.eta),
            progress=progress,
            checkpoint=checkpoint,
            checkpoint_every=int(s.checkpoint_every),
        )
    elif checkpoint is not None and not Path(checkpoint).exists():
        cae.save(checkpoint)
    return cae


def extract_features(
    cae: CAE, dataset: ViewpointDataset, *, batch_size: int = 440, progress: bool = False
) -> np.ndarray:
    """The CAE's features of every frame, (N, T, n_features) float32 in (−1, 1), read one
    recording at a time."""
    n, t = len(dataset), len(dataset.phases)
    out = np.empty((n, t, cae.config.n_features), dtype=np.float32)
    it: Iterable[int] = range(n)
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc="features", unit="cycle", leave=False)
    for i in it:
        out[i] = cae.encode(dataset.images[i], batch_size=batch_size)
    return out


def sensorimotor_frames(
    dataset: ViewpointDataset, features: np.ndarray, *, n_features: int | None = None
) -> np.ndarray:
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


def new_mtrnn(n_sequences: int, settings: MTRNNSettings | None = None, *, seed: int = 0, n_threads: int = 2) -> MTRNN:
    """An untrained MTRNN of ``settings.network`` (default :class:`MTRNNSettings`'s) with
    ``n_sequences`` initial states (:func:`~.models.new_network` for the MTRNN)."""
    return cast(MTRNN, new_network("mtrnn", n_sequences, settings, seed=seed, n_threads=n_threads))


def train_mtrnn(
    sequences: SequenceSet,
    *,
    settings: MTRNNSettings | None = None,
    seed: int = 0,
    n_threads: int = 2,
    checkpoint: PathLike | None = None,
    progress: bool = True,
    shared_initial_state: bool = False,
    model: str = "mtrnn",
    device: str = "cpu",
) -> SequenceNetwork:
    """Trains (or resumes from ``checkpoint``) the ``model`` (:data:`~.models.MODELS`: the MTRNN
    by default) on ``sequences`` (their frames and per-frame padding mask) up to
    ``settings.n_updates`` updates of ``settings.optimizer``; frames of another width than the
    network's inputs raise :class:`~devdraw.ShapeError`. With ``shared_initial_state`` every
    sequence starts from one trained initial state (:meth:`devdraw.MTRNN.fit`). ``device``: where
    a gated network trains. Returns the network, saved at ``checkpoint`` when given."""
    s = settings or MTRNNSettings()
    width = sequences.x.shape[2]
    if width != s.network.n_in:
        raise ShapeError(
            f"sequence frames have width {width}, but the network (mtrnn.network.n_io) takes {s.network.n_in}"
            f" ({N_JOINTS} joints + features)"
        )
    if width <= N_JOINTS:
        raise ShapeError(f"frames must hold the {N_JOINTS} joints and at least one visual feature, got width {width}")
    net: SequenceNetwork
    if checkpoint is not None and Path(checkpoint).exists():
        net = load_network(model, checkpoint, n_threads=n_threads, device=device)
        if net.config.n_in != width or net.n_sequences != len(sequences):
            raise FormatError(
                f"{checkpoint} holds a network for other sequences"
                f" ({net.config.n_in} wide, {net.n_sequences} sequences)"
            )
    else:
        net = new_network(model, len(sequences), s, seed=seed, n_threads=n_threads, device=device)
    todo = int(s.n_updates) - net.n_updates_  # fit takes that many more
    if todo > 0:
        net.fit(
            sequences.x,
            mask=sequences.mask,
            closed_loop=float(s.closed_loop),
            n_updates=todo,
            optimizer=s.optimizer,
            progress=progress,
            checkpoint=checkpoint,
            checkpoint_every=int(s.checkpoint_every),
            shared_initial_state=shared_initial_state,
        )
    elif checkpoint is not None and not Path(checkpoint).exists():
        net.save(checkpoint)
    return net
