"""The internal states' measures beside Figs. 5 and 7–11 (section 4.3): how well labels separate
states (:class:`Separation`), Fig. 11's dispersion of the slow states (:class:`Dispersion`), and
all of them for one network (:class:`StateMeasures`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from devdraw.viewpoint.learning.results._json import _num

__all__ = ["Separation", "Dispersion", "StateMeasures"]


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
