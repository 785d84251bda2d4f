"""Paper 1's figures as PNG (matplotlib, object API, no display needed).

Pen paths are drawn as the robot sees the tablet from behind: up the page is x (away from the
robot), right is −y (the robot's right), in millimetres. Clockwise shapes are blue, anticlockwise
orange; circles are drawn with ○ markers, triangles △, squares □, as in the paper's Fig. 7.

Every function takes plain numpy data and returns a :class:`matplotlib.figure.Figure`;
:func:`save` writes one atomically.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle

from devdraw.analysis import OccupancyGrid
from devdraw.drawing.shapes import label, shape_spec
from devdraw.io import atomic_write

__all__ = [
    "save",
    "babbling_figure",
    "imitation_figure",
    "cs0_pca_figure",
    "cs_grid_figure",
    "errors_figure",
    "roundness_figure",
    "COLORS",
    "MARKERS",
]

COLORS = {"R": "tab:blue", "L": "tab:orange"}
MARKERS = {"circle": "o", "triangle": "^", "square": "s"}


def save(fig: Figure, path: str | os.PathLike[str], *, dpi: int = 110) -> Path:
    """Write ``fig`` as PNG to ``path`` atomically (see :func:`devdraw.io.atomic_write`); returns the path."""
    return atomic_write(path, lambda f: fig.savefig(f, dpi=dpi, format="png"), binary=True)


def _page(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tablet frame (…, 2) metres → page (horizontal, vertical) millimetres."""
    p = np.asarray(p, dtype=np.float64)
    return -1000.0 * p[..., 1], 1000.0 * p[..., 0]


def _tablet_patch(ax: Axes, tablet_box: Sequence[float] | None) -> None:
    if tablet_box is None:
        return
    x0, x1, y0, y1 = tablet_box
    ax.add_patch(
        Rectangle((-1000 * y1, 1000 * x0), 1000 * (y1 - y0), 1000 * (x1 - x0), fill=False, ec="0.6", lw=0.8, ls="--")
    )


def _style(
    ax: Axes, title: str | None = None, *, labels: bool = True, adjustable: Literal["box", "datalim"] = "datalim"
) -> None:
    ax.set_aspect("equal", adjustable=adjustable)
    if title:
        ax.set_title(title, fontsize=9)
    if labels:
        ax.set_xlabel("robot's right → (mm)", fontsize=7)
        ax.set_ylabel("away from robot ↑ (mm)", fontsize=7)
    ax.tick_params(labelsize=6)


def _draw_path(ax: Axes, path: np.ndarray, **kw: Any) -> None:
    """A pen path (T, 2) m with gaps where readings are missing; isolated readings become dots.
    ``kw`` are matplotlib line properties."""
    h, v = _page(path)
    ax.plot(h, v, **kw)
    ok = np.isfinite(h) & np.isfinite(v)
    lonely = ok & ~np.roll(ok, 1) & ~np.roll(ok, -1)
    if lonely.any():
        ax.plot(h[lonely], v[lonely], ls="none", marker=".", ms=2, color=kw.get("color", "k"))


def babbling_figure(
    readings: np.ndarray,
    *,
    tablet_box: Sequence[float] | None = None,
    region: tuple[np.ndarray, float] | None = None,
    n_panels: int = 12,
    title: str = "Body babbling (Fig. 4)",
) -> Figure:
    """Fig. 4: the drawings of body babbling. ``readings`` (S, T, 2) tablet readings (NaN = none).

    The left panel overlays every sequence; the small panels show the first ``n_panels`` one by
    one. ``tablet_box`` = (x_min, x_max, y_min, y_max) m outlines the active area and ``region``
    (centre (2,), radius) the disc the demonstrations are sized to.
    """
    r = np.asarray(readings, dtype=np.float64)
    n_panels = int(min(n_panels, len(r)))
    cols = 4
    rows = max(1, int(np.ceil(n_panels / cols)))
    fig = Figure(figsize=(4 + 1.8 * cols, max(3.4, 1.35 * rows)), layout="constrained")
    gs = fig.add_gridspec(rows, cols + 2)
    big = fig.add_subplot(gs[:, :2])
    for s in range(len(r)):
        _draw_path(big, r[s], lw=0.5, alpha=0.6)
    _tablet_patch(big, tablet_box)
    if region is not None:
        c, rad = region
        h, v = _page(np.asarray(c))
        big.add_patch(Circle((float(h), float(v)), 1000 * rad, fill=False, ec="k", lw=0.8, ls=":"))
    _style(big, f"{title}: all {len(r)} sequences", adjustable="box")
    axes = [big]
    for i in range(n_panels):
        ax = fig.add_subplot(gs[i // cols, 2 + i % cols])
        _draw_path(ax, r[i], lw=0.8, color="k")
        _tablet_patch(ax, tablet_box)
        _style(ax, f"sequence {i}", labels=False, adjustable="box")
        axes.append(ax)
    if tablet_box is not None:
        x0, x1, y0, y1 = (1000 * v for v in tablet_box)
        for ax in axes:
            ax.set_xlim(-y1 - 8, -y0 + 8)
            ax.set_ylim(x0 - 8, x1 + 8)
    return fig


def imitation_figure(
    demonstrations: Mapping[str, np.ndarray],
    drawn: Sequence[Mapping[str, np.ndarray]],
    *,
    predicted: Sequence[Mapping[str, np.ndarray]] | None = None,
    scores: Sequence[Mapping[str, str]] | None = None,
    title: str = "Incremental imitation (Fig. 5)",
) -> Figure:
    """Fig. 5: one row per shape; the demonstration, then the robot's drawing after each round.

    ``drawn[r][name]`` (T, 2) is the tablet reading of round r (NaN = no reading, shown as gaps
    and dots); ``predicted[r][name]`` (T, 2), if given, the MTRNN's own pen prediction (dashed);
    ``scores[r][name]`` a short text under each drawing.
    """
    names = list(demonstrations)
    n_rounds = len(drawn)
    fig = Figure(figsize=(1.9 * (n_rounds + 1), 1.9 * len(names) + 0.4), layout="constrained")
    axes = fig.subplots(len(names), n_rounds + 1, squeeze=False)
    for i, name in enumerate(names):
        demo = np.asarray(demonstrations[name])
        spec = shape_spec(name)
        ax = axes[i, 0]
        _draw_path(ax, demo, color="0.2", lw=1.2)
        h, v = _page(demo[0])
        ax.plot([h], [v], marker="o", color="g", ms=4)
        _style(ax, f"{label(name)}: shown" if i == 0 else label(name), labels=False)
        lims = (ax.get_xlim(), ax.get_ylim())
        for r in range(n_rounds):
            ax = axes[i, r + 1]
            _draw_path(ax, demo, color="0.85", lw=3)
            if predicted is not None:
                _draw_path(ax, np.asarray(predicted[r][name]), color="0.4", lw=0.8, ls="--")
            _draw_path(ax, np.asarray(drawn[r][name]), color=COLORS[spec.direction], lw=1.2)
            _style(ax, f"round {r}" if i == 0 else None, labels=False, adjustable="box")
            pad = 0.6 * (lims[0][1] - lims[0][0])
            ax.set_xlim(lims[0][0] - pad, lims[0][1] + pad)
            ax.set_ylim(lims[1][0] - pad, lims[1][1] + pad)
            if scores is not None:
                ax.text(0.02, 0.02, scores[r][name], transform=ax.transAxes, fontsize=6, va="bottom")
    fig.suptitle(title + " — grey: shown; colour: drawn; dashed: MTRNN's prediction", fontsize=9)
    return fig


def _shape_scatter(ax: Axes, points: np.ndarray, names: Sequence[str], *, size: float = 60) -> None:
    for p, name in zip(points, names, strict=True):
        spec = shape_spec(name)
        ax.scatter(
            [p[0]],
            [p[1]],
            marker=MARKERS[spec.kind],
            s=size,
            color=COLORS[spec.direction],
            edgecolors="k",
            linewidths=0.6,
            label=label(name),
            zorder=3,
        )


def cs0_pca_figure(
    scores: np.ndarray,
    names: Sequence[str],
    *,
    explained: Sequence[float] | None = None,
    title: str = "Cs0 of the six shapes, PCA (Fig. 7)",
) -> Figure:
    """Fig. 7: the recognized slow initial states of the shapes in their first two principal components.

    ``scores`` (n, 2), one row per name; ``explained`` the two explained-variance ratios.
    """
    fig = Figure(figsize=(4.6, 4.0), layout="constrained")
    ax = fig.add_subplot()
    _shape_scatter(ax, np.asarray(scores), names)
    pc = ["PC1", "PC2"] if explained is None else [f"PC{i + 1} ({100 * e:.0f} %)" for i, e in enumerate(explained[:2])]
    ax.set_xlabel(pc[0])
    ax.set_ylabel(pc[1])
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    return fig


def cs_grid_figure(
    shape_scores: np.ndarray,
    names: Sequence[str],
    grid: OccupancyGrid,
    *,
    babbling_cs0: np.ndarray | None = None,
    title: str = "Cs space used during babbling (Fig. 8)",
) -> Figure:
    """Fig. 8: left, the shapes' Cs0 (as Fig. 7); right, the same PCA plane divided into a grid,
    coloured by how often babbling's slow context visited each cell (red = often), with the
    shapes' Cs0 on top. ``babbling_cs0`` (S, 2), if given, marks the babbling sequences' own
    initial states.
    """
    fig = Figure(figsize=(9.0, 4.0), layout="constrained")
    left, right = fig.subplots(1, 2)
    _shape_scatter(left, np.asarray(shape_scores), names)
    left.set_title("recognized Cs0 of the shapes", fontsize=9)
    left.legend(fontsize=7)
    left.grid(alpha=0.3)
    freq = np.ma.masked_equal(grid.frequency.T, 0.0)
    mesh = right.pcolormesh(grid.x_edges, grid.y_edges, freq, cmap="jet", shading="flat")
    fig.colorbar(mesh, ax=right, label="fraction of babbling frames")
    if babbling_cs0 is not None:
        b = np.asarray(babbling_cs0)
        right.scatter(b[:, 0], b[:, 1], s=6, color="k", marker=".", label="babbling Cs0")
    _shape_scatter(right, np.asarray(shape_scores), names, size=40)
    right.set_xlim(grid.x_edges[0], grid.x_edges[-1])
    right.set_ylim(grid.y_edges[0], grid.y_edges[-1])
    right.set_title("babbling's Cs over time in the same plane", fontsize=9)
    for ax in (left, right):
        ax.set_xlabel("PC1")
        ax.set_ylabel("PC2")
    fig.suptitle(title, fontsize=10)
    return fig


def errors_figure(
    errors: Mapping[str, Mapping[str, np.ndarray]],
    *,
    ylabel: str = "mean squared error to the shown shape (mm²)",
    title: str = "Error over rounds",
) -> Figure:
    """One panel per arm: ``errors[arm][shape]`` (seeds, rounds), plotted as mean ± sd per round."""
    arms = list(errors)
    fig = Figure(figsize=(4.5 * len(arms), 3.6), layout="constrained")
    axes = fig.subplots(1, len(arms), squeeze=False)[0]
    for ax, arm in zip(axes, arms, strict=True):
        for name, e in errors[arm].items():
            e = np.asarray(e, dtype=np.float64)
            spec = shape_spec(name)
            mean = np.nanmean(e, axis=0)
            sd = np.nanstd(e, axis=0)
            r = np.arange(e.shape[1])
            ls = {"circle": "-", "triangle": "--", "square": ":"}[spec.kind]
            ax.errorbar(
                r,
                mean,
                yerr=sd,
                color=COLORS[spec.direction],
                ls=ls,
                marker=MARKERS[spec.kind],
                ms=4,
                capsize=2,
                label=label(name),
            )
        ax.set_xlabel("round")
        ax.set_xticks(np.arange(max(np.asarray(v).shape[1] for v in errors[arm].values())))
        ax.set_ylabel(ylabel, fontsize=8)
        ax.set_title(f"{arm} arm", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.suptitle(title, fontsize=10)
    return fig


def roundness_figure(
    measured: Mapping[str, Mapping[str, np.ndarray]],
    paper: Mapping[str, Mapping[str, float]],
    *,
    title: str = "Roundness of drawn circles (Table II)",
) -> Figure:
    """Table II as bars: ``measured[arm][direction]`` per-seed roundness, beside ``paper[arm][direction]``.

    direction is "clockwise" or "anticlockwise".
    """
    arms = list(measured)
    dirs = ["clockwise", "anticlockwise"]
    fig = Figure(figsize=(5.5, 3.6), layout="constrained")
    ax = fig.add_subplot()
    width = 0.2
    for i, arm in enumerate(arms):
        for j, d in enumerate(dirs):
            x = i + (j - 0.5) * 2 * width
            vals = np.asarray(measured[arm][d], dtype=np.float64)
            color = COLORS["R" if d == "clockwise" else "L"]
            ax.bar(
                x - width / 2,
                np.nanmean(vals),
                width,
                yerr=np.nanstd(vals),
                color=color,
                capsize=3,
                label=f"devdraw, {d}" if i == 0 else None,
            )
            ax.scatter(np.full(len(vals), x - width / 2), vals, s=8, color="k", zorder=3)
            if arm in paper:
                ax.bar(
                    x + width / 2,
                    paper[arm][d],
                    width,
                    color=color,
                    alpha=0.35,
                    hatch="//",
                    label=f"paper, {d}" if i == 0 else None,
                )
    ax.set_xticks(np.arange(len(arms)))
    ax.set_xticklabels([f"{a} arm" for a in arms])
    ax.set_ylim(0, 1)
    ax.set_ylabel("roundness 4πS/L²")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    return fig
