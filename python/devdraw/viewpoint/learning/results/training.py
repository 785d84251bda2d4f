"""What the two trainings leave: the CAE's reconstruction errors (``cae.json``,
:class:`CAEMetrics` with a :class:`ReconstructionStats` per image group of :data:`CAE_GROUPS`) and
what the MTRNN's training took (``mtrnn.done``, :class:`MTRNNTraining`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

from devdraw.viewpoint.learning.results._json import _num

__all__ = ["CAE_GROUPS", "ReconstructionStats", "CAEMetrics", "MTRNNTraining"]


CAE_GROUPS: tuple[str, ...] = ("trained", "untrained_recording", "heldout_relation")
"""The CAE's image groups: its training images, the recordings it kept back, the held-out relations."""


@dataclass(frozen=True)
class ReconstructionStats:
    """Eq. 2 (pixels in [−1, 1]) over one group of images: ``mean`` over images, ``worst_image``,
    ``worst_cycle`` the largest per-cycle mean, ``n_images``, and ``mean_image_baseline`` the error
    of predicting every image by the mean training image."""

    mean: float
    worst_image: float
    worst_cycle: float
    n_images: int
    mean_image_baseline: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ReconstructionStats:
        return cls(
            _num(d["mean"]),
            _num(d["worst_image"]),
            _num(d["worst_cycle"]),
            int(d["n_images"]),
            _num(d["mean_image_baseline"]),
        )


@dataclass(frozen=True)
class CAEMetrics:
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

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            k: getattr(self, k)
            for k in (
                "n_updates",
                "train_seconds",
                "train_images_per_s",
                "lr",
                "lr_note",
                "final_train_mse",
                "frame_stride",
            )
        }
        d.update({name: g.to_dict() for name, g in self.groups.items()})
        d["encode_images_per_s"] = self.encode_images_per_s
        d["train_precision"] = self.train_precision
        d["data_wait_fraction"] = self.data_wait_fraction
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> CAEMetrics:
        return cls(
            n_updates=int(d["n_updates"]),
            train_seconds=float(d["train_seconds"]),
            train_images_per_s=float(d["train_images_per_s"]),
            lr=d["lr"],
            lr_note=str(d["lr_note"]),
            final_train_mse=d["final_train_mse"],
            frame_stride=int(d["frame_stride"]),
            groups={g: ReconstructionStats.from_dict(d[g]) for g in CAE_GROUPS if g in d},
            encode_images_per_s=float(d["encode_images_per_s"]),
            train_precision=d.get("train_precision"),
            data_wait_fraction=d.get("data_wait_fraction"),
        )


@dataclass(frozen=True)
class MTRNNTraining:
    """``mtrnn.done``: ``n_updates`` in all, the seconds of the last training session and per
    update, and the ``final_loss`` (eq. 5–6)."""

    n_updates: int
    seconds_this_session: float
    seconds_per_update: float
    final_loss: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> MTRNNTraining:
        return cls(
            int(d["n_updates"]), float(d["seconds_this_session"]), float(d["seconds_per_update"]), _num(d["final_loss"])
        )
