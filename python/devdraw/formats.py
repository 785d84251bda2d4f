"""Recordings written in formats other tools read: eipl's folder layout and HDF5.

- **eipl** (the layout of eipl's tutorials, Ogata Laboratory): a folder with ``joint_bounds.npy``
  ((2, D) float32: each joint's minimum and maximum over every split, what eipl's ``calc_minmax``
  gives), and one sub-folder per split (``train/``, ``test/``) holding one ``.npy`` per stream
  (``images.npy`` (N, T, H, W, C) uint8, ``joints.npy`` (N, T, D) float32, ...). eipl's tutorials
  load it as ``np.load(f"{root}/train/joints.npy")`` and scale with
  ``eipl.utils.normalization(joints, joint_bounds, (vmin, vmax))``. devdraw adds
  ``labels.json`` (each split's per-recording labels, the streams' units, and what else the
  source knows), which eipl ignores.
- **HDF5** (h5py, the ``formats`` extra): one file, one dataset per stream over every recording,
  a ``labels`` group with one dataset per label, ``split`` (0 train, 1 test), and attributes.

Both are written under a temporary name and moved into place when complete.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from devdraw.errors import ConfigError, ShapeError
from devdraw.io import PathLike, replace_dir, temporary_dir, write_json

__all__ = ["FORMATS", "joint_bounds", "write_eipl", "write_hdf5"]

FORMATS: tuple[str, ...] = ("devdraw", "eipl", "hdf5")
"""What ``devdraw dataset --format`` writes: devdraw's own folder, eipl's layout, one HDF5 file."""

SPLITS: tuple[str, ...] = ("train", "test")


def joint_bounds(joints: np.ndarray) -> np.ndarray:
    """(2, D) float32: each of the last axis's minimum and maximum over all other axes (NaN
    ignored), eipl's ``calc_minmax``."""
    flat = np.asarray(joints, dtype=np.float64).reshape(-1, np.shape(joints)[-1])
    return np.stack([np.nanmin(flat, axis=0), np.nanmax(flat, axis=0)]).astype(np.float32)


def _checked(
    out: PathLike, streams: Mapping[str, np.ndarray], split: np.ndarray, labels: list[Any], overwrite: bool
) -> Path:
    """The target path, after checking that every stream, ``split`` and ``labels`` have one row per
    recording, ``split`` holds 0/1, and ``out`` is free (or ``overwrite``)."""
    n = len(split)
    for name, a in streams.items():
        if np.shape(a)[:1] != (n,):
            raise ShapeError(f"stream {name!r} has shape {np.shape(a)}: expected {n} recordings first")
    if not np.isin(split, (0, 1)).all():
        raise ConfigError("split must hold 0 (train) or 1 (test) per recording")
    if len(labels) != n:
        raise ShapeError(f"{len(labels)} labels for {n} recordings")
    target = Path(out)
    if target.exists() and not overwrite:
        raise ConfigError(f"{target} exists (pass overwrite=True to replace it)")
    return target


def write_eipl(
    out: PathLike,
    streams: Mapping[str, np.ndarray],
    split: np.ndarray,
    *,
    labels: list[dict[str, Any]],
    meta: Mapping[str, Any],
    bounds_of: str = "joints",
    overwrite: bool = False,
) -> Path:
    """eipl's layout at ``out``: ``streams`` (name → (N, ...) array, written ``{split}/{name}.npy``
    row by row so a memory-mapped source is never whole in memory), ``split`` (N,) 0/1,
    ``labels`` one dict per recording, ``meta`` into ``labels.json``, ``joint_bounds.npy`` from
    the stream ``bounds_of``."""
    split = np.asarray(split)
    target = _checked(out, streams, split, labels, overwrite)
    tmp = temporary_dir(target)
    try:
        np.save(tmp / "joint_bounds.npy", joint_bounds(streams[bounds_of]))
        index: dict[str, Any] = {"format": "eipl", "meta": dict(meta), "splits": {}}
        for code, name in enumerate(SPLITS):
            rows = np.flatnonzero(split == code)
            (tmp / name).mkdir()
            for stream, a in streams.items():
                dst = np.lib.format.open_memmap(
                    tmp / name / f"{stream}.npy", mode="w+", dtype=a.dtype, shape=(len(rows), *a.shape[1:])
                )
                for k, i in enumerate(rows):
                    dst[k] = a[i]
                dst.flush()
                del dst
            index["splits"][name] = [labels[i] for i in rows]
        write_json(tmp / "labels.json", index, indent=1)
        replace_dir(tmp, target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)  # gone already when it was moved into place
    return target


def write_hdf5(
    out: PathLike,
    streams: Mapping[str, np.ndarray],
    split: np.ndarray,
    *,
    labels: list[dict[str, Any]],
    attrs: Mapping[str, Any],
    overwrite: bool = False,
) -> Path:
    """One HDF5 file at ``out``: a dataset per stream (images chunked one frame a chunk), the
    group ``labels`` (one dataset per label key: strings as UTF-8, numbers as they are),
    ``split`` (N,) int8 and ``attrs`` (numbers, strings, lists of them; others as JSON text)."""
    try:
        import h5py
    except ImportError as e:
        raise ConfigError("HDF5 needs h5py: pip install 'devdraw[formats]'") from e
    import json

    split = np.asarray(split, dtype=np.int8)
    target = _checked(out, streams, split, labels, overwrite)
    tmp = target.with_name(f".{target.name}.tmp-{os.getpid()}")
    try:
        with h5py.File(tmp, "w") as f:
            for name, a in streams.items():
                chunks = (1, 1, *a.shape[2:]) if a.ndim >= 4 else None
                d = f.create_dataset(name, shape=a.shape, dtype=a.dtype, chunks=chunks)
                for i in range(len(split)):
                    d[i] = a[i]
            f.create_dataset("split", data=split)
            g = f.create_group("labels")
            for key in labels[0] if labels else ():
                values = [lab[key] for lab in labels]
                if all(isinstance(v, str) for v in values):
                    g.create_dataset(key, data=np.array(values, dtype=h5py.string_dtype()))
                else:
                    g.create_dataset(key, data=np.asarray(values))
            for key, v in attrs.items():
                simple = isinstance(v, (int, float, str)) or (
                    isinstance(v, (list, tuple)) and all(isinstance(x, (int, float, str)) for x in v)
                )
                f.attrs[key] = v if simple else json.dumps(v)
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return target
