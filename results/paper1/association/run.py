"""Paper 1's association check, reported: recognition from the pen alone on fresh babbling (never
trained on), then the joints the self-model generates against the recorded ones, beside an
untrained network of the same form given the same pen (`DrawingExperiment.association_check`).
Per seed (the independent unit) the RMS joint error in degrees, trained and untrained, paired.

    python results/paper1/association/run.py RUN_FOLDER     # a devdraw drawing run's results.json
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
from devdraw.stats import t_cdf


def main() -> None:
    d = json.loads((Path(sys.argv[1]) / "results.json").read_text())
    print(f"{Path(sys.argv[1]).name}: joints associated from the pen of fresh babbling, RMS (degrees)")
    print()
    print("| arm | trained self-model | untrained network | paired t, p | seeds (sequences in all) |")
    print("|---|---|---|---|---|")
    for arm in ("right", "left"):
        runs = [r for r in d["runs"] if r["arm"] == arm and r["association"]]
        tr = np.array([math.degrees(math.sqrt(r["association"]["trained_joint_mse_rad2"])) for r in runs])
        un = np.array([math.degrees(math.sqrt(r["association"]["untrained_joint_mse_rad2"])) for r in runs])
        diff = tr - un
        t = float(diff.mean() / (diff.std(ddof=1) / math.sqrt(len(diff))))
        p = 2.0 * (1.0 - t_cdf(abs(t), len(diff) - 1))
        n_seq = sum(int(r["association"]["n_sequences"]) for r in runs)
        print(
            f"| {arm} | {tr.mean():.2f} ± {tr.std(ddof=1):.2f} | {un.mean():.2f} ± {un.std(ddof=1):.2f} | "
            f"{t:.1f}, {p:.2g} | {len(runs)} ({n_seq}) |"
        )


if __name__ == "__main__":
    main()
