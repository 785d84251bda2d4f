"""Paper 1's reports over many runs: Table II (:func:`table2`, :func:`format_table2`), the run
folder (:func:`write_run_folder`: results.json, table2.json, table2.csv, rounds.csv, summary.md
and the PNG figures of :mod:`devdraw.drawing.figures`).

Everything here reads :class:`~devdraw.drawing.results.RunResult` and writes through
:mod:`devdraw.io`.
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from devdraw.drawing import figures as F
from devdraw.drawing.config import ARMS
from devdraw.drawing.results import RunResult, Score
from devdraw.drawing.shapes import SHAPES
from devdraw.io import read_json, write_csv, write_json, write_text
from devdraw.stats import WelchTest, mean_interval, welch_test

__all__ = [
    "PAPER_TABLE2",
    "TABLE2_SHAPES",
    "RUN_FORMAT",
    "Table2Cell",
    "SHAPE_MEASURES",
    "asymmetry_tests",
    "median_rms_mm",
    "error_budget",
    "ERROR_BUDGET",
    "by_arm",
    "table2",
    "table2_dict",
    "format_table2",
    "summary_markdown",
    "write_run_folder",
    "write_figures",
    "write_arm_figures",
    "write_summary_figures",
    "arm_figure_names",
    "figure_runs",
]

PAPER_TABLE2: dict[str, dict[str, float]] = {
    "left": {"clockwise": 0.617, "anticlockwise": 0.703},
    "right": {"clockwise": 0.663, "anticlockwise": 0.103},
}
"""Table II of paper 1: roundness of the drawn circles, per arm and direction."""

TABLE2_SHAPES: tuple[tuple[str, str], ...] = (("clockwise", "circle_R"), ("anticlockwise", "circle_L"))
"""Table II's columns: (direction, the shape whose roundness it reports)."""

RUN_FORMAT = "devdraw.drawing.run/1"
"""The ``format`` entry of a run folder's results.json."""

ROUND_COLUMNS: tuple[str, ...] = (
    "recognition_loss",
    "error_prediction_mm2",
    "error_demonstration_mm2",
    "chamfer_mm",
    "roundness",
    "completeness",
    "corner_sharpness",
    "proximity",
    "start_jump_deg",
    "start_alignment",
    "rms_fit_mm",
    "rms_consistency_mm",
    "rms_motor_mm",
)
"""The measures of :class:`~devdraw.drawing.results.Score` that rounds.csv holds, in its order."""


@dataclass(frozen=True)
class Table2Cell:
    """One cell of Table II: the ``values`` over runs (one per seed), the ``mean``, ``sd``
    (ddof = 1 when more than one is finite, else 0), the Student-t 95 % interval of the mean
    [``low``, ``high``] (NaN below 2 values) and the count ``n`` of the finite (scored) values,
    beside the ``paper``'s value."""

    mean: float
    sd: float
    n: int
    values: list[float]
    paper: float
    low: float = float("nan")
    high: float = float("nan")

    @classmethod
    def of(cls, values: Sequence[float], paper: float) -> Table2Cell:
        """The cell of the per-run ``values`` (NaN: not scored) beside the ``paper``'s value."""
        vals = np.array(values, dtype=np.float64)
        m = mean_interval(vals)
        sd = m.sd if m.n > 1 else 0.0
        return cls(mean=m.mean, sd=sd, n=m.n, values=[float(v) for v in vals], paper=paper, low=m.low, high=m.high)


Table2 = dict[str, dict[str, Table2Cell]]
"""Table II: arm -> direction ("clockwise", "anticlockwise") -> cell."""


def by_arm(results: Sequence[RunResult]) -> Iterator[tuple[str, list[RunResult]]]:
    """(arm, its runs) for every arm that has runs, in :data:`ARMS` order."""
    for arm in ARMS:
        runs = [r for r in results if r.arm == arm]
        if runs:
            yield arm, runs


def table2(results: Sequence[RunResult], *, round_index: int = -1) -> Table2:
    """Table II: roundness of the clockwise (circle_R) and anticlockwise (circle_L) circles per
    arm over the runs, at round ``round_index``."""
    return {
        arm: {
            d: Table2Cell.of([r.rounds[round_index].scores[s].roundness for r in runs], PAPER_TABLE2[arm][d])
            for d, s in TABLE2_SHAPES
        }
        for arm, runs in by_arm(results)
    }


def asymmetry_tests(table: Table2) -> dict[str, WelchTest]:
    """Per arm, Welch's test of clockwise vs anticlockwise roundness (the asymmetry the paper
    reports for each arm: difference = clockwise − anticlockwise)."""
    return {arm: welch_test(row["clockwise"].values, row["anticlockwise"].values) for arm, row in table.items()}


def table2_dict(table: Table2) -> dict[str, dict[str, dict[str, Any]]]:
    """Table II as plain data (what table2.json and results.json hold)."""
    return {arm: {d: asdict(c) for d, c in row.items()} for arm, row in table.items()}


def format_table2(table: Table2, *, title: str = "Table II — roundness of drawn circles") -> str:
    """Table II as text: measured mean ± sd beside the paper's value."""
    lines = [title, f"{'':10s} {'clockwise':>30s} {'anticlockwise':>30s}   Welch CW vs CCW"]
    tests = asymmetry_tests(table)
    for arm, row in table.items():
        cells = [
            f"{c.mean:.3f} ± {c.sd:.3f} (n {c.n}, paper {c.paper:.3f})"
            for c in (row["clockwise"], row["anticlockwise"])
        ]
        w = tests[arm]
        welch = f"t {w.t:.2f}, p {w.p:.3g}" if math.isfinite(w.p) else "– (needs 2 seeds)"
        lines.append(f"{arm + ' arm':10s} {cells[0]:>30s} {cells[1]:>30s}   {welch}")
    return "\n".join(lines)


def _table2_rows(t2: Table2, t2_first: Table2) -> list[dict[str, Any]]:
    rows = []
    for label, tab in (("final", t2), ("0", t2_first)):
        for arm, row in tab.items():
            for d, c in row.items():
                rows.append(
                    {
                        "arm": arm,
                        "direction": d,
                        "round": label,
                        "mean": f"{c.mean:.4f}",
                        "sd": f"{c.sd:.4f}",
                        "n": c.n,
                        "paper": str(c.paper),
                        "values": " ".join(f"{v:.4f}" for v in c.values),
                    }
                )
    return rows


def _rounds_rows(results: Sequence[RunResult]) -> list[dict[str, Any]]:
    rows = []
    for r in results:
        for k, rec in enumerate(r.rounds):
            for name, s in rec.scores.items():
                measures = asdict(s)
                rows.append(
                    {
                        "arm": r.arm,
                        "seed": r.seed,
                        "round": k,
                        "shape": name,
                        **{c: float(measures[c]) for c in ROUND_COLUMNS},
                        "rms_demonstration_mm": s.rms_demonstration_mm,
                        "selected": int(name in rec.selected),
                    }
                )
    return rows


def write_run_folder(
    results: Sequence[RunResult],
    out: str | os.PathLike[str],
    *,
    extra: dict[str, Any] | None = None,
    figures: bool = True,
    arm_figures_written: bool = False,
) -> dict[str, Any]:
    """Writes results.json, table2.json, table2.csv, rounds.csv, summary.md and (with
    ``figures``) the PNG figures into ``out``; returns results.json's content. ``extra`` (wall
    time, seeds, …) is added to results.json and named in summary.md. ``arm_figures_written``:
    each arm's figures are already in ``out`` (:func:`write_arm_figures` of the runs
    :func:`figure_runs` picks, which :func:`~devdraw.drawing.runs.run_drawing` has its workers
    draw), so only the summary figures are drawn here."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t2, t2_first = table2(results), table2(results, round_index=0)
    summary = {
        "format": RUN_FORMAT,
        "table2": table2_dict(t2),
        "table2_round0": table2_dict(t2_first),
        "asymmetry_tests": {arm: w.to_dict() for arm, w in asymmetry_tests(t2).items()},
        "median_rms_mm": {"round0": median_rms_mm(results, round_index=0), "final": median_rms_mm(results)},
        "error_budget_mm": {arm: error_budget(runs) for arm, runs in by_arm(results)},
        "runs": [r.summary() for r in results],
        **(extra or {}),
    }
    files = ["table2.json", "table2.csv", "rounds.csv", "summary.md"]
    write_json(out / "table2.json", {"final_round": table2_dict(t2), "round0": table2_dict(t2_first)})
    write_csv(
        out / "table2.csv",
        _table2_rows(t2, t2_first),
        columns=["arm", "direction", "round", "mean", "sd", "n", "paper", "values"],
    )
    write_csv(
        out / "rounds.csv",
        _rounds_rows(results),
        columns=["arm", "seed", "round", "shape", *ROUND_COLUMNS, "rms_demonstration_mm", "selected"],
    )
    write_text(out / "summary.md", summary_markdown(results, extra=extra))
    if figures:
        files += [p.name for p in write_figures(results, out, arm_figures_written=arm_figures_written)]
    if (out / "agents").is_dir():
        files.append("agents")
    summary["files"] = files
    write_json(out / "results.json", summary)  # last: a folder with results.json is a finished run
    return summary


def clear_run_folder(out: str | os.PathLike[str]) -> None:
    """Removes an earlier run's outputs from ``out`` (its results.json first, so that an
    interrupted run never looks finished; then the files it lists, or for a run written before
    the list existed, devdraw's own names; and its ablation's tables) and leaves anything else
    there alone. The ablation's finished variants (``ablation/variants/``) stay: each is kept
    under the settings that decided it, so a rerun of the same ablation reads them instead of
    running them again."""
    out = Path(out)
    results = out / "results.json"
    if not results.exists():
        return
    try:
        listed = read_json(results).get("files")
    except (OSError, ValueError, AttributeError):
        listed = None
    results.unlink()
    names = (
        listed
        if isinstance(listed, list)
        else [
            p.name
            for p in out.iterdir()
            if p.name in ("table2.json", "table2.csv", "rounds.csv", "summary.md", "agents")
            or (p.suffix == ".png" and p.name.startswith(_FIGURE_PREFIXES))
        ]
    )
    for name in ("ablation.json", "ablation.md", "ablation.csv"):
        (out / "ablation" / name).unlink(missing_ok=True)
    for name in names:
        if not isinstance(name, str) or Path(name).name != name or name in ("", ".", ".."):
            continue  # only plain names of entries inside the folder
        p = out / name
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)


_FIGURE_PREFIXES = ("fig4_", "fig5_", "fig7_", "fig8_", "errors_over_rounds", "table2_roundness")


def _most_separated(ps: Sequence[float]) -> str:
    """``k of n (binomial p)``: the runs whose clockwise/anticlockwise split of Cs0 is the most
    separated of the 10 (exact permutation p = 0.1), and the one-sided binomial probability of at
    least k under the null (each run independently 1 in 10)."""
    if not ps:
        return "–"
    n, k = len(ps), sum(p <= 0.1 + 1e-9 for p in ps)
    tail = sum(math.comb(n, j) * 0.1**j * 0.9 ** (n - j) for j in range(k, n + 1))
    return f"{k} of {n} (p = {tail:.2g})"


def _mean_sd(vals: Sequence[float | None], fmt: str = ".3f") -> str:
    """``mean ± sd`` (ddof = 1) of the finite values, or "–" if there is none."""
    a = np.array([np.nan if v is None else float(v) for v in vals])
    if not np.isfinite(a).any():
        return "–"
    sd = float(np.nanstd(a, ddof=1)) if np.isfinite(a).sum() > 1 else 0.0
    return f"{np.nanmean(a):{fmt}} ± {sd:{fmt}}"


def _mean_ci(vals: Sequence[float], fmt: str = ".2f") -> str:
    """``mean [low, high]`` (Student-t 95 % interval of the mean) of the finite values, or "–"."""
    m = mean_interval(vals)
    if m.n == 0:
        return "–"
    if m.n == 1:
        return f"{m.mean:{fmt}}"
    return f"{m.mean:{fmt}} [{m.low:{fmt}}, {m.high:{fmt}}]"


def _cell(c: Table2Cell) -> str:
    """A Table II cell for summary.md: ``mean ± sd [low, high] (n k)``, the interval left out below 2 values."""
    interval = f" [{c.low:.3f}, {c.high:.3f}]" if math.isfinite(c.low) else ""
    return f"{c.mean:.3f} ± {c.sd:.3f}{interval} (n {c.n})"


SHAPE_MEASURES: tuple[tuple[str, str, str], ...] = (
    ("rms_demonstration_mm", "RMS error to shown (mm)", ".1f"),
    ("chamfer_mm", "chamfer (mm)", ".1f"),
    ("roundness", "roundness", ".2f"),
    ("completeness", "completeness", ".2f"),
    ("corner_sharpness", "corner sharpness", ".2f"),
    ("start_jump_deg", "start jump (°)", ".1f"),
)
"""The per-shape measures summary.md reports at round 0 and the final round: (Score attribute, heading, format)."""


def _measure(runs: Sequence[RunResult], shape: str, key: str, k: int) -> list[float]:
    return [float(getattr(r.rounds[k].scores[shape], key)) for r in runs]


def _median_score(results: Sequence[RunResult], key: str, *, round_index: int, shapes: Sequence[str]) -> float:
    """The median over runs and ``shapes`` of the :class:`~devdraw.drawing.results.Score` measure
    ``key`` at ``round_index``; NaN if none is finite."""
    a = np.array([getattr(r.rounds[round_index].scores[s], key) for r in results for s in shapes], dtype=np.float64)
    return float(np.nanmedian(a)) if np.isfinite(a).any() else float("nan")


def median_rms_mm(results: Sequence[RunResult], *, round_index: int = -1, shapes: Sequence[str] = SHAPES) -> float:
    """The median over runs and ``shapes`` of the time-aligned RMS error to the shown path (mm)
    at ``round_index`` (the headline number of the drawing quality); NaN if none is finite."""
    return _median_score(results, "rms_demonstration_mm", round_index=round_index, shapes=shapes)


ERROR_BUDGET: tuple[tuple[str, str], ...] = (
    ("rms_fit_mm", "recognition's fit (predicted pen vs shown)"),
    ("rms_consistency_mm", "the self-model's joints vs its own pen prediction"),
    ("rms_motor_mm", "the motor (true pen vs where the commands put it)"),
    ("rms_demonstration_mm", "the drawing vs the shown path"),
)
"""The error budget's parts (:class:`~devdraw.drawing.results.Score` measures) and what each is."""


def error_budget(results: Sequence[RunResult], *, round_index: int = -1) -> dict[str, float]:
    """The medians over runs and shapes, at ``round_index``, of the error budget's RMS distances
    (mm; :data:`ERROR_BUDGET`): where the drawing's error to the shown path comes from. NaN for a
    part no run measured."""
    return {key: _median_score(results, key, round_index=round_index, shapes=SHAPES) for key, _ in ERROR_BUDGET}


def summary_markdown(results: Sequence[RunResult], *, extra: dict[str, Any] | None = None) -> str:
    """A human-readable account of a run folder: Table II with 95 % intervals and Welch's test of
    each arm's asymmetry, the per-shape measures at round 0 and the final round, babbling
    statistics and the stage timings (measured values only)."""
    lines = ["# devdraw drawing — results", ""]
    c0 = results[0].config
    if extra:
        lines.append(
            f"{len(results)} runs (arms {extra.get('arms')}, seeds {extra.get('seeds')}, {c0.rounds} rounds, "
            f"optimizer {c0.optimizer.method}), wall time {extra.get('wall_time_s', float('nan')):.1f} s with "
            f"{extra.get('processes')} processes on {extra.get('machine', 'this machine')}."
        )
        lines.append("")
    t2 = table2(results)
    tests = asymmetry_tests(t2)
    lines += [
        "## Table II: roundness of the drawn circles (final round)",
        "",
        "mean ± sd, [95 % interval of the mean], n scored drawings; "
        "Welch's t-test of clockwise vs anticlockwise per arm.",
        "",
        "| arm | clockwise | paper | anticlockwise | paper | CW − CCW | Welch t (df) | p |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for arm, row in t2.items():
        cw, acw = row["clockwise"], row["anticlockwise"]
        w = tests[arm]
        lines.append(
            f"| {arm} | {_cell(cw)} | {cw.paper:.3f} | {_cell(acw)} | {acw.paper:.3f} | "
            f"{w.difference:+.3f} | " + (f"{w.t:.2f} ({w.df:.1f}) | {w.p:.3g} |" if math.isfinite(w.p) else "– | – |")
        )
    lines += [
        "",
        "Median RMS error to the shown path over every shape, arm and seed: "
        f"round 0 {median_rms_mm(results, round_index=0):.2f} mm, "
        f"final round {median_rms_mm(results):.2f} mm.",
        "",
        "## Error budget (final round, median over shapes and seeds, RMS mm)",
        "",
        "Where the error to the shown path comes from: recognition finds initial states whose predicted pen "
        "fits the shown path (fit); the self-model's generated joints put the pen elsewhere than its own "
        "prediction (consistency: the arm's forward kinematics of the commands); the motor's lag and noise "
        "move it again (motor). Each is the distance between two successive paths (shown → predicted → commanded → "
        "drawn), not an independent part: they need not add up to the drawing's error.",
        "",
        "| arm | " + " | ".join(label for _, label in ERROR_BUDGET) + " |",
        "|---|" + "---|" * len(ERROR_BUDGET),
    ]
    for arm, runs in by_arm(results):
        b = error_budget(runs)
        lines.append(f"| {arm} | " + " | ".join(f"{b[k]:.2f}" for k, _ in ERROR_BUDGET) + " |")
    lines += [
        "",
        "## Per shape, round 0 → final round",
        "",
        "mean [95 % interval of the mean] over seeds. RMS error: time-aligned distance to the shown path; chamfer: "
        "shape distance ignoring timing; completeness: fraction of a turn swept around the shown shape's centre; "
        "start jump: the first joint command's distance from the start pose.",
        "",
    ]
    head = " | ".join(f"{h} r0 | final" for _, h, _ in SHAPE_MEASURES)
    lines += [f"| arm | shape | {head} |", "|---|---|" + "---|---|" * len(SHAPE_MEASURES)]
    for arm, runs in by_arm(results):
        for shape in SHAPES:
            cells = [
                f"{_mean_ci(_measure(runs, shape, key, 0), fmt)} | {_mean_ci(_measure(runs, shape, key, -1), fmt)}"
                for key, _, fmt in SHAPE_MEASURES
            ]
            lines.append(f"| {arm} | {shape} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "## Babbling and Cs space",
        "",
        "| arm | pen on the tablet | anticlockwise share of babbling's turning | "
        "CW/CCW separation of Cs0 | runs where CW/CCW is the most separated of the 10 splits (chance 10 %) | "
        "rank of the circle pair's Cs0 distance (1–15) |",
        "|---|---|---|---|---|---|",
    ]
    for arm, runs in by_arm(results):
        sep = _mean_sd([None if r.analysis is None else r.analysis.direction_separation for r in runs])
        rank = _mean_sd([None if r.analysis is None else r.analysis.circle_pair_rank for r in runs])
        ps = [r.analysis.direction_separation_p for r in runs if r.analysis is not None]
        lines.append(
            f"| {arm} | {_mean_sd([r.babbling_stats.proximity_fraction for r in runs])} | "
            f"{_mean_sd([r.babbling_stats.anticlockwise_turning_fraction for r in runs])} | {sep} | "
            f"{_most_separated(ps)} | {rank} |"
        )
    stages = sorted({k for r in results for k in r.timings})
    if stages:
        lines += [
            "",
            "## Stage times per run (s, mean ± sd over runs; runs share the cores)",
            "",
            "| " + " | ".join(stages) + " |",
            "|" + "---|" * len(stages),
            "| "
            + " | ".join(_mean_sd([r.timings.get(k, float("nan")) for r in results], ".2f") for k in stages)
            + " |",
        ]
    return "\n".join(lines) + "\n"


def _score_text(s: Score) -> str:
    """A drawing's measures under it in Fig. 5: roundness, corner sharpness, error to the shown path."""
    parts = [f"R {s.roundness:.2f}" if math.isfinite(s.roundness) else "R –"]
    if math.isfinite(s.corner_sharpness):
        parts.append(f"C {s.corner_sharpness:.2f}")
    if math.isfinite(s.error_demonstration_mm2):
        parts.append(f"e {s.error_demonstration_mm2:.0f}mm²")
    return " ".join(parts)


def figure_runs(arms: Sequence[str]) -> list[int]:
    """The runs whose figures a run folder shows, given each run's arm: the first run of each arm,
    in :data:`ARMS` order, as indices into ``arms``."""
    return [list(arms).index(a) for a in ARMS if a in arms]


def arm_figure_names(run: RunResult) -> list[str]:
    """The files :func:`write_arm_figures` writes for ``run``: Figs. 4 and 5, and Figs. 7 and 8
    when the run has its Cs analysis."""
    arm = run.arm
    names = [f"fig4_babbling_{arm}.png", f"fig5_imitation_{arm}.png"]
    if run.analysis is not None:
        names += [f"fig7_cs0_pca_{arm}.png", f"fig8_cs_grid_{arm}.png"]
    return names


def write_arm_figures(run: RunResult, out: str | os.PathLike[str]) -> list[Path]:
    """Figs. 4, 5, 7 and 8 of one run (the run folder shows its arm's first seed) into ``out``,
    named by :func:`arm_figure_names`; returns the paths."""
    out = Path(out)
    names = iter(arm_figure_names(run))
    arm = run.arm
    tablet = run.config.pen_tablet()
    box = (*tablet.x_range, *tablet.y_range)
    reg = (np.asarray(run.region.center), float(run.region.radius))
    paths = [
        F.save(
            F.babbling_figure(
                run.babbling_reading,
                tablet_box=box,
                region=reg,
                title=f"Body babbling, {arm} arm, seed {run.seed} (Fig. 4)",
            ),
            out / next(names),
        )
    ]
    demos = {n: v.demonstration for n, v in run.rounds[0].arrays.items()}
    drawn = [{n: v.reading for n, v in rd.arrays.items()} for rd in run.rounds]
    pred = [{n: v.predicted_pen for n, v in rd.arrays.items()} for rd in run.rounds]
    scores = [{n: _score_text(s) for n, s in rd.scores.items()} for rd in run.rounds]
    paths.append(
        F.save(
            F.imitation_figure(
                demos,
                drawn,
                predicted=pred,
                scores=scores,
                title=f"Incremental imitation, {arm} arm, seed {run.seed} (Fig. 5)",
            ),
            out / next(names),
        )
    )
    a = run.analysis
    if a is not None:
        paths.append(
            F.save(
                F.cs0_pca_figure(
                    a.shape_scores, a.names, explained=a.explained, title=f"Cs0 of the shapes, PCA, {arm} arm (Fig. 7)"
                ),
                out / next(names),
            )
        )
        paths.append(
            F.save(
                F.cs_grid_figure(
                    a.shape_scores,
                    a.names,
                    a.grid,
                    babbling_cs0=a.babble_cs0,
                    title=f"Cs space used during babbling, {arm} arm (Fig. 8)",
                ),
                out / next(names),
            )
        )
    return paths


def write_summary_figures(results: Sequence[RunResult], out: str | os.PathLike[str]) -> list[Path]:
    """The figures over every run: the error to the shown shape over rounds, and Table II as bars."""
    out = Path(out)
    errors = {
        arm: {n: np.array([[rd.scores[n].error_demonstration_mm2 for rd in r.rounds] for r in runs]) for n in SHAPES}
        for arm, runs in by_arm(results)
    }
    measured = {
        arm: {d: np.array([r.rounds[-1].scores[s].roundness for r in runs]) for d, s in TABLE2_SHAPES}
        for arm, runs in by_arm(results)
    }
    return [
        F.save(
            F.errors_figure(errors, title="Error to the shown shape over rounds (mean ± sd over seeds)"),
            out / "errors_over_rounds.png",
        ),
        F.save(F.roundness_figure(measured, PAPER_TABLE2), out / "table2_roundness.png"),
    ]


def write_figures(results: Sequence[RunResult], out: Path, *, arm_figures_written: bool = False) -> list[Path]:
    """Figs. 4, 5, 7, 8 (:func:`write_arm_figures` of each run :func:`figure_runs` picks), errors
    over rounds, and Table II as bars (:func:`write_summary_figures`); returns their paths.
    ``arm_figures_written``: the arms' figures are already in ``out`` (drawn by the workers), so
    only their paths are listed and the summary figures drawn."""
    out = Path(out)
    shown = [results[i] for i in figure_runs([r.arm for r in results])]
    if arm_figures_written:
        paths = [out / n for run in shown for n in arm_figure_names(run)]
    else:
        paths = [p for run in shown for p in write_arm_figures(run, out)]
    return paths + write_summary_figures(results, out)
