"""How a sweep's summary shows its statistics: :func:`fmt_interval` (mean ± sd [95 % interval]
(n)), and paper 1's headline, Table II per cell (:func:`table2_markdown`, :func:`table2_figure`),
which :data:`devdraw.sweep.experiments.EXPERIMENT_TYPES` gives the drawing experiment. The
functions read an :class:`~devdraw.sweep.aggregate.Aggregate` (its cells, their statistics and
Welch's tests)."""

from __future__ import annotations

import math
from typing import Any

from devdraw.stats import MeanInterval

__all__ = ["fmt_interval", "table2_markdown", "table2_figure"]


def fmt_interval(s: MeanInterval, digits: int = 3) -> str:
    """``s`` as mean ± sd [95 % interval] (n); "–" without values."""
    if s.n == 0:
        return "–"
    if s.n == 1:
        return f"{s.mean:.{digits}g} (n 1)"
    return f"{s.mean:.{digits}g} ± {s.sd:.2g} [{s.low:.{digits}g}, {s.high:.{digits}g}] (n {s.n})"


def table2_markdown(agg: Any) -> list[str]:
    """Table II of every cell (final round): roundness clockwise and anticlockwise per arm, the
    cell's Welch test and the paper's values."""
    from devdraw.drawing.report import PAPER_TABLE2

    lines = [
        "## Table II — roundness of the drawn circles, final round",
        "",
        "mean ± sd [95 % interval] (n scored); Welch's test clockwise vs anticlockwise per arm",
        "",
        "| cell | arm | clockwise | anticlockwise | Welch t, p | paper cw / acw |",
        "|---|---|---|---|---|---|",
    ]
    for c in agg.cells:
        if "clockwise roundness" not in c.stats:
            continue
        t = agg.tests.get(c.name, {}).get(str(c.split))
        welch = f"{t.t:.2f}, {t.p:.3g}" if t is not None and math.isfinite(t.p) else "–"
        paper = PAPER_TABLE2.get(str(c.split), {})
        lines.append(
            f"| {c.name} | {c.split} | {fmt_interval(c.stats['clockwise roundness'])} | "
            f"{fmt_interval(c.stats['anticlockwise roundness'])} | "
            f"{welch} | {paper.get('clockwise', math.nan):.3f} / {paper.get('anticlockwise', math.nan):.3f} |"
        )
    lines.append("")
    return lines


def table2_figure(agg: Any, plt: Any) -> Any:
    """Table II's cells with their intervals and the paper's values (a matplotlib figure), or None
    when the sweep collected no roundness."""
    if "clockwise roundness" not in agg.metrics:
        return None
    from devdraw.drawing.report import PAPER_TABLE2

    names = list(dict.fromkeys(c.name for c in agg.cells))
    bars = [(arm, d) for arm in ("right", "left") for d in ("clockwise", "anticlockwise")]
    fig, ax = plt.subplots(figsize=(max(5.0, 1.6 * len(names) + 2), 3.6))
    width = 0.8 / len(bars)
    for j, (arm, d) in enumerate(bars):
        xs, ms, lo, hi = [], [], [], []
        for i, n in enumerate(names):
            try:
                s = agg.cell(n, arm).stats[f"{d} roundness"]
            except KeyError:
                continue
            xs.append(i + (j - (len(bars) - 1) / 2) * width)
            ms.append(s.mean)
            lo.append(s.mean - s.low if math.isfinite(s.low) else 0.0)
            hi.append(s.high - s.mean if math.isfinite(s.high) else 0.0)
        if xs:
            ax.bar(xs, ms, width, yerr=[lo, hi], capsize=2, label=f"{arm} arm, {d}", color=f"C{j}")
            ax.scatter(xs, [PAPER_TABLE2[arm][d]] * len(xs), marker="_", s=120, color="k", zorder=3)
    ax.set_xticks(range(len(names)), names, rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("roundness 4πS/L² (final round)")
    ax.set_ylim(0, 1.2)
    ax.set_yticks([0, 0.2, 0.4, 0.6, 0.8, 1.0])
    ax.set_title(f"Table II per cell, mean and 95 % interval over seeds (black: paper) — {agg.name}", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", ncol=4, frameon=False)
    fig.tight_layout()
    return fig
