# python results/paper1/initial-guess/compare.py NEW/rounds.csv OLD/rounds.csv
"""Issue 11: two runs of the same seeds paired drawing by drawing (arm, seed, shape; final round):
the mean difference NEW − OLD of the RMS error to the shown path, of the error budget's parts and of
the start jump, with its 95 % interval and a paired t-test, per arm and both arms together."""

import csv
import sys

import numpy as np
from devdraw.stats import mean_interval, t_cdf


def final(path):
    rows = list(csv.DictReader(open(path)))
    last = max(int(r["round"]) for r in rows)
    return {(r["arm"], r["seed"], r["shape"]): r for r in rows if int(r["round"]) == last}


new, old = final(sys.argv[1]), final(sys.argv[2])
if new.keys() != old.keys():
    raise SystemExit("the two runs did not draw the same (arm, seed, shape) drawings")
print("| arm | measure | new median | old median | mean new − old [95 % interval] | paired t (df), p | n |")
print("|---|---|---|---|---|---|---|")
for arm in ("right", "left", "both"):
    keys = [k for k in new if arm in ("both", k[0])]
    for m in ("rms_demonstration_mm", "rms_fit_mm", "rms_consistency_mm", "rms_motor_mm", "start_jump_deg"):
        a = np.array([float(new[k][m]) for k in keys])
        b = np.array([float(old[k][m]) for k in keys])
        d = a - b
        ci = mean_interval(d)
        t = ci.mean / (ci.sd / np.sqrt(ci.n))
        p = 2 * (1 - t_cdf(abs(t), ci.n - 1))
        print(
            f"| {arm} | {m} | {np.median(a):.2f} | {np.median(b):.2f} | "
            f"{ci.mean:+.2f} [{ci.low:+.2f}, {ci.high:+.2f}] | {t:.2f} ({len(d) - 1}), p = {p:.2g} | {len(d)} |"
        )
