"""What the two trainings leave: the CAE's reconstruction errors (``cae.json``,
:class:`CAEMetrics` with a :class:`ReconstructionStats` per image group of :data:`CAE_GROUPS`) and
what the MTRNN's training took (``mtrnn.done``, :class:`MTRNNTraining`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from devdraw.codec import Codec

__all__ = ["CAE_GROUPS", "ReconstructionStats", "CAEMetrics", "MTRNNTraining"]


CAE_GROUPS: tuple[str, ...] = ("trained", "untrained_recording", "heldout_relation")
"""The CAE's image groups: its training images, the recordings it kept back, the held-out relations."""


@dataclass(frozen=True)
class ReconstructionStats(Codec):
    """Eq. 2 (pixels in [−1, 1]) over one group of images: ``mean`` over images, ``worst_image``,
    ``worst_cycle`` the largest per-cycle mean, ``n_images``, and ``mean_image_baseline`` the error
    of predicting every image by the mean training image."""

    mean: float
    worst_image: float
    worst_cycle: float
    n_images: int
    mean_image_baseline: float


@dataclass(frozen=True)
class CAEMetrics(Codec):
    """``cae.json``: the CAE's training (``n_updates``, ``train_seconds``, ``train_images_per_s``,
    ``lr`` and ``lr_note``, ``final_train_mse``), ``frame_stride`` (every how many frames the
    errors were measured), the errors per image group of :data:`CAE_GROUPS` present in ``groups``,
    ``encode_images_per_s``, the precision the convolutions trained in (``train_precision``:
    ``"float32"``, ``"bfloat16"``, or both joined by ``+`` for a run resumed in another) and the
    fraction of the training time spent waiting for batches (``data_wait_fraction``); both are
    ``None`` in files written before they were recorded."""

    n_updates: int
    train_seconds: float
    train_images_per_s: float
    lr: float
    lr_note: str
    final_train_mse: float | None
    frame_stride: int
    groups: dict[str, ReconstructionStats]
    encode_images_per_s: float
    train_precision: str | None = None
    data_wait_fraction: float | None = None

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # cae.json holds each group's errors under the group's name, beside the training's numbers
        # (every cae.json so far); the codec's ``groups`` gathers them
        groups = {g: d.pop(g) for g in CAE_GROUPS if g in d}
        return {**d, "groups": groups}

    def _layout(self, d: dict[str, Any]) -> dict[str, Any]:
        # the groups written in place of ``groups``, as every cae.json holds them (see _upgrade)
        return {k2: v2 for k, v in d.items() for k2, v2 in (v.items() if k == "groups" else [(k, v)])}


@dataclass(frozen=True)
class MTRNNTraining(Codec):
    """``mtrnn.done``: ``n_updates`` in all, the seconds of the last training session and per
    update, and the ``final_loss`` (eq. 5–6)."""

    n_updates: int
    seconds_this_session: float
    seconds_per_update: float
    final_loss: float
