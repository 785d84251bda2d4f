"""The baseline studies' tables: each model's fair-mode action and object accuracy per condition,
pooled over the seeds that finished, and its paired difference to the MTRNN of the same seed and
budget.

Every network of a seed is tested on the same evaluation cycles (the same recordings, features and
order), so the difference is paired cycle by cycle; in the varied world each recording is a
demonstration of its own, so the bootstrap resamples cycles (demonstrations) within each seed
and condition (10,000 resamples, seeded). The rule, written before the numbers
(results/paper2/baselines/README.md): a network "matches" the MTRNN at a condition when the
difference's 95 % interval holds 0; it is "worse" or "better" when the interval lies below or
above 0.

    python results/paper2/baselines/aggregate.py [RUNS_ROOT] [--into SUBDIR] [--mtrnn FOLDER]

RUNS_ROOT (default runs/baselines) holds <model>/seed<k>/ (the 2,000-update study of
examples/paper2-baselines.sh) or a sweep's model-<model>/seed<k>/ (the medium study:
runs/sweep-paper2-baselines-medium/runs/baseline). Copies each finished run's small files to
results/paper2/baselines/[SUBDIR/]<model>/seed<k>/ and writes baselines.json and baselines.md there;
RUNS_ROOT may be that folder itself (results/paper2/baselines/medium: the tables of every committed
run, whichever machine ran it).
--mtrnn FOLDER: the MTRNN's runs are FOLDER/seed<k>/ instead, those of the seeds the other models
ran (the full profile's: a committed results/paper2/full-varied/, whose files are not copied again).
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
from pathlib import Path

import numpy as np
from devdraw.machine import one_line
from devdraw.stats import cluster_bootstrap_interval

HERE = Path(__file__).parent
MODELS = ("mtrnn", "ctrnn", "lstm", "gru", "nearest")
LABELS = {"mtrnn": "MTRNN", "ctrnn": "CTRNN", "lstm": "LSTM", "gru": "GRU", "nearest": "nearest neighbour"}
MEASURES = ("action", "object")
CONDITIONS = ("validation", "trained_combination", "untrained_combination", "heldout_relation")
SMALL = (
    "summary.json",
    "summary.md",
    "config.json",
    "timings.json",
    "mtrnn.done",
    "imitation.csv",
    "imitation_controls.csv",
    "evaluation.json",
    "mtrnn.npz",
)


def rows(run: Path) -> list[dict[str, str]]:
    with open(run / "imitation.csv", newline="") as f:
        return list(csv.DictReader(f))


def paired(diffs: dict[int, np.ndarray], n_resamples: int = 10_000) -> tuple[float, float, float]:
    """(mean, low, high): the pooled mean of the per-cycle differences and its bootstrap interval,
    cycles resampled within each seed."""
    rng = np.random.default_rng(0)
    all_d = np.concatenate(list(diffs.values()))
    means = np.empty(n_resamples)
    for b in range(n_resamples):
        means[b] = np.concatenate([d[rng.integers(0, len(d), len(d))] for d in diffs.values()]).mean()
    lo, hi = np.quantile(means, [0.025, 0.975])
    return float(all_d.mean()), float(lo), float(hi)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("root", nargs="?", default="runs/baselines", type=Path)
    p.add_argument("--into", default="", help="a folder under this one for the copies and tables")
    p.add_argument("--mtrnn", type=Path, default=None, help="the MTRNN's runs (seed<k>/), not copied")
    args = p.parse_args()
    root, here = args.root, HERE / args.into
    sweep = any(root.glob("model-*"))  # a sweep's folders are model-<model>
    done: dict[str, dict[int, Path]] = {}
    for m in MODELS:
        folder = root / (f"model-{m}" if sweep else m)
        if m == "mtrnn" and args.mtrnn is not None:
            folder = args.mtrnn
        for run in sorted(folder.glob("seed*")):
            if (run / "summary.json").exists():
                done.setdefault(m, {})[int(run.name.removeprefix("seed"))] = run
                if m == "mtrnn" and args.mtrnn is not None:
                    continue
                dest = here / m / run.name
                if dest.resolve() == run.resolve():
                    continue  # the committed copies themselves (RUNS_ROOT is this folder)
                dest.mkdir(parents=True, exist_ok=True)
                for f in SMALL:
                    if f == "mtrnn.npz" and m == "nearest":
                        continue  # the recaller's training cycles: the run's features and joints again
                    if (run / f).exists():
                        shutil.copy2(run / f, dest / f)
    if args.mtrnn is not None:  # the reference's seeds that the study ran, no others
        ran = {k for m, runs in done.items() if m != "mtrnn" for k in runs}
        done["mtrnn"] = {k: v for k, v in done.get("mtrnn", {}).items() if k in ran}
    # per model, seed, measure and condition: each cycle right or wrong (imitation.csv, read once)
    read = {m: {seed: rows(run) for seed, run in runs.items()} for m, runs in done.items()}
    out: dict[str, object] = {"machine": one_line(), "runs": {m: sorted(r) for m, r in done.items()}}
    lines: list[str] = []
    tables: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
    for measure in MEASURES:
        correct = {
            m: {
                seed: {c: [r[f"{measure}_correct"] == "True" for r in rs if r["condition"] == c] for c in CONDITIONS}
                for seed, rs in by_seed.items()
            }
            for m, by_seed in read.items()
        }
        table = tables[measure] = _table(done, correct)
        out[f"{measure}_accuracy_fair"] = table
        lines += [f"### {measure} accuracy", "", *_markdown(done, table), ""]
    here.mkdir(parents=True, exist_ok=True)
    (here / "baselines.json").write_text(json.dumps(out, indent=1) + "\n")
    _figure(tables, here / "baselines.png")
    (here / "baselines.md").write_text("\n".join(lines))
    print("\n".join(lines))


def _table(
    done: dict[str, dict[int, Path]], correct: dict[str, dict[int, dict[str, list[bool]]]]
) -> dict[str, dict[str, dict[str, float]]]:
    """Per model and condition: the pooled rate with its interval and, for a baseline, the paired
    difference to the MTRNN of the same seeds with the rule's verdict."""
    table: dict[str, dict[str, dict[str, float]]] = {}
    for m, runs in done.items():
        table[m] = {}
        for cond in CONDITIONS:
            hits = [h for seed in runs for h in correct[m][seed][cond]]
            if not hits:
                continue
            lo, hi = cluster_bootstrap_interval([int(h) for h in hits], [1] * len(hits))
            entry: dict[str, float] = {
                "n": len(hits),
                "seeds": len(runs),
                "rate": float(np.mean(hits)),
                "low": lo,
                "high": hi,
            }
            common = sorted(set(runs) & set(done.get("mtrnn", {})))
            if m != "mtrnn" and common:
                diffs = {}
                for seed in common:
                    a, b = correct[m][seed][cond], correct["mtrnn"][seed][cond]
                    diffs[seed] = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
                mean, dlo, dhi = paired(diffs)
                verdict = "matches" if dlo <= 0 <= dhi else ("worse" if dhi < 0 else "better")
                entry.update(
                    {"diff": mean, "diff_low": dlo, "diff_high": dhi, "paired_seeds": len(common), "verdict": verdict}
                )
            table[m][cond] = entry
    return table


def _figure(tables: dict[str, dict[str, dict[str, dict[str, float]]]], path: Path) -> None:
    """baselines.png: each model's pooled accuracy per condition with its interval, the action
    beside the object, chance dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, measure in zip(axes, MEASURES, strict=True):
        table = tables[measure]
        models = [m for m in MODELS if m in table]
        width = 0.8 / max(len(models), 1)
        for j, m in enumerate(models):
            xs, ys, lo, hi = [], [], [], []
            for k, c in enumerate(CONDITIONS):
                e = table[m].get(c)
                if e is not None:
                    xs.append(k + (j - (len(models) - 1) / 2) * width)
                    ys.append(100 * e["rate"])
                    lo.append(100 * (e["rate"] - e["low"]))
                    hi.append(100 * (e["high"] - e["rate"]))
            ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, label=LABELS[m], color=f"C{MODELS.index(m)}")
        ax.axhline(50, ls="--", lw=0.8, color="grey")
        ax.set_xticks(range(len(CONDITIONS)), [c.replace("_", "\n") for c in CONDITIONS], fontsize=7)
        ax.set_title(f"{measure} performed / named (fair mode)", fontsize=9)
        ax.set_ylim(0, 105)
    axes[0].set_ylabel("% of demonstrations (95 % interval)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="lower center", ncol=len(MODELS), frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _markdown(done: dict[str, dict[int, Path]], table: dict[str, dict[str, dict[str, float]]]) -> list[str]:
    lines = [
        "| model | seeds | " + " | ".join(c.replace("_", " ") for c in CONDITIONS) + " |",
        "|---|---|" + "---|" * len(CONDITIONS),
    ]
    for m in MODELS:
        if m not in table:
            continue
        cells = []
        for c in CONDITIONS:
            e = table[m].get(c)
            if e is None:
                cells.append("–")
                continue
            cell = f"{100 * e['rate']:.0f}% [{100 * e['low']:.0f}–{100 * e['high']:.0f}] of {e['n']}"
            if "diff" in e:
                cell += (
                    f"; {100 * e['diff']:+.0f} [{100 * e['diff_low']:+.0f}, {100 * e['diff_high']:+.0f}] {e['verdict']}"
                )
            cells.append(cell)
        lines.append(f"| {LABELS[m]} | {', '.join(str(s) for s in sorted(done[m]))} | " + " | ".join(cells) + " |")
    return lines


if __name__ == "__main__":
    main()
