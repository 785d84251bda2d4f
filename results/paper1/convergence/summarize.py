"""The convergence study's table (run.py's JSON files, one per arm) as Markdown: per cell and arm
the median over the validation seeds of the teacher-forced pen error and consistency (mm), the
final training loss and the training time, beside the linear AR reference on the same frames.

    python results/paper1/convergence/summarize.py right.json left.json
"""

from __future__ import annotations

import json
import sys

import numpy as np


def main() -> None:
    runs = [json.load(open(p)) for p in sys.argv[1:]]
    print(f"Machine: {runs[0]['machine']}; seeds {runs[0]['seeds']}; medians over the seeds.\n")
    print("| cell | arm | pen error (mm) | consistency (mm) | final loss | training (s) | n |")
    print("|---|---|---|---|---|---|---|")
    for r in runs:
        lin = list(r["linear"].values())
        print(
            f"| linear AR(8), same frames | {r['arm']} | {np.median([v['pen_error'] for v in lin]):.2f} | "
            f"{np.median([v['consistency'] for v in lin]):.2f} | – | – | {len(lin)} |"
        )
    for cell in runs[0]["cells"]:
        for r in runs:
            vals = list(r["cells"].get(cell, {}).values())
            if not vals:
                continue
            med = {
                k: float(np.median([v[k] for v in vals])) for k in ("pen_error", "consistency", "final_loss", "train_s")
            }
            print(
                f"| {cell} | {r['arm']} | {med['pen_error']:.2f} | {med['consistency']:.2f} | "
                f"{med['final_loss']:.2e} | {med['train_s']:.0f} | {len(vals)} |"
            )


if __name__ == "__main__":
    main()
