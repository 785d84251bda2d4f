# python results/paper1/validation-initial-guess/run.py  (from the repository root; writes runs/p1-validation/)
"""Issue 11, validation seeds 100-104 only: the nearest learned state as recognition's initial guess,
40 fast units, and both, beside the baseline; wall time per variant."""

import json
import time

from devdraw.drawing.ablation import write_ablation

variants = {
    "baseline": {},
    "nearest initial guess": {"recognition": {"initial_guess": "nearest"}},
    "n_fast 40": {"network": {"n_fast": 40}},
    "n_fast 40 + nearest": {"network": {"n_fast": 40}, "recognition": {"initial_guess": "nearest"}},
}
if __name__ == "__main__":
    times = {}
    for name, ov in variants.items():
        t0 = time.perf_counter()
        write_ablation(
            {name: ov},
            seeds=[100, 101, 102, 103, 104],
            out=f"runs/p1-validation/{name.replace(' ', '_').replace('+', 'and')}",
            processes=1,
            progress=False,
        )
        times[name] = time.perf_counter() - t0
        print(name, f"{times[name]:.0f} s", flush=True)
    json.dump(times, open("runs/p1-validation/times.json", "w"))
