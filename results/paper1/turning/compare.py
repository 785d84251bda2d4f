"""Does babbling that prefers a turning direction make the self-model draw that direction better
(paper 1 §VI-B)? Compares run folders of `devdraw drawing --seeds 10` with
``babbling.turning_bias`` b = 0 (the paper's babbling), +B and −B, paired by seed (each seed its
own babbling, self-model and drawings: 10 independent units per arm and bias).

    python results/paper1/turning/compare.py BASELINE PLUS MINUS [B]

Prints, per arm and shape pair: the RMS error to the shown path (final round) of the clockwise
and the anticlockwise shape, the direction gap d = RMS(CW) − RMS(CCW) (positive: anticlockwise
drawn better) under each bias, the shift of d from the baseline with its paired t-test, and the
gains over rounds (round 0 − final RMS) per direction; and the share of the commanded babbling
path's turning that is anticlockwise (regenerated from the seeds; the tablet's readings are
pinned near 0.5 by the motor's tremor, results/paper1/validation-turning/README.md).
"""

from __future__ import annotations

import csv
import math
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
from devdraw.arm import NaoArm, PenTablet
from devdraw.drawing.analysis import turning
from devdraw.drawing.babbling import BabblingConfig, command_chain
from devdraw.stats import t_cdf

PAIRS = (("circle_R", "circle_L"), ("triangle_R", "triangle_L"), ("square_R", "square_L"))


def _t_test(d: np.ndarray) -> tuple[float, float]:
    """Two-sided paired t-test of the differences d: (t, p)."""
    n = len(d)
    sd = d.std(ddof=1)
    if sd == 0:
        return float("nan"), float("nan")
    t = float(d.mean() / (sd / math.sqrt(n)))
    return t, 2.0 * (1.0 - t_cdf(abs(t), n - 1))


def _rms(folder: Path) -> dict[tuple[str, str, int], dict[int, float]]:
    """(arm, shape, round) -> seed -> RMS error to the shown path (mm), and round -1 the final."""
    rows = list(csv.DictReader(open(folder / "rounds.csv")))
    last = max(int(r["round"]) for r in rows)
    out: dict[tuple[str, str, int], dict[int, float]] = defaultdict(dict)
    for r in rows:
        k = int(r["round"])
        if k in (0, last):
            out[(r["arm"], r["shape"], 0 if k == 0 else -1)][int(r["seed"])] = float(r["rms_demonstration_mm"])
    return out


def _commanded_turning(bias: float, seeds: list[int], arm: str) -> float:
    """Mean over seeds of the share of the commanded pen path's turning that is anticlockwise."""
    a = NaoArm(arm)
    cfg = BabblingConfig(turning_bias=bias)
    vals = []
    for s in seeds:
        commands, _ = command_chain(a, cfg, tablet=PenTablet.default(), seed=s)
        vals.append(turning(np.asarray(a.forward(commands)).reshape(cfg.n_sequences, cfg.n_steps, 2))[0])
    return float(np.mean(vals))


def main() -> None:
    base, plus, minus = (Path(p) for p in sys.argv[1:4])
    b = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
    runs = {"0": _rms(base), f"+{b:g}": _rms(plus), f"−{b:g}": _rms(minus)}
    seeds = sorted(runs["0"][("right", "circle_R", -1)])
    print(f"seeds {seeds[0]}–{seeds[-1]} (n = {len(seeds)} per arm), final round, RMS to the shown path (mm)\n")
    print("| arm | shapes | bias | CW | CCW | d = CW − CCW | shift of d from b = 0 | t₉ | p | gain CW | gain CCW |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for arm in ("right", "left"):
        for cw, ccw in PAIRS:
            gap0 = None
            for name, r in runs.items():
                a = np.array([r[(arm, cw, -1)][s] for s in seeds])
                c = np.array([r[(arm, ccw, -1)][s] for s in seeds])
                g_a = np.array([r[(arm, cw, 0)][s] for s in seeds]) - a
                g_c = np.array([r[(arm, ccw, 0)][s] for s in seeds]) - c
                gap = a - c
                if gap0 is None:
                    gap0, shift = gap, "—"
                    tp = "— | —"
                else:
                    t, p = _t_test(gap - gap0)
                    shift, tp = f"{np.mean(gap - gap0):+.2f}", f"{t:.2f} | {p:.2g}"
                cells = f"{a.mean():.2f} | {c.mean():.2f} | {gap.mean():+.2f} | {shift} | {tp}"
                print(f"| {arm} | {cw[:-2]} | {name} | {cells} | {g_a.mean():+.2f} | {g_c.mean():+.2f} |")
    print("\nshare of the commanded babbling path's turning that is anticlockwise (mean over the seeds):")
    for arm in ("right", "left"):
        shares = {name: _commanded_turning(v, seeds, arm) for name, v in (("0", 0.0), (f"+{b:g}", b), (f"−{b:g}", -b))}
        print(f"  {arm}: " + ", ".join(f"b = {k}: {v:.3f}" for k, v in shares.items()))


if __name__ == "__main__":
    main()
