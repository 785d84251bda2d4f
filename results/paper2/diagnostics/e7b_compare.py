"""E7's second part read against its reference: the run with a CAE that has seen the held-out
relations (``e7_cae_with_heldout.py``'s OUT_FOLDER) beside the MTRNN of the same seed and budget
with the run's own CAE (``../baselines/mtrnn/seed<k>/``).

Per condition, the fair-mode action accuracy of both and the paired difference (the same cycles
in the same order, checked; ``e6c_pool.paired_table``); and the
held-out sequences' prediction error (worst and mean) beside holding the last frame, for both.
The rule's reading of "rises above the reference's", fixed before the run finished: the paired
difference's 95 % interval at the held-out relations lies above 0.

    python results/paper2/diagnostics/e7b_compare.py E7B_FOLDER REFERENCE_FOLDER OUT_JSON
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from devdraw.io import read_json, write_json
from devdraw.machine import one_line
from e6c_pool import paired_table, read  # noqa: E402  (beside this file)


def main() -> None:
    e7b, ref, out = (Path(a) for a in sys.argv[1:4])
    table = paired_table({0: (read(e7b / "imitation.csv"), read(ref / "imitation.csv"))})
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
