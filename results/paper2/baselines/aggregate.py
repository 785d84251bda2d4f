"""The baseline study's table: each network's fair-mode action accuracy per condition, pooled over
the seeds that finished, and its paired difference to the MTRNN of the same seed and budget.

Every network of a seed is tested on the same evaluation cycles (the same recordings, features and
order), so the difference is paired cycle by cycle; in the varied world each recording is a
demonstration of its own, so the bootstrap resamples cycles (demonstrations) within each seed
and condition (10,000 resamples, seeded). The rule, written before the numbers
(results/paper2/baselines/README.md): a network "matches" the MTRNN at a condition when the
difference's 95 % interval holds 0; it is "worse" or "better" when the interval lies below or
above 0.

    python results/paper2/baselines/aggregate.py [RUNS_ROOT]   (default runs/baselines)

Copies each finished run's small files to results/paper2/baselines/<model>/seed<k>/ and writes
baselines.json and baselines.md here.
"""

from __future__ import annotations

import csv
import json
import shutil
import sys
from pathlib import Path

import numpy as np
from devdraw.machine import one_line
from devdraw.stats import cluster_bootstrap_interval

HERE = Path(__file__).parent
MODELS = ("mtrnn", "ctrnn", "lstm", "gru")
LABELS = {"mtrnn": "MTRNN", "ctrnn": "CTRNN", "lstm": "LSTM", "gru": "GRU"}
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
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("runs/baselines")
    done: dict[str, dict[int, Path]] = {}
    for m in MODELS:
        for run in sorted((root / m).glob("seed*")):
            if (run / "summary.json").exists():
                done.setdefault(m, {})[int(run.name.removeprefix("seed"))] = run
                dest = HERE / m / run.name
                dest.mkdir(parents=True, exist_ok=True)
                for f in SMALL:
                    if (run / f).exists():
                        shutil.copy2(run / f, dest / f)
    # per network, seed and condition: each cycle's action right or wrong (imitation.csv, read once)
    correct = {
        m: {
            seed: {c: [r["action_correct"] == "True" for r in rs if r["condition"] == c] for c in CONDITIONS}
            for seed, rs in ((seed, rows(run)) for seed, run in runs.items())
        }
        for m, runs in done.items()
    }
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
    out = {"machine": one_line(), "runs": {m: sorted(r) for m, r in done.items()}, "action_accuracy_fair": table}
    (HERE / "baselines.json").write_text(json.dumps(out, indent=1) + "\n")
    lines = [
        "| network | seeds | " + " | ".join(c.replace("_", " ") for c in CONDITIONS) + " |",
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
    (HERE / "baselines.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
