"""Streams paper 1's runs to rerun through :class:`devdraw.viz.Viewer` (which alone imports rerun).

Entity layout, per run ``drawing/<arm>/seed<k>/``:

- ``babbling/pen`` — the pen reading, frame by frame on the ``babble_frame`` timeline (``devdraw
  drawing`` replays the first finished run of each arm so), and
  ``babbling/sequences/<i>`` — every babbling sequence as a line strip (static);
- ``round<r>/<shape>/demonstration``, ``…/predicted`` (the MTRNN's pen prediction) and
  ``…/executed`` (the tablet reading) — line strips on the ``round`` timeline;
  ``…/joints/<joint name>`` — the executed joints on the ``step`` timeline;
- ``errors/<shape>`` — Step 5's and the demonstration's squared errors (mm²) on ``round``;
  ``roundness/<shape>`` on ``round``;
- ``contexts/<shape>`` — the slow context trajectory of each attempt in the first three
  principal components of the run's slow states (3-D line strips, on ``round``);

and ``drawing/table2`` — Table II as text once every run has finished.

Pen positions are logged in millimetres as the robot sees the tablet: first coordinate to the
robot's right, second away from the robot (negated, since rerun's 2-D views point y down).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from devdraw.analysis import PCA
from devdraw.drawing.report import format_table2, table2
from devdraw.drawing.results import RoundRecord, RunResult
from devdraw.viz import Viewer

__all__ = ["log_layout", "log_run", "log_summary"]

_COLOURS = {"R": (31, 119, 180), "L": (255, 127, 14)}


def _page(p: np.ndarray) -> np.ndarray:
    """Tablet frame (N, 2) m → rerun's 2-D view (N, 2) mm (robot's right first, away from the robot up)."""
    p = np.asarray(p, dtype=np.float64)
    return np.column_stack([-1000.0 * p[:, 1], -1000.0 * p[:, 0]])


def _finite_runs(p: np.ndarray) -> list[np.ndarray]:
    """The gap-free pieces (≥ 2 frames) of a path (T, 2) with NaN gaps."""
    ok = np.all(np.isfinite(p), axis=1)
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return []
    return [p[r] for r in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if len(r) >= 2]


def _log_babbling(v: Viewer, root: str, reading: np.ndarray, *, live: bool) -> None:
    for i, seq in enumerate(reading):
        for k, part in enumerate(_finite_runs(seq)):
            v.set_time("babble_frame", i * reading.shape[1])
            v.line_strip2d(f"{root}/babbling/sequences/{i}/{k}", _page(part), color=(120, 120, 120))
    if live:
        chain = reading.reshape(-1, 2)
        for t in range(0, len(chain)):
            v.set_time("babble_frame", t)
            if np.all(np.isfinite(chain[t])):
                v.points2d(f"{root}/babbling/pen", _page(chain[t : t + 1]), radii=0.8)


def _log_round(v: Viewer, root: str, rec: RoundRecord, pca: PCA | None) -> None:
    r = rec.round
    v.set_time("round", r)
    for name, a in rec.arrays.items():
        colour = _COLOURS[name[-1]]
        base = f"{root}/round{r}/{name}"
        v.line_strip2d(f"{base}/demonstration", _page(a.demonstration), color=(200, 200, 200), radius=1.2)
        v.line_strip2d(f"{base}/predicted", _page(a.predicted_pen), color=(90, 90, 90), radius=0.4)
        for k, part in enumerate(_finite_runs(np.asarray(a.reading))):
            v.line_strip2d(f"{base}/executed/{k}", _page(part), color=colour, radius=0.6)
        s = rec.scores[name]
        for value, label in ((s.error_prediction_mm2, "step5"), (s.error_demonstration_mm2, "to_shown")):
            if np.isfinite(value):
                v.scalar(f"{root}/errors/{name}/{label}", value)
        if np.isfinite(s.roundness):
            v.scalar(f"{root}/roundness/{name}", s.roundness)
        if pca is not None:
            v.line_strips3d(f"{root}/contexts/{name}", [pca.transform(np.asarray(a.slow))], colors=[colour])
    for name, a in rec.arrays.items():
        v.scalar_columns(f"{root}/round{r}/{name}/joints", np.rad2deg(np.asarray(a.joints)))


def log_run(viewer: Viewer, result: RunResult, *, live_babbling: bool = True) -> None:
    """Log one finished run (see the module docstring for the entities); ``live_babbling``
    replays its babbling frame by frame (8000 points for the paper's chain)."""
    if not viewer.enabled:
        return
    root = f"drawing/{result.arm}/seed{result.seed}"
    _log_babbling(viewer, root, np.asarray(result.babbling_reading), live=live_babbling)
    slow_all = np.concatenate([np.asarray(a.slow) for rd in result.rounds for a in rd.arrays.values()])
    pca = PCA(3).fit(slow_all) if slow_all.shape[0] >= 3 and slow_all.shape[1] >= 3 else None
    for rec in result.rounds:
        _log_round(viewer, root, rec, pca)


def log_layout(viewer: Viewer, arms: Sequence[str]) -> None:
    """The viewer's layout: per arm the tablet (its first seed: babbling, demonstrations,
    executions) and its errors over rounds, and Table II."""
    views = []
    for arm in arms:
        views += [
            ("2d", f"drawing/{arm}/seed0", f"{arm} arm: the tablet (mm)"),
            ("series", f"drawing/{arm}/seed0/errors", f"{arm} arm: errors (mm²)"),
        ]
    viewer.layout([*views, ("text", "drawing/table2", "Table II")])


def log_summary(viewer: Viewer, results: Sequence[RunResult]) -> None:
    """Log Table II over all runs as text at ``drawing/table2``."""
    if not viewer.enabled or not results:
        return
    viewer.text("drawing/table2", format_table2(table2(results)))
