"""Paper 2 end to end: world → dataset → CAE → features → sequences → MTRNN → evaluation → figures.

:class:`ViewpointExperiment` runs the stages into a run folder; each stage writes its output
atomically and is skipped when that output already exists (training stages resume from their
checkpoints), so an interrupted run picks up where it stopped::

    run/
      config.json                 the settings (a different config in the same folder is refused)
      dataset/  dataset_heldout/  the recordings (trained relations; 135°, 165°, 195°, 225°)
      cae.pt                      the CAE, its optimiser and sampler (checkpoint → resume)
      features.npz  cae.json      the 10 features of every frame; reconstruction errors
      sequences.npz               training and test sequences (4 cycles joined by holds)
      mtrnn.npz                   the MTRNN (checkpoint → resume)
      evaluation.json  states.npz prediction errors, imitation, internal states
      imitation.csv  prediction.csv
      figures/*.png               Figs. 4–11 of the paper, learning curves, imitation
      summary.json  timings.json  the paper's numbers beside devdraw's; wall time per stage

Profiles: :meth:`ViewpointConfig.full` is the paper (440-step cycles, 5 recordings, CAE 7,500
updates of 200 images, MTRNN 100 sequences and 10,000 updates; about 4 h on two idle cores);
:meth:`ViewpointConfig.quick` is a small version that runs in 3–6 minutes on two cores (110-step
cycles, 2 recordings, 160 CAE updates of 40 images, 24 sequences, 2,000 MTRNN updates) through the
same code.

The imitation test starts each unseen cycle from the mean of the trained initial states, feeds
every channel for ``observe`` (the demonstration and the hand-over by default) and then lets the
network generate everything — joints and visual features — closed loop.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from devdraw.errors import ConfigError
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.world.dataset import ViewpointDataset, build_dataset
from devdraw.viewpoint.learning.training import (
    CAESettings,
    MTRNNSettings,
    cae_split,
    extract_features,
    sensorimotor_frames,
    train_cae,
    train_mtrnn,
)
from devdraw.viewpoint.learning.sequences import SequenceSet, build_sequences, combination_key, is_trained
from devdraw.viewpoint.world.tasks import HELD_OUT_POSITIONS, TRAINED_POSITIONS
from devdraw.viewpoint.world.physics import CycleConfig

__all__ = ["PAPER", "STAGES", "ViewpointConfig", "ViewpointExperiment", "format_table"]

PAPER: dict[str, float] = {
    "cae_mse_trained": 0.0141,
    "cae_mse_untrained": 0.0150,
    "mtrnn_mse_trained": 0.00140,
    "mtrnn_mse_untrained": 0.00164,
}
"""Paper 2's reported numbers (section 4): CAE reconstruction MSE, trained images at most /
untrained images at worst; MTRNN prediction MSE, trained sequences / sequences with untrained
combinations, at worst."""

STAGES: tuple[str, ...] = ("dataset", "cae", "features", "sequences", "mtrnn", "evaluation", "figures")
"""The stages in order; redoing one redoes those after it."""

_RUNTIME_KEYS = ("device", "n_threads", "workers")  # may change between invocations of one run


@dataclass(frozen=True)
class ViewpointConfig:
    """Everything a run depends on.

    ``cycle``: the world's cycle (phase lengths, noise); ``recordings`` per (object, action,
    relation) at the trained ``positions`` (degrees; default all five), ``heldout_recordings`` at
    the ``heldout_positions`` (default 135°, 165°, 195°, 225°); ``cae``,
    ``mtrnn``: training settings; ``n_sequences`` training sequences of ``tasks_per_sequence``
    cycles joined by holds of ``hold`` steps, and ``n_test_sequences`` per test split;
    ``observe``: the imitation test observes every channel through the end of this phase
    (``"demonstration"`` or ``"pass_to_robot"``) and generates the rest closed loop;
    ``feature_stride``: every how many frames the CAE's reconstruction error is measured;
    ``device`` for the CAE (``"cpu"`` | ``"cuda"``); ``n_threads`` for torch and the MTRNN;
    ``workers`` processes building the datasets.
    """

    profile: str = "full"
    seed: int = 0
    cycle: CycleConfig = field(default_factory=CycleConfig)
    recordings: int = 5
    positions: tuple[float, ...] = TRAINED_POSITIONS
    heldout_recordings: int = 2
    heldout_positions: tuple[float, ...] = HELD_OUT_POSITIONS
    cae: CAESettings = field(default_factory=CAESettings)
    mtrnn: MTRNNSettings = field(default_factory=MTRNNSettings)
    n_sequences: int = 100
    n_test_sequences: int = 20
    tasks_per_sequence: int = 4
    hold: tuple[int, int] = (5, 30)
    observe: str = "pass_to_robot"
    feature_stride: int = 4
    device: str = "cpu"
    n_threads: int = 2
    workers: int = 1

    def __post_init__(self) -> None:
        if self.profile not in ("quick", "full", "custom"):
            raise ConfigError(f"profile must be 'quick', 'full' or 'custom', got {self.profile!r}")
        if self.observe not in ("demonstration", "pass_to_robot"):
            raise ConfigError(f"observe must be 'demonstration' or 'pass_to_robot', got {self.observe!r}")
        for name in ("recordings", "heldout_recordings", "n_sequences", "n_test_sequences", "tasks_per_sequence",
                     "feature_stride", "n_threads", "workers"):  # fmt: skip
            if int(getattr(self, name)) < 1:
                raise ConfigError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.device not in ("cpu", "cuda"):
            raise ConfigError(f"device must be 'cpu' or 'cuda', got {self.device!r}")
        object.__setattr__(self, "hold", tuple(int(h) for h in self.hold))
        object.__setattr__(self, "heldout_positions", tuple(float(p) for p in self.heldout_positions))
        object.__setattr__(self, "positions", tuple(float(p) for p in self.positions))
        if not self.positions or not set(self.positions) <= set(TRAINED_POSITIONS):
            raise ConfigError(f"positions must be some of the trained relations {TRAINED_POSITIONS}, got {self.positions}")
        if not self.heldout_positions or set(self.heldout_positions) & set(TRAINED_POSITIONS):
            raise ConfigError(f"heldout_positions must be a non-empty set of untrained relations, got {self.heldout_positions}")

    @classmethod
    def full(cls, **overrides: Any) -> ViewpointConfig:
        """The paper's sizes (section 3)."""
        return replace(cls(), **overrides)

    @classmethod
    def quick(cls, **overrides: Any) -> ViewpointConfig:
        """Minutes on two cores: 110-step cycles (the same motions 4× faster), 2 recordings, CAE
        160 updates of 40 images, MTRNN 24 sequences × 2,000 updates; the same code paths."""
        base = cls(
            profile="quick",
            cycle=CycleConfig.quick(),
            recordings=2,
            heldout_recordings=1,
            cae=CAESettings(n_updates=160, batch_size=40, window=10, checkpoint_every=40),
            mtrnn=MTRNNSettings(n_updates=2000, checkpoint_every=250),
            n_sequences=24,
            n_test_sequences=12,
            feature_stride=2,
        )
        return replace(base, **overrides)

    @property
    def observe_steps(self) -> int:
        """Steps of a cycle the imitation test observes."""
        ps = self.cycle.phase_steps
        return ps[0] if self.observe == "demonstration" else ps[0] + ps[1]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["cycle"] = self.cycle.to_dict()
        d["cae"] = self.cae.to_dict()
        d["mtrnn"] = self.mtrnn.to_dict()
        d["hold"] = list(self.hold)
        d["heldout_positions"] = list(self.heldout_positions)
        d["positions"] = list(self.positions)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ViewpointConfig:
        d = dict(d)
        d["cycle"] = CycleConfig.from_dict(d["cycle"])
        d["cae"] = CAESettings(**{**d["cae"], "betas": tuple(d["cae"]["betas"])})
        d["mtrnn"] = MTRNNSettings(**{**d["mtrnn"], "betas": tuple(d["mtrnn"]["betas"])})
        d["hold"] = tuple(d["hold"])
        d["heldout_positions"] = tuple(d["heldout_positions"])
        d["positions"] = tuple(d["positions"])
        return cls(**d)


# --- small file helpers ---------------------------------------------------------------------------


def _atomic_write(path: Path, write: Callable[[Any], None], mode: str = "w") -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def _write_json(path: Path, obj: Any) -> None:
    _atomic_write(path, lambda f: json.dump(_jsonable(obj), f, indent=1))


def _read_json(path: Path) -> Any:
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def _save_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    _atomic_write(path, lambda f: np.savez(f, **arrays), mode="wb")


def _stats(v: np.ndarray) -> dict[str, float]:
    a = np.asarray(v, dtype=np.float64)
    return {"mean": float(a.mean()), "worst": float(a.max()), "best": float(a.min()), "n": int(a.size)}


# --- the experiment -------------------------------------------------------------------------------


class ViewpointExperiment:
    """One run of paper 2 into the folder ``out`` (see the module docstring).

    ``run(redo=(), progress=True, log=print)`` runs every stage, skipping those whose output
    exists (``redo`` names stages to recompute, with everything after them) and returns the
    summary dict. Each stage is also a method (``dataset()``, ``cae()``, …).
    """

    def __init__(self, config: ViewpointConfig, out: str | os.PathLike[str], *, progress: bool = True,
                 log: Callable[[str], object] | None = print) -> None:  # fmt: skip
        self.config = config
        self.out = Path(out)
        self.progress = progress
        self.log = log or (lambda _s: None)
        self.timings: dict[str, float] = {}

    # --- bookkeeping ----------------------------------------------------------------------------

    def _check_config(self) -> None:
        path = self.out / "config.json"
        mine = self.config.to_dict()
        if path.exists():
            theirs = _read_json(path)
            a = {k: v for k, v in _jsonable(mine).items() if k not in _RUNTIME_KEYS}
            b = {k: v for k, v in theirs.items() if k not in _RUNTIME_KEYS}
            if a != b:
                diff = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
                raise ConfigError(f"{self.out} holds a run with other settings ({', '.join(diff)}); use another --out")
        _write_json(path, mine)

    def _timed(self, name: str, t0: float) -> None:
        self.timings[name] = self.timings.get(name, 0.0) + time.perf_counter() - t0

    def _stage_outputs(self, name: str) -> list[Path]:
        o = self.out
        return {
            "dataset": [o / "dataset", o / "dataset_heldout"],
            "cae": [o / "cae.done"],
            "features": [o / "features.npz", o / "cae.json"],
            "sequences": [o / "sequences.npz"],
            "mtrnn": [o / "mtrnn.done"],
            "evaluation": [o / "evaluation.json", o / "states.npz"],
            "figures": [o / "figures" / "done"],
        }[name]

    def done(self, name: str) -> bool:
        """Whether stage ``name``'s output exists."""
        return all(p.exists() for p in self._stage_outputs(name))

    def _forget(self, name: str) -> None:
        import shutil

        for p in self._stage_outputs(name):
            if p.is_dir():
                shutil.rmtree(p)
            elif p.exists():
                p.unlink()
        extra = {"cae": [self.out / "cae.pt"], "mtrnn": [self.out / "mtrnn.npz"]}.get(name, [])
        for p in extra:
            if p.exists():
                p.unlink()

    # --- stages ---------------------------------------------------------------------------------

    def dataset(self) -> tuple[ViewpointDataset, ViewpointDataset]:
        """The recordings at the trained relations and at the held-out ones."""
        c = self.config
        paths = (self.out / "dataset", self.out / "dataset_heldout")
        if all(p.exists() for p in paths):
            return ViewpointDataset.load(paths[0]), ViewpointDataset.load(paths[1])
        t0 = time.perf_counter()
        main = ViewpointDataset.load(paths[0]) if paths[0].exists() else build_dataset(
            paths[0], seed=c.seed, recordings=c.recordings, positions=c.positions, config=c.cycle,
            workers=c.workers, progress=self.progress)  # fmt: skip
        held = build_dataset(paths[1], seed=c.seed + 1, recordings=c.heldout_recordings, positions=c.heldout_positions,
                             config=c.cycle, workers=c.workers, progress=self.progress)  # fmt: skip
        self._timed("dataset", t0)
        self.log(f"dataset: {len(main)} + {len(held)} cycles of {len(main.phases)} steps")
        return main, held

    def cae(self) -> Any:
        """The trained CAE (resumes from ``cae.pt``)."""
        from devdraw.viewpoint.learning.cae import CAE

        c = self.config
        ckpt = self.out / "cae.pt"
        if self.done("cae"):
            return CAE.load(ckpt, device=c.device, n_threads=c.n_threads)
        main, _ = self.dataset()
        train, _ = cae_split(main)
        t0 = time.perf_counter()
        cae = train_cae(main, instances=train, settings=c.cae, seed=c.seed, device=c.device, n_threads=c.n_threads,
                        checkpoint=ckpt, progress=self.progress)  # fmt: skip
        self._timed("cae", t0)
        if cae.n_updates_ >= c.cae.n_updates:
            _write_json(self.out / "cae.done", {"n_updates": cae.n_updates_, "seconds": cae.seconds_})
        rate = c.cae.batch_size * len(cae.history_) / max(cae.seconds_, 1e-9)
        self.log(f"CAE: {cae.n_updates_} updates, final MSE {cae.mse_history_[-1]:.4f}, {rate:.1f} images/s")
        return cae

    def features(self) -> tuple[np.ndarray, np.ndarray]:
        """The features (N, T, 10) of both datasets; writes the CAE's reconstruction errors."""
        path = self.out / "features.npz"
        if self.done("features"):
            with np.load(path) as f:
                return f["main"], f["heldout"]
        main, held = self.dataset()
        cae = self.cae()
        t0 = time.perf_counter()
        f_main = extract_features(cae, main, progress=self.progress)
        f_held = extract_features(cae, held, progress=self.progress)
        n_frames = (len(main) + len(held)) * len(main.phases)
        seconds = time.perf_counter() - t0
        metrics = self._cae_metrics(cae, main, held)
        metrics["encode_images_per_s"] = n_frames / max(seconds, 1e-9)
        _write_json(self.out / "cae.json", metrics)
        _save_npz(path, {"main": f_main, "heldout": f_held})
        self._timed("features", t0)
        return f_main, f_held

    def _cae_metrics(self, cae: Any, main: ViewpointDataset, held: ViewpointDataset) -> dict[str, Any]:
        """Reconstruction MSE (eq. 2, pixels in [−1, 1]) of trained and untrained images, per image
        and per cycle, beside the mean-image predictor."""
        c = self.config
        train, untrained = cae_split(main)
        st = int(c.feature_stride)
        per_cycle: dict[str, list[float]] = {}
        per_image: dict[str, list[np.ndarray]] = {}
        mean_img = np.zeros(cae.config.image_shape)
        count = 0
        for i in train:
            frames = np.asarray(main.images[i, ::st], dtype=np.float64) / 127.5 - 1.0
            mean_img += frames.sum(axis=0)
            count += len(frames)
        mean_img /= max(count, 1)
        groups = {"trained": (main, train), "untrained_recording": (main, untrained),
                  "heldout_relation": (held, list(range(len(held))))}  # fmt: skip
        baseline: dict[str, float] = {}
        for name, (ds, idx) in groups.items():
            errs, base = [], []
            for i in idx:
                imgs = ds.images[i, ::st]
                e = cae.reconstruction_mse(imgs)
                errs.append(e)
                per_cycle.setdefault(name, []).append(float(e.mean()))
                base.append(np.mean((np.asarray(imgs, dtype=np.float64) / 127.5 - 1.0 - mean_img) ** 2, axis=(1, 2, 3)))
            if errs:
                per_image[name] = errs
                baseline[name] = float(np.concatenate(base).mean())
        out: dict[str, Any] = {
            "n_updates": cae.n_updates_,
            "train_seconds": cae.seconds_,
            "train_images_per_s": c.cae.batch_size * len(cae.history_) / max(cae.seconds_, 1e-9),
            "lr": c.cae.lr,
            "lr_note": ("the paper's alpha = 0.01 collapsed to the mean image (constant features) in our "
                        "tests; this run used the lr above") if c.cae.lr != 0.01 else "paper's alpha",  # fmt: skip
            "final_train_mse": float(cae.mse_history_[-1]) if len(cae.mse_history_) else None,
            "frame_stride": st,
        }
        for name, errs in per_image.items():
            allv = np.concatenate(errs)
            out[name] = {
                "mean": float(allv.mean()),
                "worst_image": float(allv.max()),
                "worst_cycle": float(max(per_cycle[name])),
                "n_images": int(allv.size),
                "mean_image_baseline": baseline[name],
            }
        # a few originals and reconstructions for Fig. 4
        pick = {"trained": (main, train[0]), "untrained": (main, untrained[0]) if untrained else (held, 0)}
        ex = {}
        for name, (ds, i) in pick.items():
            steps = np.linspace(0, len(ds.phases) - 1, 6).round().astype(int)
            imgs = np.asarray(ds.images[i, steps])
            ex[f"{name}_original"] = imgs
            ex[f"{name}_reconstruction"] = cae.reconstruct(imgs)
            ex[f"{name}_steps"] = steps
            ex[f"{name}_label"] = np.array(json.dumps(ds.labels[i]))
        _save_npz(self.out / "cae_examples.npz", ex)
        return out

    def sequences(self) -> dict[str, SequenceSet]:
        """Training sequences (trained combinations) and test sequences: new joins of trained
        combinations, joins with at least one untrained combination, joins of held-out relations."""
        path = self.out / "sequences.npz"
        names = ("train", "test_trained", "test_untrained", "test_heldout")
        if self.done("sequences"):
            with np.load(path) as f:
                d = {k: f[k] for k in f.files}
            return {n: SequenceSet.from_arrays(d, prefix=f"{n}/") for n in names}
        c = self.config
        main, held = self.dataset()
        f_main, f_held = self.features()
        t0 = time.perf_counter()
        x_main = sensorimotor_frames(main, f_main)
        x_held = sensorimotor_frames(held, f_held)
        kw = dict(tasks_per_sequence=c.tasks_per_sequence, hold=c.hold, phases=main.phases)
        sets = {
            "train": build_sequences(x_main, main.labels, n_sequences=c.n_sequences, split="trained", seed=c.seed, **kw),
            "test_trained": build_sequences(x_main, main.labels, n_sequences=c.n_test_sequences, split="trained", seed=c.seed + 101, **kw),
            "test_untrained": build_sequences(x_main, main.labels, n_sequences=c.n_test_sequences, split="mixed", seed=c.seed + 102, **kw),
            "test_heldout": build_sequences(x_held, held.labels, n_sequences=c.n_test_sequences, split="all", seed=c.seed + 103, **kw),
        }  # fmt: skip
        arrays = {}
        for n, s in sets.items():
            arrays.update({f"{n}/{k}": v for k, v in s.to_arrays().items()})
        _save_npz(path, arrays)
        self._timed("sequences", t0)
        return sets

    def mtrnn(self) -> Any:
        """The trained MTRNN (resumes from ``mtrnn.npz``)."""
        from devdraw.mtrnn import MTRNN

        c = self.config
        ckpt = self.out / "mtrnn.npz"
        if self.done("mtrnn"):
            return MTRNN.load(ckpt, n_threads=c.n_threads)
        seqs = self.sequences()["train"]
        t0 = time.perf_counter()
        before = 0
        if ckpt.exists():
            before = MTRNN.load(ckpt).n_updates_
        net = train_mtrnn(seqs, settings=c.mtrnn, seed=c.seed, n_threads=c.n_threads, checkpoint=ckpt, progress=self.progress)
        seconds = time.perf_counter() - t0
        self._timed("mtrnn", t0)
        done = net.n_updates_ - before
        info = {"n_updates": net.n_updates_, "seconds_this_session": seconds,
                "seconds_per_update": seconds / max(done, 1), "final_loss": float(net.history_[-1])}  # fmt: skip
        if net.n_updates_ >= c.mtrnn.n_updates:
            _write_json(self.out / "mtrnn.done", info)
        self.log(f"MTRNN: {net.n_updates_} updates, final loss {info['final_loss']:.5f}, {info['seconds_per_update']:.3f} s/update")
        return net

    # --- evaluation ---------------------------------------------------------------------------

    def evaluation(self) -> dict[str, Any]:
        """Prediction errors, imitation (decisions and world execution) and internal states."""
        path = self.out / "evaluation.json"
        if self.done("evaluation"):
            return _read_json(path)
        c = self.config
        main, held = self.dataset()
        f_main, f_held = self.features()
        seqs = self.sequences()
        net = self.mtrnn()
        t0 = time.perf_counter()
        r = float(c.mtrnn.closed_loop)
        ps = c.cycle.phase_steps
        nd, npass, ni, _ = ps

        # prediction errors (section 4.2)
        pred: dict[str, Any] = {}
        per_seq: dict[str, np.ndarray] = {}
        for name, s in seqs.items():
            e = E.prediction_errors(net, s, closed_loop=r, trained=(name == "train"))
            e1 = e if r == 1.0 else E.prediction_errors(net, s, closed_loop=1.0, trained=(name == "train"))
            per_seq[name] = e
            pred[name] = {**_stats(e), "one_step": _stats(e1), "hold_last_baseline": _stats(E.hold_last_errors(s))}

        # imitation of whole cycles
        x_main = sensorimotor_frames(main, f_main)
        x_held = sensorimotor_frames(held, f_held)
        frames = np.concatenate([x_main, x_held])
        labels = [dict(lab, dataset="main") for lab in main.labels] + [dict(lab, dataset="heldout") for lab in held.labels]
        cond = []
        for lab in labels:
            key = combination_key(lab)
            if lab["dataset"] == "heldout":
                cond.append("heldout_relation")
            else:
                cond.append("trained_combination" if is_trained(*key) else "untrained_combination")
        out = E.imitate(net, frames, ps, observe_steps=c.observe_steps, closed_loop=r)
        gen = np.asarray(out.outputs, dtype=np.float64)
        decision = E.classify_robot_action(gen, ps)
        recorded = E.classify_robot_action(frames, ps)
        s0 = nd + npass
        obj_pos = np.stack([inst.object_positions[s0] for ds in (main, held) for inst in ds])  # where the passing left the toy
        from devdraw.viewpoint.world import tasks

        rows = []
        for i, lab in enumerate(labels):
            closed = tasks.robot_plan(decision.objects[i], decision.actions[i], tuple(ps)).closed
            ex = E.execute_imitation(gen[i, s0 : s0 + ni + 1, E.ARM_COLUMNS], object=lab["object"], start=obj_pos[i],
                                     closed=closed, config=c.cycle)  # fmt: skip
            closed_true = tasks.robot_plan(lab["object"], lab["action"], tuple(ps)).closed
            ref = E.execute_imitation(frames[i, s0 : s0 + ni + 1, E.ARM_COLUMNS], object=lab["object"], start=obj_pos[i],
                                      closed=closed_true, config=c.cycle)  # fmt: skip
            err_imit = float(np.mean((gen[i, s0 : s0 + ni] - frames[i, s0 : s0 + ni]) ** 2))
            rows.append({
                "index": i, "dataset": lab["dataset"], "condition": cond[i], "object": lab["object"],
                "action": lab["action"], "position": lab["position"], "recording": lab["recording"],
                "decided_object": decision.objects[i], "decided_action": decision.actions[i],
                "action_correct": decision.actions[i] == lab["action"], "object_correct": decision.objects[i] == lab["object"],
                "recorded_action_correct": recorded.actions[i] == lab["action"],
                "recorded_object_correct": recorded.objects[i] == lab["object"],
                "imitation_mse": err_imit, "world_motion": ex.motion, "world_lift_m": ex.lift, "world_slide_m": ex.slide,
                "world_grasped": ex.grasped, "world_correct": ex.motion == lab["action"],
                "reference_motion": ref.motion, "reference_correct": ref.motion == lab["action"],
                "distances": decision.distances[i].tolist(),
            })  # fmt: skip
        imitation: dict[str, Any] = {"keys": [list(k) for k in decision.keys], "observe_steps": c.observe_steps,
                                     "chance": {"action": 0.5, "object": 0.5, "both": 0.25}}  # fmt: skip
        plans = E.designed_trajectories(ps)
        keys = list(plans)
        imitation["designed_separation"] = {
            f"{a[0]}/{a[1]} vs {b[0]}/{b[1]}": float(np.mean((plans[a][s0 : s0 + ni] - plans[b][s0 : s0 + ni]) ** 2))
            for i, a in enumerate(keys) for b in keys[i + 1 :]
        }  # fmt: skip
        for name in ("trained_combination", "untrained_combination", "heldout_relation"):
            sel = [row for row in rows if row["condition"] == name]
            if not sel:
                continue
            imitation[name] = {
                "n": len(sel),
                "action_accuracy": float(np.mean([row["action_correct"] for row in sel])),
                "object_accuracy": float(np.mean([row["object_correct"] for row in sel])),
                "both_accuracy": float(np.mean([row["action_correct"] and row["object_correct"] for row in sel])),
                "world_success": float(np.mean([row["world_correct"] for row in sel])),
                "reference_world_success": float(np.mean([row["reference_correct"] for row in sel])),
                "recorded_action_accuracy": float(np.mean([row["recorded_action_correct"] for row in sel])),
                "recorded_object_accuracy": float(np.mean([row["recorded_object_correct"] for row in sel])),
                "imitation_mse": float(np.mean([row["imitation_mse"] for row in sel])),
            }
            if name == "heldout_relation":
                imitation[name]["per_relation_action_accuracy"] = {
                    f"{p:g}": float(np.mean([row["action_correct"] for row in sel if row["position"] == p]))
                    for p in self.config.heldout_positions
                }

        # internal states (section 4.3), beside the same measures for an untrained network: a random
        # recurrent net driven by the same inputs also carries their information in its states
        pos = np.array([lab["position"] for lab in labels])
        act = np.array([lab["action"] for lab in labels], dtype=object)
        obj = np.array([lab["object"] for lab in labels], dtype=object)
        on_trained = np.array([lab["dataset"] == "main" for lab in labels])
        rel11 = 120.0 if 120.0 in c.positions else c.positions[0]
        traj_idx = []
        for a in sorted(set(act)):
            for o in sorted(set(obj)):
                hit = [i for i, lab in enumerate(labels) if lab["dataset"] == "main" and lab["position"] == rel11
                       and lab["action"] == a and lab["object"] == o]  # fmt: skip
                if hit:
                    traj_idx.append(hit[0])
        marks = {"demonstration_start": 0, "robot_start": s0, "pass_back_start": s0 + ni, "cycle_end": len(main.phases) - 1}
        snaps = E.context_snapshots(out, ps)
        states = _state_measures(out, snaps, frames, pos, act, obj, on_trained, traj_idx, marks, s0, c.seed)
        states["fig11_position"] = rel11
        from devdraw.viewpoint.learning.training import new_mtrnn

        control = new_mtrnn(frames.shape[2], 1, c.mtrnn, seed=c.seed + 7, n_threads=c.n_threads)
        out0 = E.imitate(control, frames, ps, observe_steps=c.observe_steps, closed_loop=r)
        states_untrained = _state_measures(out0, E.context_snapshots(out0, ps), frames, pos, act, obj, on_trained,
                                           traj_idx, marks, s0, c.seed)  # fmt: skip
        slow = np.asarray(out.slow, dtype=np.float64)

        # Fig. 6: the untrained [move-side, chick] observed from 150 degrees (first recording)
        fig6 = [i for i, lab in enumerate(labels) if lab["dataset"] == "main" and lab["object"] == "chick"
                and lab["action"] == "move-side" and lab["position"] == 150.0]  # fmt: skip
        i6 = fig6[0] if fig6 else 0
        one_step = net.forward(frames[i6 : i6 + 1], closed_loop=r, u0_fast=E.mean_initial_state(net, 1)[0],
                               u0_slow=E.mean_initial_state(net, 1)[1])  # fmt: skip
        _save_npz(self.out / "states.npz", {
            **{k: v for k, v in snaps.items()},
            "position": pos, "action": act.astype(str), "object": obj.astype(str), "on_trained_relations": on_trained,
            "trained_combination": np.array([c_ == "trained_combination" for c_ in cond]),
            "fig11_indices": np.array(traj_idx, dtype=np.int64), "fig11_position": np.array(rel11), "fig11_slow": slow[traj_idx],
            "fig11_marks": np.array([marks[k] for k in ("demonstration_start", "robot_start", "pass_back_start")]),
            "fig6_index": np.array(i6), "fig6_truth": frames[i6], "fig6_generated": gen[i6],
            "fig6_one_step": np.asarray(one_step.outputs[0], dtype=np.float64),
            "generated": gen.astype(np.float32), "frames": frames.astype(np.float32),
            "pred_train": per_seq["train"], "pred_test_trained": per_seq["test_trained"],
            "pred_test_untrained": per_seq["test_untrained"], "pred_test_heldout": per_seq["test_heldout"],
        })  # fmt: skip
        _write_csv(self.out / "imitation.csv", [{k: v for k, v in row.items() if k != "distances"} for row in rows])
        _write_csv(self.out / "prediction.csv", [
            {"split": n, "sequence": j, "mse": float(v), "hold_last_mse": float(b), "n_untrained_cycles": int((~seqs[n].trained[j]).sum())}
            for n in seqs for j, (v, b) in enumerate(zip(per_seq[n], E.hold_last_errors(seqs[n]), strict=True))
        ])  # fmt: skip
        result = {"prediction": pred, "imitation": imitation, "states": states, "states_untrained_network": states_untrained,
                  "closed_loop": r}
        _write_json(path, result)
        self._timed("evaluation", t0)
        return result

    def figures(self) -> list[Path]:
        """Writes the PNG figures into ``figures/``."""
        from devdraw.viewpoint.learning import figures as LF

        folder = self.out / "figures"
        if self.done("figures"):
            return sorted(folder.glob("*.png"))
        t0 = time.perf_counter()
        paths = LF.write_all(self.out, folder, phase_steps=self.config.cycle.phase_steps)
        (folder / "done").write_text("\n".join(p.name for p in paths))
        self._timed("figures", t0)
        return paths

    # --- everything -----------------------------------------------------------------------------

    def run(self, *, redo: Sequence[str] = ()) -> dict[str, Any]:
        """Every stage (skipping finished ones; ``redo`` recomputes the named stages and all after
        them); writes ``summary.json`` and ``timings.json`` and returns the summary."""
        bad = [s for s in redo if s not in STAGES]
        if bad:
            raise ConfigError(f"unknown stage(s) {bad}; stages are {', '.join(STAGES)}")
        self.out.mkdir(parents=True, exist_ok=True)
        self._check_config()
        if redo:
            first = min(STAGES.index(s) for s in redo)
            for s in STAGES[first:]:
                self._forget(s)
        t_all = time.perf_counter()
        for stage in STAGES:
            skipped = self.done(stage)
            t0 = time.perf_counter()
            getattr(self, stage)()
            self.log(f"[{stage}] {'skipped (output exists)' if skipped else f'done in {time.perf_counter() - t0:.1f} s'}")
        wall = time.perf_counter() - t_all
        timing_path = self.out / "timings.json"
        timings = _read_json(timing_path) if timing_path.exists() else {}
        for k, v in self.timings.items():
            timings[k] = timings.get(k, 0.0) + v
        timings["wall_this_invocation_s"] = wall
        timings["stages_total_s"] = sum(v for k, v in timings.items() if k in STAGES)
        _write_json(timing_path, timings)
        summary = self.summary()
        _write_json(self.out / "summary.json", summary)
        return summary

    def summary(self) -> dict[str, Any]:
        """The paper's numbers beside this run's (from the files of the run folder)."""
        cae = _read_json(self.out / "cae.json")
        ev = _read_json(self.out / "evaluation.json")
        timings = _read_json(self.out / "timings.json") if (self.out / "timings.json").exists() else {}
        mt = _read_json(self.out / "mtrnn.done") if (self.out / "mtrnn.done").exists() else {}
        return {"profile": self.config.profile, "paper": PAPER, "cae": cae, "evaluation": ev, "timings": timings, "mtrnn": mt}


def _state_measures(out: Any, snaps: dict[str, np.ndarray], frames: np.ndarray, pos: np.ndarray, act: np.ndarray,
                    obj: np.ndarray, on_trained: np.ndarray, traj_idx: list[int], marks: dict[str, int], s0: int,
                    seed: int) -> dict[str, Any]:  # fmt: skip
    """The numbers beside Figs. 5 and 7–11 (see :func:`devdraw.viewpoint.learning.evaluation.separation`)."""
    combo = np.array([f"{a}/{o}" for a, o in zip(act, obj, strict=True)], dtype=object)
    states: dict[str, Any] = {}
    fd = snaps["fast_demo_end"]
    states["fig7_fast_demo_end_position"] = E.separation(fd[on_trained], list(pos[on_trained]), seed=seed)
    states["fig7_heldout_between_neighbours"] = E.heldout_neighbours(fd[on_trained], pos[on_trained], fd[~on_trained], pos[~on_trained])
    sd = snaps["slow_demo_end"]
    states["fig8_slow_demo_end_action"] = E.separation(sd, list(act), seed=seed)
    states["fig8_slow_demo_end_object"] = E.separation(sd, list(obj), seed=seed)
    sr = snaps["slow_robot_start"]
    states["fig9_slow_robot_start_combination"] = E.separation(sr, list(combo), seed=seed)
    states["fig9_slow_robot_start_action"] = E.separation(sr, list(act), seed=seed)
    states["fig9_slow_robot_start_object"] = E.separation(sr, list(obj), seed=seed)
    fr = snaps["fast_robot_step"]
    states["fig10_fast_robot_step_combination"] = E.separation(fr, list(combo), seed=seed)
    states["fig10_fast_robot_step_position"] = E.separation(fr[on_trained], list(pos[on_trained]), seed=seed)
    states["fig5_features_demo_start_position"] = E.separation(frames[on_trained, 0, 10:], list(pos[on_trained]), seed=seed)
    states["fig5_features_robot_start_object"] = E.separation(frames[:, s0, 10:], list(obj), seed=seed)
    slow = np.asarray(out.slow, dtype=np.float64)
    disp = {k: E.dispersion(slow[traj_idx, t]) for k, t in marks.items()}
    d0 = disp["robot_start"]
    disp["end_over_robot_start"] = disp["cycle_end"] / d0 if d0 > 0 else float("nan")
    states["fig11_dispersion"] = disp
    return states


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    if not rows:
        _atomic_write(path, lambda f: f.write(""))
        return
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    for row in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    _atomic_write(path, lambda f: f.write(buf.getvalue()))


def format_table(summary: dict[str, Any]) -> str:
    """The paper's numbers beside devdraw's, as text."""
    cae, ev = summary["cae"], summary["evaluation"]
    p, im, st = ev["prediction"], ev["imitation"], ev["states"]
    paper = summary["paper"]

    def f(v: Any, fmt: str = ".4f") -> str:
        return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)

    def pct(v: Any) -> str:
        return "–" if v is None else f"{100 * v:.0f}%"

    lines = [f"Paper 2 — {summary['profile']} profile", "",
             f"{'measure':58s} {'paper':>10s}  devdraw", "-" * 100]  # fmt: skip
    tr = cae.get("trained", {})
    un = cae.get("untrained_recording") or {}
    ho = cae.get("heldout_relation") or {}
    lines.append(f"{'CAE reconstruction MSE, trained images (worst cycle)':58s} {paper['cae_mse_trained']:>10.4f}  "
                 f"{f(tr.get('worst_cycle'))} (mean {f(tr.get('mean'))}; mean image {f(tr.get('mean_image_baseline'))})")
    lines.append(f"{'CAE reconstruction MSE, untrained recording (worst cycle)':58s} {paper['cae_mse_untrained']:>10.4f}  "
                 f"{f(un.get('worst_cycle'))} (mean {f(un.get('mean'))}; mean image {f(un.get('mean_image_baseline'))})")
    lines.append(f"{'CAE reconstruction MSE, held-out relations (worst cycle)':58s} {'–':>10s}  "
                 f"{f(ho.get('worst_cycle'))} (mean {f(ho.get('mean'))})")
    lines.append(f"MTRNN prediction MSE (eq. 5-6 per sequence; input r·x + (1-r)·y as in training, r = {ev['closed_loop']:g}; "
                 "hold-last: x̂_t = x_(t-1))")
    for key, name, ref in (("train", "trained sequences (worst)", f"{paper['mtrnn_mse_trained']:.5f}"),
                           ("test_untrained", "with untrained combinations (worst)", f"{paper['mtrnn_mse_untrained']:.5f}"),
                           ("test_trained", "new joins of trained combinations (worst)", "–"),
                           ("test_heldout", "held-out relations (worst)", "–")):  # fmt: skip
        q = p[key]
        lines.append(f"  {name:56s} {ref:>10s}  {f(q['worst'], '.5f')} (mean {f(q['mean'], '.5f')}; "
                     f"hold-last worst {f(q['hold_last_baseline']['worst'], '.5f')}, mean {f(q['hold_last_baseline']['mean'], '.5f')})")
    if ev["closed_loop"] != 1.0:
        lines.append(f"  (fed the recorded frames unmixed, r = 1, this network's worst error is {f(p['train']['one_step']['worst'], '.5f')}: "
                     "it learned to run on half its own predictions)")
    lines.append("")
    lines.append(f"Imitation (observed to step {im['observe_steps']}, then closed loop; chance: action 50%, object 50%)")
    for name, paper_says in (("trained_combination", "imitated"), ("untrained_combination", "imitated"),
                             ("heldout_relation", "all proper")):  # fmt: skip
        r = im.get(name)
        if not r:
            continue
        lines.append(f"  {name.replace('_', ' '):56s} {paper_says:>10s}  action {pct(r['action_accuracy'])}, object "
                     f"{pct(r['object_accuracy'])}, both {pct(r['both_accuracy'])}; toy moved as shown {pct(r['world_success'])} "
                     f"(recorded joints: {pct(r['reference_world_success'])}); n={r['n']}")
    sep = im.get("designed_separation", {})
    if sep:
        lines.append(f"  designed trajectories differ by (MSE): " + ", ".join(f"{k} {v:.4f}" for k, v in sep.items()))
    lines.append("")
    lines.append("Internal states (silhouette in the full space; 5-fold logistic probe, chance; the same for an untrained "
                 "network fed the same inputs)")
    for key, paper_says in (
        ("fig5_features_demo_start_position", "separated"),
        ("fig5_features_robot_start_object", "separated"),
        ("fig7_fast_demo_end_position", "separated"),
        ("fig8_slow_demo_end_action", "clustered"),
        ("fig8_slow_demo_end_object", "separated"),
        ("fig9_slow_robot_start_combination", "clustered"),
        ("fig10_fast_robot_step_combination", "distinct"),
        ("fig10_fast_robot_step_position", "not shown"),
    ):
        s = st[key]
        u = ev.get("states_untrained_network", {}).get(key, {})
        lines.append(f"  {key:56s} {paper_says:>10s}  silhouette {f(s['silhouette'], '.2f')}, probe {pct(s['probe_accuracy'])} "
                     f"(chance {pct(s['chance'])})" + ("" if key.startswith("fig5") else
                     f"; untrained net {f(u.get('silhouette'), '.2f')}, {pct(u.get('probe_accuracy'))}"))
    un = ev.get("states_untrained_network", {})
    lines.append(f"  {'fig7 held-out relations nearest a neighbouring relation':56s} {'between':>10s}  "
                 f"{pct(st['fig7_heldout_between_neighbours'])}; untrained net {pct(un.get('fig7_heldout_between_neighbours'))}")
    d = st["fig11_dispersion"]
    du = un.get("fig11_dispersion", {})
    lines.append(f"  {'fig11 slow-state spread, end of cycle / robot start':56s} {'same point':>10s}  {f(d['end_over_robot_start'], '.2f')}"
                 f"; untrained net {f(du.get('end_over_robot_start'), '.2f')}")
    t = summary.get("timings", {})
    lines.append("")
    lines.append("Time: " + ", ".join(f"{k} {v:.0f} s" for k, v in t.items() if k in STAGES)
                 + f"; CAE {cae.get('train_images_per_s', float('nan')):.1f} images/s"
                 + (f"; MTRNN {summary['mtrnn'].get('seconds_per_update', float('nan')):.3f} s/update" if summary.get("mtrnn") else ""))
    return "\n".join(lines)
