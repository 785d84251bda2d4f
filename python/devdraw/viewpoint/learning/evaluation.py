"""Paper 2's claims, measured (sections 4.1–4.2): reconstruction, prediction error, imitation.

- :func:`cae_metrics`: eq. 2 over the CAE's training images, the recordings it kept back and the
  held-out relations, beside the mean-image predictor (:class:`~.results.CAEMetrics`).
- :func:`prediction_errors`: eq. 5–6 per sequence (one-step prediction, inputs observed), the
  paper's "worst case" being the maximum over sequences; :func:`hold_last_errors` the same for
  the trivial predictor x̂_t = x_{t−1}, as a yardstick; :func:`evaluate_prediction` both for every
  split (:class:`~.results.SplitPrediction`).
- :func:`imitate`: a cycle the network never saw is observed up to a step (by default the end of
  the passing: the whole demonstration and the hand-over), then the network runs closed loop —
  every channel, joints and vision, is its own prediction — through the robot's imitation.
- :func:`designed_trajectories` / :func:`classify_robot_action`: which (object, action) the
  generated arm joints of the imitation perform, by the nearest pre-designed robot trajectory.
- Decisions with a margin (:func:`decide_with_margin`, :data:`DECISION_RATIO` fixed a priori: a
  factor is decided only when its nearest candidate is at least twice as near, in MSE, as the
  nearest with another value of that factor, else :data:`UNDECIDED`): from the generated arm
  joints (:func:`joint_decision`), from the generated visual features decoded through the CAE and
  compared with the mean recorded images of each (object, action) over the CAE's training cycles
  (:class:`VisualTemplates`, :class:`VisualDecider`; a decided cycle is left out of its own
  template), and both (:func:`combine_decisions`: the common answer, else undecided).
- :func:`execute_imitation`: the generated arm joints driven in the world (contact physics of the
  imitation phase, :func:`devdraw.viewpoint.world.physics.simulate_phase`) and how the toy moved;
  the hands grip on the true plan's schedule (:data:`WORLD_GRIP`), independent of the decision.
- :func:`imitation_rows`, :func:`evaluate_imitation`: all of that per evaluated cycle
  (:class:`EvaluationCycles`) and per condition (:class:`~.results.Imitation`).
- :data:`CONTROLS`, :func:`control_imitation_rows`: the same imitation test for the controls —
  vision removed and head joints removed while observed (:func:`control_frames`: the channels
  replaced by their mean over the training sequences, :func:`training_mean`), an untrained
  network and a network trained on demonstrations shuffled between cycles — whose summaries
  :meth:`~.results.Evaluation.control_verdicts` sets against the real network's.

The internal states (section 4.3) are :mod:`devdraw.viewpoint.learning.analysis`'s. Step indexing:
``outputs[:, t]`` predicts frame t, having consumed frames 0 … t − 1.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from devdraw.errors import ConfigError, DivergenceError, ShapeError
from devdraw.mtrnn import MTRNN, MTRNNOutput
from devdraw.viewpoint.learning.results import (
    CAE_GROUPS,
    CONDITIONS,
    MODALITIES,
    UNDECIDED,
    CAEMetrics,
    ConditionSummary,
    DecisionInfo,
    Imitation,
    ImitationRow,
    PredictionStats,
    ReconstructionStats,
    SplitPrediction,
)
from devdraw.viewpoint.learning.sequences import SequenceSet, combination_key, is_trained
from devdraw.viewpoint.learning.settings import CAESettings
from devdraw.viewpoint.learning.training import N_JOINTS, cae_split, sensorimotor_frames
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.dataset import ViewpointDataset
from devdraw.viewpoint.world.physics import CycleConfig, simulate_phase
from devdraw.viewpoint.world.scene import OBJECTS, TABLE_HEIGHT, object_model
from devdraw.viewpoint.world.tasks import ACTIONS, HandTrack, Plane

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.cae import CAE

__all__ = [
    "ARM_COLUMNS",
    "CHANCE",
    "WORLD_GRIP",
    "phase_bounds",
    "mean_initial_state",
    "prediction_errors",
    "hold_last_errors",
    "evaluate_prediction",
    "observation_mask",
    "imitate",
    "designed_trajectories",
    "designed_separation",
    "RobotDecision",
    "classify_robot_action",
    "UNDECIDED",
    "DECISION_RATIO",
    "MODALITIES",
    "MarginDecision",
    "decide_with_margin",
    "joint_decision",
    "combine_decisions",
    "Decoder",
    "cycle_id",
    "visual_steps",
    "VisualTemplates",
    "VisualDecider",
    "Execution",
    "execute_imitation",
    "motion_of",
    "conditions_of",
    "EvaluationCycles",
    "reference_executions",
    "imitation_rows",
    "condition_summaries",
    "evaluate_imitation",
    "HEAD_COLUMNS",
    "VISION_COLUMNS",
    "INPUT_CONTROLS",
    "CONTROLS",
    "training_mean",
    "remove_channels",
    "control_frames",
    "control_imitation_rows",
    "cae_metrics",
    "reconstruction_examples",
]

ARM_COLUMNS = slice(2, 10)
"""Where the eight arm joints sit in a frame (after HeadYaw, HeadPitch)."""

LIFT_THRESHOLD = 0.03
"""A toy raised more than this (m) during the imitation was lifted: move-up (designed: 6 cm)."""
SLIDE_THRESHOLD = 0.025
"""A toy displaced sideways more than this (m) without being lifted was slid: move-side (designed: 5 cm)."""

WORLD_GRIP = "true_plan"
"""Whose grip schedule the world check executes the generated joints with: the true plan's (the
demonstrated object and action), recorded in :attr:`~.results.Imitation.world_grip`. Files
written before this was recorded used the decided trajectory's (``"decided"``)."""


def phase_bounds(phase_steps: Sequence[int]) -> tuple[int, int, int, int]:
    """(n_demo, n_pass, n_imit, n_back): the steps of the cycle's four phases."""
    nd, npass, ni, nb = (int(p) for p in phase_steps)
    return nd, npass, ni, nb


def mean_initial_state(net: MTRNN, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(u0_fast (n, n_fast), u0_slow (n, n_slow)): the mean of the trained sequences' initial
    states, repeated — where a new sequence starts."""
    sd = net.state_dict()
    f = np.asarray(sd["u0_fast"], dtype=np.float64).mean(axis=0, keepdims=True)
    s = np.asarray(sd["u0_slow"], dtype=np.float64).mean(axis=0, keepdims=True)
    return np.repeat(f, n, axis=0), np.repeat(s, n, axis=0)


def _per_sequence_mse(y: np.ndarray, x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Eq. 5–6 for each sequence: mean over its real steps t ≥ 1 and its channels, (S,)."""
    err = (y[:, 1:] - x[:, 1:]) ** 2 * mask[:, 1:]
    return err.sum(axis=(1, 2)) / np.maximum(mask[:, 1:].sum(axis=(1, 2)), 1.0)


def prediction_errors(
    net: MTRNN,
    sequences: SequenceSet,
    *,
    closed_loop: float | np.ndarray = 1.0,
    trained: bool = False,
) -> np.ndarray:
    """Eq. 5–6 per sequence (S,): the network predicts every frame from the observed previous
    ones (ratio ``closed_loop``, as in training). ``trained``: the sequences are the training
    ones and start from their learned initial states; otherwise from :func:`mean_initial_state`."""
    if trained:
        if len(sequences) != net.n_sequences:
            raise ShapeError(f"{len(sequences)} sequences for a network trained on {net.n_sequences}")
        out = net.forward(sequences.x, mask=sequences.mask, closed_loop=closed_loop)
    else:
        f0, s0 = mean_initial_state(net, len(sequences))
        out = net.forward(sequences.x, mask=sequences.mask, closed_loop=closed_loop, u0_fast=f0, u0_slow=s0)
    return _per_sequence_mse(np.asarray(out.outputs, dtype=np.float64), sequences.x.astype(np.float64), sequences.mask)


def hold_last_errors(sequences: SequenceSet) -> np.ndarray:
    """The per-sequence error (S,) of predicting each frame by the previous one — what a network
    that learned nothing but "nothing changes" would score."""
    y = np.concatenate([sequences.x[:, :1], sequences.x[:, :-1]], axis=1).astype(np.float64)
    return _per_sequence_mse(y, sequences.x.astype(np.float64), sequences.mask)


def observation_mask(
    n_cycles: int, phase_steps: Sequence[int], width: int, *, observe_steps: int, sensor_steps: int | None = None
) -> np.ndarray:
    """(n_cycles, T, width) float32: 1 for the first ``observe_steps`` steps of a cycle, 0 after;
    with ``sensor_steps`` the head joints and the visual features (every channel but the arm
    joints, :data:`ARM_COLUMNS`) are observed for their first ``sensor_steps`` steps instead."""
    t = sum(int(p) for p in phase_steps)
    for name, v in (("observe_steps", observe_steps), ("sensor_steps", sensor_steps)):
        if v is not None and not 1 <= int(v) <= t:
            raise ConfigError(f"{name} must lie in [1, {t}], got {v}")
    m = np.zeros((int(n_cycles), t, int(width)), dtype=np.float32)
    m[:, : int(observe_steps)] = 1.0
    if sensor_steps is not None:
        arms = np.zeros(int(width), dtype=bool)
        arms[ARM_COLUMNS] = True
        m[:, :, ~arms] = 0.0
        m[:, : int(sensor_steps), ~arms] = 1.0
    return m


def imitate(
    net: MTRNN,
    frames: np.ndarray,
    phase_steps: Sequence[int],
    *,
    observe_steps: int | None = None,
    sensor_steps: int | None = None,
    closed_loop: float | np.ndarray = 1.0,
    warmup: np.ndarray | None = None,
) -> MTRNNOutput:
    """Imitation of cycles ``frames`` (M, T, n): from the mean initial state, every channel is
    observed (ratio ``closed_loop``) for the first ``observe_steps`` steps (default: the
    demonstration and the passing), and generated closed loop after that; with ``sensor_steps``
    the head joints and vision are observed for that many steps instead (the fair mode: the arms
    through the demonstration, the head and vision through the passing; :func:`observation_mask`).
    ``warmup`` (W, n): frames observed in full before every cycle (a trained cycle and a hold, as
    in three of a training sequence's four slots), so the test cycle starts from wherever they
    leave the network instead of the mean initial state. Returns the forward pass over the cycles
    (the warm-up's steps cut off): ``outputs`` (M, T, n) the generated frames, ``fast`` / ``slow``
    the contexts."""
    x = np.asarray(frames)
    if x.ndim != 3:
        raise ShapeError(f"frames must be (cycles, steps, width), got shape {x.shape}")
    nd, npass, ni, nb = phase_bounds(phase_steps)
    if x.shape[1] != nd + npass + ni + nb:
        raise ShapeError(f"cycles of {x.shape[1]} steps do not match phases {tuple(phase_steps)}")
    obs = nd + npass if observe_steps is None else int(observe_steps)
    mask = observation_mask(len(x), phase_steps, x.shape[2], observe_steps=obs, sensor_steps=sensor_steps)
    f0, s0 = mean_initial_state(net, len(x))
    if warmup is None:
        return net.forward(x, mask=mask, closed_loop=closed_loop, u0_fast=f0, u0_slow=s0)
    w = np.asarray(warmup, dtype=x.dtype)
    if w.ndim != 2 or w.shape[1] != x.shape[2] or len(w) < 1:
        raise ShapeError(f"warmup must be (steps, {x.shape[2]}), got shape {w.shape}")
    xw = np.concatenate([np.broadcast_to(w, (len(x), *w.shape)), x], axis=1)
    mw = np.concatenate([np.ones((len(x), len(w), x.shape[2]), dtype=mask.dtype), mask], axis=1)
    out = net.forward(xw, mask=mw, closed_loop=closed_loop, u0_fast=f0, u0_slow=s0)
    k = len(w)
    return MTRNNOutput(outputs=out.outputs[:, k:], fast=out.fast[:, k:], slow=out.slow[:, k:], loss=out.loss)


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


@dataclass(frozen=True)
class Execution:
    """The toy in the robot's hands during an executed imitation: ``lift`` (m) the most it rose,
    ``slide`` (m) its sideways displacement at the end (along the robot's left, +y), ``grasped``
    the fraction of steps the hands held it, ``motion`` the action this amounts to
    (``"move-up"``, ``"move-side"`` or ``"none"``), ``path`` (n·k + 1, 3) its (u, v, tilt) in the
    action plane (u along +y, v up, metres; tilt radians)."""

    lift: float
    slide: float
    grasped: float
    motion: str
    path: np.ndarray


def motion_of(lift: float, slide: float) -> str:
    """The action a toy's motion amounts to: lifted more than :data:`LIFT_THRESHOLD` → move-up;
    else slid more than :data:`SLIDE_THRESHOLD` → move-side; else none."""
    if lift > LIFT_THRESHOLD:
        return "move-up"
    if abs(slide) > SLIDE_THRESHOLD:
        return "move-side"
    return "none"


def execute_imitation(
    arm_joints: np.ndarray,
    *,
    object: str,
    start: np.ndarray,
    closed: np.ndarray,
    config: CycleConfig,
) -> Execution:
    """Drive the robot's arms along ``arm_joints`` ((n_imit + 1, 8) scaled to [−1, 1], at the
    step boundaries of the imitation phase) with the real toy ``object`` in the world, which starts
    at ``start`` (3,) metres (where the passing left it); the hands grip during the steps where
    ``closed`` (n_imit,) is True (the recorded channels hold no gripper, so the caller gives a
    grip schedule: :func:`imitation_rows` gives the true plan's, :data:`WORLD_GRIP`). Joints are
    clipped to their limits."""
    q_s = np.asarray(arm_joints, dtype=np.float64)
    n_imit = int(config.phase_steps[2])
    if q_s.shape != (n_imit + 1, 8):
        raise ShapeError(f"arm_joints must have shape ({n_imit + 1}, 8), got {q_s.shape}")
    cl = np.asarray(closed, dtype=bool)
    if cl.shape != (n_imit,):
        raise ShapeError(f"closed must have shape ({n_imit},), got {cl.shape}")
    full = np.zeros((len(q_s), len(robot.JOINT_NAMES)))
    full[:, ARM_COLUMNS] = np.clip(q_s, -1.0, 1.0)
    q = robot.unscale_joints(full)[:, ARM_COLUMNS]
    hands = [
        robot.arm_points(q[:, robot.ARM_JOINTS[s].start - 2 : robot.ARM_JOINTS[s].stop - 2], s)[:, 3]
        for s in ("left", "right")
    ]
    model = object_model(tasks.parse_object(object))
    p0 = np.asarray(start, dtype=np.float64)
    plane = Plane(origin=np.array([p0[0], p0[1], TABLE_HEIGHT]), e_u=np.array([0.0, 1.0, 0.0]))
    sil = tasks.silhouette(model, tasks.OBJECT_YAW_ROBOT, plane.e_u)
    uvw = plane.to_plane(p0)
    tracks = [HandTrack(h, cl, tasks.ROBOT_HAND_RADIUS) for h in hands]
    res = simulate_phase(
        silhouette=sil,
        mass=model.mass,
        plane=plane,
        start=(float(uvw[0]), max(float(uvw[1]), -sil.bottom), 0.0),
        hands=tracks,
        step_seconds=config.step_seconds,
        substeps=config.substeps,
    )
    path = res.poses
    lift = float(path[:, 1].max() - path[0, 1])
    slide = float(path[-1, 0] - path[0, 0])
    return Execution(lift, slide, float(np.mean(res.grasped)), motion_of(lift, slide), path)


def _execute_generated(
    arm_joints: np.ndarray, *, object: str, start: np.ndarray, closed: np.ndarray, config: CycleConfig
) -> Execution:
    """:func:`execute_imitation` of generated joints; a contact simulation that diverges (the toy
    flung more than a metre, or non-finite) is a failed imitation: motion ``"diverged"``, lift and
    slide NaN, an empty path. (Recorded joints never diverge, so their execution raises.)"""
    try:
        return execute_imitation(arm_joints, object=object, start=start, closed=closed, config=config)
    except DivergenceError:
        return Execution(math.nan, math.nan, math.nan, "diverged", np.empty((0, 3)))


# --- the whole evaluation ---------------------------------------------------------------------------

CHANCE: dict[str, float] = {"action": 0.5, "object": 0.5, "both": 0.25}
"""Chance levels of the imitation decision: two actions, two objects, four pairs."""


def evaluate_prediction(
    net: MTRNN, sequences: Mapping[str, SequenceSet], *, closed_loop: float
) -> tuple[dict[str, SplitPrediction], dict[str, np.ndarray]]:
    """Eq. 5–6 for every split of ``sequences`` (``"train"`` from its learned initial states, the
    others from the mean one) with the ratio ``closed_loop``, with r = 1 and for hold-last: (the
    summaries, the per-sequence errors (S,) with ``closed_loop``)."""
    summaries: dict[str, SplitPrediction] = {}
    per_sequence: dict[str, np.ndarray] = {}
    for name, s in sequences.items():
        trained = name == "train"
        e = prediction_errors(net, s, closed_loop=closed_loop, trained=trained)
        e1 = e if closed_loop == 1.0 else prediction_errors(net, s, closed_loop=1.0, trained=trained)
        per_sequence[name] = e
        summaries[name] = SplitPrediction(
            PredictionStats.of(e), PredictionStats.of(e1), PredictionStats.of(hold_last_errors(s))
        )
    return summaries, per_sequence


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


# --- the decision with a margin: joints, vision, both ---------------------------------------------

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


class Decoder(Protocol):
    """What the visual decision needs of the CAE: features (..., F) → images (..., H, W, C) in [−1, 1]."""

    def decode(self, features: np.ndarray, *, batch_size: int = ...) -> np.ndarray: ...


def cycle_id(label: Mapping[str, Any]) -> tuple[str, str, str, float, int]:
    """Which recorded cycle a label names: (dataset, object, action, position, recording); a
    dataset's labels without ``dataset`` are ``"main"``'s."""
    return (
        str(label.get("dataset", "main")),
        str(label["object"]),
        str(label["action"]),
        float(label["position"]),
        int(label["recording"]),
    )


def visual_steps(phase_steps: Sequence[int], stride: int) -> np.ndarray:
    """The steps (n',) of a cycle the visual decision compares: the imitation phase, every
    ``stride``-th step from its first."""
    if isinstance(stride, bool) or int(stride) < 1:
        raise ConfigError(f"the visual decision's stride must be >= 1, got {stride!r}")
    nd, npass, ni, _ = phase_bounds(phase_steps)
    return np.arange(nd + npass, nd + npass + ni, int(stride))


@dataclass(frozen=True, eq=False)
class VisualTemplates:
    """The recorded images of each (object, action) over the robot's imitation: ``sums``
    (K, n', H, W, C) float64 of the images in [−1, 1] at ``steps`` (n', every ``stride``-th step
    of the imitation) of the ``counts`` (K,)
    training cycles of ``keys`` (every relation: the robot's own view while it imitates does not
    depend on where the demonstrator sat); ``members`` maps each summed cycle's :func:`cycle_id`
    to (its key's index, its index in ``images``), the recordings (N, T, H, W, C) uint8 it came
    from, so that a cycle being decided is left out of its own template (:meth:`template`)."""

    keys: list[tuple[str, str]]
    stride: int
    steps: np.ndarray
    sums: np.ndarray
    counts: np.ndarray
    members: dict[tuple[str, str, str, float, int], tuple[int, int]]
    images: np.ndarray
    means: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "means",
            (self.sums / np.maximum(self.counts, 1).reshape(-1, *[1] * (self.sums.ndim - 1))).astype(np.float32),
        )

    @classmethod
    def of(
        cls,
        images: np.ndarray,
        labels: Sequence[Mapping[str, Any]],
        instances: Sequence[int],
        phase_steps: Sequence[int],
        *,
        stride: int = 1,
    ) -> VisualTemplates:
        """The templates of the training cycles ``instances`` of a dataset (its ``images`` (N, T,
        H, W, C) uint8 and ``labels``): the CAE's training recordings at the trained relations
        (:func:`~.training.cae_split`), never the recordings kept back or the held-out relations.
        Each (object, action) needs two cycles, so that one left out leaves a template."""
        x = np.asarray(images) if not isinstance(images, np.ndarray) else images
        if x.ndim != 5 or x.dtype != np.uint8:
            raise ShapeError(f"images must be uint8 (cycles, steps, H, W, C), got {x.dtype} {x.shape}")
        if len(labels) != len(x):
            raise ShapeError(f"{len(labels)} labels for {len(x)} recorded cycles")
        steps = visual_steps(phase_steps, stride)
        if x.shape[1] != sum(int(p) for p in phase_steps):
            raise ShapeError(f"cycles of {x.shape[1]} steps do not match phases {tuple(phase_steps)}")
        keys = [(o, a) for o in OBJECTS for a in ACTIONS]
        sums = np.zeros((len(keys), len(steps), *x.shape[2:]), dtype=np.float64)
        counts = np.zeros(len(keys), dtype=np.int64)
        members: dict[tuple[str, str, str, float, int], tuple[int, int]] = {}
        for i in instances:
            lab = labels[int(i)]
            k = keys.index((tasks.parse_object(lab["object"]), tasks.parse_action(lab["action"])))
            sums[k] += _unit(x[int(i)][steps])
            counts[k] += 1
            members[cycle_id(lab)] = (k, int(i))
        short = [f"{o}/{a}" for (o, a), n in zip(keys, counts, strict=True) if n < 2]
        if short:
            raise ConfigError(
                f"the visual templates need >= 2 training cycles per (object, action); {', '.join(short)} have fewer"
            )
        return cls(keys, int(stride), steps, sums, counts, members, x)

    def template(self, k: int, *, leave_out: tuple[str, str, str, float, int] | None = None) -> np.ndarray:
        """The mean image sequence (n', H, W, C) of key ``k``, without the cycle ``leave_out`` (a
        :func:`cycle_id`) when it is one of the key's."""
        member = self.members.get(leave_out) if leave_out is not None else None
        if member is not None and member[0] == k:
            own = _unit(self.images[member[1]][self.steps])
            return ((self.sums[k] - own) / (self.counts[k] - 1)).astype(np.float32)
        return self.means[k]

    def distances(self, images: np.ndarray, *, leave_out: tuple[str, str, str, float, int] | None = None) -> np.ndarray:
        """(K,) pixel MSE between ``images`` (n', H, W, C) in [−1, 1] and each key's template
        (leaving out ``leave_out``'s cycle, see :meth:`template`)."""
        y = np.asarray(images, dtype=np.float32)
        if y.shape != self.sums.shape[1:]:
            raise ShapeError(f"images must have shape {self.sums.shape[1:]} (the templates' steps), got {y.shape}")
        return np.array(
            [
                np.mean(np.square(y - self.template(k, leave_out=leave_out)), dtype=np.float64)
                for k in range(len(self.keys))
            ]
        )


class VisualDecider:
    """The visual decision: the generated visual features of the robot's imitation, at the
    templates' steps, decoded through ``decoder`` (the CAE) in batches of ``batch_size`` images,
    compared by pixel MSE with the :class:`VisualTemplates` of each (object, action); a cycle
    that trained the templates is compared with templates that leave it out. Counts what it
    decoded: ``decoded_images``, ``decode_seconds`` and ``compare_seconds`` over all its calls."""

    def __init__(self, decoder: Decoder, templates: VisualTemplates, *, batch_size: int = 500) -> None:
        if isinstance(batch_size, bool) or int(batch_size) < 1:
            raise ConfigError(f"batch_size must be >= 1, got {batch_size!r}")
        self.decoder = decoder
        self.templates = templates
        self.batch_size = int(batch_size)
        self.decoded_images = 0
        self.decode_seconds = 0.0
        self.compare_seconds = 0.0

    def distances(self, generated: np.ndarray, cycles: EvaluationCycles) -> np.ndarray:
        """(M, K) pixel MSE of each cycle's decoded generated imitation to each template; NaN for
        a cycle whose generated features are not finite."""
        g = np.asarray(generated)
        if g.ndim != 3 or g.shape[0] != len(cycles) or g.shape[2] <= N_JOINTS:
            raise ShapeError(f"generated frames must be ({len(cycles)}, steps, > {N_JOINTS}), got {g.shape}")
        steps = self.templates.steps
        feats = g[:, steps, VISION_COLUMNS].astype(np.float32)
        out = np.full((len(g), len(self.templates.keys)), np.nan)
        ok = [i for i in range(len(g)) if np.all(np.isfinite(feats[i]))]
        per_batch = max(1, self.batch_size // max(len(steps), 1))
        for s in range(0, len(ok), per_batch):
            idx = ok[s : s + per_batch]
            t0 = time.perf_counter()
            images = self.decoder.decode(feats[idx], batch_size=self.batch_size)
            self.decode_seconds += time.perf_counter() - t0
            self.decoded_images += len(idx) * len(steps)
            t0 = time.perf_counter()
            for j, i in enumerate(idx):
                out[i] = self.templates.distances(images[j], leave_out=cycle_id(cycles.labels[i]))
            self.compare_seconds += time.perf_counter() - t0
        return out

    def decide(
        self, generated: np.ndarray, cycles: EvaluationCycles, *, ratio: float = DECISION_RATIO
    ) -> MarginDecision:
        """:func:`decide_with_margin` on :meth:`distances`."""
        return decide_with_margin(self.distances(generated, cycles), self.templates.keys, ratio=ratio)

    def info(self, *, ratio: float = DECISION_RATIO) -> DecisionInfo:
        """The rule and what this decider decoded so far, for :class:`~.results.Imitation`."""
        t = self.templates
        return DecisionInfo(
            ratio=float(ratio),
            visual_stride=t.stride,
            visual_steps=len(t.steps),
            template_cycles={f"{o}/{a}": int(n) for (o, a), n in zip(t.keys, t.counts, strict=True)},
            decoded_images=self.decoded_images,
            decode_seconds=self.decode_seconds,
            compare_seconds=self.compare_seconds,
        )


def conditions_of(labels: Sequence[Mapping[str, Any]], roles: Mapping[str, Sequence[int]] | None = None) -> list[str]:
    """The imitation condition (:data:`~.results.CONDITIONS`) of each evaluated cycle: ``labels``
    with ``dataset`` ``"main"`` (first, in the main dataset's order, so that ``roles`` from
    :func:`~.training.mtrnn_split` index them) or ``"heldout"``. See :meth:`EvaluationCycles.of`."""
    test = None if roles is None else {int(i) for i in roles["test"]}
    validation = set() if roles is None else {int(i) for i in roles["validation"]}
    out = []
    for i, lab in enumerate(labels):
        if lab["dataset"] == "heldout":
            out.append("heldout_relation")
        elif not is_trained(*combination_key(lab)):
            out.append("untrained_combination")
        elif test is None or i in test:
            out.append("trained_combination")
        else:
            out.append("validation" if i in validation else "seen_recording")
    return out


@dataclass(frozen=True)
class EvaluationCycles:
    """The whole cycles the imitation test runs on: the trained relations' recordings, then the
    held-out relations'. ``frames`` (M, T, 10 + F) the sensorimotor frames; ``labels`` M dataset
    labels with ``dataset`` (``"main"`` or ``"heldout"``) added; ``conditions`` M of
    :data:`~.results.CONDITIONS`; ``object_starts`` (M, 3) where the passing left the toy
    (metres), where the robot's imitation starts."""

    frames: np.ndarray
    labels: list[dict[str, Any]]
    conditions: list[str]
    object_starts: np.ndarray

    @classmethod
    def of(
        cls,
        main: ViewpointDataset,
        heldout: ViewpointDataset,
        features_main: np.ndarray,
        features_heldout: np.ndarray,
        *,
        roles: Mapping[str, Sequence[int]] | None = None,
    ) -> EvaluationCycles:
        """The cycles of both datasets, with their CAE features (N, T, F) each. ``roles`` (from
        :func:`~.training.mtrnn_split` of ``main``) names what the MTRNN made of each recording of a
        trained combination: its ``"test"`` recordings are the condition ``trained_combination``
        (new recordings), its ``"validation"`` ones ``validation`` and those it only trained on
        ``seen_recording``; without ``roles`` every such recording is ``trained_combination``
        (runs from before the split)."""
        frames = np.concatenate(
            [sensorimotor_frames(main, features_main), sensorimotor_frames(heldout, features_heldout)]
        )
        labels = [dict(lab, dataset="main") for lab in main.labels] + [
            dict(lab, dataset="heldout") for lab in heldout.labels
        ]
        conditions = conditions_of(labels, roles)
        nd, npass, _, _ = phase_bounds(main.config.phase_steps)
        starts = np.stack([inst.object_positions[nd + npass] for ds in (main, heldout) for inst in ds])
        return cls(frames, labels, conditions, starts)

    def __len__(self) -> int:
        return len(self.labels)

    @property
    def position(self) -> np.ndarray:
        """(M,) float relations, degrees."""
        return np.array([lab["position"] for lab in self.labels])

    @property
    def action(self) -> np.ndarray:
        """(M,) object array of actions."""
        return np.array([lab["action"] for lab in self.labels], dtype=object)

    @property
    def object(self) -> np.ndarray:
        """(M,) object array of objects."""
        return np.array([lab["object"] for lab in self.labels], dtype=object)

    @property
    def on_trained(self) -> np.ndarray:
        """(M,) bool: recorded at a trained relation."""
        return np.array([lab["dataset"] == "main" for lab in self.labels])


def reference_executions(cycles: EvaluationCycles, config: CycleConfig) -> list[Execution]:
    """The recorded arm joints of every cycle's imitation executed in the world of ``config``
    with the true plan's grip: what the world check of a perfect imitation gives. It depends on
    the recordings alone, so one computation serves the network and every control."""
    nd, npass, ni, _ = phase_bounds(config.phase_steps)
    s0 = nd + npass
    return [
        execute_imitation(
            cycles.frames[i, s0 : s0 + ni + 1, ARM_COLUMNS],
            object=lab["object"],
            start=cycles.object_starts[i],
            closed=tasks.robot_plan(
                lab["object"], lab["action"], phase_bounds(config.phase_steps), config.handover
            ).closed,
            config=config,
        )
        for i, lab in enumerate(cycles.labels)
    ]


def imitation_rows(
    generated: np.ndarray,
    cycles: EvaluationCycles,
    config: CycleConfig,
    *,
    vision: VisualDecider | None = None,
    reference: Sequence[Execution] | None = None,
) -> list[ImitationRow]:
    """Each cycle's imitation: the decisions on the ``generated`` frames (M, T, n) — the nearest
    designed trajectory (``decided_*``), and with a margin (:data:`DECISION_RATIO`) from the arm
    joints (:func:`joint_decision`), from the visual features decoded through the CAE (``vision``,
    a :class:`VisualDecider`; without one the visual and combined decisions are not made) and
    both combined (:func:`combine_decisions`) — the decision on the recorded joints, and both
    joints executed in the world of ``config``. Both executions grip with the schedule of the
    *true* plan (:data:`WORLD_GRIP`: the demonstrated object and action's designed trajectory),
    never that of the decided one, so the world check does not depend on the decision: the toy
    moves as shown only if the generated arm joints carry it there (a contact simulation of
    generated joints that diverges counts as a failure, motion ``"diverged"``). ``reference``: the
    recorded joints' executions (:func:`reference_executions`), computed here when not given."""
    ps = config.phase_steps
    nd, npass, ni, _ = phase_bounds(ps)
    s0 = nd + npass
    frames = cycles.frames
    if generated.shape != frames.shape:
        raise ShapeError(f"generated frames {generated.shape} do not match the cycles' {frames.shape}")
    decision = classify_robot_action(generated, ps, handover=config.handover)
    recorded = classify_robot_action(frames, ps, handover=config.handover)
    joints = decide_with_margin(decision.distances, decision.keys)
    visual = None if vision is None else vision.decide(generated, cycles)
    if visual is not None and visual.keys != joints.keys:
        raise ShapeError(f"the visual templates' keys {visual.keys} are not the designed trajectories' {joints.keys}")
    refs = reference_executions(cycles, config) if reference is None else list(reference)
    if len(refs) != len(cycles):
        raise ShapeError(f"{len(refs)} reference executions for {len(cycles)} cycles")
    rows = []
    for i, lab in enumerate(cycles.labels):
        closed_true = tasks.robot_plan(lab["object"], lab["action"], phase_bounds(ps), config.handover).closed
        ex = _execute_generated(
            generated[i, s0 : s0 + ni + 1, ARM_COLUMNS],
            object=lab["object"],
            start=cycles.object_starts[i],
            closed=closed_true,
            config=config,
        )
        ref = refs[i]
        seen: dict[str, Any] = {}
        if visual is not None:
            seen = dict(
                visual_action=visual.actions[i],
                visual_object=visual.objects[i],
                visual_ratio=float(visual.ratio[i]),
                combined_action=combine_decisions([joints.actions[i]], [visual.actions[i]])[0],
                combined_object=combine_decisions([joints.objects[i]], [visual.objects[i]])[0],
                visual_distances=visual.distances[i].tolist(),
            )
        rows.append(
            ImitationRow(
                index=i,
                dataset=lab["dataset"],
                condition=cycles.conditions[i],
                object=lab["object"],
                action=lab["action"],
                position=lab["position"],
                recording=lab["recording"],
                decided_object=decision.objects[i],
                decided_action=decision.actions[i],
                action_correct=decision.actions[i] == lab["action"],
                object_correct=decision.objects[i] == lab["object"],
                recorded_action_correct=recorded.actions[i] == lab["action"],
                recorded_object_correct=recorded.objects[i] == lab["object"],
                imitation_mse=float(np.mean((generated[i, s0 : s0 + ni] - frames[i, s0 : s0 + ni]) ** 2)),
                world_motion=ex.motion,
                world_lift_m=ex.lift,
                world_slide_m=ex.slide,
                world_grasped=ex.grasped,
                world_correct=ex.motion == lab["action"],
                reference_motion=ref.motion,
                reference_correct=ref.motion == lab["action"],
                distances=decision.distances[i].tolist(),
                joint_action=joints.actions[i],
                joint_object=joints.objects[i],
                joint_ratio=float(joints.ratio[i]),
                **seen,
            )
        )
    return rows


def condition_summaries(
    rows: Sequence[ImitationRow], *, heldout_positions: Sequence[float], replicas: bool
) -> dict[str, ConditionSummary]:
    """A :class:`~.results.ConditionSummary` per condition of :data:`~.results.CONDITIONS` that
    ``rows`` hold (the held-out one also per relation of ``heldout_positions``); ``replicas``:
    the recordings of a combination replay one demonstration (the fixed world: its
    ``CycleConfig.demonstrator`` is None)."""
    conditions = {}
    for name in CONDITIONS:
        sel = [r for r in rows if r.condition == name]
        if sel:
            conditions[name] = ConditionSummary.of(
                sel, relations=heldout_positions if name == "heldout_relation" else None, replicas=replicas
            )
    return conditions


def evaluate_imitation(
    rows: Sequence[ImitationRow],
    *,
    phase_steps: Sequence[int],
    handover: str,
    observe_steps: int,
    heldout_positions: Sequence[float],
    decision: DecisionInfo | None = None,
    recordings: str = "all",
    sensor_steps: int | None = None,
    replicas: bool,
) -> Imitation:
    """The imitation test's summary: per condition of ``rows`` (the held-out one also per relation
    of ``heldout_positions``), beside the chance levels and the designed trajectories' separation
    (with the world's ``handover``); ``decision``: how the decisions with a margin were made
    (:meth:`VisualDecider.info`); ``recordings``: the MTRNN's recording policy; ``observe_steps``
    and ``sensor_steps`` how the cycles were observed (:class:`~.results.Imitation`)."""
    conditions = condition_summaries(rows, heldout_positions=heldout_positions, replicas=replicas)
    return Imitation(
        keys=list(designed_trajectories(phase_steps, handover)),
        observe_steps=int(observe_steps),
        chance=dict(CHANCE),
        designed_separation=designed_separation(phase_steps, handover),
        conditions=conditions,
        world_grip=WORLD_GRIP,
        decision=decision,
        recordings=recordings,
        sensor_steps=sensor_steps,
    )


# --- controls ---------------------------------------------------------------------------------------

HEAD_COLUMNS = slice(0, 2)
"""Where the two head joints (HeadYaw, HeadPitch) sit in a frame."""
VISION_COLUMNS = slice(N_JOINTS, None)
"""Where the visual features sit in a frame (after the ten joints)."""

INPUT_CONTROLS: dict[str, slice] = {"vision_removed": VISION_COLUMNS, "head_removed": HEAD_COLUMNS}
"""The controls that remove channels from the observed part of a cycle, and which channels:
``vision_removed`` the visual features, ``head_removed`` the two head joints (through which the
neck's tracking of the toy shows the action)."""

CONTROLS: tuple[str, ...] = (*INPUT_CONTROLS, "untrained_network", "demonstration_shuffled")
"""The controls the imitation test runs beside the real network, through the same cycles, decision
and world check: :data:`INPUT_CONTROLS` (the trained network fed cycles with channels replaced by
their training mean while observed), ``untrained_network`` (a network of the same sizes that
never trained, from the same mean-initial-state rule) and ``demonstration_shuffled`` (a network
trained like the real one on the same sequences with their demonstrations shuffled between
cycles, :func:`~.sequences.shuffle_demonstrations`, fed the unaltered cycles: what the rest of a
cycle alone teaches)."""


def training_mean(sequences: SequenceSet) -> np.ndarray:
    """(n,) float64: each channel's mean over the real (mask 1) steps of the training
    ``sequences`` — the frames the network trained on, holds included, never the test cycles."""
    x = np.asarray(sequences.x, dtype=np.float64)
    m = np.asarray(sequences.mask, dtype=np.float64)
    if x.ndim != 3 or m.shape != x.shape:
        raise ShapeError(f"sequences must have frames and mask of one shape (S, T, n), got {x.shape} and {m.shape}")
    weight = m.sum(axis=(0, 1))
    if np.any(weight <= 0):
        raise ShapeError("every channel needs at least one real training step for its mean")
    return (x * m).sum(axis=(0, 1)) / weight


def remove_channels(frames: np.ndarray, columns: slice, mean: np.ndarray, *, observe_steps: int) -> np.ndarray:
    """A copy of ``frames`` (M, T, n) whose ``columns`` hold their training ``mean`` ((n,), from
    :func:`training_mean`) at every step t < ``observe_steps``; the later steps (never fed to the
    network by :func:`imitate`) and the other channels are unchanged."""
    x = np.asarray(frames)
    mu = np.asarray(mean, dtype=np.float64)
    if x.ndim != 3:
        raise ShapeError(f"frames must be (cycles, steps, width), got shape {x.shape}")
    if mu.shape != (x.shape[2],):
        raise ShapeError(f"mean must have shape ({x.shape[2]},), one value per channel, got {mu.shape}")
    if not 1 <= int(observe_steps) <= x.shape[1]:
        raise ConfigError(f"observe_steps must lie in [1, {x.shape[1]}], got {observe_steps}")
    cols = np.arange(x.shape[2])[columns]
    if cols.size == 0:
        raise ShapeError(f"columns {columns} select no channel of frames {x.shape[2]} wide")
    out = x.copy()
    out[:, : int(observe_steps), cols] = mu[cols].astype(x.dtype)
    return out


def control_frames(name: str, frames: np.ndarray, mean: np.ndarray, *, observe_steps: int) -> np.ndarray:
    """The cycles ``frames`` as the input control ``name`` of :data:`INPUT_CONTROLS` feeds them:
    its channels replaced by their training ``mean`` while observed (:func:`remove_channels`)."""
    if name not in INPUT_CONTROLS:
        raise ConfigError(f"input control must be one of {', '.join(INPUT_CONTROLS)}, got {name!r}")
    return remove_channels(frames, INPUT_CONTROLS[name], mean, observe_steps=observe_steps)


def control_imitation_rows(
    net: MTRNN,
    untrained: MTRNN,
    cycles: EvaluationCycles,
    *,
    train_mean: np.ndarray,
    config: CycleConfig,
    observe_steps: int,
    closed_loop: float | np.ndarray = 1.0,
    untrained_output: MTRNNOutput | None = None,
    vision: VisualDecider | None = None,
    reference: Sequence[Execution] | None = None,
    shuffled: MTRNN | None = None,
    sensor_steps: int | None = None,
) -> dict[str, list[ImitationRow]]:
    """Each control of :data:`CONTROLS` run through the real network's imitation test: the same
    ``cycles``, the same :func:`imitate` (``observe_steps``, ``sensor_steps``, ``closed_loop``;
    an input control replaces its channels while they are observed), decision and world
    check (:func:`imitation_rows`, scored against the unaltered recorded cycles). The input controls
    feed the trained ``net`` the cycles of :func:`control_frames` (``train_mean`` from
    :func:`training_mean` of the training sequences); ``untrained_network`` runs ``untrained``
    (``untrained_output``: its imitation, when already computed); ``demonstration_shuffled`` runs
    ``shuffled`` on the unaltered cycles (left out where ``shuffled`` is None); ``vision``: the
    visual decision the real network's rows had (:func:`imitation_rows`); ``reference``: the
    recorded joints' executions (:func:`reference_executions`, computed once here when not given).
    Rows per control name."""
    refs = reference_executions(cycles, config) if reference is None else list(reference)
    rows: dict[str, list[ImitationRow]] = {}
    for name in CONTROLS:
        if name == "demonstration_shuffled":
            if shuffled is None:
                continue
            out = imitate(
                shuffled,
                cycles.frames,
                config.phase_steps,
                observe_steps=observe_steps,
                sensor_steps=sensor_steps,
                closed_loop=closed_loop,
            )
        elif name == "untrained_network":
            out = (
                untrained_output
                if untrained_output is not None
                else imitate(
                    untrained,
                    cycles.frames,
                    config.phase_steps,
                    observe_steps=observe_steps,
                    sensor_steps=sensor_steps,
                    closed_loop=closed_loop,
                )
            )
        else:
            removed = observe_steps if sensor_steps is None else sensor_steps  # head and vision: observed so long
            x = control_frames(name, cycles.frames, train_mean, observe_steps=removed)
            out = imitate(
                net,
                x,
                config.phase_steps,
                observe_steps=observe_steps,
                sensor_steps=sensor_steps,
                closed_loop=closed_loop,
            )
        rows[name] = imitation_rows(
            np.asarray(out.outputs, dtype=np.float64), cycles, config, vision=vision, reference=refs
        )
    return rows


# --- the CAE ----------------------------------------------------------------------------------------


def _unit(images: np.ndarray) -> np.ndarray:
    """uint8 images in [0, 255] as float64 in [−1, 1] (the CAE's scale)."""
    return np.asarray(images, dtype=np.float64) / 127.5 - 1.0


def cae_metrics(
    cae: CAE,
    main: ViewpointDataset,
    heldout: ViewpointDataset,
    *,
    settings: CAESettings,
    frame_stride: int,
    encode_images_per_s: float,
) -> CAEMetrics:
    """Reconstruction MSE (eq. 2, pixels in [−1, 1]) of every ``frame_stride``-th frame of the
    trained images, the untrained recording and the held-out relations, per image and per cycle,
    beside the mean training image as a predictor. ``settings``: what the CAE trained with;
    ``encode_images_per_s``: how fast its features were extracted."""
    train, untrained = cae_split(main)
    st = int(frame_stride)
    mean_img = np.zeros(cae.config.image_shape)
    count = 0
    for i in train:
        frames = _unit(main.images[i, ::st])
        mean_img += frames.sum(axis=0)
        count += len(frames)
    mean_img /= max(count, 1)
    groups = dict(
        zip(CAE_GROUPS, ((main, train), (main, untrained), (heldout, list(range(len(heldout))))), strict=True)
    )
    stats = {}
    for name, (ds, idx) in groups.items():
        errs = [cae.reconstruction_mse(ds.images[i, ::st]) for i in idx]
        if not errs:
            continue
        base = [np.mean((_unit(ds.images[i, ::st]) - mean_img) ** 2, axis=(1, 2, 3)) for i in idx]
        allv = np.concatenate(errs)
        stats[name] = ReconstructionStats(
            mean=float(allv.mean()),
            worst_image=float(allv.max()),
            worst_cycle=float(max(float(e.mean()) for e in errs)),
            n_images=int(allv.size),
            mean_image_baseline=float(np.concatenate(base).mean()),
        )
    return CAEMetrics(
        n_updates=cae.n_updates_,
        train_seconds=cae.seconds_,
        train_images_per_s=settings.batch_size * len(cae.history_) / max(cae.seconds_, 1e-9),
        lr=settings.lr,
        lr_note=(
            "the paper's alpha = 0.01 collapsed to the mean image (constant features) in our "
            "tests; this run used the lr above"
        )
        if settings.lr != 0.01
        else "paper's alpha",
        final_train_mse=float(cae.mse_history_[-1]) if len(cae.mse_history_) else None,
        frame_stride=st,
        groups=stats,
        encode_images_per_s=encode_images_per_s,
        train_precision=cae.stats["train_precision"],
        data_wait_fraction=cae.stats["data_wait_fraction"],
    )


def reconstruction_examples(cae: CAE, main: ViewpointDataset, heldout: ViewpointDataset) -> dict[str, np.ndarray]:
    """Fig. 4's images: six frames of a trained and of an untrained recording (a held-out one when
    every recording trained the CAE) and their reconstructions, with the steps and labels."""
    train, untrained = cae_split(main)
    pick = {"trained": (main, train[0]), "untrained": (main, untrained[0]) if untrained else (heldout, 0)}
    ex = {}
    for name, (ds, i) in pick.items():
        steps = np.linspace(0, len(ds.phases) - 1, 6).round().astype(int)
        imgs = np.asarray(ds.images[i, steps])
        ex[f"{name}_original"] = imgs
        ex[f"{name}_reconstruction"] = cae.reconstruct(imgs)
        ex[f"{name}_steps"] = steps
        ex[f"{name}_label"] = np.array(json.dumps(ds.labels[i]))
    return ex
