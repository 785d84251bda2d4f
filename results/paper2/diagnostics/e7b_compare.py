"""E7's second part read against its reference: the run with a CAE that has seen the held-out
relations (``e7_cae_with_heldout.py``'s OUT_FOLDER) beside the MTRNN of the same seed and budget
with the run's own CAE (``../baselines/mtrnn/seed<k>/``).

Per condition, the fair-mode action accuracy of both and the paired difference (the same cycles
in the same order, checked; the bootstrap over cycles of ``../baselines/aggregate.py``); and the
held-out sequences' prediction error (worst and mean) beside holding the last frame, for both.
The rule's reading of "rises above the reference's", fixed before the run finished: the paired
difference's 95 % interval at the held-out relations lies above 0.

    python results/paper2/diagnostics/e7b_compare.py E7B_FOLDER REFERENCE_FOLDER OUT_JSON
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
from devdraw.io import read_json, write_json
from devdraw.machine import one_line

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
from aggregate import paired  # noqa: E402


def rows(folder: Path) -> list[dict[str, str]]:
    with (folder / "imitation.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def main() -> None:
    e7b, ref, out = (Path(a) for a in sys.argv[1:4])
    mine, theirs = rows(e7b), rows(ref)
    table = {}
    for cond in sorted({r["condition"] for r in mine}):
        a = [r for r in mine if r["condition"] == cond]
        b = [r for r in theirs if r["condition"] == cond]
        if [(r["object"], r["action"], float(r["position"])) for r in a] != [
            (r["object"], r["action"], float(r["position"])) for r in b
        ]:
            raise SystemExit(f"the reference's {cond} cycles are not this run's")
        ca = np.array([r["action_correct"] == "True" for r in a], dtype=float)
        cb = np.array([r["action_correct"] == "True" for r in b], dtype=float)
        mean, lo, hi = paired({0: ca - cb})
        table[cond] = {"n": len(a), "e7b": ca.mean(), "reference": cb.mean(), "diff": mean, "low": lo, "high": hi}
    pred = {}
    for name, folder in (("e7b", e7b), ("reference", ref)):
        p = read_json(folder / "summary.json")["evaluation"]["prediction"]["test_heldout"]
        pred[name] = {
            "worst": p["worst"],
            "mean": p["mean"],
            "hold_last_worst": p["hold_last_baseline"]["worst"],
            "hold_last_mean": p["hold_last_baseline"]["mean"],
        }
    result = {"e7b": str(e7b), "reference": str(ref), "action_accuracy_fair": table, "heldout_prediction": pred}
    write_json(out, {**result, "machine": one_line()})
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
