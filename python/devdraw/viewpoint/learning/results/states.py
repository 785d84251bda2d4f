"""The internal states' measures beside Figs. 5 and 7–11 (section 4.3): how well labels separate
states (:class:`Separation`), Fig. 11's dispersion of the slow states (:class:`Dispersion`), and
all of them for one network (:class:`StateMeasures`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from devdraw.codec import Codec

__all__ = ["Separation", "Dispersion", "StateMeasures"]


@dataclass(frozen=True)
class Separation(Codec):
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


@dataclass(frozen=True)
class Dispersion(Codec):
    """Fig. 11: the mean pairwise distance between the slow states of one cycle per (action,
    object) at the start of the demonstration, of the robot's action and of the passing back, and at
    the end of the cycle; ``end_over_robot_start`` their ratio (do the cycles end where they began?)."""

    demonstration_start: float
    robot_start: float
    pass_back_start: float
    cycle_end: float
    end_over_robot_start: float


@dataclass(frozen=True)
class StateMeasures(Codec):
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
