"""Paper 2's claims, measured (sections 4.2–4.3): prediction error, imitation, internal states.

- :func:`prediction_errors`: eq. 5–6 per sequence (one-step prediction, inputs observed), the
  paper's "worst case" being the maximum over sequences; :func:`hold_last_errors` the same for
  the trivial predictor x̂_t = x_{t−1}, as a yardstick.
- :func:`imitate`: a cycle the network never saw is observed up to a step (by default the end of
  the passing: the whole demonstration and the hand-over), then the network runs closed loop —
  every channel, joints and vision, is its own prediction — through the robot's imitation.
- :func:`designed_trajectories` / :func:`classify_robot_action`: which (object, action) the
  generated arm joints of the imitation perform, by the nearest pre-designed robot trajectory.
- :func:`execute_imitation`: the generated arm joints driven in the world (contact physics of the
  imitation phase, :func:`devdraw.viewpoint.world.physics.simulate_phase`) and how the toy moved.
- :func:`context_snapshots`, :func:`separation`: the context states the paper's Figs. 7–10 show,
  with a silhouette score and a cross-validated linear probe beside each picture.

Step indexing follows DESIGN.md: ``outputs[:, t]`` predicts frame t, and the context ``c(t)`` is
the state that emits it, having consumed frames 0 … t − 1. "When the demonstration ends" is
therefore t = n_demo (all demonstration frames consumed); "when the robot starts" t = n_demo +
n_pass; "robot step k" t = n_demo + n_pass + k.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from devdraw.analysis import linear_probe_accuracy, silhouette_score
from devdraw.errors import ConfigError, ShapeError
from devdraw.mtrnn import MTRNN, MTRNNOutput
from devdraw.viewpoint.world import robot
from devdraw.viewpoint.world import tasks
from devdraw.viewpoint.world.scene import OBJECTS, TABLE_HEIGHT, object_model
from devdraw.viewpoint.learning.sequences import SequenceSet
from devdraw.viewpoint.world.tasks import ACTIONS, HandTrack, Plane
from devdraw.viewpoint.world.physics import CycleConfig, simulate_phase

__all__ = [
    "ARM_COLUMNS",
    "mean_initial_state",
    "prediction_errors",
    "hold_last_errors",
    "observation_mask",
    "imitate",
    "designed_trajectories",
    "RobotDecision",
    "classify_robot_action",
    "Execution",
    "execute_imitation",
    "motion_of",
    "context_snapshots",
    "separation",
    "heldout_neighbours",
    "dispersion",
]

ARM_COLUMNS = slice(2, 10)
"""Where the eight arm joints sit in a frame (after HeadYaw, HeadPitch)."""

LIFT_THRESHOLD = 0.03
"""A toy raised more than this (m) during the imitation was lifted: move-up (designed: 6 cm)."""
SLIDE_THRESHOLD = 0.025
"""A toy displaced sideways more than this (m) without being lifted was slid: move-side (designed: 5 cm)."""


def _phase_bounds(phase_steps: Sequence[int]) -> tuple[int, int, int, int]:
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


def observation_mask(n_cycles: int, phase_steps: Sequence[int], width: int, *, observe_steps: int) -> np.ndarray:
    """(n_cycles, T, width) float32: 1 for the first ``observe_steps`` steps of a cycle, 0 after."""
    t = sum(int(p) for p in phase_steps)
    if not 1 <= int(observe_steps) <= t:
        raise ConfigError(f"observe_steps must lie in [1, {t}], got {observe_steps}")
    m = np.zeros((int(n_cycles), t, int(width)), dtype=np.float32)
    m[:, : int(observe_steps)] = 1.0
    return m


def imitate(
    net: MTRNN,
    frames: np.ndarray,
    phase_steps: Sequence[int],
    *,
    observe_steps: int | None = None,
    closed_loop: float | np.ndarray = 1.0,
) -> MTRNNOutput:
    """Imitation of cycles ``frames`` (M, T, n): from the mean initial state, every channel is
    observed (ratio ``closed_loop``) for the first ``observe_steps`` steps (default: the
    demonstration and the passing), and generated closed loop after that. Returns the forward
    pass: ``outputs`` (M, T, n) the generated frames, ``fast`` / ``slow`` the contexts."""
    x = np.asarray(frames)
    if x.ndim != 3:
        raise ShapeError(f"frames must be (cycles, steps, width), got shape {x.shape}")
    nd, npass, ni, nb = _phase_bounds(phase_steps)
    if x.shape[1] != nd + npass + ni + nb:
        raise ShapeError(f"cycles of {x.shape[1]} steps do not match phases {tuple(phase_steps)}")
    obs = nd + npass if observe_steps is None else int(observe_steps)
    mask = observation_mask(len(x), phase_steps, x.shape[2], observe_steps=obs)
    f0, s0 = mean_initial_state(net, len(x))
    return net.forward(x, mask=mask, closed_loop=closed_loop, u0_fast=f0, u0_slow=s0)


def designed_trajectories(phase_steps: Sequence[int]) -> dict[tuple[str, str], np.ndarray]:
    """The robot's pre-designed arm joints for each (object, action), scaled to [−1, 1] like the
    dataset: (T, 8) per key, in :data:`~devdraw.viewpoint.world.robot.JOINT_NAMES` [2:] order."""
    out = {}
    steps = tuple(int(p) for p in phase_steps)
    for o in OBJECTS:
        for a in ACTIONS:
            arms = tasks.robot_plan(o, a, steps).arms[:-1]  # type: ignore[arg-type]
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


def classify_robot_action(frames: np.ndarray, phase_steps: Sequence[int], *, window: str = "imitation") -> RobotDecision:
    """Nearest pre-designed trajectory to the arm joints of ``frames`` (M, T, ≥ 10) over the
    imitation phase (``window="imitation"``) or the passing and the imitation (``"robot"``)."""
    x = np.asarray(frames, dtype=np.float64)
    nd, npass, ni, _ = _phase_bounds(phase_steps)
    if x.ndim != 3 or x.shape[2] < 10:
        raise ShapeError(f"frames must be (cycles, steps, >= 10) with the joints first, got {x.shape}")
    if window not in ("imitation", "robot"):
        raise ConfigError(f"window must be 'imitation' or 'robot', got {window!r}")
    a = nd + npass if window == "imitation" else nd
    b = nd + npass + ni
    plans = designed_trajectories(phase_steps)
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
    ``closed`` (n_imit,) is True (the recorded channels hold no gripper, so the caller gives the
    grip schedule of the trajectory the robot chose). Joints are clipped to their limits."""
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
    hands = [robot.arm_points(q[:, robot.ARM_JOINTS[s].start - 2 : robot.ARM_JOINTS[s].stop - 2], s)[:, 3] for s in ("left", "right")]
    model = object_model(tasks.parse_object(object))
    p0 = np.asarray(start, dtype=np.float64)
    plane = Plane(origin=np.array([p0[0], p0[1], TABLE_HEIGHT]), e_u=np.array([0.0, 1.0, 0.0]))
    sil = tasks.silhouette(model, tasks.OBJECT_YAW_ROBOT, plane.e_u)
    uvw = plane.to_plane(p0)
    tracks = [HandTrack(h, cl, tasks.ROBOT_HAND_RADIUS) for h in hands]
    res = simulate_phase(
        silhouette=sil, mass=model.mass, plane=plane, start=(float(uvw[0]), max(float(uvw[1]), -sil.bottom), 0.0),
        hands=tracks, step_seconds=config.step_seconds, substeps=config.substeps,
    )  # fmt: skip
    path = res.poses
    lift = float(path[:, 1].max() - path[0, 1])
    slide = float(path[-1, 0] - path[0, 0])
    return Execution(lift, slide, float(np.mean(res.grasped)), motion_of(lift, slide), path)


def context_snapshots(out: MTRNNOutput, phase_steps: Sequence[int], *, robot_step: int | None = None) -> dict[str, np.ndarray]:
    """The states of Figs. 7–10 from a forward pass over whole cycles: ``fast_demo_end`` and
    ``slow_demo_end`` (t = n_demo), ``slow_robot_start`` (t = n_demo + n_pass), ``fast_robot_step``
    (t = n_demo + n_pass + ``robot_step``; default the middle of the imitation, step 80 of the
    paper's 160), each (M, units)."""
    nd, npass, ni, _ = _phase_bounds(phase_steps)
    k = ni // 2 if robot_step is None else int(robot_step)
    if not 0 <= k < ni:
        raise ConfigError(f"robot_step must lie in [0, {ni}), got {robot_step}")
    fast, slow = np.asarray(out.fast), np.asarray(out.slow)
    return {
        "fast_demo_end": fast[:, nd].astype(np.float64),
        "slow_demo_end": slow[:, nd].astype(np.float64),
        "slow_robot_start": slow[:, nd + npass].astype(np.float64),
        "fast_robot_step": fast[:, nd + npass + k].astype(np.float64),
    }


def separation(x: np.ndarray, labels: Sequence[object], *, seed: int = 0, folds: int = 5) -> dict[str, float]:
    """How well ``labels`` (N,) separate the states ``x`` (N, d): the silhouette score in the full
    space, and the accuracy of a 5-fold logistic probe (with the majority-class chance level)."""
    x = np.asarray(x, dtype=np.float64)
    lab = list(labels)
    n_classes = len(set(lab))
    if n_classes < 2 or n_classes >= len(lab):
        return {"silhouette": float("nan"), "probe_accuracy": float("nan"), "chance": float("nan"), "n": float(len(lab))}
    counts = np.unique(np.array([repr(v) for v in lab]), return_counts=True)[1]
    k = int(max(2, min(folds, counts.min()))) if counts.min() >= 2 else 2
    probe = linear_probe_accuracy(x, lab, folds=k, seed=seed)
    return {
        "silhouette": silhouette_score(x, lab),
        "probe_accuracy": probe.accuracy,
        "chance": probe.chance,
        "n": float(len(lab)),
    }


def heldout_neighbours(trained_x: np.ndarray, trained_pos: Sequence[float], heldout_x: np.ndarray, heldout_pos: Sequence[float]) -> float:
    """The fraction of held-out-relation states (e.g. 135°) whose nearest trained-relation centroid
    is one of its two neighbours (120° or 150°): do unseen viewpoints fall between the seen ones?"""
    tx, hx = np.asarray(trained_x, dtype=np.float64), np.asarray(heldout_x, dtype=np.float64)
    tp = np.asarray(trained_pos, dtype=np.float64)
    rel = np.unique(tp)
    cent = np.stack([tx[tp == r].mean(axis=0) for r in rel])
    hits = []
    for v, p in zip(hx, heldout_pos, strict=True):
        nearest = rel[int(np.argmin(np.sum((cent - v) ** 2, axis=1)))]
        below, above = rel[rel < p], rel[rel > p]
        neighbours = {float(below.max()) if below.size else math.nan, float(above.min()) if above.size else math.nan}
        hits.append(float(nearest) in neighbours)
    return float(np.mean(hits)) if hits else float("nan")


def dispersion(states: np.ndarray) -> float:
    """Mean pairwise Euclidean distance between the rows of ``states`` (M, d)."""
    s = np.asarray(states, dtype=np.float64)
    if len(s) < 2:
        return 0.0
    d = np.sqrt(np.sum((s[:, None] - s[None]) ** 2, axis=-1))
    return float(d[np.triu_indices(len(s), 1)].mean())
