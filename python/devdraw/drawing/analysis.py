"""Paper 1's measurements beyond the single drawing: how babbling's pen paths turn, whether
recognition from the pen alone recovers the joints (the association check), and the Cs space of
Figs. 7 and 8 (PCA of the recognized slow initial states, babbling's use of the same plane).

Pure functions of trajectories and a trained network; :class:`~devdraw.drawing.experiment.DrawingExperiment`
calls them and stores their typed results (:mod:`devdraw.drawing.results`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from devdraw.analysis import PCA, occupancy_grid
from devdraw.arm import NaoArm, PenTablet
from devdraw.drawing.babbling import Babbling, joint_box
from devdraw.drawing.config import RecognitionSettings
from devdraw.drawing.imitation import RoundResult
from devdraw.drawing.normalize import Normalizer
from devdraw.drawing.results import AssociationErrors, BabblingStats, CsAnalysis, Familiarity
from devdraw.mtrnn import MTRNN

__all__ = ["turning", "babbling_stats", "association_data", "association_errors", "cs_analysis"]

_MOVING_M = 2e-4
"""Displacements per frame below this (m) carry no heading (the pen rests or jitters)."""


def turning(reading: np.ndarray) -> tuple[float, float]:
    """How babbling's pen paths curve: (fraction of their turning that is anticlockwise, total
    turning in rad) over readings (S, T, 2) m with NaN gaps; each gap-free run of a sequence
    turns by the heading changes between its moving frames. The fraction is NaN without turning."""
    pos, neg = 0.0, 0.0
    for seq in reading:
        ok = np.all(np.isfinite(seq), axis=1)
        # Runs of consecutive readings, each long enough to have a heading.
        idx = np.flatnonzero(ok)
        if len(idx) < 3:
            continue
        breaks = np.flatnonzero(np.diff(idx) > 1)
        for run in np.split(idx, breaks + 1):
            d = np.diff(seq[run], axis=0)
            d = d[np.linalg.norm(d, axis=1) > _MOVING_M]
            if len(d) < 2:
                continue
            h = np.arctan2(d[:, 1], d[:, 0])
            turn = np.angle(np.exp(1j * np.diff(h)))
            pos += float(turn[turn > 0].sum())
            neg += float(-turn[turn < 0].sum())
    total = pos + neg
    return (pos / total if total > 0 else float("nan")), total


def babbling_stats(babbling: Babbling, arm: NaoArm, tablet: PenTablet | None) -> BabblingStats:
    """Babbling's proximity, targets, turning and joint box (see :class:`BabblingStats`)."""
    fraction, total = turning(babbling.sequences()[1])
    box = joint_box(arm, babbling.config, tablet)
    return BabblingStats(
        proximity_fraction=babbling.proximity_fraction(),
        n_targets=float(len(babbling.targets)),
        anticlockwise_turning_fraction=fraction,
        total_turning_rad=total,
        joint_box_deg=np.rad2deg(box).tolist(),
    )


def association_data(fresh: Babbling, normalizer: Normalizer) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The association check's inputs from fresh babbling: (x (S, T, 4), mask (S, T, 4), joints
    (S, T, 2) rad). Only sequences whose pen is read at least half the time are kept (all, if none
    is); the pen is observed where read, the joints only at frame 0 (the start pose)."""
    joints, reading, prox = fresh.sequences()
    keep = prox.mean(axis=1) >= 0.5
    if not keep.any():
        keep[:] = True
    joints, reading, prox = joints[keep], reading[keep], prox[keep]
    x = np.full(joints.shape[:2] + (4,), 0.5)
    x[..., :2] = normalizer.channels(slice(0, 2)).transform(joints)
    mask = np.zeros_like(x)
    mask[:, 0, :2] = 1.0
    pen = normalizer.channels(slice(2, 4)).transform(reading)
    x[..., 2:] = np.where(np.isfinite(pen), pen, 0.5)
    mask[..., 2:] = prox[..., None].astype(float)
    return x, mask, joints


def association_errors(
    net: MTRNN,
    x: np.ndarray,
    mask: np.ndarray,
    joints: np.ndarray,
    normalizer: Normalizer,
    recognition: RecognitionSettings,
) -> AssociationErrors:
    """Recognize ``x`` / ``mask`` (from :func:`association_data`) through ``net``, starting at its
    mean learned initial states, then generate: the joints' error against ``joints`` (S, T, 2)
    rad and the pen's loss on the observed frames (frame 0 excluded: y_0 is never trained)."""
    rs = recognition
    sd = net.state_dict()
    f0 = np.repeat(np.asarray(sd["u0_fast"]).mean(0, keepdims=True), len(x), 0)
    s0 = np.repeat(np.asarray(sd["u0_slow"]).mean(0, keepdims=True), len(x), 0)
    rec = net.recognize(
        x,
        mask=mask,
        closed_loop=rs.closed_loop,
        n_iterations=int(rs.n_iterations),
        infer=rs.infer,
        u0_fast=f0,
        u0_slow=s0,
        optimizer=rs.optimizer,
    )
    y = np.asarray(
        net.generate(rec.u0_fast, rec.u0_slow, x.shape[1], x=x, mask=mask, closed_loop=rs.closed_loop).outputs
    )
    q = normalizer.channels(slice(0, 2)).inverse(y[..., :2])
    pen_err = np.nanmean(np.where(mask[:, 1:, 2:] > 0, (y[:, 1:, 2:] - x[:, 1:, 2:]) ** 2, np.nan))
    return AssociationErrors(joint_mse_rad2=float(np.mean((q[:, 1:] - joints[:, 1:]) ** 2)), pen_loss=float(pen_err))


def _sigmoid(u: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-u))


def _rms_spread(points: np.ndarray) -> float:
    """RMS distance of points (N, d) from their mean."""
    return float(np.sqrt(np.mean(np.sum((points - points.mean(axis=0)) ** 2, axis=1))))


def direction_separation(cs0: np.ndarray, group: np.ndarray) -> float:
    """The distance between the mean of the rows of ``cs0`` in ``group`` and of the others, over
    the two groups' mean RMS spread (> 1: the groups separate)."""
    within = float(np.mean([_rms_spread(cs0[g]) for g in (group, ~group)]))
    return float(np.linalg.norm(cs0[group].mean(0) - cs0[~group].mean(0)) / max(within, 1e-12))


def separation_null(cs0: np.ndarray, group: np.ndarray) -> tuple[np.ndarray, float]:
    """The exact permutation null of :func:`direction_separation`: its value for every way of
    splitting the rows into two groups of the sizes of ``group`` (each split once: a split and
    its complement are the same), and the p-value, the share of splits separating at least as
    much as ``group`` (it is among them). Six shapes split 3 + 3 give 10 splits, so p ≥ 0.1."""
    from itertools import combinations

    n, k = len(cs0), int(np.sum(group))
    splits = []
    for c in combinations(range(n), k):
        g = np.zeros(n, dtype=bool)
        g[list(c)] = True
        if 2 * k == n and not g[0]:
            continue  # its complement, which contains row 0, is the same split
        splits.append(g)
    null = np.array([direction_separation(cs0, g) for g in splits])
    observed = direction_separation(cs0, group)
    return null, float(np.mean(null >= observed - 1e-12 * max(abs(observed), 1.0)))


def cs_analysis(
    rounds: Sequence[RoundResult], net: MTRNN, x: np.ndarray, mask: np.ndarray, *, closed_loop: float, bins: int = 24
) -> CsAnalysis:
    """Cs space (Figs. 7 and 8) with the final model ``net``, trained on babbling ``x`` / ``mask``
    (S, T, 4) with ratio ``closed_loop``, and the imitation ``rounds``.

    Cs0 is taken as the slow context *activation* at frame 0, sigmoid(u0_slow), so that it lives in
    the same space as the slow activations c_slow(t) the network runs through. The PCA is fitted on
    the six shapes' Cs0 of the last round (Fig. 7); babbling's c_slow(t) of every frame is projected
    on it and gridded with ``bins`` × ``bins`` cells (Fig. 8). ``direction_separation`` is the
    distance between the mean Cs0 of the clockwise and of the anticlockwise shapes over their mean
    RMS spread (8-D; > 1: the directions separate) and ``direction_separation_p`` its exact
    permutation p-value over the 10 ways to split the six shapes 3 + 3 (:func:`separation_null`;
    0.1 when the directions are the most separated split, the smallest possible), ``circle_pair_rank`` the rank of the
    Circle(R)–Circle(L) distance among the 15 pairwise distances (1 = the closest pair).
    """
    last = rounds[-1]
    names = [str(a.name) for a in last.attempts]
    cs0 = _sigmoid(np.stack([a.u0_slow for a in last.attempts]))
    sd = net.state_dict()
    n = len(x)
    out = net.forward(
        x,
        mask=mask,
        closed_loop=closed_loop,
        u0_fast=np.asarray(sd["u0_fast"])[:n],
        u0_slow=np.asarray(sd["u0_slow"])[:n],
    )
    slow = np.asarray(out.slow).reshape(-1, cs0.shape[1])
    pca = PCA(2).fit(cs0)
    shape_scores = pca.transform(cs0)
    babble_scores = pca.transform(slow)
    babble_cs0 = pca.transform(_sigmoid(np.asarray(sd["u0_slow"])[:n]))
    allpts = np.vstack([shape_scores, babble_scores])
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    pad = 0.08 * (hi - lo + 1e-9)
    grid = occupancy_grid(
        babble_scores, bins=bins, extent=(lo[0] - pad[0], hi[0] + pad[0], lo[1] - pad[1], hi[1] + pad[1])
    )
    spread = _rms_spread(slow)
    d_babble = np.sort(np.linalg.norm(slow[None] - cs0[:, None], axis=-1), axis=1)[:, :20]
    freq = grid.frequency_at(shape_scores)
    familiarity = {
        nm: Familiarity(float(freq[i]), float(d_babble[i].mean() / max(spread, 1e-12))) for i, nm in enumerate(names)
    }
    # Paper's Fig. 7 claims: clockwise and anticlockwise separate; the two circles lie close.
    is_r = np.array([nm.endswith("_R") for nm in names])
    separation = direction_separation(cs0, is_r)
    _, separation_p = separation_null(cs0, is_r)
    pair = np.linalg.norm(cs0[:, None] - cs0[None], axis=-1)[np.triu_indices(len(names), 1)]
    circles = float(np.linalg.norm(cs0[names.index("circle_R")] - cs0[names.index("circle_L")]))
    return CsAnalysis(
        names=names,
        direction_separation=separation,
        direction_separation_p=separation_p,
        circle_pair_rank=int(np.sum(pair < circles)) + 1,
        shape_scores=shape_scores,
        explained=[float(v) for v in pca.explained_variance_ratio_],
        babble_scores=babble_scores,
        babble_cs0=babble_cs0,
        grid=grid,
        familiarity=familiarity,
        cs0_by_round=[np.stack([a.u0_slow for a in r.attempts]) for r in rounds],
    )
