"""What a run of paper 1 produces, as typed data: one attempt's measures (:class:`Score`) and
arrays (:class:`AttemptArrays`), a round (:class:`RoundRecord`), babbling's statistics
(:class:`BabblingStats`), the association check (:class:`AssociationCheck`), the Cs-space analysis
(:class:`CsAnalysis`) and the whole run (:class:`RunResult`).

Everything here is plain data: picklable (a :class:`RunResult` crosses the process pool) and
turned into the run folder's JSON by the ``to_dict`` methods and :meth:`RunResult.summary`.
Errors are stored in the units of their names (mm², mm, degrees); NaN marks a measure that does
not apply (a circle's corner sharpness) or could not be taken (no pen reading).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from devdraw.analysis import OccupancyGrid
from devdraw.codec import Codec
from devdraw.drawing.config import DrawingConfig
from devdraw.drawing.imitation import Attempt, RoundResult
from devdraw.drawing.shapes import Region
from devdraw.errors import ConfigError

__all__ = [
    "Score",
    "AttemptArrays",
    "RoundRecord",
    "BabblingStats",
    "AssociationErrors",
    "AssociationCheck",
    "Familiarity",
    "CsAnalysis",
    "RunResult",
]


@dataclass(frozen=True)
class Score(Codec):
    """One attempt's scalar measures: ``recognition_loss`` (network units²), Step 5's
    ``error_prediction_mm2`` (reading vs the MTRNN's prediction) and ``error_demonstration_mm2``
    (reading vs the shown path), ``chamfer_mm``, ``roundness`` (4πS/L²), ``completeness``
    (fraction of a turn swept around the shown shape's centre), ``corner_sharpness``,
    ``proximity`` (fraction of frames with a reading), ``start_jump_deg`` and ``start_alignment``,
    and the error budget ``rms_fit_mm``, ``rms_consistency_mm``, ``rms_motor_mm`` (see
    :class:`~devdraw.drawing.imitation.Attempt`; NaN in run folders written before they existed)."""

    shape: str | None
    recognition_loss: float
    error_prediction_mm2: float
    error_demonstration_mm2: float
    chamfer_mm: float
    roundness: float
    completeness: float
    corner_sharpness: float
    proximity: float
    start_jump_deg: float
    start_alignment: float
    rms_fit_mm: float = float("nan")
    rms_consistency_mm: float = float("nan")
    rms_motor_mm: float = float("nan")

    @classmethod
    def of(cls, a: Attempt) -> Score:
        """The measures of a scored attempt, errors converted from m² / m."""
        return cls(
            shape=a.name,
            recognition_loss=a.recognition_loss,
            error_prediction_mm2=1e6 * a.error_prediction,
            error_demonstration_mm2=1e6 * a.error_demonstration,
            chamfer_mm=1e3 * a.chamfer,
            roundness=a.roundness,
            completeness=a.completeness,
            corner_sharpness=a.corner_sharpness,
            proximity=a.proximity,
            start_jump_deg=a.start_jump_deg,
            start_alignment=a.start_alignment,
            rms_fit_mm=1e3 * a.rms_fit,
            rms_consistency_mm=1e3 * a.rms_consistency,
            rms_motor_mm=1e3 * a.rms_motor,
        )

    @property
    def rms_demonstration_mm(self) -> float:
        """The time-aligned RMS distance (mm) of the drawing from the shown path."""
        return math.sqrt(self.error_demonstration_mm2) if self.error_demonstration_mm2 >= 0 else float("nan")


@dataclass(frozen=True)
class AttemptArrays:
    """The trajectories of one attempt (T frames): ``demonstration``, ``reading`` (NaN where
    none), ``pen`` and ``predicted_pen`` (T, 2) m; ``commands`` and ``joints`` (T, 2) rad;
    ``u0_fast`` (n_fast,) and ``u0_slow`` (n_slow,) the recognized initial states; ``slow``
    (T, n_slow) the slow context activations of the generation."""

    demonstration: np.ndarray
    reading: np.ndarray
    pen: np.ndarray
    predicted_pen: np.ndarray
    commands: np.ndarray
    joints: np.ndarray
    u0_slow: np.ndarray
    u0_fast: np.ndarray
    slow: np.ndarray

    @classmethod
    def of(cls, a: Attempt) -> AttemptArrays:
        """The record of what the imitation loop produced."""
        return cls(
            demonstration=a.demonstration,
            reading=a.reading,
            pen=a.pen,
            predicted_pen=a.predicted_pen,
            commands=a.commands,
            joints=a.joints,
            u0_slow=a.u0_slow,
            u0_fast=a.u0_fast,
            slow=a.slow,
        )


@dataclass(frozen=True)
class RoundRecord:
    """One round of one run: per shape (in demonstration order) its ``arrays`` and ``scores``,
    and the shapes ``selected`` for retraining."""

    round: int
    arrays: dict[str, AttemptArrays]
    scores: dict[str, Score]
    selected: list[str]

    @classmethod
    def of(cls, r: RoundResult) -> RoundRecord:
        """The record of what the imitation loop produced."""
        names = [a.name for a in r.attempts]
        if any(n is None for n in names):
            raise ConfigError("a round record needs named shapes, not user trajectories")
        return cls(
            round=r.round,
            arrays={str(a.name): AttemptArrays.of(a) for a in r.attempts},
            scores={str(a.name): Score.of(a) for a in r.attempts},
            selected=[str(r.attempts[i].name) for i in r.selected],
        )

    def to_dict(self) -> dict[str, Any]:
        """The round's scalars, as results.json holds them."""
        return {
            "round": self.round,
            "shapes": {n: s.to_dict() for n, s in self.scores.items()},
            "selected": self.selected,
        }


@dataclass(frozen=True)
class BabblingStats(Codec):
    """Babbling's measures: ``proximity_fraction`` (frames with a reading), ``n_targets`` (random
    targets reached), ``anticlockwise_turning_fraction`` and ``total_turning_rad`` of its pen
    paths, ``joint_box_deg`` (2, 2) the box its targets were drawn from ([min, max] per joint)."""

    proximity_fraction: float
    n_targets: float
    anticlockwise_turning_fraction: float
    total_turning_rad: float
    joint_box_deg: list[list[float]]


@dataclass(frozen=True)
class AssociationErrors:
    """How well states recognized from the pen alone generate the joints that drew it:
    ``joint_mse_rad2`` (rad²) and ``pen_loss`` (network units², observed frames only)."""

    joint_mse_rad2: float
    pen_loss: float


@dataclass(frozen=True)
class AssociationCheck:
    """The association check on ``n_sequences`` fresh babbling sequences: through the
    ``trained`` self-model and, as a control, through an ``untrained`` network."""

    n_sequences: int
    trained: AssociationErrors
    untrained: AssociationErrors

    def to_dict(self) -> dict[str, float]:
        """Plain data, as results.json holds it."""
        out = {"n_sequences": float(self.n_sequences)}
        for label, e in (("trained", self.trained), ("untrained", self.untrained)):
            out[f"{label}_joint_mse_rad2"] = e.joint_mse_rad2
            out[f"{label}_pen_loss"] = e.pen_loss
        return out


@dataclass(frozen=True)
class Familiarity:
    """Where a shape's Cs0 lies relative to babbling: ``grid_frequency`` of its cell in Fig. 8's
    grid, ``distance`` to the 20 nearest babbling slow states in units of their RMS spread."""

    grid_frequency: float
    distance: float


@dataclass(frozen=True)
class CsAnalysis:
    """Cs space with the final model (Figs. 7 and 8); see :func:`devdraw.drawing.analysis.cs_analysis`.

    ``names`` the shapes; ``shape_scores`` (6, 2) their Cs0 in the PCA plane, ``explained`` its two
    explained-variance ratios; ``babble_scores`` (S·T, 2) babbling's slow states and ``babble_cs0``
    (S, 2) its sequences' initial states in that plane; ``grid`` the occupancy of
    ``babble_scores``; ``familiarity`` per shape; ``direction_separation`` (with its exact
    permutation p-value ``direction_separation_p``) and ``circle_pair_rank`` Fig. 7's claims as
    numbers; ``cs0_by_round`` (6, n_slow) per round.
    """

    names: list[str]
    direction_separation: float
    direction_separation_p: float
    circle_pair_rank: int
    shape_scores: np.ndarray
    explained: list[float]
    babble_scores: np.ndarray
    babble_cs0: np.ndarray
    grid: OccupancyGrid
    familiarity: dict[str, Familiarity]
    cs0_by_round: list[np.ndarray]


@dataclass
class RunResult:
    """What one run (one arm, one seed) produced.

    ``babbling_reading`` (S, T, 2) m the babbling sequences' tablet readings; ``train_loss`` the
    self-model's loss before each training update; ``rounds`` one record per imitation round;
    ``association`` and ``analysis`` None when the run skipped them; ``timings`` seconds per phase.
    """

    config: DrawingConfig
    region: Region
    babbling_reading: np.ndarray
    babbling_stats: BabblingStats
    train_loss: list[float]
    association: AssociationCheck | None
    rounds: list[RoundRecord]
    analysis: CsAnalysis | None
    timings: dict[str, float]

    @property
    def arm(self) -> str:
        """ "right" or "left"."""
        return self.config.arm

    @property
    def seed(self) -> int:
        """The run's root seed."""
        return int(self.config.seed)

    def summary(self) -> dict[str, Any]:
        """The scalars of the run, JSON-ready (no trajectories): one entry of results.json."""
        a = self.analysis
        cs: dict[str, Any] = {
            "explained_variance_ratio": None if a is None else a.explained,
            "shape_scores": {}
            if a is None
            else {n: list(map(float, v)) for n, v in zip(a.names, a.shape_scores, strict=True)},
            "babbling_familiarity": None if a is None else {n: asdict(f) for n, f in a.familiarity.items()},
            "direction_separation": None if a is None else a.direction_separation,
            "direction_separation_p": None if a is None else a.direction_separation_p,
            "circle_pair_rank": None if a is None else a.circle_pair_rank,
        }
        return {
            "arm": self.arm,
            "seed": self.seed,
            "config": self.config.to_dict(),
            "region": self.region.to_dict(),
            "babbling": self.babbling_stats.to_dict(),
            "train_loss_final": self.train_loss[-1] if self.train_loss else None,
            "association": {} if self.association is None else self.association.to_dict(),
            "rounds": [r.to_dict() for r in self.rounds],
            "cs": cs,
            "timings_s": self.timings,
        }
