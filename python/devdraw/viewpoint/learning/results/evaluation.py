"""All of the evaluation (``evaluation.json``, :class:`Evaluation`): prediction, the imitation test
and its controls in each observation mode (:class:`ImitationMode`), the internal states; and the
verdict of the real network against the controls (:func:`beats_controls`, :func:`control_verdicts`
over :data:`VERDICT_MEASURES`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from devdraw.codec import OMIT_EMPTY, OMIT_NONE, Codec
from devdraw.errors import ConfigError
from devdraw.stats import wilson_interval
from devdraw.viewpoint.learning.results.imitation import CONDITIONS, ConditionSummary, Imitation
from devdraw.viewpoint.learning.results.prediction import SplitPrediction
from devdraw.viewpoint.learning.results.states import StateMeasures

__all__ = [
    "VERDICT_MEASURES",
    "verdict_value",
    "beats_controls",
    "control_verdicts",
    "ImitationMode",
    "Evaluation",
]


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
class ImitationMode(Codec):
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


@dataclass(frozen=True)
class Evaluation(Codec):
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
    # not written while empty / None: files from before the controls, the observation modes
    controls: dict[str, dict[str, ConditionSummary]] = field(default_factory=dict, metadata=OMIT_EMPTY)
    observe: str | None = field(default=None, metadata=OMIT_NONE)
    other_modes: dict[str, ImitationMode] = field(default_factory=dict, metadata=OMIT_EMPTY)

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # evaluation.json keeps ``fig11_position`` among the states (every file so far)
        states = dict(d["states"])
        return {**d, "states": states, "fig11_position": states.pop("fig11_position")}

    def _layout(self, d: dict[str, Any]) -> dict[str, Any]:
        # ``fig11_position`` written among the states (see _upgrade)
        d["states"] = {**d["states"], "fig11_position": d.pop("fig11_position")}
        return d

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
