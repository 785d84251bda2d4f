"""E0 (the determinism audit) and E1 (input probes, no MTRNN) on a finished run folder of the varied
world and on the fixed world's dataset, both through the run's CAE.

E0. Per (object, action, relation): the largest difference between two of its recordings, of the
head joints over steps 0-219 and of the CAE features over steps 0-159 (max |a - b|, radians and
feature units), beside the same between different combinations (the median over pairs of
combinations, first recordings). Replicas: within ~ 0 while between is large.

E1. Can the inputs alone tell the action of a combination the network never trained on? From
x[t] - x[0] at t = 40, 60, ..., 140, 159 (the demonstration), of the head joints alone, the visual
features alone and both, a regularised logistic probe (devdraw.analysis.transfer_probe, L2 1e-2)
of the action is fitted on the MTRNN's training cycles (the trained combinations' training
recordings) and tested on the untrained combinations (one vote per demonstration: each recording
in the varied world, the majority over a combination's recordings in the fixed world, where they
replay one demonstration) and on the held-out relations (one vote per demonstration likewise).
Also the object from vision in the first 20 frames (x[0:20] flattened).

What each outcome would mean (written before the numbers, from the issue): >= 90 % from vision:
the inputs carry the action, an MTRNN that fails takes a shortcut; only from the head: the CAE
misses the motion; fails only at held-out relations: the CAE's viewpoint coverage is the
bottleneck.

    python results/paper2/diagnostics/e0_e1.py RUN_FOLDER FIXED_DATASET

Writes e0_e1.json beside this file.
"""

from __future__ import annotations

import collections
import itertools
import json
import sys
import time
from pathlib import Path

import numpy as np
from devdraw.analysis import transfer_probe
from devdraw.io import read_json
from devdraw.machine import one_line
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.experiment import ViewpointExperiment
from devdraw.viewpoint.learning.training import extract_features, mtrnn_split, sensorimotor_frames
from devdraw.viewpoint.world.dataset import ViewpointDataset

TIMES = (40, 60, 80, 100, 120, 140, 159)


def e0(frames: np.ndarray, labels: list[dict]) -> dict[str, float]:
    by: dict[tuple, list[int]] = collections.defaultdict(list)
    for i, lab in enumerate(labels):
        by[(lab["object"], lab["action"], lab["position"])].append(i)
    head, feat = frames[:, :220, 0:2], frames[:, :160, 10:]
    within_h = [
        float(np.abs(head[a] - head[b]).max()) for idx in by.values() for a, b in itertools.combinations(idx, 2)
    ]
    within_f = [
        float(np.abs(feat[a] - feat[b]).max()) for idx in by.values() for a, b in itertools.combinations(idx, 2)
    ]
    firsts = [idx[0] for idx in by.values()]
    between_h = [float(np.abs(head[a] - head[b]).max()) for a, b in itertools.combinations(firsts, 2)]
    between_f = [float(np.abs(feat[a] - feat[b]).max()) for a, b in itertools.combinations(firsts, 2)]
    return {
        "combinations": len(by),
        "head_within_max_rad": max(within_h),
        "head_within_median_rad": float(np.median(within_h)),
        "head_between_median_rad": float(np.median(between_h)),
        "features_within_max": max(within_f),
        "features_within_median": float(np.median(within_f)),
        "features_between_median": float(np.median(between_f)),
    }


def inputs(frames: np.ndarray) -> dict[str, np.ndarray]:
    d = frames[:, list(TIMES)] - frames[:, :1]
    return {
        "head": d[:, :, 0:2].reshape(len(d), -1),
        "vision": d[:, :, 10:].reshape(len(d), -1),
        "both": np.concatenate([d[:, :, 0:2], d[:, :, 10:]], axis=2).reshape(len(d), -1),
    }


def votes(pred: np.ndarray, labels: list[dict], truth: str, *, replicas: bool) -> dict[str, float]:
    """Accuracy with one vote per demonstration: each recording, or (replicas) a combination's majority."""
    if not replicas:
        right = [p == lab[truth] for p, lab in zip(pred, labels, strict=True)]
        return {"accuracy": float(np.mean(right)), "n_demonstrations": len(right)}
    by: dict[tuple, list[bool]] = collections.defaultdict(list)
    for p, lab in zip(pred, labels, strict=True):
        by[(lab["object"], lab["action"], lab["position"])].append(p == lab[truth])
    right = [np.mean(v) > 0.5 for v in by.values()]
    return {"accuracy": float(np.mean(right)), "n_demonstrations": len(right)}


def e1(
    main: ViewpointDataset, held: ViewpointDataset, f_main: np.ndarray, f_held: np.ndarray, *, replicas: bool
) -> dict:
    roles = mtrnn_split(main, policy="split")
    xm, xh = sensorimotor_frames(main, f_main), sensorimotor_frames(held, f_held)
    tr, un = roles["train"], roles["untrained"]
    lab_m, lab_h = main.labels, held.labels
    out: dict[str, dict] = {}
    im, ih = inputs(xm), inputs(xh)
    for name in ("head", "vision", "both"):
        y = [lab_m[i]["action"] for i in tr]
        p_un = transfer_probe(im[name][tr], y, im[name][un])
        p_he = transfer_probe(im[name][tr], y, ih[name])
        out[f"action from {name}"] = {
            "untrained_combination": votes(p_un, [lab_m[i] for i in un], "action", replicas=replicas),
            "heldout_relation": votes(p_he, lab_h, "action", replicas=replicas),
        }
    first = lambda x: x[:, :20, 10:].reshape(len(x), -1)  # noqa: E731
    y = [lab_m[i]["object"] for i in tr]
    out["object from vision, first 20 frames"] = {
        "untrained_combination": votes(
            transfer_probe(first(xm)[tr], y, first(xm)[un]), [lab_m[i] for i in un], "object", replicas=replicas
        ),
        "heldout_relation": votes(transfer_probe(first(xm)[tr], y, first(xh)), lab_h, "object", replicas=replicas),
    }
    return out


def main() -> None:
    run, fixed_path = Path(sys.argv[1]), Path(sys.argv[2])
    t0 = time.perf_counter()
    cfg = ViewpointConfig.from_dict(read_json(run / "config.json"))
    exp = ViewpointExperiment(cfg, run, progress=False, log=None)
    main_ds, held = exp.dataset()
    f_main, f_held = exp.features()
    fixed = ViewpointDataset.load(fixed_path)
    cae = exp.cae()
    f_fixed = extract_features(cae, fixed)
    result: dict[str, object] = {
        "machine": one_line(),
        "run": str(run),
        "fixed_dataset": str(fixed_path),
        "times": list(TIMES),
    }
    result["E0"] = {
        "varied": e0(sensorimotor_frames(main_ds, f_main), main_ds.labels),
        "fixed": e0(sensorimotor_frames(fixed, f_fixed), fixed.labels),
    }
    result["E1 varied"] = e1(main_ds, held, f_main, f_held, replicas=False)
    result["seconds"] = round(time.perf_counter() - t0, 1)
    text = json.dumps(result, indent=2) + "\n"
    Path(__file__).with_name("e0_e1.json").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
