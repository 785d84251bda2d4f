"""How much the varied world's recordings of one combination differ, beside what separates the two
actions: the demonstrator's right hand over the demonstration (steps 0-159 of the paper's cycle),
for every trained combination and 5 recordings, base seed 0, without images.

Two distances between two recordings a, b:
- step by step: the RMS over the steps of |hand_a(t) - hand_b(t)| (timing included);
- path shape: the symmetric mean nearest-point distance between the two hand paths, each taken
  relative to where its toy started (timing and the toy's start left out).
"within" pairs are two recordings of one (object, action, relation); "between" pairs one recording
of each action at the same (object, relation). Writes variation.json beside this file.

    python results/paper2/world/variation.py
"""

from __future__ import annotations

import itertools
import json
import time
from pathlib import Path

import numpy as np
from devdraw.machine import one_line
from devdraw.viewpoint.world import physics as world
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import ACTIONS, TRAINED_POSITIONS

RECORDINGS = 5


def step_rms(a: world.Cycle, b: world.Cycle) -> float:
    n = a.config.phase_steps[0]
    d = a.demonstrator_hands[:n, 0] - b.demonstrator_hands[:n, 0]
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def path_distance(a: world.Cycle, b: world.Cycle) -> float:
    n = a.config.phase_steps[0]
    p = a.demonstrator_hands[:n, 0] - a.object_positions[0]
    q = b.demonstrator_hands[:n, 0] - b.object_positions[0]
    d = np.linalg.norm(p[:, None] - q[None], axis=2)
    return float(0.5 * (d.min(axis=1).mean() + d.min(axis=0).mean()))


def summary(v: list[float]) -> dict[str, float]:
    a = np.asarray(v) * 100.0
    return {
        "min_cm": float(a.min()),
        "median_cm": float(np.median(a)),
        "max_cm": float(a.max()),
        "n_pairs": int(a.size),
    }


def main() -> None:
    t0 = time.perf_counter()
    out: dict[str, object] = {"machine": one_line()}
    for name in ("varied", "fixed"):
        cfg = world.CycleConfig.of_world(name)
        within: dict[str, list[float]] = {"step": [], "path": []}
        between: dict[str, list[float]] = {"step": [], "path": []}
        for o in OBJECTS:
            for p in TRAINED_POSITIONS:
                rec = {
                    (a, r): world.simulate_cycle(o, a, p, recording=r, config=cfg, render_images=False)
                    for a in ACTIONS
                    for r in range(RECORDINGS)
                }
                for a in ACTIONS:
                    for r, s in itertools.combinations(range(RECORDINGS), 2):
                        within["step"].append(step_rms(rec[(a, r)], rec[(a, s)]))
                        within["path"].append(path_distance(rec[(a, r)], rec[(a, s)]))
                for r in range(RECORDINGS):
                    for s in range(RECORDINGS):
                        between["step"].append(step_rms(rec[(ACTIONS[0], r)], rec[(ACTIONS[1], s)]))
                        between["path"].append(path_distance(rec[(ACTIONS[0], r)], rec[(ACTIONS[1], s)]))
        out[name] = {
            "within_step": summary(within["step"]),
            "between_step": summary(between["step"]),
            "within_path": summary(within["path"]),
            "between_path": summary(between["path"]),
            "min_within_step_over_mean_between_step": float(np.min(within["step"]) / np.mean(between["step"])),
            "median_within_path_over_median_between_path": float(
                np.median(within["path"]) / np.median(between["path"])
            ),
        }
    out["seconds"] = time.perf_counter() - t0
    path = Path(__file__).with_name("variation.json")
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
