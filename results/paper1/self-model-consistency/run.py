# python results/paper1/self-model-consistency/run.py ARM N_FAST OUT.json  (from the repository root)
"""Issue 11, validation seeds 100-104 only: where the self-model's consistency error (the arm's
forward kinematics of its generated joints against its own pen prediction, the largest term of
the drawings' error budget) comes from. For each seed the default self-model is trained on its
babbling (paper 1's phase 1), then measured three ways, all in mm of pen:

- ``learned``: the babbling it was trained on, each sequence generated freely from its own learned
  initial state with the inputs imitation uses (the joints observed at frames 0-2, nothing else):
  consistency, the predicted pen against the tablet reading, the joints' RMS error in degrees;
  and the same sequences teacher-forced (every recorded frame fed in): the pen's one-step error
  against holding the last frame (one and two frames back), and the consistency.
- ``fresh``: fresh babbling (24 sequences, those read at least 90 % of the time) recognised from
  its pen like a shown shape and generated: median consistency and recognition's fit.
- ``shapes``: the six shown shapes, round 0 (before any retraining): the same medians.

If the consistency on ``learned`` matches that on the shapes, the error is the trained self-model's
own, not recognition's finding states away from the learned ones."""

import json
import sys
from dataclasses import replace

import numpy as np
from devdraw.drawing.babbling import babble
from devdraw.drawing.config import DrawingConfig
from devdraw.drawing.experiment import DrawingExperiment
from devdraw.seeds import derive_seed


def rms_mm(a: np.ndarray, b: np.ndarray, where: np.ndarray) -> float:
    return 1e3 * float(np.sqrt((((a - b) ** 2).sum(-1))[where].mean()))


def measure(seed: int, arm: str, n_fast: int) -> dict:
    base = DrawingConfig()
    exp = DrawingExperiment(DrawingConfig(seed=seed, arm=arm, network=replace(base.network, n_fast=n_fast)))
    agent = exp.train_self_model()
    norm, net, fk = agent.normalizer, agent.net, exp.arm_.forward
    sd = net.state_dict()
    f, s = np.asarray(sd["u0_fast"]), np.asarray(sd["u0_slow"])
    x, m = exp.x_, exp.mask_
    joints, reading, _ = exp.babbling_.sequences()
    seen = m[..., 2] > 0
    seen[:, :2] = False  # from frame 2: y_0 is never trained, and hold-last two frames back needs frame t - 2
    data_pen = np.stack([fk(q) for q in joints])  # = the reading where read (to 0.004 mm)
    out = {}
    for mode in ("free", "teacher"):
        if mode == "free":
            xi, mi = np.full_like(x, 0.5), np.zeros_like(m)
            xi[:, :3, :2], mi[:, :3, :2] = x[:, :3, :2], 1.0
            ratio = 0.0
        else:
            xi, mi, ratio = x, m, 1.0
        y = norm.inverse(
            np.array(net.generate(f, s, x.shape[1], x=xi, mask=mi, closed_loop=ratio).outputs, dtype=np.float64)
        )
        q, p = y[..., :2], y[..., 2:]
        qfk = np.stack([fk(a) for a in q])
        out[mode] = {
            "consistency": rms_mm(qfk, p, seen),
            "pen_error": rms_mm(p, data_pen, seen),
            "joint_error_deg": float(np.degrees(np.sqrt(((q[:, 2:] - joints[:, 2:]) ** 2).mean()))),
        }
    w1, w2 = seen[:, 2:] & seen[:, 1:-1], seen[:, 2:] & seen[:, :-2]
    out["teacher"]["hold_last_1"] = rms_mm(data_pen[:, 1:-1], data_pen[:, 2:], w1)
    out["teacher"]["hold_last_2"] = rms_mm(data_pen[:, :-2], data_pen[:, 2:], w2)
    fresh = babble(
        exp.arm_,
        replace(exp.config.babbling, n_sequences=24),
        motor=exp.motor_,
        tablet=exp.tablet_,
        seed=derive_seed(seed, "consistency", "fresh"),
    )
    fj, _, fp = fresh.sequences()
    keep = fp.mean(axis=1) >= 0.9
    att = agent.draw_all(fresh.pen.reshape(fj.shape)[keep])
    out["fresh"] = {
        "n": int(keep.sum()),
        "consistency": float(np.median([1e3 * a.rms_consistency for a in att])),
        "fit": float(np.median([1e3 * a.rms_fit for a in att])),
    }
    att = agent.draw_all(exp.demonstrations())
    out["shapes"] = {
        "consistency": float(np.median([1e3 * a.rms_consistency for a in att])),
        "fit": float(np.median([1e3 * a.rms_fit for a in att])),
    }
    return out


if __name__ == "__main__":
    arm, n_fast, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    res = {}
    for seed in (100, 101, 102, 103, 104):
        res[str(seed)] = measure(seed, arm, n_fast)
        print(seed, json.dumps(res[str(seed)]), flush=True)
    with open(path, "w") as fh:
        json.dump({"arm": arm, "n_fast": n_fast, "seeds": res}, fh, indent=1)
