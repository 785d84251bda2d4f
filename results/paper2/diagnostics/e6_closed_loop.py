"""E6's check of why a network generates no robot action: the closed loop's error per channel
group over the robot's phase, as observed in the fair mode and with more observed.

For a trained run folder (an ``e6_ground_truth.py`` output, or any run with ``features.npz``), the
122 test cycles (the evaluation's) are run from the mean initial state three ways: the fair mode;
the head and vision observed through the robot's phase too (so only the arms are generated); and
every channel observed (teacher forcing). Per way: the mean squared error of the head joints, the
arm joints and the visual channels over the robot's phase, and of the arms and vision over its
first 20 steps. Arms that are wrong even with everything else observed follow their own last
input, not what the network sees.

    python results/paper2/diagnostics/e6_closed_loop.py RUN_FOLDER OUT_JSON
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from devdraw.io import read_json, write_json
from devdraw.machine import one_line
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.experiment import ViewpointExperiment
from devdraw.viewpoint.learning.training import mtrnn_split
from devdraw.viewpoint.world.dataset import ViewpointDataset

GROUPS = {"head": E.HEAD_COLUMNS, "arms": E.ARM_COLUMNS, "vision": E.VISION_COLUMNS}


def errors(y: np.ndarray, x: np.ndarray, start: int, stop: int) -> dict[str, float]:
    err = (y[:, start:stop] - x[:, start:stop]) ** 2
    out = {g: float(err[:, :, sl].mean()) for g, sl in GROUPS.items()}
    out["arms_first20"] = float(err[:, :20, GROUPS["arms"]].mean())
    out["vision_first20"] = float(err[:, :20, GROUPS["vision"]].mean())
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path)
    p.add_argument("out", type=Path)
    args = p.parse_args()
    cfg = replace(ViewpointConfig.from_dict(read_json(args.run / "config.json")), n_threads=1)
    main_ds = ViewpointDataset.load(args.run / "dataset")
    held_ds = ViewpointDataset.load(args.run / "dataset_heldout")
    with np.load(args.run / "features.npz") as z:
        f_main, f_held = z["main"], z["heldout"]
    net = ViewpointExperiment(cfg, args.run, progress=False).mtrnn()  # the trained network (the stage is done)
    cycles = E.EvaluationCycles.of(
        main_ds, held_ds, f_main, f_held, roles=mtrnn_split(main_ds, policy=cfg.mtrnn_recordings)
    )
    x, ps, r = cycles.frames, cfg.cycle.phase_steps, cfg.mtrnn.closed_loop
    steps, sensors = cfg.observation_for("fair")
    nd, npass, ni, _ = E.phase_bounds(ps)
    s0, s1 = nd + npass, nd + npass + ni
    ways = {
        "fair": {"observe_steps": steps, "sensor_steps": sensors},
        "head_and_vision_observed_through_the_robot_phase": {"observe_steps": steps, "sensor_steps": s1},
        "everything_observed": {"observe_steps": s1},
    }
    result = {
        "run": str(args.run),
        "cycles": len(x),
        "robot_phase_steps": [s0, s1],
        "closed_loop": r,
        "mse": {k: errors(E.imitate(net, x, ps, closed_loop=r, **kw).outputs, x, s0, s1) for k, kw in ways.items()},
        "machine": one_line(),
    }
    write_json(args.out, result)
    print(json.dumps(result["mse"], indent=1))


if __name__ == "__main__":
    main()
