"""Paper 2's datasets in formats other tools read (:mod:`devdraw.formats`): eipl's folder layout
and one HDF5 file, with a train/test split by recording.

The split holds out the last ``test_recordings`` recordings of every combination (eipl's
tutorials hold out whole recordings the same way); which combinations paper 2's MTRNN trains on
(its Table 2) is a matter of the experiment, not of the data, and stays in the labels: each
recording's object, action, positional relation and recording number travel with it.

Streams, per recording of T steps: ``images`` (T, 120, 160, 3) uint8 RGB from the robot's head,
``joints`` (T, 10) float32 radians in ``robot.JOINT_NAMES`` order (``joint_limits`` (10, 2) the
limits), ``object_positions`` (T, 3)
float32 metres in the robot's torso frame, ``object_pixels`` (T, 2) float32 pixels,
``grasped`` (T,) int8 (0 free, 1 the demonstrator's, 2 the robot's).
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from devdraw import formats
from devdraw.errors import ConfigError
from devdraw.io import PathLike
from devdraw.viewpoint.world.dataset import ViewpointDataset

__all__ = ["split_by_recording", "export_dataset"]


def split_by_recording(labels: list[dict], test_recordings: int = 1) -> np.ndarray:
    """(N,) int8: 1 for the last ``test_recordings`` recordings of each (object, action,
    position), 0 for the others."""
    k = int(test_recordings)
    if k < 0:
        raise ConfigError(f"test_recordings must be >= 0, got {test_recordings}")
    groups: dict[tuple, list[int]] = defaultdict(list)
    for i, lab in enumerate(labels):
        groups[(lab["object"], lab["action"], float(lab["position"]))].append(i)
    split = np.zeros(len(labels), dtype=np.int8)
    for rows in groups.values():
        if k >= len(rows):
            raise ConfigError(f"test_recordings={k} leaves no training recording of a combination with {len(rows)}")
        ordered = sorted(rows, key=lambda i: int(labels[i]["recording"]))
        split[ordered[len(ordered) - k :]] = 1
    return split


def export_dataset(
    ds: ViewpointDataset, out: PathLike, format: str, *, test_recordings: int = 1, overwrite: bool = False
) -> Path:
    """Writes ``ds`` at ``out`` as ``format`` (``"eipl"``: a folder; ``"hdf5"``: one file)."""
    if format not in ("eipl", "hdf5"):
        raise ConfigError(f"format must be 'eipl' or 'hdf5' here, got {format!r}")
    split = split_by_recording(ds.labels, test_recordings)
    streams = dict(ds.arrays)
    meta = {
        "source": "devdraw.viewpoint.dataset",
        "seed": ds.seed,
        "world": ds.config.world,
        **{k: ds.manifest[k] for k in ("config", "joint_names", "joint_limits", "phases", "phase_steps")},
        "units": {
            "images": "uint8 RGB",
            "joints": "rad",
            "object_positions": "m, robot torso frame",
            "object_pixels": "px (u, v)",
            "grasped": "0 free, 1 demonstrator, 2 robot",
        },
        "test_recordings": int(test_recordings),
    }
    if format == "eipl":
        return formats.write_eipl(out, streams, split, labels=ds.labels, meta=meta, overwrite=overwrite)
    return formats.write_hdf5(out, streams, split, labels=ds.labels, attrs=meta, overwrite=overwrite)
