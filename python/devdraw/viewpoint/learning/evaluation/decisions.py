"""Which (object, action) an imitation's arm joints perform, plainly and with a margin.

- :func:`designed_trajectories`, :func:`designed_separation`: the robot's pre-designed arm joints
  for each (object, action) and how far apart they are.
- :func:`classify_robot_action` (:class:`RobotDecision`): the nearest designed trajectory to the
  generated arm joints; :data:`CHANCE` the decision's chance levels.
- Decisions with a margin (:func:`decide_with_margin`, :class:`MarginDecision`,
  :data:`DECISION_RATIO` fixed a priori: a factor is decided only when its nearest candidate is at
  least twice as near, in MSE, as the nearest with another value of that factor, else
  :data:`~.results.UNDECIDED`): from the generated arm joints (:func:`joint_decision`), and two
  decisions of one factor combined (:func:`combine_decisions`: the common answer, else undecided).
  The visual decision is :mod:`~.evaluation.visual`'s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from devdraw.errors import ConfigError, ShapeError
from devdraw.viewpoint.learning.evaluation.cycles import ARM_COLUMNS, phase_bounds
from devdraw.viewpoint.learning.results import UNDECIDED
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import ACTIONS

__all__ = [
    "CHANCE",
    "designed_trajectories",
    "designed_separation",
    "RobotDecision",
    "classify_robot_action",
    "DECISION_RATIO",
    "MarginDecision",
    "decide_with_margin",
    "joint_decision",
    "combine_decisions",
]


CHANCE: dict[str, float] = {"action": 0.5, "object": 0.5, "both": 0.25}
"""Chance levels of the imitation decision: two actions, two objects, four pairs."""


def designed_trajectories(phase_steps: Sequence[int], handover: str) -> dict[tuple[str, str], np.ndarray]:
    """The robot's pre-designed arm joints for each (object, action) with the world's ``handover``
    (:data:`~devdraw.viewpoint.world.tasks.HANDOVERS`), scaled to [−1, 1] like the dataset:
    (T, 8) per key, in :data:`~devdraw.viewpoint.world.robot.JOINT_NAMES` [2:] order."""
    out = {}
    steps = phase_bounds(phase_steps)
    for o in OBJECTS:
        for a in ACTIONS:
            arms = tasks.robot_plan(o, a, steps, handover).arms[:-1]
            q = np.zeros((len(arms), len(robot.JOINT_NAMES)))
            q[:, ARM_COLUMNS] = arms
            out[(o, a)] = robot.scale_joints(q, dtype=np.float64)[:, ARM_COLUMNS]
    return out


def designed_separation(phase_steps: Sequence[int], handover: str) -> dict[str, float]:
    """The MSE (scaled joints) over the imitation phase between every two designed trajectories
    (with the world's ``handover``), keyed ``"object/action vs object/action"``: how different
    the choices of the decision are."""
    nd, npass, ni, _ = phase_bounds(phase_steps)
    s0 = nd + npass
    plans = designed_trajectories(phase_steps, handover)
    keys = list(plans)
    return {
        f"{a[0]}/{a[1]} vs {b[0]}/{b[1]}": float(np.mean((plans[a][s0 : s0 + ni] - plans[b][s0 : s0 + ni]) ** 2))
        for i, a in enumerate(keys)
        for b in keys[i + 1 :]
    }


@dataclass(frozen=True)
class RobotDecision:
    """Which designed trajectory each generated imitation is nearest to: ``objects`` and
    ``actions`` (M,), ``distances`` (M, 4) mean squared distances (scaled joints) to the
    designed trajectories of ``keys`` (4 (object, action) pairs)."""

    objects: list[str]
    actions: list[str]
    distances: np.ndarray
    keys: list[tuple[str, str]]


def classify_robot_action(
    frames: np.ndarray, phase_steps: Sequence[int], *, handover: str, window: str = "imitation"
) -> RobotDecision:
    """Nearest pre-designed trajectory (with the world's ``handover``) to the arm joints of
    ``frames`` (M, T, ≥ 10) over the imitation phase (``window="imitation"``) or the passing and
    the imitation (``"robot"``)."""
    x = np.asarray(frames, dtype=np.float64)
    nd, npass, ni, _ = phase_bounds(phase_steps)
    if x.ndim != 3 or x.shape[2] < 10:
        raise ShapeError(f"frames must be (cycles, steps, >= 10) with the joints first, got {x.shape}")
    if window not in ("imitation", "robot"):
        raise ConfigError(f"window must be 'imitation' or 'robot', got {window!r}")
    a = nd + npass if window == "imitation" else nd
    b = nd + npass + ni
    plans = designed_trajectories(phase_steps, handover)
    keys = list(plans)
    arms = x[:, a:b, ARM_COLUMNS]
    dist = np.stack([np.mean((arms - plans[k][a:b][None]) ** 2, axis=(1, 2)) for k in keys], axis=1)
    best = np.argmin(dist, axis=1)
    return RobotDecision([keys[i][0] for i in best], [keys[i][1] for i in best], dist, keys)


DECISION_RATIO = 0.5
"""The margin, fixed a priori (never chosen on accuracies): a factor (object or action) is decided
only when the nearest candidate's mean squared distance is below ``DECISION_RATIO`` times that of
the nearest candidate with another value of that factor — at least twice as near — and is
:data:`UNDECIDED` otherwise (a tie, equal distances, is undecided)."""


@dataclass(frozen=True)
class MarginDecision:
    """Decisions with a margin on distances to candidates ``keys`` ((object, action) pairs):
    ``objects`` and ``actions`` (M,) a value of a key or :data:`UNDECIDED`, each decided on its
    own (:func:`decide_with_margin`); ``distances`` (M, K); ``ratio`` (M,) the nearest distance
    over the second nearest (NaN where a distance is not finite; 1 where both are 0)."""

    objects: list[str]
    actions: list[str]
    distances: np.ndarray
    keys: list[tuple[str, str]]
    ratio: np.ndarray


def decide_with_margin(
    distances: np.ndarray, keys: Sequence[tuple[str, str]], *, ratio: float = DECISION_RATIO
) -> MarginDecision:
    """Per row of ``distances`` (M, K) to the (object, action) ``keys``: the nearest key, and each
    factor (object, action) decided as the nearest key's only when its distance is below
    ``ratio`` × the distance of the nearest key that differs in that factor (:data:`DECISION_RATIO`);
    :data:`UNDECIDED` otherwise, or where a distance is not finite. Both factors are decided
    exactly when the nearest key is ``ratio``-times nearer than the second nearest."""
    d = np.asarray(distances, dtype=np.float64)
    ks = [(str(k[0]), str(k[1])) for k in keys]
    if d.ndim != 2 or d.shape[1] != len(ks) or len(ks) < 2:
        raise ShapeError(f"distances must be (cycles, {len(ks)}) for {len(ks)} >= 2 keys, got {d.shape}")
    if not 0.0 < float(ratio) < 1.0:
        raise ConfigError(f"ratio must lie in (0, 1), got {ratio}")
    objects, actions, ratios = [], [], []
    for row in d:
        if not np.all(np.isfinite(row)):
            objects.append(UNDECIDED)
            actions.append(UNDECIDED)
            ratios.append(math.nan)
            continue
        best = int(np.argmin(row))
        second = float(np.sort(row)[1])
        ratios.append(1.0 if second == 0.0 else float(row[best]) / second)
        decided = []
        for f in (0, 1):
            rival = min(float(row[j]) for j, k in enumerate(ks) if k[f] != ks[best][f])
            decided.append(ks[best][f] if row[best] < float(ratio) * rival else UNDECIDED)
        objects.append(decided[0])
        actions.append(decided[1])
    return MarginDecision(objects, actions, d, ks, np.array(ratios, dtype=np.float64))


def joint_decision(
    frames: np.ndarray, phase_steps: Sequence[int], *, handover: str, ratio: float = DECISION_RATIO
) -> MarginDecision:
    """The decision with a margin (:func:`decide_with_margin`) on the distances of the arm joints
    of ``frames`` (M, T, ≥ 10) to the designed trajectories over the imitation phase
    (:func:`classify_robot_action`'s)."""
    d = classify_robot_action(frames, phase_steps, handover=handover)
    return decide_with_margin(d.distances, d.keys, ratio=ratio)


def combine_decisions(a: Sequence[str], b: Sequence[str]) -> list[str]:
    """Per cycle, the common answer of two decisions of one factor, :data:`UNDECIDED` where they
    differ or either is undecided."""
    if len(a) != len(b):
        raise ShapeError(f"decisions of {len(a)} and {len(b)} cycles cannot be combined")
    return [x if x == y and x != UNDECIDED else UNDECIDED for x, y in zip(a, b, strict=True)]
