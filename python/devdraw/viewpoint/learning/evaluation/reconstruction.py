"""The CAE's reconstruction (section 4.1, eq. 2) and Fig. 4's examples.

- :func:`cae_metrics`: eq. 2 over the CAE's training images, the recordings it kept back and the
  held-out relations, beside the mean-image predictor (:class:`~.results.CAEMetrics`).
- :func:`reconstruction_examples`: six frames of a trained and of an untrained recording and their
  reconstructions.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import numpy as np

from devdraw.viewpoint.learning.evaluation.cycles import _unit
from devdraw.viewpoint.learning.results import CAE_GROUPS, CAEMetrics, ReconstructionStats
from devdraw.viewpoint.learning.settings import CAESettings
from devdraw.viewpoint.learning.training import cae_split
from devdraw.viewpoint.world.dataset import ViewpointDataset

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.cae import CAE

__all__ = ["cae_metrics", "reconstruction_examples"]


def cae_metrics(
    cae: CAE,
    main: ViewpointDataset,
    heldout: ViewpointDataset,
    *,
    settings: CAESettings,
    frame_stride: int,
    encode_images_per_s: float,
) -> CAEMetrics:
    """Reconstruction MSE (eq. 2, pixels in [−1, 1]) of every ``frame_stride``-th frame of the
    trained images, the untrained recording and the held-out relations, per image and per cycle,
    beside the mean training image as a predictor. ``settings``: what the CAE trained with;
    ``encode_images_per_s``: how fast its features were extracted."""
    train, untrained = cae_split(main)
    st = int(frame_stride)
    mean_img = np.zeros(cae.config.image_shape)
    count = 0
    for i in train:
        frames = _unit(main.images[i, ::st])
        mean_img += frames.sum(axis=0)
        count += len(frames)
    mean_img /= max(count, 1)
    groups = dict(
        zip(CAE_GROUPS, ((main, train), (main, untrained), (heldout, list(range(len(heldout))))), strict=True)
    )
    stats = {}
    for name, (ds, idx) in groups.items():
        errs = [cae.reconstruction_mse(ds.images[i, ::st]) for i in idx]
        if not errs:
            continue
        base = [np.mean((_unit(ds.images[i, ::st]) - mean_img) ** 2, axis=(1, 2, 3)) for i in idx]
        allv = np.concatenate(errs)
        stats[name] = ReconstructionStats(
            mean=float(allv.mean()),
            worst_image=float(allv.max()),
            worst_cycle=float(max(float(e.mean()) for e in errs)),
            n_images=int(allv.size),
            mean_image_baseline=float(np.concatenate(base).mean()),
        )
    return CAEMetrics(
        n_updates=cae.n_updates_,
        train_seconds=cae.seconds_,
        train_images_per_s=settings.batch_size * len(cae.history_) / max(cae.seconds_, 1e-9),
        lr=settings.optimizer.lr,
        lr_note=(
            "the paper's alpha = 0.01 collapsed to the mean image (constant features) in our "
            "tests; this run used the lr above"
        )
        if settings.optimizer.lr != 0.01
        else "paper's alpha",
        final_train_mse=float(cae.mse_history_[-1]) if len(cae.mse_history_) else None,
        frame_stride=st,
        groups=stats,
        encode_images_per_s=encode_images_per_s,
        train_precision=cae.stats["train_precision"],
        data_wait_fraction=cae.stats["data_wait_fraction"],
    )


def reconstruction_examples(cae: CAE, main: ViewpointDataset, heldout: ViewpointDataset) -> dict[str, np.ndarray]:
    """Fig. 4's images: six frames of a trained and of an untrained recording (a held-out one when
    every recording trained the CAE) and their reconstructions, with the steps and labels."""
    train, untrained = cae_split(main)
    pick = {"trained": (main, train[0]), "untrained": (main, untrained[0]) if untrained else (heldout, 0)}
    ex = {}
    for name, (ds, i) in pick.items():
        steps = np.linspace(0, len(ds.phases) - 1, 6).round().astype(int)
        imgs = np.asarray(ds.images[i, steps])
        ex[f"{name}_original"] = imgs
        ex[f"{name}_reconstruction"] = cae.reconstruct(imgs)
        ex[f"{name}_steps"] = steps
        ex[f"{name}_label"] = np.array(json.dumps(ds.labels[i]))
    return ex
