"""A sweep's aggregated table: per cell (variant and grid values, less the experiment's split key)
and split value (drawing: the arm) and metric, the mean over seeds with its sd and Student-t 95 %
interval (:func:`devdraw.stats.mean_interval`; ``n`` counts the finite values, so an unscored
drawing is left out, not averaged as 0); for drawing also Welch's test of clockwise against
anticlockwise roundness per arm, the asymmetry of paper 1's Table II.

:func:`aggregate` computes it from the finished runs' results files; :func:`write_aggregate`
writes sweep.json, sweep.csv, summary.md and the plots.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from devdraw.errors import ConfigError
from devdraw.io import write_csv, write_json, write_text
from devdraw.stats import MeanInterval, WelchTest, mean_interval, welch_test
from devdraw.sweep.experiments import experiment
from devdraw.sweep.spec import RunSpec, SweepSpec, cell_key
from devdraw.sweep.tables import fmt_interval

__all__ = ["CellStats", "Aggregate", "aggregate", "choose", "write_aggregate", "summary_markdown"]


@dataclass(frozen=True)
class CellStats:
    """One row group of the table: the cell's readable ``name``, its ``variant`` and ``grid``
    values (the split key left out), the ``split`` value (drawing: the arm; None without a
    split), the ``seeds`` that finished, and per metric its :class:`~devdraw.stats.MeanInterval`
    and the per-seed ``values`` (NaN where a run has no value), and the ``overrides`` its runs
    share (the split key's left out)."""

    name: str
    variant: str
    grid: dict[str, Any]
    split: Any
    seeds: list[int]
    stats: dict[str, MeanInterval]
    values: dict[str, list[float]]
    overrides: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "variant": self.variant,
            "grid": dict(self.grid),
            "split": self.split,
            "seeds": list(self.seeds),
            "overrides": dict(self.overrides),
            "metrics": {m: {**s.to_dict(), "values": self.values[m]} for m, s in self.stats.items()},
        }


@dataclass(frozen=True)
class Aggregate:
    """The whole table: the spec's ``name``, ``experiment``, ``profile``, ``split`` key and
    ``metrics``; the ``cells``; for drawing the Welch ``tests`` (cell name → arm → test); the run
    counts and the failed runs' errors (key → one line); ``choice`` the spec's ``[choose]`` result
    (:func:`choose`), None without one or while ``choice_pending`` (> 0) of its runs have neither
    finished nor failed: a choice among part of the cells is not the spec's choice."""

    name: str
    experiment: str
    profile: str
    split: str | None
    metrics: list[str]
    cells: list[CellStats]
    tests: dict[str, dict[str, WelchTest]] = field(default_factory=dict)
    n_runs: int = 0
    n_finished: int = 0
    failures: dict[str, str] = field(default_factory=dict)
    choice: dict[str, Any] | None = None
    choice_pending: int = 0

    def cell(self, name: str, split: Any = None) -> CellStats:
        """The cell called ``name`` (with ``split`` value), or a KeyError."""
        for c in self.cells:
            if c.name == name and c.split == split:
                return c
        raise KeyError((name, split))

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "experiment": self.experiment,
            "profile": self.profile,
            "split": self.split,
            "metrics": list(self.metrics),
            "n_runs": self.n_runs,
            "n_finished": self.n_finished,
            "n_failed": len(self.failures),
            "failures": dict(self.failures),
            "cells": [c.to_dict() for c in self.cells],
            "tests": {n: {a: t.to_dict() for a, t in row.items()} for n, row in self.tests.items()},
            "choice": self.choice,
            "choice_pending": self.choice_pending,
        }


def _clean(v: float) -> float:
    return v if math.isfinite(v) else math.nan


def aggregate(
    spec: SweepSpec,
    runs: Sequence[RunSpec],
    records: Mapping[str, Mapping[str, Any]],
    *,
    failures: Mapping[str, str] | None = None,
) -> Aggregate:
    """The table over the finished runs (``records``: run key → results file) of ``runs``."""
    exp = experiment(spec.experiment)
    names = list(spec.metrics or exp.default_metrics)
    if spec.choose is not None and spec.choose.metric not in names:
        names.append(spec.choose.metric)
    split = exp.split
    groups: dict[tuple[str, Any], dict[str, Any]] = {}
    seen: set[str] = set()
    for r in runs:
        rec = records.get(r.key)
        if rec is None:
            continue
        available = exp.metrics(rec["result"])
        seen |= set(available)
        grid = {k: v for k, v in r.grid if k != split}
        value = rec["config"].get(split) if split is not None else None
        name = cell_key(r.cell, without=(split,) if split else ())
        ov = {k: v for k, v in r.overrides.items() if k != split}
        g = groups.setdefault(
            (name, value),
            {"variant": r.variant, "grid": grid, "seeds": [], "values": {m: [] for m in names}, "overrides": ov},
        )
        g["seeds"].append(r.seed)
        for m in names:
            g["values"][m].append(_clean(available.get(m, math.nan)))
    named = [*spec.metrics, *([spec.choose.metric] if spec.choose is not None else [])]
    if records and groups and named:  # a default metric that does not apply to these runs is only left empty
        missing = [m for m in named if m not in seen]
        if missing:
            example = ", ".join(sorted(seen)[:12])
            raise ConfigError(
                f"metrics {missing} are in no run's result (e.g. {example}, …); the runs are kept: fix the spec's "
                "metrics and run the sweep again, nothing is recomputed"
            )
    cells = [
        CellStats(
            name,
            g["variant"],
            g["grid"],
            value,
            g["seeds"],
            {m: mean_interval(v) for m, v in g["values"].items()},
            g["values"],
            g["overrides"],
        )
        for (name, value), g in groups.items()
    ]
    tests: dict[str, dict[str, WelchTest]] = {}
    if exp.paired is not None:  # the experiment's two metrics compared by Welch's test in each cell
        first, second = exp.paired
        for c in cells:
            a, b = c.values.get(first), c.values.get(second)
            if a is not None and b is not None:
                tests.setdefault(c.name, {})[str(c.split)] = welch_test(a, b)
    pending = (
        sum(1 for r in runs if r.key not in records and r.key not in (failures or {})) if spec.choose is not None else 0
    )
    return Aggregate(
        spec.name,
        spec.experiment,
        spec.profile,
        split,
        names,
        cells,
        tests,
        len(runs),
        len(records),
        dict(failures or {}),
        None if pending else choose(spec, cells),
        pending,
    )


def choose(spec: SweepSpec, cells: Sequence[CellStats]) -> dict[str, Any] | None:
    """The spec's ``[choose]``: per cell name, the mean over its split values (arms) of the
    metric's mean over seeds; the cell with the lowest (``goal`` min) or highest (max) finite
    score, first in the spec's order on a tie; None without ``[choose]`` or without any finite
    score. The result names the chosen cell, its variant, grid values and overrides, and every
    cell's score."""
    if spec.choose is None:
        return None
    m = spec.choose.metric
    scores: dict[str, list[float]] = {}
    info: dict[str, CellStats] = {}
    for c in cells:
        s = c.stats.get(m)
        scores.setdefault(c.name, []).append(s.mean if s is not None and s.n else math.nan)
        info.setdefault(c.name, c)
    score = {n: (float(np.nanmean(v)) if any(math.isfinite(x) for x in v) else math.nan) for n, v in scores.items()}
    finite = {n: v for n, v in score.items() if math.isfinite(v)}
    if not finite:
        return None
    pick = (min if spec.choose.goal == "min" else max)(finite, key=lambda n: finite[n])
    c = info[pick]
    return {
        "metric": m,
        "goal": spec.choose.goal,
        "cell": pick,
        "variant": c.variant,
        "grid": dict(c.grid),
        "overrides": dict(c.overrides),
        "score": finite[pick],
        "scores": score,
    }


def summary_markdown(agg: Aggregate, *, extra: Mapping[str, Any] | None = None) -> str:
    """The table as markdown: the experiment's headline table first (paper 1's Table II with the
    paper's values and Welch's tests), then every metric per cell as mean ± sd [95 % interval]
    (n), then the failed runs."""
    extra = dict(extra or {})
    lines = [f"# Sweep {agg.name}: {agg.experiment}, profile {agg.profile}", ""]
    if "machine" in extra:
        lines.append(f"Machine: {extra['machine']}.  ")
    if "backend" in extra:
        lines.append(f"Backend: {extra['backend']}.  ")
    lines.append(f"Runs: {agg.n_finished} of {agg.n_runs} finished, {len(agg.failures)} failed.")
    if agg.profile == "quick":
        lines.append("\nA quick profile is a smoke test: its numbers are not paper 1's or paper 2's experiment.")
    lines.append("")
    exp = experiment(agg.experiment)
    if exp.headline is not None:
        lines += exp.headline(agg)
    lines += ["## Every metric", "", "mean ± sd [95 % interval] (n finite values) over seeds", ""]
    head = (
        "| metric | "
        + " | ".join(f"{c.name}" + (f" ({c.split})" if c.split is not None else "") for c in agg.cells)
        + " |"
    )
    lines += [head, "|---|" + "---|" * len(agg.cells)]
    for m in agg.metrics:
        lines.append(f"| {m} | " + " | ".join(fmt_interval(c.stats[m]) for c in agg.cells) + " |")
    if agg.choice is not None:
        ch = agg.choice
        lines += [
            "",
            f"## Chosen: {ch['cell']}",
            "",
            f"The cell with the {'lowest' if ch['goal'] == 'min' else 'highest'} mean `{ch['metric']}`"
            f"{' (mean over arms)' if agg.split else ''}: {ch['score']:.4g}. "
            f"Its overrides: `{ch['overrides']}`. Every cell:",
            "",
        ]
        lines += [f"- {n}: {v:.4g}" for n, v in ch["scores"].items()]
        if exp.choice_note:
            lines += ["", exp.choice_note]
    elif agg.choice_pending:
        lines += [
            "",
            "## Not chosen yet",
            "",
            f"{agg.choice_pending} of the {agg.n_runs} runs have not run: the spec's choice is made once every run has "
            "finished or failed, never among part of its cells.",
        ]
    if agg.failures:
        lines += ["", "## Failed runs", ""] + [f"- `{k}`: {e}" for k, e in agg.failures.items()]
    return "\n".join(lines) + "\n"


def _csv_rows(agg: Aggregate) -> list[dict[str, Any]]:
    rows = []
    for c in agg.cells:
        for m, s in c.stats.items():
            rows.append(
                {
                    "cell": c.name,
                    "variant": c.variant,
                    **c.grid,
                    "split": "" if c.split is None else c.split,
                    "metric": m,
                    "mean": s.mean,
                    "sd": s.sd,
                    "low": s.low,
                    "high": s.high,
                    "n": s.n,
                }
            )
    return rows


def _plots(agg: Aggregate, out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from devdraw.io import atomic_write

    written: list[str] = []
    if not agg.cells:
        return written

    def save(fig: Any, name: str) -> None:
        atomic_write(out / name, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
        plt.close(fig)
        written.append(name)

    names = list(dict.fromkeys(c.name for c in agg.cells))
    headline = experiment(agg.experiment).headline_figure
    if headline is not None:
        file_name, draw = headline
        fig = draw(agg, plt)
        if fig is not None:
            save(fig, file_name)
    metrics = agg.metrics[:12]
    cols = min(3, len(metrics))
    rows = int(math.ceil(len(metrics) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.8 * rows), squeeze=False)
    splits = list(dict.fromkeys(c.split for c in agg.cells))
    for ax, m in zip(axes.ravel(), metrics, strict=False):
        for j, sv in enumerate(splits):
            xs, ms, err = [], [], []
            for i, n in enumerate(names):
                try:
                    s = agg.cell(n, sv).stats[m]
                except KeyError:
                    continue
                if s.n == 0:
                    continue
                xs.append(i + 0.15 * (j - (len(splits) - 1) / 2))
                ms.append(s.mean)
                err.append(s.high - s.mean if math.isfinite(s.high) else 0.0)
            if xs:
                ax.errorbar(xs, ms, yerr=err, fmt="o", capsize=3, ms=4, label=None if sv is None else str(sv))
        ax.set_title(m, fontsize=8)
        ax.set_xlim(-0.5, len(names) - 0.5)
        ax.set_xticks(range(len(names)), names, rotation=20, ha="right", fontsize=6)
        ax.tick_params(axis="y", labelsize=7)
        if splits != [None]:
            ax.legend(fontsize=6)
    for ax in axes.ravel()[len(metrics) :]:
        ax.axis("off")
    fig.suptitle(f"{agg.name}: mean and 95 % interval over seeds", fontsize=9)
    fig.tight_layout()
    save(fig, "metrics.png")
    return written


def write_aggregate(
    agg: Aggregate, out: str | Path, *, extra: Mapping[str, Any] | None = None, figures: bool = True
) -> list[str]:
    """Writes sweep.json, sweep.csv, summary.md and (with ``figures``) table2.png / metrics.png
    into ``out``; returns the file names."""
    out = Path(out)
    write_json(out / "sweep.json", {**agg.to_dict(), **dict(extra or {})})
    grid_keys = list(dict.fromkeys(k for c in agg.cells for k in c.grid))
    write_csv(
        out / "sweep.csv",
        _csv_rows(agg),
        columns=["cell", "variant", *grid_keys, "split", "metric", "mean", "sd", "low", "high", "n"],
    )
    write_text(out / "summary.md", summary_markdown(agg, extra=extra))
    files = ["sweep.json", "sweep.csv", "summary.md"]
    if agg.choice is not None:
        write_json(out / "choice.json", agg.choice)
        files.append("choice.json")
    else:
        (out / "choice.json").unlink(missing_ok=True)  # an earlier choice is not this table's
    if figures:
        files += _plots(agg, out)
    return files
