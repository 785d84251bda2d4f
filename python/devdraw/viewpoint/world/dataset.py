"""Paper 2's training data: 2 objects x 2 actions x 5 positional relations x 5 recordings = 100
imitative interaction cycles of 440 steps, each step 10 joint angles and a 120x160 RGB image.

On disk (format ``devdraw.viewpoint.dataset``, version 1) a dataset is a folder::

    manifest.json        format, version, seed, cycle config, joint names and limits, phases,
                         the instances' labels, and each array's file, dtype and shape
    images.npy           uint8 (N, T, 120, 160, 3) RGB
    joints.npy           float32 (N, T, 10) radians, in JOINT_NAMES order
    object_positions.npy float32 (N, T, 3) the toy's centre in the robot's torso frame, metres
    object_pixels.npy    float32 (N, T, 2) where the toy's centroid appears (u, v), pixels
    grasped.npy          int8 (N, T) 0 free, 1 held by the demonstrator, 2 by the robot

The folder is built under a temporary name and renamed into place when complete, so a dataset
either exists whole or not at all. Arrays open memory-mapped: 44,000 images are 2.5 GB as
uint8 and are read only when touched. Scaling to [-1, 1] (joints by their limits, pixels from
[0, 255]) happens on access, in float32.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from tqdm import tqdm

from devdraw import __version__, nao, pool
from devdraw._checks import integer
from devdraw.errors import ConfigError, FormatError, ShapeError
from devdraw.io import read_json, remove_stale_temporaries, replace_dir, temporary_dir, write_json
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.physics import CycleConfig, simulate_cycle
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import ACTIONS, PHASES, TRAINED_POSITIONS

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "scale_images",
    "unscale_images",
    "default_workers",
    "check_out_dir",
    "build_dataset",
    "ViewpointInstance",
    "ViewpointDataset",
]

FORMAT_NAME = "devdraw.viewpoint.dataset"
"""The format's name in a manifest (a name on disk, not a module path: it stays when modules move)."""
FORMAT_VERSION = 1
_MANIFEST = "manifest.json"
_ARRAYS = ("images", "joints", "object_positions", "object_pixels", "grasped")


def scale_images(images: np.ndarray) -> np.ndarray:
    """Pixels uint8 [0, 255] to float32 [-1, 1] (paper 2, section 3.2), any shape."""
    x = np.asarray(images)
    if x.dtype != np.uint8:
        raise ShapeError(f"images must be uint8, got {x.dtype}")
    return x.astype(np.float32) * np.float32(1.0 / 127.5) - np.float32(1.0)


def unscale_images(scaled: np.ndarray) -> np.ndarray:
    """Invert :func:`scale_images`: float [-1, 1] to uint8 [0, 255] (rounded, clipped)."""
    x = np.asarray(scaled, dtype=np.float32)
    return np.clip(np.rint((x + 1.0) * 127.5), 0, 255).astype(np.uint8)


# --- building -----------------------------------------------------------------------------------


def default_workers(n_tasks: int) -> int:
    """Processes worth starting for ``n_tasks`` recordings: the cores this process may use
    (:func:`devdraw.pool.default_workers`), at most one per recording, at least one."""
    return max(1, min(pool.default_workers(), int(n_tasks)))


def _instances(
    objects: Sequence[str], actions: Sequence[str], positions: Sequence[float], recordings: int
) -> list[dict[str, Any]]:
    return [
        {"object": o, "action": a, "position": float(p), "recording": r}
        for o in objects
        for a in actions
        for p in positions
        for r in range(recordings)
    ]


@dataclass(frozen=True)
class _Job:
    """One recording to simulate into slot ``index`` of the arrays in ``folder`` (sent to workers)."""

    folder: str
    index: int
    label: dict[str, Any]
    seed: int
    config: dict[str, Any]


def _write_instance(job: _Job) -> int:
    """Simulate one recording and write it into its slot of the arrays (runs in workers too)."""
    label = job.label
    cycle = simulate_cycle(
        label["object"],
        label["action"],
        label["position"],
        recording=label["recording"],
        seed=job.seed,
        config=CycleConfig.from_dict(job.config),
    )
    values = {
        "images": cycle.images,
        "joints": cycle.joints.astype(np.float32),
        "object_positions": cycle.object_positions.astype(np.float32),
        "object_pixels": cycle.object_pixels.astype(np.float32),
        "grasped": cycle.grasped.astype(np.int8),
    }
    for name, value in values.items():
        arr = np.load(os.path.join(job.folder, f"{name}.npy"), mmap_mode="r+")
        arr[job.index] = value
        arr.flush()
        del arr
    return job.index


def _is_dataset_folder(path: Path) -> bool:
    try:
        manifest = read_json(path / _MANIFEST)
    except (OSError, FormatError):
        return False
    return isinstance(manifest, dict) and manifest.get("format") == FORMAT_NAME


def check_out_dir(out_dir: str | os.PathLike[str], *, overwrite: bool) -> Path:
    """Where a new dataset may go: raises :class:`~devdraw.ConfigError` if ``out_dir`` holds
    something and ``overwrite`` is not set, or holds something other than a dataset."""
    out = Path(out_dir)
    if out.exists() and not overwrite and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(f"{out} exists; pass overwrite=True (--overwrite) to replace it")
    if out.exists() and overwrite and out.is_dir() and any(out.iterdir()) and not _is_dataset_folder(out):
        raise ConfigError(f"{out} is not a devdraw dataset; refusing to overwrite it")
    return out


def _combinations(
    objects: Sequence[str], actions: Sequence[str], positions: Sequence[float]
) -> tuple[list[str], list[str], list[float]]:
    """The canonical objects, actions and positions (degrees), each a non-empty list without repeats."""
    objs = [tasks.parse_object(o) for o in objects]
    acts = [tasks.parse_action(a) for a in actions]
    pos = [tasks.parse_position(p) for p in positions]
    for name, values in (("objects", objs), ("actions", acts), ("positions", pos)):
        if not values or len(set(values)) != len(values):
            raise ConfigError(f"{name} must be a non-empty list without repeats, got {values}")
    return objs, acts, pos


def _world_description(cfg: CycleConfig) -> dict[str, Any]:
    """What a reader of the arrays needs to know of the world: the cycle settings, the joints and
    their limits (radians), the phases."""
    return {
        "config": cfg.to_dict(),
        "joint_names": list(robot.JOINT_NAMES),
        "joint_limits": robot.joint_limits().tolist(),
        "phases": list(PHASES),
        "phase_steps": list(cfg.phase_steps),
    }


def _array_specs(n: int, t: int) -> dict[str, tuple[tuple[int, ...], str]]:
    """Each array's (shape, dtype) for ``n`` instances of ``t`` steps."""
    w, h = nao.CAMERA_RESOLUTION
    return {
        "images": ((n, t, int(h), int(w), 3), "uint8"),
        "joints": ((n, t, len(robot.JOINT_NAMES)), "float32"),
        "object_positions": ((n, t, 3), "float32"),
        "object_pixels": ((n, t, 2), "float32"),
        "grasped": ((n, t), "int8"),
    }


def _check_disk(out: Path, shapes: dict[str, tuple[tuple[int, ...], str]]) -> None:
    """A :class:`ConfigError` when the arrays of ``shapes`` would not fit on the disk of ``out``."""
    need = sum(int(np.prod(shape, dtype=object)) * np.dtype(dtype).itemsize for shape, dtype in shapes.values())
    where = out.absolute()
    while not where.exists():
        where = where.parent
    free = shutil.disk_usage(where).free
    if need > free:
        raise ConfigError(f"the dataset needs {need / 1e9:.3g} GB, more than the {free / 1e9:.3g} GB free at {where}")


def _simulate(jobs: list[_Job], workers: int, progress: bool) -> None:
    """Run every job, in ``workers`` processes (spawned: no state shared with this one) or here."""
    with tqdm(total=len(jobs), desc="dataset", unit="cycle", disable=not progress) as bar:
        if workers == 1:
            for job in jobs:
                _write_instance(job)
                bar.update(1)
        else:
            with pool.process_pool(workers) as workers_pool:
                for _ in workers_pool.map(_write_instance, jobs):
                    bar.update(1)


def build_dataset(
    out_dir: str | os.PathLike[str],
    *,
    seed: int = 0,
    recordings: int = 5,
    positions: Sequence[float] = TRAINED_POSITIONS,
    objects: Sequence[str] = OBJECTS,
    actions: Sequence[str] = ACTIONS,
    config: CycleConfig | None = None,
    quick: bool = False,
    workers: int = 1,
    overwrite: bool = False,
    progress: bool = True,
) -> ViewpointDataset:
    """Simulate and save the dataset: every (object, action, position) x ``recordings`` cycles.

    ``positions`` in degrees; ``config`` the cycle settings (default: the paper's 440 steps);
    ``quick`` uses :meth:`CycleConfig.quick` (110 steps) for tests; ``workers`` processes
    simulate in parallel (1: in this process; more are spawned, so a script that asks for them
    needs the ``if __name__ == "__main__":`` guard; ``devdraw dataset`` takes
    :func:`default_workers`). The result does not depend on ``workers``: every recording has its
    own seed, :func:`~devdraw.viewpoint.world.physics.cycle_seed`;
    an existing dataset at ``out_dir`` is replaced only with ``overwrite``. Everything is checked
    before any simulation. Shows a tqdm bar when ``progress``. Returns the loaded dataset.
    """
    if quick and config is not None:
        raise ConfigError("give either quick=True or a config, not both")
    cfg = CycleConfig.quick() if quick else (config if config is not None else CycleConfig())
    recordings = integer(recordings, "recordings", low=1)
    workers = integer(workers, "workers", low=1)
    seed = integer(seed, "seed")
    objs, acts, pos = _combinations(objects, actions, positions)
    out = check_out_dir(out_dir, overwrite=overwrite)
    shapes = _array_specs(len(objs) * len(acts) * len(pos) * recordings, cfg.total_steps)
    _check_disk(out, shapes)

    labels = _instances(objs, acts, pos, recordings)
    remove_stale_temporaries(out.parent)
    tmp = temporary_dir(out)
    try:
        for name, (shape, dtype) in shapes.items():
            arr = np.lib.format.open_memmap(tmp / f"{name}.npy", mode="w+", dtype=dtype, shape=shape)
            del arr
        jobs = [_Job(str(tmp), i, lab, int(seed), cfg.to_dict()) for i, lab in enumerate(labels)]
        started = time.perf_counter()
        _simulate(jobs, int(workers), progress)
        manifest = {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "devdraw_version": __version__,
            "seed": int(seed),
            "recordings": int(recordings),
            "objects": objs,
            "actions": acts,
            "positions": pos,
            **_world_description(cfg),
            "instances": labels,
            "arrays": {k: {"file": f"{k}.npy", "dtype": d, "shape": list(s)} for k, (s, d) in shapes.items()},
            "build_seconds": round(time.perf_counter() - started, 3),
        }
        write_json(tmp / _MANIFEST, manifest, indent=1)
        replace_dir(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ViewpointDataset.load(out)


# --- loading ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ViewpointInstance:
    """One recorded cycle of T steps.

    ``images`` (T, 120, 160, 3) uint8 RGB, memory-mapped; ``joint_angles`` (T, 10) float32
    radians (JOINT_NAMES order); ``phases`` (T,) int8 index into ``PHASES``; ``object_positions``
    (T, 3) float32 metres; ``object_pixels`` (T, 2) float32 pixels; ``grasped`` (T,) int8; and
    the labels ``object``, ``action``, ``position`` (degrees), ``recording``.
    """

    object: str
    action: str
    position: float
    recording: int
    images: np.ndarray
    joint_angles: np.ndarray
    phases: np.ndarray
    object_positions: np.ndarray
    object_pixels: np.ndarray
    grasped: np.ndarray

    @property
    def joints(self) -> np.ndarray:
        """Joint angles scaled to [-1, 1] by their limits, (T, 10) float32."""
        return robot.scale_joints(self.joint_angles)

    def scaled_images(self) -> np.ndarray:
        """Images scaled to [-1, 1], (T, 120, 160, 3) float32 (reads them from disk)."""
        return scale_images(self.images)

    @property
    def phase_names(self) -> list[str]:
        """The phase of each step by name, (T,)."""
        return [PHASES[i] for i in self.phases]

    @property
    def labels(self) -> dict[str, Any]:
        """The instance's labels: object, action, position (degrees), recording."""
        return {"object": self.object, "action": self.action, "position": self.position, "recording": self.recording}


def _read_manifest(folder: Path) -> dict[str, Any]:
    try:
        manifest = read_json(folder / _MANIFEST)
    except FileNotFoundError as exc:
        raise FormatError(f"{folder} holds no {_MANIFEST}: not a devdraw dataset") from exc
    except OSError as exc:
        raise FormatError(f"cannot read {folder / _MANIFEST}: {exc}") from exc
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT_NAME:
        raise FormatError(f"{folder} is not a {FORMAT_NAME} folder")
    if manifest.get("version") != FORMAT_VERSION:
        raise FormatError(
            f"{folder} has format version {manifest.get('version')}; this devdraw reads version {FORMAT_VERSION}"
        )
    return manifest


def _open_array(folder: Path, spec: dict[str, Any]) -> np.ndarray:
    """One array of the folder, memory-mapped read-only, checked against its ``spec`` in the manifest."""
    name = spec["file"]
    if not isinstance(name, str) or Path(name).name != name or name in ("", ".", ".."):
        raise FormatError(f"the manifest names {name!r} as an array file: expected a file name inside the folder")
    try:
        arr = np.load(folder / name, mmap_mode="r")
    except (OSError, ValueError, EOFError) as exc:
        raise FormatError(f"cannot open {folder / name}: {exc}") from exc
    if list(arr.shape) != list(spec["shape"]) or str(arr.dtype) != spec["dtype"]:
        raise FormatError(
            f"{spec['file']} is {arr.dtype}{list(arr.shape)}, the manifest says {spec['dtype']}{spec['shape']}"
        )
    return arr


class ViewpointDataset:
    """A saved dataset, opened lazily (see the module docstring for the format).

    ``len(ds)`` instances; ``ds[i]`` a :class:`ViewpointInstance`; ``ds.images`` (N, T, 120,
    160, 3) uint8 and ``ds.joint_angles`` (N, T, 10) float32 radians, both memory-mapped;
    ``ds.phases`` (T,) int8; ``ds.labels`` a list of dicts.
    """

    def __init__(self, path: Path, manifest: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        self.path = path
        self.manifest = manifest
        self._arrays = arrays
        self.config = CycleConfig.from_dict(manifest["config"])
        self.seed = int(manifest["seed"])
        self.labels: list[dict[str, Any]] = [dict(x) for x in manifest["instances"]]
        self.phases = np.repeat(np.arange(len(PHASES), dtype=np.int8), manifest["phase_steps"])
        self.phases.setflags(write=False)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ViewpointDataset:
        """Open a dataset folder; raises :class:`~devdraw.FormatError` if it is not one this
        devdraw can read."""
        folder = Path(path)
        manifest = _read_manifest(folder)
        try:
            arrays = {name: _open_array(folder, manifest["arrays"][name]) for name in _ARRAYS}
            if len(manifest["instances"]) != arrays["images"].shape[0]:
                raise FormatError("the manifest's instances do not match the arrays")
            if sum(manifest["phase_steps"]) != arrays["images"].shape[1]:
                raise FormatError(
                    f"the manifest's phase_steps {manifest['phase_steps']} do not add up to the arrays' "
                    f"{arrays['images'].shape[1]} steps"
                )
            return cls(folder, manifest, arrays)
        except FormatError:
            raise  # already says what is wrong
        except (KeyError, TypeError, ValueError) as exc:
            raise FormatError(f"{folder / _MANIFEST} is incomplete or malformed ({type(exc).__name__}: {exc})") from exc

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, index: int) -> ViewpointInstance:
        i = int(index)
        if not -len(self) <= i < len(self):
            raise IndexError(f"instance {index} out of range for {len(self)} instances")
        i %= len(self)
        lab = self.labels[i]
        a = self._arrays
        return ViewpointInstance(
            object=lab["object"],
            action=lab["action"],
            position=float(lab["position"]),
            recording=int(lab["recording"]),
            images=a["images"][i],
            joint_angles=a["joints"][i],
            phases=self.phases,
            object_positions=a["object_positions"][i],
            object_pixels=a["object_pixels"][i],
            grasped=a["grasped"][i],
        )

    def __iter__(self) -> Iterator[ViewpointInstance]:
        for i in range(len(self)):
            yield self[i]

    @property
    def arrays(self) -> Mapping[str, np.ndarray]:
        """Every array by name (``images``, ``joints``, ``object_positions``, ``object_pixels``,
        ``grasped``; the module's docstring gives shapes and units), memory-mapped read-only."""
        return MappingProxyType(self._arrays)

    @property
    def images(self) -> np.ndarray:
        """All images, (N, T, 120, 160, 3) uint8, memory-mapped (read-only)."""
        return self._arrays["images"]

    @property
    def joint_angles(self) -> np.ndarray:
        """All joint angles, (N, T, 10) float32 radians, memory-mapped (read-only)."""
        return self._arrays["joints"]

    def joints(self, *, scaled: bool = True) -> np.ndarray:
        """All joints (N, T, 10) float32: scaled to [-1, 1] by their limits, or radians."""
        return robot.scale_joints(self.joint_angles) if scaled else np.array(self.joint_angles)

    def select(
        self,
        *,
        object: str | None = None,
        action: str | None = None,
        position: float | None = None,
        recording: int | None = None,
    ) -> list[int]:
        """Indices of the instances with the given labels (None matches anything)."""
        obj = tasks.parse_object(object) if object is not None else None
        act = tasks.parse_action(action) if action is not None else None
        pos = tasks.parse_position(position) if position is not None else None
        return [
            i
            for i, lab in enumerate(self.labels)
            if (obj is None or lab["object"] == obj)
            and (act is None or lab["action"] == act)
            and (pos is None or abs(lab["position"] - pos) < 1e-9)
            and (recording is None or lab["recording"] == recording)
        ]

    def iter_images(
        self,
        batch_size: int = 200,
        *,
        scaled: bool = True,
        shuffle: bool = False,
        seed: int = 0,
        instances: Sequence[int] | None = None,
    ) -> Iterator[np.ndarray]:
        """Yield the frames of the given instances (all by default) in batches (B, 120, 160, 3):
        float32 in [-1, 1] when ``scaled``, else uint8; shuffled with ``seed`` when ``shuffle``.
        Only one batch is in memory at a time."""
        if int(batch_size) < 1:
            raise ConfigError(f"batch_size must be >= 1, got {batch_size}")
        inst = np.arange(len(self)) if instances is None else np.asarray(instances, dtype=np.int64)
        t = len(self.phases)
        flat = (inst[:, None] * t + np.arange(t)[None, :]).reshape(-1)
        if shuffle:
            flat = np.random.default_rng(seed).permutation(flat)
        frames = self.images.reshape(-1, *self.images.shape[2:])
        for start in range(0, len(flat), int(batch_size)):
            idx = flat[start : start + int(batch_size)]
            order = np.argsort(idx, kind="stable")  # read the file forwards
            batch = np.empty((len(idx), *frames.shape[1:]), dtype=np.uint8)
            batch[order] = frames[idx[order]]
            yield scale_images(batch) if scaled else batch

    def nbytes_on_disk(self) -> int:
        """Size of the dataset folder, bytes."""
        return sum(f.stat().st_size for f in self.path.iterdir() if f.is_file())

    def __repr__(self) -> str:
        return f"ViewpointDataset({str(self.path)!r}, {len(self)} instances x {len(self.phases)} steps)"
