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
from devdraw.drawing.experiment import RunResult, format_table2, table2

__all__ = ["log_run", "log_summary"]

_COLOURS = {"R": (31, 119, 180), "L": (255, 127, 14)}


def _page(p: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=np.float64)
    return np.column_stack([-1000.0 * p[:, 1], -1000.0 * p[:, 0]])


def _finite_runs(p: np.ndarray) -> list[np.ndarray]:
    ok = np.all(np.isfinite(p), axis=1)
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return []
    return [p[r] for r in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if len(r) >= 2]


def log_run(viewer: object, result: RunResult, *, live_babbling: bool = True) -> None:
    """Log one finished run (see the module docstring for the entities); ``live_babbling``
    replays its babbling frame by frame (8000 points for the paper's chain)."""
    v = viewer
    if not getattr(v, "enabled", False):
        return
    root = f"drawing/{result.arm}/seed{result.seed}"
    reading = np.asarray(result.babbling_reading)
    for i, seq in enumerate(reading):
        for k, part in enumerate(_finite_runs(seq)):
            v.set_time("babble_frame", i * reading.shape[1])  # type: ignore[attr-defined]
            v.line_strip2d(f"{root}/babbling/sequences/{i}/{k}", _page(part), color=(120, 120, 120))  # type: ignore[attr-defined]
    if live_babbling:
        chain = reading.reshape(-1, 2)
        for t in range(0, len(chain)):
            v.set_time("babble_frame", t)  # type: ignore[attr-defined]
            if np.all(np.isfinite(chain[t])):
                v.points2d(f"{root}/babbling/pen", _page(chain[t : t + 1]), radii=0.8)  # type: ignore[attr-defined]
    slow_all = np.concatenate([np.asarray(a["slow"]) for rd in result.rounds for a in rd.values()])
    pca = PCA(3).fit(slow_all) if slow_all.shape[0] >= 3 and slow_all.shape[1] >= 3 else None
    for r, (arrays, scores) in enumerate(zip(result.rounds, result.scores)):
        v.set_time("round", r)  # type: ignore[attr-defined]
        for name, a in arrays.items():
            colour = _COLOURS[name[-1]]
            base = f"{root}/round{r}/{name}"
            v.line_strip2d(f"{base}/demonstration", _page(a["demonstration"]), color=(200, 200, 200), radius=1.2)  # type: ignore[attr-defined]
            v.line_strip2d(f"{base}/predicted", _page(a["predicted_pen"]), color=(90, 90, 90), radius=0.4)  # type: ignore[attr-defined]
            for k, part in enumerate(_finite_runs(np.asarray(a["reading"]))):
                v.line_strip2d(f"{base}/executed/{k}", _page(part), color=colour, radius=0.6)  # type: ignore[attr-defined]
            s = scores[name]
            for key, label in (("error_prediction_mm2", "step5"), ("error_demonstration_mm2", "to_shown")):
                if s[key] is not None and np.isfinite(s[key]):
                    v.scalar(f"{root}/errors/{name}/{label}", s[key])  # type: ignore[attr-defined]
            if s["roundness"] is not None and np.isfinite(s["roundness"]):
                v.scalar(f"{root}/roundness/{name}", s["roundness"])  # type: ignore[attr-defined]
            if pca is not None:
                v.line_strips3d(f"{root}/contexts/{name}", [pca.transform(np.asarray(a["slow"]))], colors=[colour])  # type: ignore[attr-defined]
        for name, a in arrays.items():
            joints = np.asarray(a["joints"])
            for t in range(len(joints)):
                v.set_time("step", t)  # type: ignore[attr-defined]
                v.scalars(f"{root}/round{r}/{name}/joints", np.rad2deg(joints[t]))  # type: ignore[attr-defined]


def log_summary(viewer: object, results: Sequence[RunResult]) -> None:
    """Log Table II over all runs as text at ``drawing/table2``."""
    if not getattr(viewer, "enabled", False) or not results:
        return
    viewer.text("drawing/table2", format_table2(table2(results)))  # type: ignore[attr-defined]
