"""The imitation test's results: one row per imitated cycle (:class:`ImitationRow`, ``imitation.csv``),
the summary of a condition's rows (:class:`ConditionSummary`, with a :class:`DecisionSummary` per
modality of :data:`MODALITIES` and its demonstrations for the cluster bootstrap,
:func:`demonstration_interval`), how the decisions with a margin were made
(:class:`DecisionInfo`) and the whole test (:class:`Imitation`, a summary per condition of
:data:`CONDITIONS`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from devdraw.codec import OMIT_EMPTY, OMIT_NONE, Codec
from devdraw.errors import ConfigError
from devdraw.stats import cluster_bootstrap_interval

__all__ = [
    "CONDITIONS",
    "WORLD_GRIPS",
    "UNDECIDED",
    "MODALITIES",
    "ImitationRow",
    "DecisionSummary",
    "ConditionSummary",
    "demonstration_interval",
    "demonstration_key",
    "DecisionInfo",
    "Imitation",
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
class DecisionSummary(Codec):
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


@dataclass(frozen=True)
class ConditionSummary(Codec):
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
    # not written while None / empty: files from before them do not have them
    per_relation_action_accuracy: dict[str, float] | None = field(default=None, metadata=OMIT_NONE)
    decisions: dict[str, DecisionSummary] = field(default_factory=dict, metadata=OMIT_EMPTY)
    demonstrations: list[list[int]] | None = field(default=None, metadata=OMIT_NONE)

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
class DecisionInfo(Codec):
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


@dataclass(frozen=True)
class Imitation(Codec):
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

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # evaluation.json writes each condition's summary under the condition's name (every file so
        # far; the codec's ``conditions`` gathers them); files from before ``world_grip`` was recorded
        # gripped on the decided trajectory's schedule ("decided")
        conditions = {c: d.pop(c) for c in CONDITIONS if c in d}
        return {"world_grip": "decided", **d, "conditions": conditions}

    def _layout(self, d: dict[str, Any]) -> dict[str, Any]:
        # the written order: keys … designed_separation, world_grip, recordings, the conditions by
        # name, then decision and sensor_steps where there are (None: not written; see _upgrade)
        tail = {k: d.pop(k) for k in ("decision", "sensor_steps") if d.get(k) is not None}
        conditions = d.pop("conditions")
        d.pop("decision", None), d.pop("sensor_steps", None)
        world_grip, recordings = d.pop("world_grip"), d.pop("recordings")
        return {**d, "world_grip": world_grip, "recordings": recordings, **conditions, **tail}

    def __post_init__(self) -> None:
        if self.world_grip not in WORLD_GRIPS:
            raise ConfigError(f"world_grip must be one of {', '.join(WORLD_GRIPS)}, got {self.world_grip!r}")
        if self.recordings not in ("split", "all"):
            raise ConfigError(f"recordings must be 'split' or 'all', got {self.recordings!r}")
