"""The results of a paper-2 run, typed: what the evaluation computes and the report, the figures and
the viewer read.

Each class writes itself with ``to_dict()`` as the JSON of the run folder (``cae.json``,
``evaluation.json``, ``mtrnn.done``: the keys and values those files have always had) and reads
itself back with ``from_dict()``; a number JSON cannot hold (NaN) is written as ``null`` and read
back as NaN.

- :class:`ReconstructionStats`, :class:`CAEMetrics`: the CAE's reconstruction errors (``cae.json``).
- :class:`MTRNNTraining`: what the MTRNN's training took (``mtrnn.done``).
- :class:`PredictionStats`, :class:`SplitPrediction`: prediction errors per sequence split.
- :class:`ImitationRow`, :class:`ConditionSummary`, :class:`Imitation`: the imitation test.
- :class:`Separation`, :class:`Dispersion`, :class:`StateMeasures`: the internal states.
- :func:`beats_controls`: the verdict of the real network against the controls.
- :class:`ImitationMode`: the imitation test and its controls in one observation mode.
- :class:`Evaluation`: all of the evaluation (``evaluation.json``), the controls' imitation included.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

from devdraw.errors import ConfigError
from devdraw.stats import cluster_bootstrap_interval, wilson_interval

__all__ = [
    "demonstration_interval",
    "CONDITIONS",
    "CAE_GROUPS",
    "WORLD_GRIPS",
    "UNDECIDED",
    "MODALITIES",
    "ReconstructionStats",
    "CAEMetrics",
    "MTRNNTraining",
    "PredictionStats",
    "SplitPrediction",
    "ImitationRow",
    "DecisionSummary",
    "ConditionSummary",
    "DecisionInfo",
    "Imitation",
    "Separation",
    "Dispersion",
    "StateMeasures",
    "VERDICT_MEASURES",
    "verdict_value",
    "beats_controls",
    "control_verdicts",
    "ImitationMode",
    "Evaluation",
]

CONDITIONS: tuple[str, ...] = (
    "trained_combination",
    "untrained_combination",
    "heldout_relation",
    "validation",
    "seen_recording",
)
"""The imitation test's conditions: Table 2's combinations on recordings the MTRNN never trained on,
the other ten combinations, the held-out relations (the three of paper 2's claims); then the
validation recordings of Table 2's combinations (kept back for choosing settings, not a claim) and
the recordings the MTRNN trained on (:func:`~.training.mtrnn_split`)."""

WORLD_GRIPS: tuple[str, ...] = ("true_plan", "decided")
"""Whose grip schedule the world check can have executed the generated joints with: the true plan's
(the demonstrated object and action; today's) or the decided trajectory's (files from before)."""

UNDECIDED = "undecided"
"""What a decision with a margin says when its nearest candidate is not clearly the nearest
(:func:`~devdraw.viewpoint.learning.evaluation.decide_with_margin`)."""

MODALITIES: tuple[str, ...] = ("joints", "vision", "combined")
"""What the imitation's decisions with a margin read: the generated arm joints, the generated
visual features decoded through the CAE, and both (their common answer, else undecided)."""

CAE_GROUPS: tuple[str, ...] = ("trained", "untrained_recording", "heldout_relation")
"""The CAE's image groups: its training images, the recordings it kept back, the held-out relations."""


def _num(v: Any) -> float:
    """A JSON number back as a float (``null``, written for NaN, as NaN)."""
    return math.nan if v is None else float(v)


# --- the CAE and the MTRNN's training -------------------------------------------------------------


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


# --- prediction -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class PredictionStats:
    """Per-sequence errors summarised: ``mean``, ``worst`` (the paper's measure), ``best``, ``n``."""

    mean: float
    worst: float
    best: float
    n: int

    @classmethod
    def of(cls, errors: np.ndarray) -> PredictionStats:
        """The summary of per-sequence errors ``errors`` (S,)."""
        a = np.asarray(errors, dtype=np.float64)
        return cls(float(a.mean()), float(a.max()), float(a.min()), int(a.size))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PredictionStats:
        return cls(_num(d["mean"]), _num(d["worst"]), _num(d["best"]), int(d["n"]))


@dataclass(frozen=True)
class SplitPrediction:
    """One split's prediction errors: ``errors`` with the training's input mix r, ``one_step`` fed
    the recorded frames (r = 1), and the ``hold_last_baseline`` x̂_t = x_(t−1)."""

    errors: PredictionStats
    one_step: PredictionStats
    hold_last_baseline: PredictionStats

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.errors.to_dict(),
            "one_step": self.one_step.to_dict(),
            "hold_last_baseline": self.hold_last_baseline.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SplitPrediction:
        return cls(
            PredictionStats.from_dict(d),
            PredictionStats.from_dict(d["one_step"]),
            PredictionStats.from_dict(d["hold_last_baseline"]),
        )


# --- imitation ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ImitationRow:
    """One imitated cycle (a row of ``imitation.csv``): which it is (``index`` into the evaluated
    cycles, ``dataset`` ``"main"``/``"heldout"``, ``condition`` of :data:`CONDITIONS`, its
    ``object``, ``action``, ``position`` degrees, ``recording``), what the generated joints chose
    (``decided_*`` and whether right), whether the recorded joints are classified right, the
    ``imitation_mse`` of the generated frames over the imitation phase, what the toy did when the
    generated joints were executed (``world_*``: motion, lift and slide in metres, fraction of steps
    grasped, whether the motion is the demonstrated action) and when the recorded ones were
    (``reference_*``), and ``distances`` (4,) to the designed trajectories (not in the CSV).

    The ``decided_*`` / ``*_correct`` fields are the nearest designed trajectory without a margin
    (the decision of runs evaluated before the margins existed). The decisions with a margin
    (a value or :data:`UNDECIDED`): ``joint_action`` / ``joint_object`` from the arm joints, with
    ``joint_ratio`` the nearest distance over the second nearest; ``visual_action`` /
    ``visual_object`` / ``visual_ratio`` from the decoded visual features, with ``visual_distances``
    (4,) pixel MSE to each template (not in the CSV); ``combined_*`` their common answer. None (NaN,
    empty) where not decided (the visual and combined ones without a CAE)."""

    index: int
    dataset: str
    condition: str
    object: str
    action: str
    position: float
    recording: int
    decided_object: str
    decided_action: str
    action_correct: bool
    object_correct: bool
    recorded_action_correct: bool
    recorded_object_correct: bool
    imitation_mse: float
    world_motion: str
    world_lift_m: float
    world_slide_m: float
    world_grasped: float
    world_correct: bool
    reference_motion: str
    reference_correct: bool
    distances: list[float] = field(default_factory=list)
    joint_action: str | None = None
    joint_object: str | None = None
    joint_ratio: float = math.nan
    visual_action: str | None = None
    visual_object: str | None = None
    visual_ratio: float = math.nan
    combined_action: str | None = None
    combined_object: str | None = None
    visual_distances: list[float] = field(default_factory=list)

    def csv_row(self) -> dict[str, Any]:
        """The row of ``imitation.csv``: every field but ``distances`` and ``visual_distances``."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("distances", "visual_distances")}

    def decision(self, modality: str) -> tuple[str, str] | None:
        """(action, object) decided with a margin by ``modality`` of :data:`MODALITIES`; None where
        that decision was not made."""
        if modality not in MODALITIES:
            raise ConfigError(f"modality must be one of {', '.join(MODALITIES)}, got {modality!r}")
        prefix = {"joints": "joint", "vision": "visual", "combined": "combined"}[modality]
        a, o = getattr(self, f"{prefix}_action"), getattr(self, f"{prefix}_object")
        return None if a is None or o is None else (a, o)


@dataclass(frozen=True)
class DecisionSummary:
    """One modality's decisions with a margin over a condition's cycles: the fractions right
    (``action_accuracy``, ``object_accuracy``; an undecided cycle counts as not right) and
    undecided (``action_undecided``, ``object_undecided``)."""

    action_accuracy: float
    object_accuracy: float
    action_undecided: float
    object_undecided: float

    @classmethod
    def of(cls, decided: Sequence[tuple[str, str]], truth: Sequence[tuple[str, str]]) -> DecisionSummary:
        """The summary of ``decided`` (action, object) pairs against the demonstrated ``truth`` (non-empty)."""
        if len(decided) != len(truth) or not decided:
            raise ConfigError(f"{len(decided)} decisions for {len(truth)} cycles (need the same number, > 0)")
        n = len(decided)
        return cls(
            action_accuracy=sum(d[0] == t[0] for d, t in zip(decided, truth, strict=True)) / n,
            object_accuracy=sum(d[1] == t[1] for d, t in zip(decided, truth, strict=True)) / n,
            action_undecided=sum(d[0] == UNDECIDED for d in decided) / n,
            object_undecided=sum(d[1] == UNDECIDED for d in decided) / n,
        )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> DecisionSummary:
        return cls(**{f.name: _num(d[f.name]) for f in fields(cls)})


@dataclass(frozen=True)
class ConditionSummary:
    """The imitation test over the ``n`` cycles of one condition: fractions right (``action``,
    ``object``, ``both``), the toy moved as demonstrated (``world_success``; with the recorded
    joints ``reference_world_success``), the recorded joints classified right, the mean
    ``imitation_mse``; for held-out relations the action accuracy per relation (keys like ``"135"``);
    ``decisions``: per modality of :data:`MODALITIES` decided for every row, its
    :class:`DecisionSummary` (empty in files written before the decisions with a margin);
    ``demonstrations``: per distinct demonstration (:func:`demonstration_key`), [recordings,
    actions right, objects right], the clusters that the cluster bootstrap resamples (None in
    files written before it)."""

    n: int
    action_accuracy: float
    object_accuracy: float
    both_accuracy: float
    world_success: float
    reference_world_success: float
    recorded_action_accuracy: float
    recorded_object_accuracy: float
    imitation_mse: float
    per_relation_action_accuracy: dict[str, float] | None = None
    decisions: dict[str, DecisionSummary] = field(default_factory=dict)
    demonstrations: list[list[int]] | None = None

    @property
    def n_demonstrations(self) -> int | None:
        """The effective n: how many distinct demonstrations the ``n`` recordings show."""
        return None if self.demonstrations is None else len(self.demonstrations)

    @classmethod
    def of(
        cls, rows: Sequence[ImitationRow], *, relations: Sequence[float] | None = None, replicas: bool = False
    ) -> ConditionSummary:
        """The summary of ``rows`` (non-empty); ``relations``: also the action accuracy per relation;
        ``replicas``: the recordings of a combination replay one demonstration (the fixed world),
        so they count as one demonstration (:func:`demonstration_key`)."""

        def mean(v: Sequence[bool] | Sequence[float]) -> float:
            return float(np.mean(v))

        per_relation = None
        if relations is not None:
            per_relation = {f"{p:g}": mean([r.action_correct for r in rows if r.position == p]) for p in relations}
        truth = [(r.action, r.object) for r in rows]
        decisions = {}
        for m in MODALITIES:
            decided = [r.decision(m) for r in rows]
            if all(d is not None for d in decided):
                decisions[m] = DecisionSummary.of([d for d in decided if d is not None], truth)
        return cls(
            n=len(rows),
            action_accuracy=mean([r.action_correct for r in rows]),
            object_accuracy=mean([r.object_correct for r in rows]),
            both_accuracy=mean([r.action_correct and r.object_correct for r in rows]),
            world_success=mean([r.world_correct for r in rows]),
            reference_world_success=mean([r.reference_correct for r in rows]),
            recorded_action_accuracy=mean([r.recorded_action_correct for r in rows]),
            recorded_object_accuracy=mean([r.recorded_object_correct for r in rows]),
            imitation_mse=mean([r.imitation_mse for r in rows]),
            per_relation_action_accuracy=per_relation,
            decisions=decisions,
            demonstrations=_demonstrations(rows, replicas=replicas),
        )

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        if self.per_relation_action_accuracy is None:
            del d["per_relation_action_accuracy"]
        if self.decisions:
            d["decisions"] = {m: s.to_dict() for m, s in self.decisions.items()}
        else:
            del d["decisions"]
        if self.demonstrations is None:
            del d["demonstrations"]
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ConditionSummary:
        per = d.get("per_relation_action_accuracy")
        return cls(
            n=int(d["n"]),
            **{
                k: _num(d[k])
                for k in (
                    "action_accuracy",
                    "object_accuracy",
                    "both_accuracy",
                    "world_success",
                    "reference_world_success",
                    "recorded_action_accuracy",
                    "recorded_object_accuracy",
                    "imitation_mse",
                )
            },
            per_relation_action_accuracy=None if per is None else {k: _num(v) for k, v in per.items()},
            decisions={m: DecisionSummary.from_dict(v) for m, v in d.get("decisions", {}).items()},
            demonstrations=None
            if d.get("demonstrations") is None
            else [[int(x) for x in c] for c in d["demonstrations"]],
        )


def demonstration_interval(summaries: Sequence[ConditionSummary], measure: str) -> tuple[float, float, int] | None:
    """The cluster bootstrap 95 % interval (:func:`~devdraw.stats.cluster_bootstrap_interval`) of
    the ``measure`` (``"action"`` or ``"object"``) accuracy pooled over ``summaries``, resampling
    their distinct demonstrations, and how many there are (the effective n); None where a summary
    does not list its demonstrations (files written before them)."""
    if any(c.demonstrations is None for c in summaries):
        return None
    column = {"action": 1, "object": 2}[measure]
    clusters = [d for c in summaries for d in (c.demonstrations or [])]
    lo, hi = cluster_bootstrap_interval([d[column] for d in clusters], [d[0] for d in clusters])
    return lo, hi, len(clusters)


def demonstration_key(row: ImitationRow, *, replicas: bool) -> tuple[str, str, str, float, int]:
    """Which demonstration a row's recording shows: its dataset, object, action and relation, and
    its recording where each recording is a demonstration of its own (the varied world), or 0
    where the recordings of a combination replay one demonstration (``replicas``, the fixed world)."""
    return (row.dataset, row.object, row.action, float(row.position), 0 if replicas else int(row.recording))


def _demonstrations(rows: Sequence[ImitationRow], *, replicas: bool) -> list[list[int]]:
    """[recordings, actions right, objects right] per distinct demonstration of ``rows``, in key order."""
    out: dict[tuple[str, str, str, float, int], list[int]] = {}
    for r in rows:
        c = out.setdefault(demonstration_key(r, replicas=replicas), [0, 0, 0])
        c[0] += 1
        c[1] += int(bool(r.action_correct))
        c[2] += int(bool(r.object_correct))
    return [out[k] for k in sorted(out)]


@dataclass(frozen=True)
class DecisionInfo:
    """How the imitation's decisions with a margin were made: ``ratio`` (a factor is decided only
    when its nearest candidate is nearer than ``ratio`` × the nearest with another value of it),
    the visual decision's ``visual_stride`` (every how many steps of the imitation phase it
    compares) and ``visual_steps`` (images per cycle), ``template_cycles`` (the training cycles
    per ``"object/action"`` template; a cycle decided is left out of its own), and what decoding
    took over all the imitation tests of the run (the network's and the controls'):
    ``decoded_images``, ``decode_seconds``, ``compare_seconds`` (the templates' MSE)."""

    ratio: float
    visual_stride: int
    visual_steps: int
    template_cycles: dict[str, int]
    decoded_images: int
    decode_seconds: float
    compare_seconds: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> DecisionInfo:
        return cls(
            ratio=float(d["ratio"]),
            visual_stride=int(d["visual_stride"]),
            visual_steps=int(d["visual_steps"]),
            template_cycles={k: int(v) for k, v in d["template_cycles"].items()},
            decoded_images=int(d["decoded_images"]),
            decode_seconds=float(d["decode_seconds"]),
            compare_seconds=float(d["compare_seconds"]),
        )


@dataclass(frozen=True)
class Imitation:
    """The imitation test: the designed trajectories' ``keys`` ((object, action), the order of
    :attr:`ImitationRow.distances`), ``observe_steps``, the ``chance`` levels, the
    ``designed_separation`` (MSE between every two designed trajectories over the imitation), a
    :class:`ConditionSummary` per condition of :data:`CONDITIONS` that has cycles, and
    ``world_grip``: whose grip schedule the world check executed the generated joints with
    (:data:`WORLD_GRIPS`; ``"decided"`` in files written before it was recorded, which gripped on
    the decided trajectory's schedule); ``decision``: how the decisions with a margin were made
    (:class:`DecisionInfo`; None without a visual decision and in files from before);
    ``recordings``: which recordings of the trained combinations the MTRNN trained on
    (:data:`~.training.MTRNN_RECORDINGS`: ``"split"``, so ``trained_combination`` holds only
    recordings it never saw; ``"all"`` in files from before the split, where it saw them all);
    ``observe_steps``: how many steps of each cycle the arm joints were observed, and
    ``sensor_steps`` the head joints and vision where that differs (the fair mode; None: as long
    as the arms)."""

    keys: list[tuple[str, str]]
    observe_steps: int
    chance: dict[str, float]
    designed_separation: dict[str, float]
    conditions: dict[str, ConditionSummary]
    world_grip: str
    decision: DecisionInfo | None = None
    recordings: str = "all"
    sensor_steps: int | None = None

    def __post_init__(self) -> None:
        if self.world_grip not in WORLD_GRIPS:
            raise ConfigError(f"world_grip must be one of {', '.join(WORLD_GRIPS)}, got {self.world_grip!r}")
        if self.recordings not in ("split", "all"):
            raise ConfigError(f"recordings must be 'split' or 'all', got {self.recordings!r}")

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "keys": [list(k) for k in self.keys],
            "observe_steps": self.observe_steps,
            "chance": dict(self.chance),
            "designed_separation": dict(self.designed_separation),
            "world_grip": self.world_grip,
            "recordings": self.recordings,
            **{name: c.to_dict() for name, c in self.conditions.items()},
        }
        if self.decision is not None:
            d["decision"] = self.decision.to_dict()
        if self.sensor_steps is not None:
            d["sensor_steps"] = self.sensor_steps
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Imitation:
        return cls(
            keys=[(str(k[0]), str(k[1])) for k in d["keys"]],
            observe_steps=int(d["observe_steps"]),
            chance={k: float(v) for k, v in d["chance"].items()},
            designed_separation={k: _num(v) for k, v in d["designed_separation"].items()},
            conditions={c: ConditionSummary.from_dict(d[c]) for c in CONDITIONS if c in d},
            world_grip=str(d.get("world_grip", "decided")),
            decision=DecisionInfo.from_dict(d["decision"]) if "decision" in d else None,
            recordings=str(d.get("recordings", "all")),
            sensor_steps=None if d.get("sensor_steps") is None else int(d["sensor_steps"]),
        )


# --- internal states ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Separation:
    """How well labels separate states: the ``silhouette`` score in the full space, the accuracy of
    a cross-validated logistic probe (``probe_accuracy``) beside its majority-class ``chance``,
    over ``n`` states; the silhouette in the plane of the states' first two principal components
    (``silhouette_pc12``) and in that of the third and fourth (``silhouette_pc34``), the planes
    the paper's figures show; NaN where there is nothing to separate (and in files written before
    the planes were measured)."""

    silhouette: float
    probe_accuracy: float
    chance: float
    n: float
    silhouette_pc12: float = math.nan
    silhouette_pc34: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Separation:
        return cls(
            _num(d["silhouette"]),
            _num(d["probe_accuracy"]),
            _num(d["chance"]),
            _num(d["n"]),
            _num(d.get("silhouette_pc12")),
            _num(d.get("silhouette_pc34")),
        )


@dataclass(frozen=True)
class Dispersion:
    """Fig. 11: the mean pairwise distance between the slow states of one cycle per (action,
    object) at the start of the demonstration, of the robot's action and of the passing back, and at
    the end of the cycle; ``end_over_robot_start`` their ratio (do the cycles end where they began?)."""

    demonstration_start: float
    robot_start: float
    pass_back_start: float
    cycle_end: float
    end_over_robot_start: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Dispersion:
        return cls(**{f.name: _num(d[f.name]) for f in fields(cls)})


@dataclass(frozen=True)
class StateMeasures:
    """The numbers beside Figs. 5 and 7–11: each ``figN_<state>_<label>`` is how well ``label``
    separates that state (:class:`Separation`); ``fig7_heldout_between_neighbours`` the fraction
    of held-out-relation states nearest a neighbouring trained relation; ``fig11_dispersion``."""

    fig7_fast_demo_end_position: Separation
    fig7_heldout_between_neighbours: float
    fig8_slow_demo_end_action: Separation
    fig8_slow_demo_end_object: Separation
    fig9_slow_robot_start_combination: Separation
    fig9_slow_robot_start_action: Separation
    fig9_slow_robot_start_object: Separation
    fig10_fast_robot_step_combination: Separation
    fig10_fast_robot_step_position: Separation
    fig5_features_demo_start_position: Separation
    fig5_features_robot_start_object: Separation
    fig11_dispersion: Dispersion

    def separation(self, name: str) -> Separation:
        """The :class:`Separation` field ``name`` (e.g. ``"fig8_slow_demo_end_action"``)."""
        v = getattr(self, name)
        if not isinstance(v, Separation):
            raise KeyError(f"{name} is not a separation measure")
        return v

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.to_dict() if isinstance(v, (Separation, Dispersion)) else v
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> StateMeasures:
        kw: dict[str, Any] = {}
        for f in fields(cls):
            if f.name == "fig7_heldout_between_neighbours":
                kw[f.name] = _num(d[f.name])
            elif f.name == "fig11_dispersion":
                kw[f.name] = Dispersion.from_dict(d[f.name])
            else:
                kw[f.name] = Separation.from_dict(d[f.name])
        return cls(**kw)


# --- all of it ------------------------------------------------------------------------------------


VERDICT_MEASURES: tuple[str, ...] = ("action", "object", "combined_action", "combined_object")
"""The imitation measures the controls' verdict is given for (:func:`beats_controls`): the action
and object accuracy of the nearest designed trajectory, and those of the combined decision with a
margin (joints and vision agreeing; absent in files from before it)."""


def verdict_value(summary: ConditionSummary, measure: str) -> float | None:
    """The accuracy ``measure`` of :data:`VERDICT_MEASURES` in ``summary``; None where it was not
    measured (a combined decision in a file from before it)."""
    if measure not in VERDICT_MEASURES:
        raise ConfigError(f"measure must be one of {', '.join(VERDICT_MEASURES)}, got {measure!r}")
    if measure in ("action", "object"):
        return float(getattr(summary, f"{measure}_accuracy"))
    combined = summary.decisions.get("combined")
    return None if combined is None else float(getattr(combined, f"{measure.removeprefix('combined_')}_accuracy"))


def beats_controls(real: ConditionSummary, controls: Mapping[str, ConditionSummary], measure: str) -> bool | None:
    """Whether the real network beats every control on ``measure`` (:data:`VERDICT_MEASURES`:
    ``"action"``, ``"object"``, ``"combined_action"``, ``"combined_object"`` accuracy) in one
    condition. The rule, fixed in advance: the lower end of the real network's Wilson 95 %
    interval (round(accuracy · n) right of n) lies strictly above every control's point estimate.
    None when there is no control to beat or the measure was not made. A clear margin, not a
    significance test: it does not account for the controls' own sampling noise."""
    p = verdict_value(real, measure)
    if not controls or p is None:
        return None
    theirs = [verdict_value(c, measure) for c in controls.values()]
    if any(v is None for v in theirs):
        return None
    if real.n <= 0 or not math.isfinite(p):
        return False
    low, _ = wilson_interval(int(round(p * real.n)), real.n)
    return all(v is not None and low > v for v in theirs)


def _controls_to_dict(controls: Mapping[str, Mapping[str, ConditionSummary]]) -> dict[str, Any]:
    return {name: {c: s.to_dict() for c, s in per.items()} for name, per in controls.items()}


def _controls_from_dict(d: Mapping[str, Any]) -> dict[str, dict[str, ConditionSummary]]:
    return {name: {c: ConditionSummary.from_dict(per[c]) for c in CONDITIONS if c in per} for name, per in d.items()}


def control_verdicts(
    imitation: Imitation, controls: Mapping[str, Mapping[str, ConditionSummary]]
) -> dict[str, dict[str, bool]]:
    """Per condition of ``imitation`` and per measure of :data:`VERDICT_MEASURES`: does the real
    network beat every control of ``controls`` (:func:`beats_controls`)? Empty without controls."""
    out: dict[str, dict[str, bool]] = {}
    for name, real in imitation.conditions.items():
        ctl = {c: per[name] for c, per in controls.items() if name in per}
        verdicts = {m: beats_controls(real, ctl, m) for m in VERDICT_MEASURES}
        found = {m: v for m, v in verdicts.items() if v is not None}
        if found:
            out[name] = found
    return out


@dataclass(frozen=True)
class ImitationMode:
    """The imitation test in one observation mode (``observe``:
    :data:`~devdraw.viewpoint.learning.config.OBSERVE`, ``"demonstration"`` or
    ``"pass_to_robot"``): the network's :class:`Imitation` and each control's condition summaries
    (``controls``, as :attr:`Evaluation.controls`)."""

    observe: str
    imitation: Imitation
    controls: dict[str, dict[str, ConditionSummary]] = field(default_factory=dict)

    def control_verdicts(self) -> dict[str, dict[str, bool]]:
        """:func:`control_verdicts` of this mode."""
        return control_verdicts(self.imitation, self.controls)

    def to_dict(self) -> dict[str, Any]:
        return {
            "observe": self.observe,
            "imitation": self.imitation.to_dict(),
            "controls": _controls_to_dict(self.controls),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ImitationMode:
        return cls(
            observe=str(d["observe"]),
            imitation=Imitation.from_dict(d["imitation"]),
            controls=_controls_from_dict(d.get("controls", {})),
        )


@dataclass(frozen=True)
class Evaluation:
    """``evaluation.json``: ``prediction`` per sequence split, the ``imitation`` test, the internal
    ``states`` of the trained network and the same measures of an untrained one fed the same inputs
    (``states_untrained_network``), the ``closed_loop`` ratio r the network ran with, the
    relation whose cycles Fig. 11 follows (``fig11_position``, stored among the states), and the
    imitation test of each control (``controls``: control name → condition →
    :class:`ConditionSummary`, the names of
    :data:`~devdraw.viewpoint.learning.evaluation.CONTROLS`; empty in files written before the
    controls were run, and then not written). ``observe`` is the observation mode of
    ``imitation`` and ``controls`` (the run's ``ViewpointConfig.observe``; None in files from
    before it was recorded), ``other_modes`` the same test in the other observation modes
    (:class:`ImitationMode`; empty in files from before the two-mode rule, ``docs/viewpoint.md``)."""

    prediction: dict[str, SplitPrediction]
    imitation: Imitation
    states: StateMeasures
    states_untrained_network: StateMeasures
    closed_loop: float
    fig11_position: float
    controls: dict[str, dict[str, ConditionSummary]] = field(default_factory=dict)
    observe: str | None = None
    other_modes: dict[str, ImitationMode] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.observe is not None and self.observe in self.other_modes:
            raise ConfigError(f"the other observation modes repeat the main one, {self.observe!r}")
        if any(k != m.observe for k, m in self.other_modes.items()):
            raise ConfigError("other_modes must be keyed by each mode's observe")

    def control_verdicts(self) -> dict[str, dict[str, bool]]:
        """Per condition of the imitation test and per measure of :data:`VERDICT_MEASURES`: does the
        real network beat every control (:func:`beats_controls`)? Empty without controls."""
        return control_verdicts(self.imitation, self.controls)

    def main_mode(self) -> ImitationMode:
        """``imitation`` and ``controls`` as one :class:`ImitationMode`; a file from before
        ``observe`` was recorded names it ``"main"``."""
        return ImitationMode(self.observe or "main", self.imitation, self.controls)

    def modes(self) -> dict[str, ImitationMode]:
        """Every observation mode this evaluation ran the imitation test in, the main one first."""
        main = self.main_mode()
        return {main.observe: main, **self.other_modes}

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "prediction": {k: v.to_dict() for k, v in self.prediction.items()},
            "imitation": self.imitation.to_dict(),
            "states": {**self.states.to_dict(), "fig11_position": self.fig11_position},
            "states_untrained_network": self.states_untrained_network.to_dict(),
            "closed_loop": self.closed_loop,
        }
        if self.controls:
            d["controls"] = _controls_to_dict(self.controls)
        if self.observe is not None:
            d["observe"] = self.observe
        if self.other_modes:
            d["other_modes"] = {k: m.to_dict() for k, m in self.other_modes.items()}
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Evaluation:
        return cls(
            prediction={k: SplitPrediction.from_dict(v) for k, v in d["prediction"].items()},
            imitation=Imitation.from_dict(d["imitation"]),
            states=StateMeasures.from_dict(d["states"]),
            states_untrained_network=StateMeasures.from_dict(d["states_untrained_network"]),
            closed_loop=float(d["closed_loop"]),
            fig11_position=float(d["states"]["fig11_position"]),
            controls=_controls_from_dict(d.get("controls", {})),
            observe=str(d["observe"]) if "observe" in d else None,
            other_modes={k: ImitationMode.from_dict(v) for k, v in d.get("other_modes", {}).items()},
        )
