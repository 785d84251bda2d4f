"""Paper 2 end to end: world → dataset → CAE → features → sequences → MTRNN → evaluation → figures.

:class:`ViewpointExperiment` runs the stages into a run folder; each stage writes its output
atomically (:mod:`devdraw.io`) and is skipped when that output already exists (training stages
resume from their checkpoints), so an interrupted run picks up where it stopped::

    run/
      config.json                 the settings (a different config in the same folder is refused)
      dataset/  dataset_heldout/  the recordings (trained relations; 135°, 165°, 195°, 225°)
      cae.pt                      the CAE, its optimiser and sampler (checkpoint → resume)
      features.npz  cae.json      the 10 features of every frame; reconstruction errors
      sequences.npz               training and test sequences (4 cycles joined by holds)
      mtrnn.npz                   the MTRNN (checkpoint → resume); the config's other model in its place
      mtrnn_shuffled.npz          the control MTRNN trained on shuffled demonstrations (likewise)
      evaluation.json  states.npz prediction errors, imitation and its controls, internal states
      imitation.csv  prediction.csv  imitation_controls.csv
      imitation_<mode>.csv  imitation_controls_<mode>.csv   the same test in the other observation mode
      figures/*.png               Figs. 4–11 of the paper, learning curves, imitation
      summary.json  timings.json  the paper's numbers beside devdraw's; wall time per stage
      summary.md                  the same table as text, with the machine and the stage times
      reused.json                 the stages taken from another run (``upstream``), and whence

Runs that agree on the settings before the MTRNN (:meth:`~.config.ViewpointConfig.upstream`: the
seed, the world, the recordings, the CAE) compute the same recordings, CAE and features: given
``upstream``, the folder of such a run, a run takes those stages' outputs from it (hard links
where the file system allows, else copies) instead of computing them, and records so in
``reused.json``. ``devdraw sweep`` does this for the variants of one seed; ``devdraw viewpoint
--reuse RUN`` on the command line.

What each stage computes lives elsewhere: the settings in :mod:`~.config`, training in
:mod:`~.training`, the measures in :mod:`~.evaluation` and :mod:`~.analysis` (run over a whole run
by :mod:`~.evaluation_stage`), the typed results in :mod:`~.results`, the report in
:mod:`~.report` and the pictures in :mod:`~.figures`.

The imitation test starts each unseen cycle from the mean of the trained initial states, feeds
every channel for ``observe`` (the demonstration and the hand-over by default) and then lets the
network generate everything — joints and visual features — closed loop.

Seeds: every random stream of a run comes from its root seed s and a name
(:func:`devdraw.seeds.derive_seed`), so no stream is another's:

- the recordings at the trained relations from s (each recording keyed by its combination,
  :func:`devdraw.viewpoint.world.physics.cycle_seed`), those at the held-out relations from
  ``derive_seed(s, "dataset", "heldout")``;
- the CAE's initial weights and batches from ``derive_seed(s, "cae")``;
- each sequence set of :data:`SPLITS` from ``derive_seed(s, "sequences", <split>)``;
- the MTRNN's initial weights from ``derive_seed(s, "mtrnn")``, the untrained control network's
  from ``derive_seed(s, "mtrnn", "untrained control")``; the shuffled-demonstration control
  network starts from the real network's initial weights and trains on the same sequences (drawn
  from ``derive_seed(s, "sequences", "train")``), whose demonstrations are permuted by
  ``derive_seed(s, "sequences", "train", "shuffled demonstrations")``: the data is the one
  difference between the two;
- the folds of the internal-state probes from ``derive_seed(s, "probes")``.
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Callable, Collection, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from devdraw._checks import need_stage
from devdraw._core import __version__
from devdraw.errors import ConfigError
from devdraw.io import (
    PathLike,
    jsonable,
    link_or_copy,
    read_json,
    remove_stale_temporaries,
    save_npz,
    write_csv,
    write_json,
    write_text,
)
from devdraw.machine import describe
from devdraw.seeds import derive_seed
from devdraw.viewpoint.learning import STAGES
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.claims import claims_markdown, judge, summary_file
from devdraw.viewpoint.learning.config import UPSTREAM_STAGES, ViewpointConfig
from devdraw.viewpoint.learning.evaluation_stage import evaluate_run
from devdraw.viewpoint.learning.models import MODEL_LABELS, TRAINED, SequenceNetwork, load_network
from devdraw.viewpoint.learning.nearest import NearestRecall
from devdraw.viewpoint.learning.report import Summary, summary_markdown
from devdraw.viewpoint.learning.results import Evaluation, MTRNNTraining
from devdraw.viewpoint.learning.sequences import SequenceSet, build_sequences, shuffle_demonstrations
from devdraw.viewpoint.learning.training import (
    cae_split,
    extract_features,
    mtrnn_split,
    sensorimotor_frames,
    train_cae,
    train_mtrnn,
)
from devdraw.viewpoint.world.dataset import ViewpointDataset, build_dataset

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.cae import CAE

__all__ = ["STAGES", "SPLITS", "ViewpointConfig", "ViewpointExperiment"]

SPLITS: tuple[str, ...] = ("train", "test_trained", "test_untrained", "test_heldout", "validation")
"""The sequence sets: training (the trained combinations' training recordings); joins of the
trained combinations' test recordings, joins with at least one untrained combination (the other
slots from the test recordings), joins of the held-out relations; joins of the validation
recordings (only where there are any, see :func:`~.training.mtrnn_split`)."""


class ViewpointExperiment:
    """One run of paper 2 into the folder ``out`` (see the module docstring).

    ``run(redo=())`` runs every stage, skipping those whose output exists (``redo`` names stages
    to recompute, with everything after them) and returns the :class:`~.report.Summary`. Each
    stage is also a method (``dataset()``, ``cae()``, …) returning its result.
    """

    def __init__(
        self,
        config: ViewpointConfig,
        out: PathLike,
        *,
        progress: bool = True,
        log: Callable[[str], object] | None = print,
        upstream: PathLike | None = None,
    ) -> None:
        self.config = config
        self.out = Path(out)
        self.upstream = None if upstream is None else Path(upstream)
        self.progress = progress
        self.log: Callable[[str], object] = log or (lambda _s: None)
        self.timings: dict[str, float] = {}

    # --- bookkeeping ----------------------------------------------------------------------------

    def _check_config(self) -> None:
        path = self.out / "config.json"
        if path.exists():
            mine = jsonable(self.config.runtime_free())
            # Read through the config type, so that a setting added since (at its default) matches.
            theirs = jsonable(ViewpointConfig.from_dict(read_json(path)).runtime_free())
            if mine != theirs:
                diff = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
                raise ConfigError(f"{self.out} holds a run with other settings ({', '.join(diff)}); use another --out")
        write_json(path, self.config.to_dict())

    def _timed(self, name: str, t0: float) -> None:
        """Adds stage ``name``'s time since ``t0`` to this invocation's and to ``timings.json`` at
        once, so that a later kill of the invocation does not lose it."""
        dt = time.perf_counter() - t0
        self.timings[name] = self.timings.get(name, 0.0) + dt
        self._update_timings({name: dt})

    def _stage_outputs(self, name: str) -> list[Path]:
        o = self.out
        return {
            "dataset": [o / "dataset", o / "dataset_heldout"],
            "cae": [o / "cae.done"],
            "features": [o / "features.npz", o / "cae.json"],
            "sequences": [o / "sequences.npz"],
            "mtrnn": [o / "mtrnn.done"],
            "mtrnn_shuffled": [o / "mtrnn_shuffled.done"] if self.config.shuffled_control else [],
            "evaluation": [o / "evaluation.json", o / "states.npz", o / "imitation_controls.csv"],
            "figures": [o / "figures" / "done"],
        }[name]

    def done(self, name: str) -> bool:
        """Whether stage ``name``'s output exists."""
        return all(p.exists() for p in self._stage_outputs(name))

    _SHARED_FILES: dict[str, tuple[str, ...]] = {
        "dataset": ("dataset", "dataset_heldout"),
        "cae": ("cae.pt", "cae.done"),
        "features": ("cae_examples.npz", "cae.json", "features.npz"),  # features.npz last: it marks the stage done
    }

    def _take_upstream(self, upstream: Path, keep_own: Collection[str]) -> None:
        """Takes every stage of :data:`~.config.UPSTREAM_STAGES` this run lacks and ``upstream``
        finished (not those in ``keep_own``, which this invocation recomputes) from that run, and
        records it in ``reused.json``. A run with other settings before the MTRNN is refused; a
        folder holding no run (yet) lends nothing."""
        path = upstream / "config.json"
        if not path.exists():
            self.log(f"not reusing stages: {upstream} holds no viewpoint run")
            return
        mine, theirs = self.config.upstream(), ViewpointConfig.from_dict(read_json(path)).upstream()
        diff = sorted(k for k in mine if jsonable(mine[k]) != jsonable(theirs[k]))
        if diff:
            raise ConfigError(
                f"cannot reuse stages: {upstream} has other settings before the MTRNN ({', '.join(diff)})"
            )
        if upstream.resolve() == self.out.resolve():
            return
        for name in UPSTREAM_STAGES:
            files = self._SHARED_FILES[name]
            if name in keep_own or self.done(name) or not all((upstream / f).exists() for f in files):
                continue
            for f in files:
                link_or_copy(upstream / f, self.out / f)
            record = self.out / "reused.json"
            write_json(record, {**(read_json(record) if record.exists() else {}), name: str(upstream.resolve())})
            self.log(f"[{name}] reused from {upstream}")

    def _forget(self, name: str) -> None:
        checkpoints = {
            "cae": [self.out / "cae.pt"],
            "mtrnn": [self.out / "mtrnn.npz"],
            "mtrnn_shuffled": [self.out / "mtrnn_shuffled.npz"],
        }.get(name, [])
        for p in self._stage_outputs(name) + checkpoints:
            if p.is_dir():
                shutil.rmtree(p)
            elif p.exists():
                p.unlink()

    # --- stages ---------------------------------------------------------------------------------

    def dataset(self) -> tuple[ViewpointDataset, ViewpointDataset]:
        """The recordings at the trained relations and at the held-out ones."""
        c = self.config
        paths = (self.out / "dataset", self.out / "dataset_heldout")
        if all(p.exists() for p in paths):
            return ViewpointDataset.load(paths[0]), ViewpointDataset.load(paths[1])
        t0 = time.perf_counter()
        main = (
            ViewpointDataset.load(paths[0])
            if paths[0].exists()
            else build_dataset(
                paths[0],
                seed=c.seed,
                recordings=c.recordings,
                positions=c.positions,
                config=c.cycle,
                workers=c.workers,
                progress=self.progress,
            )
        )
        held = build_dataset(
            paths[1],
            seed=derive_seed(c.seed, "dataset", "heldout"),
            recordings=c.heldout_recordings,
            positions=c.heldout_positions,
            config=c.cycle,
            workers=c.workers,
            progress=self.progress,
        )
        self._timed("dataset", t0)
        self.log(f"dataset: {len(main)} + {len(held)} cycles of {len(main.phases)} steps")
        return main, held

    def cae(self) -> CAE:
        """The trained CAE (resumes from ``cae.pt``)."""
        from devdraw.viewpoint.learning.cae import CAE  # torch: the viewpoint extra

        c = self.config
        ckpt = self.out / "cae.pt"
        if self.done("cae"):
            return CAE.load(ckpt, device=c.device, n_threads=c.n_threads, precision=c.cae.precision)
        main, _ = self.dataset()
        train, _ = cae_split(main)
        t0 = time.perf_counter()
        cae = train_cae(
            main,
            instances=train,
            settings=c.cae,
            seed=derive_seed(c.seed, "cae"),
            device=c.device,
            n_threads=c.n_threads,
            checkpoint=ckpt,
            progress=self.progress,
        )
        self._timed("cae", t0)
        if cae.n_updates_ >= c.cae.n_updates:
            write_json(self.out / "cae.done", {"n_updates": cae.n_updates_, "seconds": cae.seconds_})
        rate = c.cae.batch_size * len(cae.history_) / max(cae.seconds_, 1e-9)
        self.log(f"CAE: {cae.n_updates_} updates, final MSE {cae.mse_history_[-1]:.4f}, {rate:.1f} images/s")
        return cae

    def features(self) -> tuple[np.ndarray, np.ndarray]:
        """The features (N, T, 10) of both datasets; writes the CAE's reconstruction errors and
        Fig. 4's examples."""
        path = self.out / "features.npz"
        if self.done("features"):
            with np.load(path) as f:
                return f["main"], f["heldout"]
        main, held = self.dataset()
        cae = self.cae()
        t0 = time.perf_counter()
        f_main = extract_features(cae, main, progress=self.progress)
        f_held = extract_features(cae, held, progress=self.progress)
        rate = (len(main) + len(held)) * len(main.phases) / max(time.perf_counter() - t0, 1e-9)
        c = self.config
        metrics = E.cae_metrics(
            cae, main, held, settings=c.cae, frame_stride=c.feature_stride, encode_images_per_s=rate
        )
        save_npz(self.out / "cae_examples.npz", E.reconstruction_examples(cae, main, held))
        write_json(self.out / "cae.json", metrics.to_dict())
        save_npz(path, {"main": f_main, "heldout": f_held})
        self._timed("features", t0)
        return f_main, f_held

    def sequences(self) -> dict[str, SequenceSet]:
        """The sequence sets of :data:`SPLITS`."""
        path = self.out / "sequences.npz"
        if self.done("sequences"):
            with np.load(path) as f:
                d = {k: f[k] for k in f.files}
            return {n: SequenceSet.from_arrays(d, prefix=f"{n}/") for n in SPLITS if f"{n}/x" in d}
        c = self.config
        main, held = self.dataset()
        f_main, f_held = self.features()
        t0 = time.perf_counter()
        x_main = sensorimotor_frames(main, f_main)
        x_held = sensorimotor_frames(held, f_held)
        draw = self._draw
        roles = mtrnn_split(main, policy=c.mtrnn_recordings)
        sets = {
            "train": draw("train", x_main, main, c.n_sequences, "trained", roles["train"]),
            "test_trained": draw("test_trained", x_main, main, c.n_test_sequences, "trained", roles["test"]),
            "test_untrained": draw(
                "test_untrained", x_main, main, c.n_test_sequences, "mixed", roles["test"] + roles["untrained"]
            ),
            "test_heldout": draw("test_heldout", x_held, held, c.n_test_sequences, "all"),
        }
        if roles["validation"]:
            sets["validation"] = draw("validation", x_main, main, c.n_test_sequences, "trained", roles["validation"])
        save_npz(path, {f"{n}/{k}": v for n, s in sets.items() for k, v in s.to_arrays().items()})
        self._timed("sequences", t0)
        return sets

    def _draw(
        self, name: str, x: np.ndarray, ds: ViewpointDataset, n: int, split: str, instances: list[int] | None = None
    ) -> SequenceSet:
        """The sequence set ``name`` of ``n`` sequences of ``split`` drawn from the frames ``x`` of ``ds``."""
        c = self.config
        return build_sequences(
            x,
            ds.labels,
            n_sequences=n,
            split=split,
            seed=derive_seed(c.seed, "sequences", name),
            tasks_per_sequence=c.tasks_per_sequence,
            hold=c.hold,
            phases=ds.phases,
            instances=instances,
        )

    def shuffled_training_sequences(self) -> SequenceSet:
        """The training sequences with the demonstrations shuffled between the training cycles
        (:func:`~.sequences.shuffle_demonstrations`): the same cycles, holds and order as the
        ``train`` set of :meth:`sequences`; only each cycle's demonstration phase comes from another."""
        main, _ = self.dataset()
        x, train = self._training_cycles(shuffled=True)
        return self._draw("train", x, main, self.config.n_sequences, "trained", train)

    def _training_cycles(self, *, shuffled: bool) -> tuple[np.ndarray, list[int]]:
        """(The frames of every cycle of the trained relations' dataset, the indices of the ones the
        network trains on); with ``shuffled`` their demonstrations shuffled between those cycles,
        as the shuffled-demonstration control trains on them."""
        c = self.config
        main, _ = self.dataset()
        f_main, _ = self.features()
        train = mtrnn_split(main, policy=c.mtrnn_recordings)["train"]
        x = sensorimotor_frames(main, f_main)
        if shuffled:
            x = shuffle_demonstrations(
                x,
                train,
                demo_steps=c.cycle.phase_steps[0],
                seed=derive_seed(c.seed, "sequences", "train", "shuffled demonstrations"),
            )
        return x, train

    def mtrnn(self) -> SequenceNetwork:
        """The trained network (the config's ``model``: the MTRNN by default; resumes from ``mtrnn.npz``)."""
        return self._train_mtrnn("mtrnn", lambda: self.sequences()["train"])

    def mtrnn_shuffled(self) -> SequenceNetwork | None:
        """The shuffled-demonstration control network (resumes from ``mtrnn_shuffled.npz``): the
        real network's settings and initial weights, trained on
        :meth:`shuffled_training_sequences`. None where the config's ``shuffled_control`` is off."""
        if not self.config.shuffled_control:
            return None
        return self._train_mtrnn("mtrnn_shuffled", self.shuffled_training_sequences)

    def _train_mtrnn(self, name: str, training_set: Callable[[], SequenceSet]) -> SequenceNetwork:
        """Stage ``name``: a network of the config's ``model`` and settings from the initial weights of
        ``derive_seed(s, "mtrnn")``, trained on ``training_set()``, checkpointed in ``<name>.npz``;
        ``<name>.done`` holds its :class:`~.results.MTRNNTraining` when it reached its updates.
        The ``nearest`` model is made from the training cycles instead (:meth:`_recaller`)."""
        c = self.config
        ckpt = self.out / f"{name}.npz"
        if self.done(name):
            return load_network(c.model, ckpt, n_threads=c.n_threads, device=c.device)
        if c.model not in TRAINED:
            return self._recaller(name)
        seqs = training_set()
        t0 = time.perf_counter()
        before = load_network(c.model, ckpt).n_updates_ if ckpt.exists() else 0
        net = train_mtrnn(
            seqs,
            settings=c.mtrnn,
            seed=derive_seed(c.seed, "mtrnn"),
            n_threads=c.n_threads,
            checkpoint=ckpt,
            progress=self.progress,
            model=c.model,
            device=c.device,
        )
        seconds = time.perf_counter() - t0
        self._timed(name, t0)
        info = MTRNNTraining(
            n_updates=net.n_updates_,
            seconds_this_session=seconds,
            seconds_per_update=seconds / max(net.n_updates_ - before, 1),
            final_loss=float(net.history_[-1]),
        )
        if net.n_updates_ >= c.mtrnn.n_updates:
            write_json(self.out / f"{name}.done", info.to_dict())
        label = MODEL_LABELS[c.model] + ("" if name == "mtrnn" else " (shuffled-demonstration control)")
        self.log(
            f"{label}: {net.n_updates_} updates, final loss {info.final_loss:.5f}, "
            f"{info.seconds_per_update:.3f} s/update"
        )
        return net

    def _recaller(self, name: str) -> SequenceNetwork:
        """Stage ``name`` of the ``nearest`` model: the recaller of the training cycles (for
        ``mtrnn_shuffled``, of those cycles with their demonstrations shuffled), in ``<name>.npz``."""
        t0 = time.perf_counter()
        x, train = self._training_cycles(shuffled=name == "mtrnn_shuffled")
        net = NearestRecall(x[train])
        net.save(self.out / f"{name}.npz")
        self._timed(name, t0)
        info = MTRNNTraining(
            n_updates=0, seconds_this_session=time.perf_counter() - t0, seconds_per_update=0.0, final_loss=math.nan
        )
        write_json(self.out / f"{name}.done", info.to_dict())
        label = MODEL_LABELS["nearest"] + ("" if name == "mtrnn" else " (shuffled-demonstration control)")
        self.log(f"{label}: {net.n_sequences} training cycles held")
        return net

    def evaluation(self) -> Evaluation:
        """Prediction errors, imitation (decisions and world execution) and internal states, beside
        the same internal-state measures of an untrained network fed the same inputs, and the
        imitation test of each control (:data:`~.evaluation.CONTROLS`: vision removed, head joints
        removed, the untrained network, the network trained on shuffled demonstrations where the
        config has it; rows in ``imitation_controls.csv``). The decisions with a
        margin read the joints and the visual features decoded through the trained CAE (loaded,
        not retrained), against templates of the CAE's training recordings
        (:class:`~.evaluation.VisualTemplates`); their per-cycle distances go to ``states.npz``
        (``decision_joint_distances``, ``decision_visual_distances``, ``decision_keys``).

        The imitation test and its controls run in every observation mode
        (:data:`~.config.OBSERVE`): the config's ``observe`` is the main one, whose generated
        states the internal-state measures read; each other mode's test goes to
        ``Evaluation.other_modes`` and its rows to ``imitation_<mode>.csv`` and
        ``imitation_controls_<mode>.csv`` (the two-mode rule of ``docs/viewpoint.md``)."""
        path = self.out / "evaluation.json"
        if self.done("evaluation"):
            return Evaluation.from_dict(read_json(path))
        c = self.config
        main, held = self.dataset()
        cycles = E.EvaluationCycles.of(main, held, *self.features(), roles=mtrnn_split(main, policy=c.mtrnn_recordings))
        seqs = self.sequences()
        net = self.mtrnn()
        shuffled = self.mtrnn_shuffled()
        cae = self.cae()  # trained: loaded from cae.pt (its stage is done before the features)
        t0 = time.perf_counter()
        result, arrays, per_sequence, tests = evaluate_run(c, cycles, main, seqs, net, shuffled, cae, log=self.log)
        save_npz(self.out / "states.npz", arrays)
        self._write_prediction(seqs, per_sequence)
        for mode, t in tests.items():  # imitation.csv, imitation_controls.csv; the other mode's with its name
            suffix = "" if mode == c.observe else f"_{mode}"
            write_csv(self.out / f"imitation{suffix}.csv", [row.csv_row() for row in t.rows])
            write_csv(
                self.out / f"imitation_controls{suffix}.csv",
                [{"control": name, **row.csv_row()} for name, rs in t.control_rows.items() for row in rs],
            )
        write_json(path, result.to_dict())
        self._timed("evaluation", t0)
        return result

    def _write_prediction(self, seqs: dict[str, SequenceSet], per_sequence: dict[str, np.ndarray]) -> None:
        """``prediction.csv``: one row per sequence."""
        write_csv(
            self.out / "prediction.csv",
            [
                {
                    "split": n,
                    "sequence": j,
                    "mse": float(v),
                    "hold_last_mse": float(b),
                    "n_untrained_cycles": int((~seqs[n].trained[j]).sum()),
                }
                for n in seqs
                for j, (v, b) in enumerate(zip(per_sequence[n], E.hold_last_errors(seqs[n]), strict=True))
            ],
        )

    def figures(self) -> list[Path]:
        """Writes the PNG figures into ``figures/`` (from the evaluation's files: a
        :class:`~devdraw.StageError` before the evaluation stage has run)."""
        from devdraw.viewpoint.learning import figures as LF

        folder = self.out / "figures"
        if self.done("figures"):
            return sorted(folder.glob("*.png"))
        self._need_evaluation()
        t0 = time.perf_counter()
        paths = LF.write_all(self.out, folder, phase_steps=self.config.cycle.phase_steps, model=self.config.model)
        write_text(folder / "done", "\n".join(p.name for p in paths))
        self._timed("figures", t0)
        return paths

    # --- everything -----------------------------------------------------------------------------

    def run(self, *, redo: Sequence[str] = (), estimate: bool = False) -> Summary:
        """Every stage (skipping finished ones; ``redo`` recomputes the named stages and all after
        them, and so does a stage that had to run, e.g. a stage added since the folder was made: in
        a run from before the shuffled-demonstration control, that control's training, then the
        evaluation and the figures); writes ``summary.json`` and ``timings.json`` and returns the
        summary. With ``upstream``, the missing stages before the MTRNN are first taken from it
        (never those ``redo`` names). With ``estimate`` it first logs how long the unfinished
        expensive stages will take on this machine
        (:func:`~devdraw.viewpoint.learning.estimate.estimate_remaining`, a few seconds)."""
        bad = [s for s in redo if s not in STAGES]
        if bad:
            raise ConfigError(f"unknown stage(s) {bad}; stages are {', '.join(STAGES)}")
        if self.out.exists() and not self.out.is_dir():
            raise ConfigError(f"{self.out} is a file, not a folder for the run")
        self.out.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(self.out)
        if not (self.out / "config.json").exists() and any(self.out.iterdir()):
            raise ConfigError(f"{self.out} holds something other than a viewpoint run; choose another --out")
        self._check_config()
        redone = STAGES[min(STAGES.index(s) for s in redo) :] if redo else ()
        for s in redone:
            self._forget(s)
        if self.upstream is not None:
            self._take_upstream(self.upstream, keep_own=redone)
        if estimate:
            from devdraw.viewpoint.learning.estimate import estimate_remaining, format_estimate

            self.log(format_estimate(estimate_remaining(self.config, self.out, {s: self.done(s) for s in STAGES})))
        t_all = time.perf_counter()
        recomputed = False
        for stage in STAGES:
            if recomputed:  # a stage before it ran: its output may depend on what that one wrote
                self._forget(stage)
            skipped = self.done(stage)
            t0 = time.perf_counter()
            getattr(self, stage)()
            recomputed = recomputed or not skipped
            self.log(
                f"[{stage}] {'skipped (output exists)' if skipped else f'done in {time.perf_counter() - t0:.1f} s'}"
            )
        self._write_timings(time.perf_counter() - t_all)
        summary = self.summary()
        write_json(self.out / "summary.json", summary_file(summary))
        write_text(
            self.out / "summary.md",
            summary_markdown(
                summary,
                seed=self.config.seed,
                machine=describe().one_line(),
                version=__version__,
                claims=claims_markdown(judge([summary]), title="Paper 2's claims on this run alone"),
            ),
        )
        return summary

    def _write_timings(self, wall: float) -> None:
        """Records this invocation's wall time in ``timings.json`` (its stage times are there already)."""
        self._update_timings({}, wall=wall)

    def _update_timings(self, add: dict[str, float], *, wall: float | None = None) -> None:
        path = self.out / "timings.json"
        timings = read_json(path) if path.exists() else {}
        for k, v in add.items():
            timings[k] = timings.get(k, 0.0) + v
        if wall is not None:
            timings["wall_this_invocation_s"] = wall
        timings["stages_total_s"] = sum(v for k, v in timings.items() if k in STAGES)
        write_json(path, timings)

    def summary(self) -> Summary:
        """The paper's numbers beside this run's (from the files of the run folder; a
        :class:`~devdraw.StageError` before the evaluation stage has run)."""
        self._need_evaluation()
        return Summary.read(self.out, profile=self.config.profile, model=self.config.model)

    def _need_evaluation(self) -> None:
        """The figures and the summary read the files the evaluation writes, and do not compute
        them: a :class:`~devdraw.StageError` naming the call to make first when they are missing."""
        need_stage(self.done("evaluation"), "ViewpointExperiment", "evaluation()", alternative="run()")
