"""Paper 2's internal states (section 4.3): what the MTRNN's contexts carry, beside Figs. 5 and 7–11.

- :func:`context_snapshots`: the states the figures show, from a forward pass over whole cycles.
- :func:`separation`: how well labels separate states — a silhouette score in the full space and
  in the principal-component planes the paper plots (:class:`devdraw.analysis.PCA`), and a
  cross-validated linear probe (with its chance level), so a picture never stands alone.
- :func:`heldout_neighbours`: do unseen viewpoints fall between the seen ones?
- :func:`dispersion`, :func:`trajectory_marks`, :func:`fig11_cycles`: Fig. 11's slow-state
  trajectories and how far apart they lie at the marked steps.
- :func:`state_measures`: all of the above for one network (:class:`StateMeasures`); the run
  computes it for the trained network and for an untrained one fed the same inputs (a random
  recurrent net also carries its inputs' information in its states).

Step indexing follows the MTRNN's: ``outputs[:, t]`` predicts frame t, and the context ``c(t)`` is
the state that emits it, having consumed frames 0 … t − 1. "When the demonstration ends" is
therefore t = n_demo (all demonstration frames consumed); "when the robot starts" t = n_demo +
n_pass; "robot step k" t = n_demo + n_pass + k.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

from devdraw.analysis import PCA, linear_probe_accuracy, silhouette_score
from devdraw.errors import ConfigError
from devdraw.mtrnn import MTRNNOutput
from devdraw.viewpoint.learning.evaluation import EvaluationCycles, phase_bounds
from devdraw.viewpoint.learning.results import Dispersion, Separation, StateMeasures

__all__ = [
    "context_snapshots",
    "separation",
    "heldout_neighbours",
    "dispersion",
    "trajectory_marks",
    "fig11_cycles",
    "state_measures",
]


def context_snapshots(
    out: MTRNNOutput, phase_steps: Sequence[int], *, robot_step: int | None = None
) -> dict[str, np.ndarray]:
    """The states of Figs. 7–10 from a forward pass over whole cycles: ``fast_demo_end`` and
    ``slow_demo_end`` (t = n_demo), ``slow_robot_start`` (t = n_demo + n_pass), ``fast_robot_step``
    (t = n_demo + n_pass + ``robot_step``; default the middle of the imitation, step 80 of the
    paper's 160), each (M, units) float64."""
    nd, npass, ni, _ = phase_bounds(phase_steps)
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


def separation(
    x: np.ndarray, labels: Sequence[object], *, seed: int = 0, folds: int = 5, groups: Sequence[object] | None = None
) -> Separation:
    """How well ``labels`` (N,) separate the states ``x`` (N, d): the silhouette score in the full
    space and in the planes of principal components 1–2 and 3–4 (where the states have four
    dimensions of variance), and the accuracy of a (at most) ``folds``-fold logistic probe with the
    majority-class chance level, its folds keeping each of ``groups`` (N,) whole where given (the
    combinations: no recording of a combination is tested against another recording of it). NaN
    everywhere when there are fewer than two classes or no class has two states, or the states have
    no dimension (a model without internal state); the probe NaN when a class has fewer than two
    groups."""
    x = np.asarray(x, dtype=np.float64)
    lab = list(labels)
    n_classes = len(set(lab))
    if n_classes < 2 or n_classes >= len(lab) or (x.ndim == 2 and x.shape[1] == 0):
        return Separation(math.nan, math.nan, math.nan, float(len(lab)))
    keys = np.array([repr(v) for v in lab])
    if groups is None:
        counts = np.unique(keys, return_counts=True)[1]
    else:
        g = np.array([repr(v) for v in groups])
        counts = np.array([len(set(g[keys == c])) for c in np.unique(keys)])
    k = int(max(2, min(folds, counts.min()))) if counts.min() >= 2 else 2
    if groups is not None and counts.min() < 2:
        probe_acc, probe_chance = math.nan, math.nan
    else:
        probe = linear_probe_accuracy(x, lab, folds=k, seed=seed, groups=groups)
        probe_acc, probe_chance = probe.accuracy, probe.chance
    pc12 = pc34 = math.nan
    if min(x.shape) >= 4:
        pcs = PCA(4).fit_transform(x)
        pc12, pc34 = silhouette_score(pcs[:, :2], lab), silhouette_score(pcs[:, 2:4], lab)
    return Separation(silhouette_score(x, lab), probe_acc, probe_chance, float(len(lab)), pc12, pc34)


def heldout_neighbours(
    trained_x: np.ndarray, trained_pos: Sequence[float], heldout_x: np.ndarray, heldout_pos: Sequence[float]
) -> float:
    """The fraction of held-out-relation states (e.g. 135°) whose nearest trained-relation centroid
    is one of its two neighbours (120° or 150°): do unseen viewpoints fall between the seen ones?
    NaN for states of no dimension."""
    tx, hx = np.asarray(trained_x, dtype=np.float64), np.asarray(heldout_x, dtype=np.float64)
    if tx.ndim == 2 and tx.shape[1] == 0:
        return float("nan")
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
    """Mean pairwise Euclidean distance between the rows of ``states`` (M, d); NaN for d = 0."""
    s = np.asarray(states, dtype=np.float64)
    if s.ndim == 2 and s.shape[1] == 0:
        return float("nan")
    if len(s) < 2:
        return 0.0
    d = np.sqrt(np.sum((s[:, None] - s[None]) ** 2, axis=-1))
    return float(d[np.triu_indices(len(s), 1)].mean())


def trajectory_marks(phase_steps: Sequence[int]) -> dict[str, int]:
    """Fig. 11's marked steps of a cycle: the start of the demonstration, of the robot's action and
    of the passing back, and the cycle's last step."""
    nd, npass, ni, nb = phase_bounds(phase_steps)
    s0 = nd + npass
    return {
        "demonstration_start": 0,
        "robot_start": s0,
        "pass_back_start": s0 + ni,
        "cycle_end": nd + npass + ni + nb - 1,
    }


def fig11_cycles(cycles: EvaluationCycles, positions: Sequence[float]) -> tuple[float, list[int]]:
    """(relation, indices): Fig. 11 follows, at 120° (or the first trained relation when 120° is
    not among ``positions``), the first recorded cycle of each (action, object) there."""
    rel = 120.0 if 120.0 in positions else positions[0]
    idx = []
    for a in sorted(set(cycles.action)):
        for o in sorted(set(cycles.object)):
            hit = [
                i
                for i, lab in enumerate(cycles.labels)
                if lab["dataset"] == "main" and lab["position"] == rel and lab["action"] == a and lab["object"] == o
            ]
            if hit:
                idx.append(hit[0])
    return rel, idx


def state_measures(
    out: MTRNNOutput, cycles: EvaluationCycles, phase_steps: Sequence[int], *, trajectories: list[int], seed: int
) -> StateMeasures:
    """The numbers beside Figs. 5 and 7–11 for the forward pass ``out`` over ``cycles``:
    separations of the context snapshots (:func:`context_snapshots`) and of the visual features by
    relation, action, object and their combination (probes seeded with ``seed``, their folds
    grouped by combination and relation: :func:`separation`), the held-out relations'
    neighbours, and the spread of the slow states of the cycles ``trajectories``."""
    snaps = context_snapshots(out, phase_steps)
    pos, act, obj, on = cycles.position, cycles.action, cycles.object, cycles.on_trained
    combo = np.array([f"{a}/{o}" for a, o in zip(act, obj, strict=True)], dtype=object)
    group = np.array([f"{a}/{o}/{p:g}" for a, o, p in zip(act, obj, pos, strict=True)], dtype=object)
    sep = functools.partial(separation, seed=seed)

    def grouped(x: np.ndarray, labels: Sequence[object], where: np.ndarray | None = None) -> Separation:
        if where is None:
            return sep(x, labels, groups=list(group))
        return sep(x[where], labels, groups=list(group[where]))

    fd, sd, sr, fr = snaps["fast_demo_end"], snaps["slow_demo_end"], snaps["slow_robot_start"], snaps["fast_robot_step"]
    robot_start = trajectory_marks(phase_steps)["robot_start"]
    frames = cycles.frames
    slow = np.asarray(out.slow, dtype=np.float64)
    disp = {k: dispersion(slow[trajectories, t]) for k, t in trajectory_marks(phase_steps).items()}
    d0 = disp["robot_start"]
    return StateMeasures(
        fig7_fast_demo_end_position=grouped(fd, list(pos[on]), on),
        fig7_heldout_between_neighbours=heldout_neighbours(fd[on], pos[on], fd[~on], pos[~on]),
        fig8_slow_demo_end_action=grouped(sd, list(act)),
        fig8_slow_demo_end_object=grouped(sd, list(obj)),
        fig9_slow_robot_start_combination=grouped(sr, list(combo)),
        fig9_slow_robot_start_action=grouped(sr, list(act)),
        fig9_slow_robot_start_object=grouped(sr, list(obj)),
        fig10_fast_robot_step_combination=grouped(fr, list(combo)),
        fig10_fast_robot_step_position=grouped(fr, list(pos[on]), on),
        fig5_features_demo_start_position=grouped(frames[:, 0, 10:], list(pos[on]), on),
        fig5_features_robot_start_object=grouped(frames[:, robot_start, 10:], list(obj)),
        fig11_dispersion=Dispersion(**disp, end_over_robot_start=disp["cycle_end"] / d0 if d0 > 0 else math.nan),
    )
