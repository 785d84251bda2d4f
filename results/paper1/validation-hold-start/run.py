# python results/paper1/validation-hold-start/run.py
# (from the repository root; writes runs/p1-validation-hold-start.json)
"""Issue 11, validation seeds 100-104 only: how many frames of the start pose recognition observes
(hold_start 3, the default, to 6), with the start jump of round 0 as well as of the final round."""

import json
import os
import time
from dataclasses import replace

import numpy as np
from devdraw.drawing.config import DrawingConfig
from devdraw.drawing.report import error_budget, median_rms_mm
from devdraw.drawing.runs import run_drawing

out = {}
for k in (3, 4, 5, 6):
    t0 = time.perf_counter()
    base = DrawingConfig()
    base = replace(base, recognition=replace(base.recognition, hold_start=k))
    res, _ = run_drawing(seeds=[100, 101, 102, 103, 104], base=base, processes=1, progress=False, figures=False)
    row = {}
    for arm in ("right", "left"):
        rr = [r for r in res if r.config.arm == arm]
        j0 = [r.rounds[0].scores[s].start_jump_deg for r in rr for s in r.rounds[0].scores]
        jf = [r.rounds[-1].scores[s].start_jump_deg for r in rr for s in r.rounds[-1].scores]
        row[arm] = dict(
            jump0_max=float(np.max(j0)),
            jump0_median=float(np.median(j0)),
            jumpf_max=float(np.max(jf)),
            median_rms=median_rms_mm(rr),
            median_rms_r0=median_rms_mm(rr, round_index=0),
            circles=median_rms_mm(rr, shapes=("circle_R", "circle_L")),
            budget=error_budget(rr),
        )
    row["seconds"] = time.perf_counter() - t0
    out[k] = row
    print(k, json.dumps(row), flush=True)
os.makedirs("runs", exist_ok=True)
json.dump(out, open("runs/p1-validation-hold-start.json", "w"), indent=1)
