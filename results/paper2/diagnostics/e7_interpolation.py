"""E7, first part (issue 26): does the CAE place the held-out viewpoints between the trained ones?

For each held-out relation θ (135°, 165°, 195°, 225°) and each object, action and held-out
recording, the CAE's features f over the demonstration (steps 0-159) are compared with the mean
features of the trained neighbours θ − 15° and θ + 15° (the mean over their recordings, so the
demonstrator's variation averages out): the ratio

    R = ‖f(θ) − ½ (f(θ − 15°) + f(θ + 15°))‖ / ‖f(θ − 15°) − f(θ + 15°)‖

(Frobenius norms over steps and features; the denominator is the distance between two relations
30° apart). Two references on the same features and the same kind of denominator: the same ratio
for a *trained* relation's own recordings between its trained neighbours 30° away (150° between
120° and 180°, 180° between 150° and 210°, 210° between 180° and 240°): the interpolation error of
a viewpoint the CAE did see; and the recording floor, ‖f_r(θ) − mean_r f(θ)‖ / ‖f(θ − 30°) −
f(θ + 30°)‖ at those relations: how far one recording lies from its relation's mean.

Rule, written before the numbers (2026-12-24): the held-out viewpoints lie between their
neighbours if their median R is at most the trained relations' median R at 30° plus a tenth; the
CAE maps them off the line between their neighbours (its viewpoint coverage a bottleneck, as the
paper's §5 suspects) if their median R exceeds 1.

    python results/paper2/diagnostics/e7_interpolation.py RUN_FOLDER [RUN_FOLDER ...]

Writes e7_interpolation.json beside this file.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
from devdraw.machine import one_line
from devdraw.viewpoint.world.dataset import ViewpointDataset

DEMONSTRATION = slice(0, 160)


def _groups(features: np.ndarray, labels: list[dict]) -> dict[tuple[str, str, float], list[np.ndarray]]:
    out: dict[tuple[str, str, float], list[np.ndarray]] = defaultdict(list)
    for f, lab in zip(features, labels, strict=True):
        out[(lab["object"], lab["action"], float(lab["position"]))].append(f[DEMONSTRATION].astype(np.float64))
    return out


def measure(run: Path) -> dict:
    feats = np.load(run / "features.npz")
    main = _groups(feats["main"], ViewpointDataset.load(run / "dataset").labels)
    held = _groups(feats["heldout"], ViewpointDataset.load(run / "dataset_heldout").labels)
    mean = {k: np.mean(v, axis=0) for k, v in main.items()}
    heldout, trained, floor = [], [], []
    for (o, a, th), recs in held.items():
        lo, hi = mean[(o, a, th - 15.0)], mean[(o, a, th + 15.0)]
        span = np.linalg.norm(lo - hi)
        heldout += [float(np.linalg.norm(f - 0.5 * (lo + hi)) / span) for f in recs]
    for (o, a, th), recs in main.items():
        if (o, a, th - 30.0) in mean and (o, a, th + 30.0) in mean:
            lo, hi = mean[(o, a, th - 30.0)], mean[(o, a, th + 30.0)]
            span = np.linalg.norm(lo - hi)
            trained += [float(np.linalg.norm(f - 0.5 * (lo + hi)) / span) for f in recs]
            floor += [float(np.linalg.norm(f - mean[(o, a, th)]) / span) for f in recs]
    return {
        "heldout_R": heldout,
        "trained_30_R": trained,
        "recording_floor": floor,
        "median": {
            "heldout_R": float(np.median(heldout)),
            "trained_30_R": float(np.median(trained)),
            "recording_floor": float(np.median(floor)),
        },
    }


def main() -> None:
    out = {"machine": one_line(), "runs": {}}
    for arg in sys.argv[1:]:
        run = Path(arg)
        out["runs"][run.name] = measure(run)
        print(run.name, json.dumps(out["runs"][run.name]["median"]))
    allh = [r for v in out["runs"].values() for r in v["heldout_R"]]
    allt = [r for v in out["runs"].values() for r in v["trained_30_R"]]
    out["pooled_median"] = {"heldout_R": float(np.median(allh)), "trained_30_R": float(np.median(allt))}
    print("pooled", json.dumps(out["pooled_median"]))
    (Path(__file__).parent / "e7_interpolation.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
