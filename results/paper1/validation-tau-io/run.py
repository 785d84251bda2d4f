# python results/paper1/validation-tau-io/run.py  (from the repository root; writes runs/p1-validation-tau-io/)
"""Issue 11, validation seeds 100-104 only: the io layer's time constant (paper 1 gives none)."""
import json, time
from devdraw.drawing.ablation import write_ablation
variants = {"baseline": {}, "tau_io 1": {"tau_io": 1.0}, "tau_io 1.5": {"tau_io": 1.5}}
times = {}
for name, ov in variants.items():
    t0 = time.perf_counter()
    write_ablation({name: ov}, seeds=[100, 101, 102, 103, 104], out=f"runs/p1-validation-tau-io/{name.replace(' ', '_')}", processes=1, progress=False)
    times[name] = time.perf_counter() - t0
    print(name, f"{times[name]:.0f} s", flush=True)
json.dump(times, open("runs/p1-validation-tau-io/times.json", "w"))
