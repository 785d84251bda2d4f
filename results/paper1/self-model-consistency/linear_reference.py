# python results/paper1/self-model-consistency/linear_reference.py > linear_reference.json  (repository root)
"""A simple reference model for the self-model's consistency error, on the same validation
babbling (seeds 100-104, both arms): linear autoregressive predictors given exactly the
information the MTRNN's output has at a horizon h (the recorded frames up to t - h; the drawing
preset's output y_t sees frames up to t - 2, so h = 2 is the MTRNN's case, h = 1 a one-frame
horizon). Order 8 (frames t - h ... t - h - 7 of joints and pen), least squares fitted on the first
half of each seed's babbling sequences and tested on the other half, with two separate readouts
as the MTRNN has: the joints (2) and the pen (2). Reported in mm of pen, on the frames the tablet
read: the pen readout's one-step error, and the consistency (the arm's forward kinematics of the
predicted joints against the predicted pen). If a linear model's two readouts agree far better
than the MTRNN's 2.7 mm (teacher-forced, README), the horizon does not explain the MTRNN's
inconsistency."""

from __future__ import annotations

import json

import numpy as np
from devdraw.drawing.config import DrawingConfig
from devdraw.drawing.experiment import DrawingExperiment
from devdraw.machine import one_line

ORDER = 8


def lagged(frames: np.ndarray, h: int) -> tuple[np.ndarray, np.ndarray]:
    """(features (S, T', 4·ORDER + 1), target frame index t per row) for t = h + ORDER - 1 … T - 1."""
    s, t, n = frames.shape
    ts = np.arange(h + ORDER - 1, t)
    cols = [frames[:, ts - h - k] for k in range(ORDER)]
    feats = np.concatenate(cols + [np.ones((s, len(ts), 1))], axis=-1)
    return feats, ts


def measure(arm: str, seed: int, h: int) -> dict[str, float]:
    exp = DrawingExperiment(DrawingConfig(seed=seed, arm=arm))
    exp.build_body()
    bab = exp.babble()
    joints, reading, prox = bab.sequences()
    fk = exp.arm_.forward
    pen = np.stack([fk(q) for q in joints])  # the true pen (= the reading where read, to 0.004 mm)
    frames = np.concatenate([joints, pen], axis=-1)
    feats, ts = lagged(frames, h)
    half = len(frames) // 2
    fit, test = slice(0, half), slice(half, None)
    target = frames[:, ts]
    a = feats[fit].reshape(-1, feats.shape[-1])
    coef, *_ = np.linalg.lstsq(a, target[fit].reshape(-1, 4), rcond=None)
    pred = (feats[test].reshape(-1, feats.shape[-1]) @ coef).reshape(target[test].shape)
    q_hat, p_hat = pred[..., :2], pred[..., 2:]
    seen = prox[test][:, ts] & np.all(np.isfinite(reading[test][:, ts]), axis=-1)
    qfk = np.stack([fk(q) for q in q_hat])
    rms = lambda d: 1e3 * float(np.sqrt(((d**2).sum(-1))[seen].mean()))  # noqa: E731
    return {
        "consistency_mm": rms(qfk - p_hat),
        "pen_error_mm": rms(p_hat - reading[test][:, ts]),
        "hold_last_mm": rms(pen[test][:, ts - h] - reading[test][:, ts]),
    }


def main() -> None:
    out: dict[str, object] = {"machine": one_line(), "order": ORDER, "seeds": list(range(100, 105))}
    for arm in ("right", "left"):
        for h in (2, 1):
            per = [measure(arm, s, h) for s in range(100, 105)]
            out[f"{arm}/h{h}"] = {
                "per_seed": per,
                "mean": {k: float(np.mean([p[k] for p in per])) for k in per[0]},
            }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
