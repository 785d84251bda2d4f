"""Does the hand-over give the answer away? Linear probes of the action and the object from what
the robot records before its own action, in the varied world (canonical hand-over) and the fixed
world of the earlier runs (continuous hand-over), on the paper's 440-step cycles.

What is probed (every 5th step of the window, flattened):
- the robot's own arm joints before its action (steps 0-219, 8 joints): may name neither the
  action nor the object;
- the passing's frames (steps 160-219): the head joints, and the camera images mean-pooled 8 x 8
  (15 x 20 x 3): may not name the action. They show the toy, so the object is visible in them by
  design (the paper's robot sees the toy it is handed): its probe is the classifier's check that it
  can find what is there.

The probe: devdraw.analysis.linear_probe_accuracy, logistic, 5 folds grouped by relation (leave
one relation out): every test fold holds all four (object, action) pairs of one relation, trained
on the other four relations, so a label counts as decodable only if it generalises to a relation
the probe did not see, and both labels are balanced in every fold. (Folds grouped by combination
would push an undecodable action below chance: the held-out combination's nearest training
recordings are the other action's at the same object and relation.) Chance is 50 %.

    python results/paper2/world/handover_leak.py VARIED_DATASET [FIXED_DATASET]

VARIED_DATASET: a run folder's ``dataset`` (the varied world, trained relations, 5 recordings);
FIXED_DATASET (built here when missing, 100 cycles, about 2 minutes on two cores): the fixed world,
same seed. Writes handover_leak.json beside this file.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
from devdraw.analysis import linear_probe_accuracy
from devdraw.machine import one_line
from devdraw.viewpoint.world.dataset import ViewpointDataset, build_dataset, default_workers
from devdraw.viewpoint.world.physics import CycleConfig


def windows(ds: ViewpointDataset) -> dict[str, np.ndarray]:
    nd, npass, _, _ = ds.config.phase_steps
    arms = ds.joints(scaled=True)[:, : nd + npass : 5, 2:10]
    head = ds.joints(scaled=True)[:, nd : nd + npass : 5, 0:2]
    steps = list(range(nd, nd + npass, 5))
    imgs = np.asarray(ds.images[:, steps], dtype=np.float32) / 255.0  # (N, S, 120, 160, 3)
    n, s, h, w, c = imgs.shape
    pooled = imgs.reshape(n, s, h // 8, 8, w // 8, 8, c).mean(axis=(3, 5))
    return {
        "robot arm joints before its action": arms.reshape(len(arms), -1),
        "passing: head joints": head.reshape(len(head), -1),
        "passing: images": pooled.reshape(n, -1),
        "passing: head joints and images": np.concatenate([head.reshape(n, -1), pooled.reshape(n, -1)], axis=1),
    }


def probes(ds: ViewpointDataset) -> dict[str, dict[str, float]]:
    labels = ds.labels
    groups = [lab["position"] for lab in labels]
    out: dict[str, dict[str, float]] = {}
    for name, x in windows(ds).items():
        out[name] = {}
        for target in ("action", "object"):
            y = [lab[target] for lab in labels]
            r = linear_probe_accuracy(x, y, folds=5, seed=0, groups=groups)
            out[name][target] = round(float(r.accuracy), 4)
    return out


def main() -> None:
    varied = ViewpointDataset.load(sys.argv[1])
    fixed_path = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("runs/fixed-world-dataset")
    t0 = time.perf_counter()
    if not (fixed_path / "manifest.json").exists():
        fixed = build_dataset(
            fixed_path,
            seed=int(varied.manifest["seed"]),
            recordings=5,
            config=CycleConfig.of_world("fixed"),
            workers=default_workers(100),
        )
    else:
        fixed = ViewpointDataset.load(fixed_path)
    result = {
        "machine": one_line(),
        "cycles": {"varied": len(varied), "fixed": len(fixed)},
        "chance": 0.5,
        "varied (canonical hand-over)": probes(varied),
        "fixed (continuous hand-over)": probes(fixed),
        "seconds": round(time.perf_counter() - t0, 1),
    }
    Path(__file__).with_name("handover_leak.json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
