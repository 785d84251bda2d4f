"""E6c pooled over seeds: the paired difference in action correctness between the network with the
CAE's features and the object and relation codes and the reference (the MTRNN of ``../baselines/``
with the CAE's features, same seed and budget), per condition, pooled over the seeds given, the
bootstrap resampling cycles within each seed (``../baselines/aggregate.py``'s ``paired``).

    python results/paper2/diagnostics/e6c_pool.py OUT_JSON SEED=E6C_FOLDER:REFERENCE_FOLDER ...

Each E6C_FOLDER holds ``imitation_e6.csv`` (``e6_ground_truth.py``), each REFERENCE_FOLDER
``imitation.csv``; the cycles must be the same, in the same order.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
from devdraw.io import write_json
from devdraw.machine import one_line

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
from aggregate import paired  # noqa: E402


def read(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def key(r: dict) -> tuple[str, str, float]:
    return str(r["object"]), str(r["action"]), float(r["position"])


def paired_table(runs: dict[int, tuple[list[dict], list[dict]]]) -> dict[str, dict]:
    """Per condition, pooled over ``runs`` (seed -> (this network's rows, the reference's rows), as
    ``imitation.csv`` writes them, read back or as ``csv_row()`` gives them): cycles, seeds, both
    action accuracies and the paired difference with its bootstrap interval (cycles resampled
    within each seed). The two sides' cycles must be the same, in the same order."""
    conditions = sorted({str(r["condition"]) for rows, _ in runs.values() for r in rows})
    table = {}
    for cond in conditions:
        diffs, mine_rate, ref_rate = {}, [], []
        for seed, (rows, ref) in runs.items():
            a = [r for r in rows if str(r["condition"]) == cond]
            b = [r for r in ref if str(r["condition"]) == cond]
            if [key(r) for r in a] != [key(r) for r in b]:
                raise SystemExit(f"seed {seed}: the reference's {cond} cycles are not this run's")
            ca = np.array([str(r["action_correct"]) == "True" for r in a], dtype=float)
            cb = np.array([str(r["action_correct"]) == "True" for r in b], dtype=float)
            diffs[seed] = ca - cb
            mine_rate.append(ca)
            ref_rate.append(cb)
        mean, lo, hi = paired(diffs)
        table[cond] = {
            "n": int(sum(len(d) for d in diffs.values())),
            "seeds": sorted(diffs),
            "network": float(np.concatenate(mine_rate).mean()),
            "reference": float(np.concatenate(ref_rate).mean()),
            "diff": mean,
            "low": lo,
            "high": hi,
        }
    return table


def main() -> None:
    out = Path(sys.argv[1])
    runs = {}
    for arg in sys.argv[2:]:
        seed, folders = arg.split("=", 1)
        mine, ref = folders.split(":", 1)
        runs[int(seed)] = (read(Path(mine) / "imitation_e6.csv"), read(Path(ref) / "imitation.csv"))
    table = paired_table(runs)
    write_json(out, {"action_accuracy_fair": table, "machine": one_line()})
    print(json.dumps(table, indent=1))


if __name__ == "__main__":
    main()
