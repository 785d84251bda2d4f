"""Paper 1's clockwise/anticlockwise asymmetry on the circles, per arm, paired by seed (each seed
its own babbling, self-model and drawings: independent units), on metrics that are not pinned by
the motor: the RMS error to the shown path, the chamfer distance and recognition's fit (the RMS
between the self-model's predicted pen and the shown path), beside roundness, which the ideal
controller (results/paper1/ideal-controller/) shows pinned near 0.76-0.78 by the motor noise.

    python results/paper1/asymmetry/paired.py RUN_FOLDER [ROUND]    # ROUND: 0 or final (default)
"""

from __future__ import annotations

import csv
import math
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
from devdraw.stats import t_cdf

METRICS = ("rms_demonstration_mm", "chamfer_mm", "rms_fit_mm", "roundness")


def _t_test(d: np.ndarray) -> tuple[float, float]:
    """Two-sided paired t-test of the differences d: (t, p), with devdraw.stats' Student t."""
    n = len(d)
    t = float(d.mean() / (d.std(ddof=1) / math.sqrt(n)))
    return t, 2.0 * (1.0 - t_cdf(abs(t), n - 1))


def main() -> None:
    folder = Path(sys.argv[1])
    which = sys.argv[2] if len(sys.argv) > 2 else "final"
    rows = list(csv.DictReader(open(folder / "rounds.csv")))
    last = max(int(r["round"]) for r in rows)
    want = 0 if which == "0" else last
    vals: dict[tuple[str, str, str], dict[int, float]] = defaultdict(dict)
    for r in rows:
        if int(r["round"]) == want and r["shape"].startswith("circle"):
            for m in METRICS:
                vals[(r["arm"], r["shape"], m)][int(r["seed"])] = float(r[m])
    print(f"{folder.name}, round {want}: circles, clockwise (R) against anticlockwise (L), paired by seed")
    print("| arm | metric | clockwise | anticlockwise | mean difference CW − CCW | t | p | n |")
    print("|---|---|---|---|---|---|---|---|")
    for arm in ("right", "left"):
        for m in METRICS:
            cw, ccw = vals[(arm, "circle_R", m)], vals[(arm, "circle_L", m)]
            seeds = sorted(set(cw) & set(ccw))
            a, b = np.array([cw[s] for s in seeds]), np.array([ccw[s] for s in seeds])
            t, p = _t_test(a - b)
            cells = f"{a.mean():.3f} | {b.mean():.3f} | {np.mean(a - b):+.3f} | {t:.2f} | {p:.2g} | {len(seeds)}"
            print(f"| {arm} | {m} | {cells} |")


if __name__ == "__main__":
    main()
