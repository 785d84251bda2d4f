"""Paper 1 end to end: body babbling, the self-model, incremental imitation, analyses, Table II.

:class:`DrawingExperiment` is one run (one arm, one seed) with the phases as methods::

    exp = DrawingExperiment(DrawingConfig(arm="right", seed=0))
    exp.babble()              # Phase 1 data (Babbling)
    exp.train_self_model()    # Phase 1 training -> DrawingAgent
    exp.imitate()             # Phase 2, Steps 1-7 -> list[RoundResult]
    exp.analyze()             # Cs0 PCA, Cs grid of babbling, babbling statistics
    exp.result()              # everything as a RunResult (plain arrays and dicts)

:func:`run_drawing` runs several arms and seeds (in a process pool), writes the run folder
(results.json, table2.csv/json, rounds.csv, PNG figures) and returns the aggregated results.
"""

from __future__ import annotations

import csv
import io
import json
import math
import multiprocessing as mp
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from devdraw.analysis import PCA, occupancy_grid
from devdraw.drawing.babbling import Babbling, BabblingConfig, babble, joint_box
from devdraw.drawing.imitation import (
    Attempt,
    DrawingAgent,
    RecognitionSettings,
    RetrainSettings,
    RoundResult,
    incremental_imitation,
)
from devdraw.drawing.normalize import Normalizer
from devdraw.drawing.shapes import SHAPES, Region, demonstrations, fit_to_arm
from devdraw.errors import ConfigError

__all__ = [
    "DrawingConfig",
    "DrawingExperiment",
    "RunResult",
    "run_drawing",
    "table2",
    "PAPER_TABLE2",
    "ABLATIONS",
]

#: Table II of paper 1: roundness of the drawn circles.
PAPER_TABLE2: dict[str, dict[str, float]] = {
    "left": {"clockwise": 0.617, "anticlockwise": 0.703},
    "right": {"clockwise": 0.663, "anticlockwise": 0.103},
}

ARMS = ("right", "left")


@dataclass(frozen=True)
class DrawingConfig:
    """Everything one run of paper 1 depends on.

    Network: the ``drawing`` preset with 4 io units, ``n_fast`` / ``n_slow`` context units and
    time constants ``tau_*``, trained on babbling with ``train_updates`` Adam updates of size
    ``train_lr`` and closed-loop ratio ``train_closed_loop`` (1 = teacher forcing).
    Demonstrations: the six shapes, ``demo_steps`` frames, sized to ``shape_scale`` × the radius of
    the largest disc the arm reaches on the tablet, with speed profile ``demo_speed``, noise
    ``demo_noise`` (m) and start point ``demo_start``. ``joint_scaling`` "limits" maps each joint's
    limits to the sigmoid's [0.1, 0.9] (so the network's neutral output 0.5 is the middle of the
    joint range), "babbling" maps the babbling box instead. Body: ``arm`` "right"/"left", ``pen_offset``,
    ``motor`` (overrides of :class:`devdraw.arm.MotorModel`'s settings), ``tablet`` (overrides of
    :class:`devdraw.arm.PenTablet`'s). ``n_threads`` is the MTRNN's thread count.
    """

    arm: str = "right"
    seed: int = 0
    babbling: BabblingConfig = field(default_factory=BabblingConfig)
    n_fast: int = 20
    n_slow: int = 8
    tau_io: float = 2.0
    tau_fast: float = 5.0
    tau_slow: float = 70.0
    train_updates: int = 4000
    train_lr: float = 0.01
    train_closed_loop: float = 1.0
    recognition: RecognitionSettings = field(default_factory=RecognitionSettings)
    retrain: RetrainSettings = field(default_factory=RetrainSettings)
    rounds: int = 3
    shape_scale: float = 0.8
    demo_steps: int = 100
    demo_speed: str = "uniform"
    demo_noise: float = 0.0
    demo_start: str = "top"
    joint_scaling: str = "limits"
    pen_offset: tuple[float, float] = (0.0, 0.0)
    motor: dict[str, float] = field(default_factory=dict)
    tablet: dict[str, float] = field(default_factory=dict)
    n_threads: int = 1

    @classmethod
    def quick(cls, **overrides: Any) -> DrawingConfig:
        """A small, fast configuration for tests and smoke runs (seconds, not minutes)."""
        base = cls(
            babbling=BabblingConfig(n_sequences=16, n_steps=100),
            train_updates=150,
            recognition=RecognitionSettings(n_iterations=60),
            retrain=RetrainSettings(n_updates=40),
            rounds=2,
        )
        return replace(base, **overrides)

    def validate(self) -> None:
        if self.arm not in ARMS:
            raise ConfigError(f"arm must be 'right' or 'left', got {self.arm!r}")
        if not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {self.seed!r}")
        if int(self.rounds) < 1:
            raise ConfigError(f"rounds must be ≥ 1, got {self.rounds}")
        if int(self.train_updates) < 0:
            raise ConfigError(f"train_updates must be ≥ 0, got {self.train_updates}")
        if self.joint_scaling not in ("limits", "babbling"):
            raise ConfigError(f"joint_scaling must be 'limits' or 'babbling', got {self.joint_scaling!r}")
        if not 0.0 < self.shape_scale <= 1.0:
            raise ConfigError(f"shape_scale must lie in (0, 1], got {self.shape_scale}")
        self.babbling.validate()
        self.recognition.validate()

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["pen_offset"] = list(self.pen_offset)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> DrawingConfig:
        d = dict(d)
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ConfigError(f"unknown DrawingConfig settings: {sorted(unknown)}")
        if "babbling" in d:
            d["babbling"] = BabblingConfig(**d["babbling"])
        if "recognition" in d:
            d["recognition"] = RecognitionSettings(**d["recognition"])
        if "retrain" in d:
            d["retrain"] = RetrainSettings(**d["retrain"])
        if "pen_offset" in d:
            d["pen_offset"] = tuple(d["pen_offset"])
        return cls(**d)


@dataclass
class RunResult:
    """What one run produced, as plain data (picklable, JSON-able through :meth:`summary`).

    ``rounds[r][shape]`` holds that attempt's arrays (demonstration, reading, predicted_pen,
    commands, joints, u0_slow) and ``scores[r][shape]`` its scalar measures. ``analysis`` holds
    the Cs-space data of the figures; ``timings`` seconds per phase.
    """

    config: dict[str, Any]
    region: dict[str, Any]
    babbling_reading: np.ndarray
    babbling_stats: dict[str, float]
    train_loss: list[float]
    association: dict[str, float]
    rounds: list[dict[str, dict[str, np.ndarray]]]
    scores: list[dict[str, dict[str, Any]]]
    selected: list[list[str]]
    analysis: dict[str, Any]
    timings: dict[str, float]

    @property
    def arm(self) -> str:
        return str(self.config["arm"])

    @property
    def seed(self) -> int:
        return int(self.config["seed"])

    def summary(self) -> dict[str, Any]:
        """The scalars of the run, JSON-ready (no trajectories)."""
        a = self.analysis
        return {
            "arm": self.arm,
            "seed": self.seed,
            "config": self.config,
            "region": self.region,
            "babbling": self.babbling_stats,
            "train_loss_final": self.train_loss[-1] if self.train_loss else None,
            "association": self.association,
            "rounds": [{"round": r, "shapes": s, "selected": self.selected[r]} for r, s in enumerate(self.scores)],
            "cs": {
                "explained_variance_ratio": a.get("explained"),
                "shape_scores": {n: list(map(float, v)) for n, v in zip(a.get("names", []), a.get("shape_scores", []))},
                "babbling_familiarity": a.get("familiarity"),
                "direction_separation": a.get("direction_separation"),
                "circle_pair_rank": a.get("circle_pair_rank"),
            },
            "timings_s": self.timings,
        }


def _motor(config: DrawingConfig) -> object:
    from devdraw.arm import MotorModel

    return MotorModel.from_dict(config.motor) if config.motor else MotorModel()


def _tablet(config: DrawingConfig) -> object:
    from devdraw.arm import PenTablet

    return PenTablet.from_dict(config.tablet) if config.tablet else PenTablet.default()


def _turning_stats(reading: np.ndarray) -> dict[str, float]:
    """How babbling's pen paths curve: the fraction of their turning that is anticlockwise."""
    pos, neg = 0.0, 0.0
    for seq in reading:
        ok = np.all(np.isfinite(seq), axis=1)
        # Runs of consecutive readings, each long enough to have a heading.
        idx = np.flatnonzero(ok)
        if len(idx) < 3:
            continue
        breaks = np.flatnonzero(np.diff(idx) > 1)
        for run in np.split(idx, breaks + 1):
            p = seq[run]
            d = np.diff(p, axis=0)
            moving = np.linalg.norm(d, axis=1) > 2e-4
            d = d[moving]
            if len(d) < 2:
                continue
            h = np.arctan2(d[:, 1], d[:, 0])
            turn = np.angle(np.exp(1j * np.diff(h)))
            pos += float(turn[turn > 0].sum())
            neg += float(-turn[turn < 0].sum())
    total = pos + neg
    return {"anticlockwise_turning_fraction": pos / total if total > 0 else float("nan"), "total_turning_rad": total}


class DrawingExperiment:
    """One run of paper 1 for one arm and seed; see the module docstring."""

    def __init__(self, config: DrawingConfig | None = None) -> None:
        self.config = config or DrawingConfig()

    # --- Phase 1 -------------------------------------------------------------------------------

    def build_body(self) -> tuple[object, object, object]:
        """(arm, motor, tablet) of this run."""
        from devdraw.arm import NaoArm

        c = self.config
        c.validate()
        self.arm_ = NaoArm(c.arm, pen_offset=c.pen_offset)
        self.motor_ = _motor(c)
        self.tablet_ = _tablet(c)
        return self.arm_, self.motor_, self.tablet_

    def babble(self) -> Babbling:
        """Phase 1 data: body babbling (sets ``babbling_``)."""
        if not hasattr(self, "arm_"):
            self.build_body()
        t0 = time.perf_counter()
        self.babbling_ = babble(self.arm_, self.config.babbling, motor=self.motor_, tablet=self.tablet_, seed=self.config.seed)
        self._time("babble", t0)
        return self.babbling_

    def normalizer(self) -> Normalizer:
        """Joints scaled by their limits (or the babbling box), the pen by the tablet's active area."""
        t = self.tablet_
        joints = self.arm_.limits if self.config.joint_scaling == "limits" else joint_box(self.arm_, self.config.babbling, t)  # type: ignore[attr-defined]
        return Normalizer.for_arm(
            joints,
            (t.x_range[0], t.y_range[0]),  # type: ignore[attr-defined]
            (t.x_range[1], t.y_range[1]),  # type: ignore[attr-defined]
        )

    def new_network(self, n_sequences: int, *, seed: int | None = None) -> object:
        from devdraw import MTRNN, MTRNNConfig

        c = self.config
        cfg = MTRNNConfig.drawing(n_io=4, n_fast=c.n_fast, n_slow=c.n_slow, tau_io=c.tau_io, tau_fast=c.tau_fast, tau_slow=c.tau_slow)
        return MTRNN(cfg, n_sequences, seed=c.seed if seed is None else seed, n_threads=c.n_threads)

    def train_self_model(self, *, progress: bool = False) -> DrawingAgent:
        """Phase 1 training: the MTRNN learns babbling (sets ``agent_``, ``x_``, ``mask_``)."""
        if not hasattr(self, "babbling_"):
            self.babble()
        c = self.config
        t0 = time.perf_counter()
        norm = self.normalizer()
        self.x_, self.mask_ = self.babbling_.dataset(norm)
        net = self.new_network(len(self.x_))
        net.fit(self.x_, mask=self.mask_, closed_loop=c.train_closed_loop, n_updates=int(c.train_updates),  # type: ignore[attr-defined]
                optimizer="adam", lr=c.train_lr, progress=progress)
        self.train_loss_ = [float(v) for v in net.history_]  # type: ignore[attr-defined]
        self.agent_ = DrawingAgent(net, norm, self.arm_, motor=self.motor_, tablet=self.tablet_, recognition=c.recognition)
        self._time("train", t0)
        return self.agent_

    def association_check(self, *, n_sequences: int = 8) -> dict[str, float]:
        """Recognition on fresh babbling (not trained on): from the pen channels only, how well
        do the recognized states generate the joints that drew them? Compared with the same
        recognition through an untrained network. Errors are mean squared joint errors (rad²)."""
        c = self.config
        fresh_cfg = replace(c.babbling, n_sequences=max(1, int(n_sequences)))
        fresh = babble(self.arm_, fresh_cfg, motor=self.motor_, tablet=self.tablet_, seed=c.seed + 7919)
        joints, reading, prox = fresh.sequences()
        # Keep only sequences whose pen is read at least half the time (recognizable ones).
        keep = prox.mean(axis=1) >= 0.5
        if not keep.any():
            keep[:] = True
        joints, reading, prox = joints[keep], reading[keep], prox[keep]
        norm = self.agent_.normalizer
        x = np.full(joints.shape[:2] + (4,), 0.5)
        x[..., :2] = norm.channels(slice(0, 2)).transform(joints)
        mask = np.zeros_like(x)
        mask[:, 0, :2] = 1.0
        pen = norm.channels(slice(2, 4)).transform(reading)
        x[..., 2:] = np.where(np.isfinite(pen), pen, 0.5)
        mask[..., 2:] = prox[..., None].astype(float)
        out: dict[str, float] = {"n_sequences": float(len(x))}
        rs = c.recognition
        for label, net in (("trained", self.agent_.net), ("untrained", self.new_network(1, seed=c.seed + 1))):
            sd = net.state_dict()  # type: ignore[attr-defined]
            f0 = np.repeat(np.asarray(sd["u0_fast"]).mean(0, keepdims=True), len(x), 0)
            s0 = np.repeat(np.asarray(sd["u0_slow"]).mean(0, keepdims=True), len(x), 0)
            rec = net.recognize(x, mask=mask, closed_loop=rs.closed_loop, n_iterations=int(rs.n_iterations), lr=rs.lr,  # type: ignore[attr-defined]
                                infer=rs.infer, u0_fast=f0, u0_slow=s0)
            y = np.asarray(net.generate(rec.u0_fast, rec.u0_slow, x.shape[1], x=x, mask=mask, closed_loop=rs.closed_loop).outputs)  # type: ignore[attr-defined]
            q = norm.channels(slice(0, 2)).inverse(y[..., :2])
            pen_err = np.nanmean(np.where(mask[:, 1:, 2:] > 0, (y[:, 1:, 2:] - x[:, 1:, 2:]) ** 2, np.nan))
            out[f"{label}_joint_mse_rad2"] = float(np.mean((q[:, 1:] - joints[:, 1:]) ** 2))
            out[f"{label}_pen_loss"] = float(pen_err)
        return out

    # --- Phase 2 -------------------------------------------------------------------------------

    def region(self) -> Region:
        """The largest disc the arm reaches on the tablet (shapes are sized to it)."""
        if not hasattr(self, "region_"):
            self.region_ = fit_to_arm(self.arm_, self.tablet_)
        return self.region_

    def demonstrations(self) -> dict[str, np.ndarray]:
        """Step 1: the six shown shapes (name -> (demo_steps, 2) metres)."""
        c = self.config
        reg = self.region()
        return demonstrations(SHAPES, center=reg.center, radius=c.shape_scale * reg.radius, n_steps=c.demo_steps,
                              speed=c.demo_speed, noise=c.demo_noise, seed=c.seed, start=c.demo_start)

    def imitate(self, *, on_round: Callable[[RoundResult], object] | None = None) -> list[RoundResult]:
        """Phase 2: Steps 1-7 for ``config.rounds`` rounds (sets ``rounds_``)."""
        if not hasattr(self, "agent_"):
            self.train_self_model()
        t0 = time.perf_counter()
        self.demos_ = self.demonstrations()
        self.rounds_ = incremental_imitation(self.agent_, self.demos_, self.x_, self.mask_, rounds=int(self.config.rounds),
                                             retrain=self.config.retrain, seed=self.config.seed * 7 + 11, on_round=on_round)
        self._time("imitate", t0)
        return self.rounds_

    # --- analyses ------------------------------------------------------------------------------

    def analyze(self, *, bins: int = 24) -> dict[str, Any]:
        """Cs space (Figs. 7 and 8) with the final model, and babbling statistics.

        Cs0 is taken as the slow context *activation* at frame 0, sigmoid(u0_slow), so that it
        lives in the same space as the slow activations c_slow(t) the network runs through. The
        PCA is fitted on the six shapes' Cs0 of the last round (Fig. 7); babbling's c_slow(t) of
        every frame is projected on it and gridded (Fig. 8). ``direction_separation`` is the
        distance between the mean Cs0 of the clockwise and of the anticlockwise shapes over their mean
        RMS spread (8-D; > 1: the directions separate), ``circle_pair_rank`` the rank of the
        Circle(R)–Circle(L) distance among the 15 pairwise distances (1 = the closest pair). ``familiarity`` of a shape is the
        grid frequency of the cell its Cs0 falls in (what Fig. 8 shows), and ``distance`` the mean
        8-D distance from its Cs0 to the 20 nearest babbling slow states, in units of the babbling
        states' RMS spread (how far outside the part of Cs that babbling used it lies).
        """
        last = self.rounds_[-1]
        names = [a.name for a in last.attempts]
        cs0 = 1.0 / (1.0 + np.exp(-np.stack([a.u0_slow for a in last.attempts])))
        net = self.agent_.net
        sd = net.state_dict()  # type: ignore[attr-defined]
        n = len(self.x_)
        out = net.forward(self.x_, mask=self.mask_, closed_loop=self.config.train_closed_loop,  # type: ignore[attr-defined]
                          u0_fast=np.asarray(sd["u0_fast"])[:n], u0_slow=np.asarray(sd["u0_slow"])[:n])
        slow = np.asarray(out.slow).reshape(-1, cs0.shape[1])
        pca = PCA(2).fit(cs0)
        shape_scores = pca.transform(cs0)
        babble_scores = pca.transform(slow)
        babble_cs0 = pca.transform(1.0 / (1.0 + np.exp(-np.asarray(sd["u0_slow"])[:n])))
        allpts = np.vstack([shape_scores, babble_scores])
        lo, hi = allpts.min(axis=0), allpts.max(axis=0)
        pad = 0.08 * (hi - lo + 1e-9)
        extent = (lo[0] - pad[0], hi[0] + pad[0], lo[1] - pad[1], hi[1] + pad[1])
        grid = occupancy_grid(babble_scores, bins=bins, extent=extent)
        spread = float(np.sqrt(np.mean(np.sum((slow - slow.mean(axis=0)) ** 2, axis=1))))
        d_babble = np.sort(np.linalg.norm(slow[None] - cs0[:, None], axis=-1), axis=1)[:, :20]
        freq = grid.frequency_at(shape_scores)
        familiarity = {
            nm: {"grid_frequency": float(freq[i]), "distance": float(d_babble[i].mean() / max(spread, 1e-12))}
            for i, nm in enumerate(names)
        }
        # Paper's Fig. 7 claims: clockwise and anticlockwise separate; the two circles lie close.
        is_r = np.array([nm.endswith("_R") for nm in names])
        within = np.mean([np.sqrt(np.mean(np.sum((cs0[g] - cs0[g].mean(0)) ** 2, axis=1))) for g in (is_r, ~is_r)])
        separation = float(np.linalg.norm(cs0[is_r].mean(0) - cs0[~is_r].mean(0)) / max(within, 1e-12))
        pair = np.linalg.norm(cs0[:, None] - cs0[None], axis=-1)[np.triu_indices(len(names), 1)]
        circles = float(np.linalg.norm(cs0[names.index("circle_R")] - cs0[names.index("circle_L")]))
        circle_rank = int(np.sum(pair < circles)) + 1
        self.analysis_ = {
            "names": names,
            "direction_separation": separation,
            "circle_pair_rank": circle_rank,
            "shape_scores": shape_scores,
            "explained": [float(v) for v in pca.explained_variance_ratio_],
            "babble_scores": babble_scores,
            "babble_cs0": babble_cs0,
            "grid": grid,
            "familiarity": familiarity,
            "cs0_by_round": [np.stack([a.u0_slow for a in r.attempts]) for r in self.rounds_],
        }
        return self.analysis_

    # --- everything ----------------------------------------------------------------------------

    def run(self, *, progress: bool = False, on_round: Callable[[RoundResult], object] | None = None) -> RunResult:
        """All phases; returns :meth:`result`."""
        self.build_body()
        self.babble()
        self.train_self_model(progress=progress)
        t0 = time.perf_counter()
        self.association_ = self.association_check()
        self._time("association_check", t0)
        self.imitate(on_round=on_round)
        t0 = time.perf_counter()
        self.analyze()
        self._time("analyze", t0)
        return self.result()

    def result(self) -> RunResult:
        """The run as a :class:`RunResult`."""
        reading = self.babbling_.sequences()[1]
        stats = {"proximity_fraction": self.babbling_.proximity_fraction(), "n_targets": float(len(self.babbling_.targets))}
        stats.update(_turning_stats(reading))
        box = joint_box(self.arm_, self.config.babbling, self.tablet_)
        stats["joint_box_deg"] = np.rad2deg(box).tolist()  # type: ignore[assignment]
        rounds, scores, selected = [], [], []
        for r in self.rounds_:
            rounds.append({a.name: _attempt_arrays(a) for a in r.attempts})  # type: ignore[misc]
            scores.append({a.name: a.summary() for a in r.attempts})  # type: ignore[misc]
            selected.append([r.attempts[i].name for i in r.selected])  # type: ignore[misc]
        return RunResult(
            config=self.config.to_dict(),
            region=self.region().to_dict(),
            babbling_reading=reading,
            babbling_stats=stats,
            train_loss=self.train_loss_,
            association=getattr(self, "association_", {}),
            rounds=rounds,
            scores=scores,
            selected=selected,
            analysis=getattr(self, "analysis_", {}),
            timings=dict(getattr(self, "timings_", {})),
        )

    def _time(self, name: str, t0: float) -> None:
        if not hasattr(self, "timings_"):
            self.timings_: dict[str, float] = {}
        self.timings_[name] = self.timings_.get(name, 0.0) + time.perf_counter() - t0


def _attempt_arrays(a: Attempt) -> dict[str, np.ndarray]:
    return {
        "demonstration": a.demonstration,
        "reading": a.reading,
        "pen": a.pen,
        "predicted_pen": a.predicted_pen,
        "commands": a.commands,
        "joints": a.joints,
        "u0_slow": a.u0_slow,
        "u0_fast": a.u0_fast,
        "slow": a.slow,
    }


def _run_one(config: DrawingConfig, agent_dir: str | None = None) -> RunResult:
    exp = DrawingExperiment(config)
    result = exp.run()
    if agent_dir is not None:
        exp.agent_.save(Path(agent_dir) / f"agent_{config.arm}_seed{config.seed}.npz")
    return result


# --- many runs ---------------------------------------------------------------------------------


def table2(results: Sequence[RunResult], *, round_index: int = -1) -> dict[str, dict[str, dict[str, float]]]:
    """Table II: roundness of the clockwise (circle_R) and anticlockwise (circle_L) circles per arm,
    mean, sd (ddof = 1 when n > 1, else 0) and n over the runs, at round ``round_index``."""
    table: dict[str, dict[str, dict[str, float]]] = {}
    for arm in ARMS:
        runs = [r for r in results if r.arm == arm]
        if not runs:
            continue
        table[arm] = {}
        for direction, shape in (("clockwise", "circle_R"), ("anticlockwise", "circle_L")):
            vals = np.array([float(r.scores[round_index][shape]["roundness"]) for r in runs])
            sd = float(np.nanstd(vals, ddof=1)) if np.sum(np.isfinite(vals)) > 1 else 0.0
            table[arm][direction] = {"mean": float(np.nanmean(vals)), "sd": sd, "n": int(len(vals)),
                                     "values": [float(v) for v in vals], "paper": PAPER_TABLE2[arm][direction]}
    return table


def format_table2(table: dict[str, dict[str, dict[str, float]]], *, title: str = "Table II — roundness of drawn circles") -> str:
    """Table II as text: measured mean ± sd (n) beside the paper's value."""
    lines = [title, f"{'':10s} {'clockwise':>26s} {'anticlockwise':>26s}"]
    for arm, row in table.items():
        cells = []
        for d in ("clockwise", "anticlockwise"):
            c = row[d]
            cells.append(f"{c['mean']:.3f} ± {c['sd']:.3f} (paper {c['paper']:.3f})")
        lines.append(f"{arm + ' arm':10s} {cells[0]:>26s} {cells[1]:>26s}")
    return "\n".join(lines)


def _pool_context() -> mp.context.BaseContext:
    # Fork would copy a parent whose Rust thread pools may hold locks; spawn starts clean.
    return mp.get_context("spawn")


def _spawn_can_import_main() -> bool:
    """Spawned workers re-import ``__main__`` from its file; a script read from stdin has none."""
    import __main__

    path = getattr(__main__, "__file__", None)
    return path is None or os.path.exists(path)


def run_many(
    configs: Sequence[DrawingConfig],
    *,
    processes: int = 2,
    progress: bool = True,
    on_result: Callable[[RunResult], object] | None = None,
    agent_dir: str | os.PathLike[str] | None = None,
) -> list[RunResult]:
    """Runs every config (in a pool of ``processes``; 1 = in this process) and returns the results
    in the order of ``configs``. ``on_result`` is called as each run finishes; with ``agent_dir``
    each run's trained agent is saved there as ``agent_<arm>_seed<k>.npz`` (final model)."""
    from tqdm.auto import tqdm

    adir = None if agent_dir is None else os.fspath(agent_dir)
    if adir is not None:
        Path(adir).mkdir(parents=True, exist_ok=True)
    results: list[RunResult | None] = [None] * len(configs)
    bar = tqdm(total=len(configs), desc="drawing runs", unit="run", disable=not progress)
    try:
        if processes <= 1 or len(configs) == 1 or not _spawn_can_import_main():
            for i, c in enumerate(configs):
                bar.set_postfix_str(f"{c.arm} arm, seed {c.seed}")
                results[i] = _run_one(c, adir)
                if on_result is not None:
                    on_result(results[i])  # type: ignore[arg-type]
                bar.update(1)
        else:
            with ProcessPoolExecutor(max_workers=int(processes), mp_context=_pool_context()) as pool:
                futures = {pool.submit(_run_one, c, adir): i for i, c in enumerate(configs)}
                for fut in as_completed(futures):
                    i = futures[fut]
                    results[i] = fut.result()
                    if on_result is not None:
                        on_result(results[i])  # type: ignore[arg-type]
                    bar.set_postfix_str(f"{configs[i].arm} arm, seed {configs[i].seed} done")
                    bar.update(1)
    finally:
        bar.close()
    return [r for r in results if r is not None]


def _jsonable(o: Any) -> Any:
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    if isinstance(o, (np.floating, float)):
        v = float(o)
        return v if math.isfinite(v) else None
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.bool_,)):
        return bool(o)
    return o


def _write_text(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_run_folder(results: Sequence[RunResult], out: str | os.PathLike[str], *, extra: dict[str, Any] | None = None,
                     figures: bool = True) -> dict[str, Any]:
    """Writes results.json, table2.json, table2.csv, rounds.csv and the PNG figures into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t2 = table2(results)
    t2_first = table2(results, round_index=0)
    summary = {
        "format": "devdraw.drawing.run/1",
        "table2": t2,
        "table2_round0": t2_first,
        "runs": [r.summary() for r in results],
        **(extra or {}),
    }
    _write_text(out / "results.json", json.dumps(_jsonable(summary), indent=1))
    _write_text(out / "table2.json", json.dumps(_jsonable({"final_round": t2, "round0": t2_first}), indent=1))
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["arm", "direction", "round", "mean", "sd", "n", "paper", "values"])
    for label, tab in (("final", t2), ("0", t2_first)):
        for arm, row in tab.items():
            for d, c in row.items():
                w.writerow([arm, d, label, f"{c['mean']:.4f}", f"{c['sd']:.4f}", c["n"], c["paper"], " ".join(f"{v:.4f}" for v in c["values"])])
    _write_text(out / "table2.csv", buf.getvalue())
    buf = io.StringIO()
    w = csv.writer(buf)
    cols = ["recognition_loss", "error_prediction_mm2", "error_demonstration_mm2", "chamfer_mm", "roundness", "corner_sharpness",
            "proximity", "start_jump_deg", "start_alignment"]
    w.writerow(["arm", "seed", "round", "shape", *cols, "selected"])
    for r in results:
        for k, shapes in enumerate(r.scores):
            for name, s in shapes.items():
                w.writerow([r.arm, r.seed, k, name, *[("" if s[c] is None or not math.isfinite(float(s[c])) else f"{float(s[c]):.6g}") for c in cols],
                            int(name in r.selected[k])])
    _write_text(out / "rounds.csv", buf.getvalue())
    _write_text(out / "summary.md", summary_markdown(results, extra=extra))
    if figures:
        write_figures(results, out)
    return summary


def summary_markdown(results: Sequence[RunResult], *, extra: dict[str, Any] | None = None) -> str:
    """A short human-readable account of a run folder: Table II, the per-shape outcome from the
    first to the last round, how each drawing set off, and babbling statistics (measured values
    only, mean ± sd over seeds)."""

    def ms(vals: list[Any], fmt: str = ".3f") -> str:
        a = np.array([np.nan if v is None else float(v) for v in vals])
        if not np.isfinite(a).any():
            return "–"
        sd = float(np.nanstd(a, ddof=1)) if np.isfinite(a).sum() > 1 else 0.0
        return f"{np.nanmean(a):{fmt}} ± {sd:{fmt}}"

    lines = ["# devdraw drawing — results", ""]
    if extra:
        lines.append(f"{len(results)} runs, seeds {extra.get('seeds')}, wall time {extra.get('wall_time_s', float('nan')):.1f} s.")
        lines.append("")
    lines += ["## Table II: roundness of the drawn circles (final round)", "",
              "| arm | clockwise (devdraw) | paper | anticlockwise (devdraw) | paper |", "|---|---|---|---|---|"]
    for arm, row in table2(results).items():
        cw, acw = row["clockwise"], row["anticlockwise"]
        lines.append(f"| {arm} | {cw['mean']:.3f} ± {cw['sd']:.3f} | {cw['paper']:.3f} | {acw['mean']:.3f} ± {acw['sd']:.3f} | {acw['paper']:.3f} |")
    lines += ["", "## Per shape, round 0 → final round", "",
              "start alignment: cosine between how the drawing and the shown shape set off (first 5 frames); "
              "start jump: first joint command's distance from the start pose.", "",
              "| arm | shape | roundness r0 | roundness final | error to shown r0 (mm²) | final | corner sharpness r0 | final | start alignment r0 | start jump r0 (°) |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for arm in ARMS:
        runs = [r for r in results if r.arm == arm]
        if not runs:
            continue
        for shape in SHAPES:
            def col(key: str, k: int) -> str:
                fmt = ".0f" if key.startswith("error") else ".1f" if key.endswith("deg") else ".2f"
                return ms([r.scores[k][shape][key] for r in runs], fmt)
            lines.append(f"| {arm} | {shape} | {col('roundness', 0)} | {col('roundness', -1)} | {col('error_demonstration_mm2', 0)} | "
                         f"{col('error_demonstration_mm2', -1)} | {col('corner_sharpness', 0)} | {col('corner_sharpness', -1)} | "
                         f"{col('start_alignment', 0)} | {col('start_jump_deg', 0)} |")
    lines += ["", "## Babbling and Cs space", "", "| arm | pen on the tablet | anticlockwise share of babbling's turning | "
              "CW/CCW separation of Cs0 | rank of the circle pair's Cs0 distance (1–15) |", "|---|---|---|---|---|"]
    for arm in ARMS:
        runs = [r for r in results if r.arm == arm]
        if not runs:
            continue
        lines.append(f"| {arm} | {ms([r.babbling_stats['proximity_fraction'] for r in runs])} | "
                     f"{ms([r.babbling_stats['anticlockwise_turning_fraction'] for r in runs])} | "
                     f"{ms([r.analysis.get('direction_separation') for r in runs])} | {ms([r.analysis.get('circle_pair_rank') for r in runs])} |")
    return "\n".join(lines) + "\n"


def write_figures(results: Sequence[RunResult], out: Path) -> list[Path]:
    """Figs. 4, 5, 7, 8 (first seed of each arm), errors over rounds, and Table II as bars."""
    from devdraw.drawing import figures as F

    paths = []
    tablet = _tablet(DrawingConfig.from_dict(results[0].config))
    box = (*tablet.x_range, *tablet.y_range)  # type: ignore[attr-defined]
    for arm in ARMS:
        runs = [r for r in results if r.arm == arm]
        if not runs:
            continue
        r0 = runs[0]
        reg = (np.asarray(r0.region["center"]), float(r0.region["radius"]))
        paths.append(F.save(F.babbling_figure(r0.babbling_reading, tablet_box=box, region=reg,
                                              title=f"Body babbling, {arm} arm, seed {r0.seed} (Fig. 4)"), out / f"fig4_babbling_{arm}.png"))
        demos = {n: v["demonstration"] for n, v in r0.rounds[0].items()}
        drawn = [{n: v["reading"] for n, v in rd.items()} for rd in r0.rounds]
        pred = [{n: v["predicted_pen"] for n, v in rd.items()} for rd in r0.rounds]
        scores = [{n: _score_text(s) for n, s in sc.items()} for sc in r0.scores]
        paths.append(F.save(F.imitation_figure(demos, drawn, predicted=pred, scores=scores,
                                               title=f"Incremental imitation, {arm} arm, seed {r0.seed} (Fig. 5)"), out / f"fig5_imitation_{arm}.png"))
        a = r0.analysis
        if a:
            paths.append(F.save(F.cs0_pca_figure(a["shape_scores"], a["names"], explained=a["explained"],
                                                 title=f"Cs0 of the shapes, PCA, {arm} arm (Fig. 7)"), out / f"fig7_cs0_pca_{arm}.png"))
            paths.append(F.save(F.cs_grid_figure(a["shape_scores"], a["names"], a["grid"], babbling_cs0=a["babble_cs0"],
                                                 title=f"Cs space used during babbling, {arm} arm (Fig. 8)"), out / f"fig8_cs_grid_{arm}.png"))
    errors: dict[str, dict[str, np.ndarray]] = {}
    measured: dict[str, dict[str, np.ndarray]] = {}
    for arm in ARMS:
        runs = [r for r in results if r.arm == arm]
        if not runs:
            continue
        errors[arm] = {n: np.array([[float(sc[n]["error_demonstration_mm2"]) for sc in r.scores] for r in runs]) for n in SHAPES}
        measured[arm] = {d: np.array([float(r.scores[-1][s]["roundness"]) for r in runs]) for d, s in (("clockwise", "circle_R"), ("anticlockwise", "circle_L"))}
    paths.append(F.save(F.errors_figure(errors, title="Error to the shown shape over rounds (mean ± sd over seeds)"), out / "errors_over_rounds.png"))
    paths.append(F.save(F.roundness_figure(measured, PAPER_TABLE2), out / "table2_roundness.png"))
    return paths


def _score_text(s: dict[str, Any]) -> str:
    parts = [f"R {s['roundness']:.2f}" if s["roundness"] is not None and math.isfinite(s["roundness"]) else "R –"]
    cs = s.get("corner_sharpness")
    if cs is not None and math.isfinite(cs):
        parts.append(f"C {cs:.2f}")
    e = s.get("error_demonstration_mm2")
    if e is not None and math.isfinite(e):
        parts.append(f"e {e:.0f}mm²")
    return " ".join(parts)


def run_drawing(
    *,
    arms: Sequence[str] = ARMS,
    seeds: int | Sequence[int] = 5,
    base: DrawingConfig | None = None,
    out: str | os.PathLike[str] | None = None,
    processes: int = 2,
    progress: bool = True,
    on_result: Callable[[RunResult], object] | None = None,
    figures: bool = True,
) -> tuple[list[RunResult], dict[str, Any]]:
    """Runs ``base`` for every arm and seed; writes the run folder if ``out`` is given (with the
    trained agents in ``out/agents/``, loadable with :meth:`DrawingAgent.load`).

    Returns (results, summary dict with Table II). ``seeds`` is a count (0 … N−1) or a list.
    """
    base = base or DrawingConfig()
    for a in arms:
        if a not in ARMS:
            raise ConfigError(f"unknown arm {a!r}; choose from {ARMS} or 'both'")
    seed_list = list(range(int(seeds))) if isinstance(seeds, (int, np.integer)) else [int(s) for s in seeds]
    if not seed_list:
        raise ConfigError("need at least one seed")
    configs = [replace(base, arm=a, seed=s) for a in arms for s in seed_list]
    for c in configs:
        c.validate()
    t0 = time.perf_counter()
    agent_dir = None if out is None else Path(out) / "agents"
    results = run_many(configs, processes=processes, progress=progress, on_result=on_result, agent_dir=agent_dir)
    wall = time.perf_counter() - t0
    extra = {"wall_time_s": wall, "processes": processes, "seeds": seed_list, "arms": list(arms)}
    if out is not None:
        summary = write_run_folder(results, out, extra=extra, figures=figures)
    else:
        summary = {"table2": table2(results), "table2_round0": table2(results, round_index=0), **extra}
    return results, summary


#: Embodiment ablations (overrides of the default configuration) for ``devdraw drawing --ablation``.
ABLATIONS: dict[str, dict[str, Any]] = {
    "baseline": {},
    "first prediction held at the start pose": {"recognition": {"hold_start": 2}},
    "pen-only recognition, no start pose": {"recognition": {"start": "rest"}},
    "joints scaled by the babbling box": {"joint_scaling": "babbling"},
    "no outward roughness": {"motor": {"outward_roughness_sd": 0.0, "outward_lift_sd": 0.0}},
    "noiseless motor": {"motor": {"noise_sd": 0.0, "outward_roughness_sd": 0.0, "lift_sd": 0.0, "outward_lift_sd": 0.0}},
    "babbling over the full joint limits": {"babbling": {"box": "limits"}},
    "pen-uniform babbling": {"babbling": {"distribution": "pen"}},
    "shapes start at the bottom": {"demo_start": "bottom"},
}


def apply_overrides(base: DrawingConfig, overrides: dict[str, Any]) -> DrawingConfig:
    """``base`` with ``overrides`` applied; nested settings (babbling, recognition, retrain) and
    the motor/tablet dicts are merged key by key."""
    kw: dict[str, Any] = {}
    for k, v in overrides.items():
        cur = getattr(base, k)
        if k in ("babbling", "recognition", "retrain"):
            kw[k] = replace(cur, **v)
        elif k in ("motor", "tablet"):
            kw[k] = {**cur, **v}
        else:
            kw[k] = v
    return replace(base, **kw)


def _outcomes(results: Sequence[RunResult]) -> dict[str, dict[str, float]]:
    """Per arm: circle roundness (round 0 and final) and, for triangles and squares, the change
    of corner sharpness and of the error to the shown shape from round 0 to the final round."""
    out: dict[str, dict[str, float]] = {}
    for arm in ARMS:
        runs = [r for r in results if r.arm == arm]
        if not runs:
            continue
        row: dict[str, float] = {}

        def mean(vals: list[float]) -> float:
            a = np.asarray(vals, dtype=np.float64)
            return float(np.nanmean(a)) if np.isfinite(a).any() else float("nan")

        def val(x: Any) -> float:
            return float("nan") if x is None else float(x)

        for s in ("circle_R", "circle_L"):
            row[f"{s} roundness r0"] = mean([val(r.scores[0][s]["roundness"]) for r in runs])
            row[f"{s} roundness final"] = mean([val(r.scores[-1][s]["roundness"]) for r in runs])
            row[f"{s} start alignment r0"] = mean([val(r.scores[0][s]["start_alignment"]) for r in runs])
        for s in ("triangle_R", "triangle_L", "square_R", "square_L"):
            row[f"{s} sharpness final"] = mean([val(r.scores[-1][s]["corner_sharpness"]) for r in runs])
            row[f"{s} error change mm2"] = mean([val(r.scores[-1][s]["error_demonstration_mm2"]) - val(r.scores[0][s]["error_demonstration_mm2"]) for r in runs])
        row["babbling anticlockwise turning"] = mean([r.babbling_stats["anticlockwise_turning_fraction"] for r in runs])
        row["babbling proximity"] = mean([r.babbling_stats["proximity_fraction"] for r in runs])
        out[arm] = row
    return out


def write_ablation(
    variants: dict[str, dict[str, Any]],
    *,
    arms: Sequence[str] = ARMS,
    seeds: int | Sequence[int] = 5,
    base: DrawingConfig | None = None,
    out: str | os.PathLike[str],
    processes: int = 2,
    progress: bool = True,
) -> str:
    """Runs every ablation variant (overrides of ``base``) for the arms and seeds, writes
    ablation.json and ablation.csv into ``out`` and returns the table as text."""
    base = base or DrawingConfig()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table: dict[str, Any] = {}
    for name, overrides in variants.items():
        cfg = apply_overrides(base, overrides)
        results, _ = run_drawing(arms=arms, seeds=seeds, base=cfg, out=None, processes=processes, progress=progress, figures=False)
        table[name] = {"overrides": overrides, "outcomes": _outcomes(results), "table2": table2(results)}
    _write_text(out / "ablation.json", json.dumps(_jsonable(table), indent=1))
    cols = None
    buf = io.StringIO()
    w = csv.writer(buf)
    lines = []
    for name, entry in table.items():
        for arm, row in entry["outcomes"].items():
            if cols is None:
                cols = list(row)
                w.writerow(["variant", "arm", *cols])
            w.writerow([name, arm, *[f"{row[c]:.4f}" for c in cols]])
            lines.append(f"{name:34s} {arm:5s} circle R {row['circle_R roundness final']:.3f} (r0 {row['circle_R roundness r0']:.3f})"
                         f"  circle L {row['circle_L roundness final']:.3f} (r0 {row['circle_L roundness r0']:.3f})")
    _write_text(out / "ablation.csv", buf.getvalue())
    return "\n".join(lines)
