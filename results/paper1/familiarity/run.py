"""Fig. 8's familiarity, reported: how familiar each shape's Cs0 is to the self-model's babbling
(the share of babbling's slow states in the Cs-plane grid cell of the shape's Cs0, and the mean
distance from Cs0 to the 20 nearest babbling slow states in units of their RMS spread; computed by
`devdraw.drawing.analysis.cs_analysis` with the final model), and whether the paper's "shapes
requiring arm motions used in babbling are drawn better" holds: per seed (the independent unit),
the Spearman correlation over the six shapes between the distance and the final round's RMS
error, then the seeds whose correlation is positive (more familiar: less error) against a sign
test.

    python results/paper1/familiarity/run.py RUN_FOLDER     # a devdraw drawing run's results.json
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

SHAPES = ("circle_R", "circle_L", "triangle_R", "triangle_L", "square_R", "square_L")


def _ranks(v: np.ndarray) -> np.ndarray:
    return np.argsort(np.argsort(v)).astype(float)


def main() -> None:
    d = json.loads((Path(sys.argv[1]) / "results.json").read_text())
    print(f"{Path(sys.argv[1]).name}: Fig. 8's familiarity of each shape's Cs0 (final model), mean over seeds")
    print()
    print("| arm | shape | grid frequency | distance (RMS spreads) | final RMS error (mm) |")
    print("|---|---|---|---|---|")
    for arm in ("right", "left"):
        runs = [r for r in d["runs"] if r["arm"] == arm]
        for s in SHAPES:
            f = np.mean([r["cs"]["babbling_familiarity"][s]["grid_frequency"] for r in runs])
            dist = np.mean([r["cs"]["babbling_familiarity"][s]["distance"] for r in runs])
            rms = np.mean([math.sqrt(r["rounds"][-1]["shapes"][s]["error_demonstration_mm2"]) for r in runs])
            print(f"| {arm} | {s} | {f:.4f} | {dist:.3f} | {rms:.2f} |")
    print()
    print("| arm | seeds with a positive Spearman ρ (distance vs error) | mean ρ | sign test p (two-sided) |")
    print("|---|---|---|---|")
    for arm in ("right", "left"):
        rhos = []
        for r in (r for r in d["runs"] if r["arm"] == arm):
            dist = np.array([r["cs"]["babbling_familiarity"][s]["distance"] for s in SHAPES])
            err = np.array([r["rounds"][-1]["shapes"][s]["error_demonstration_mm2"] for s in SHAPES])
            rhos.append(float(np.corrcoef(_ranks(dist), _ranks(err))[0, 1]))
        n, k = len(rhos), sum(x > 0 for x in rhos)
        tail = sum(math.comb(n, j) for j in range(max(k, n - k), n + 1)) / 2**n
        print(f"| {arm} | {k} of {n} | {np.mean(rhos):+.2f} | {min(1.0, 2 * tail):.2g} |")


if __name__ == "__main__":
    main()
