# python results/paper1/convergence/run.py ARM OUT.json  (from the repository root)
"""Issue 27's convergence study of the self-model, validation seeds 100-104 only: does more or
differently scheduled training close the gap between the MTRNN's teacher-forced one-step pen
error and joint/pen consistency and a linear autoregressive reference on the same frames?

One factor at a time around the default (4,000 Adam updates at rate 0.01, closed-loop ratio 0.5,
20 fast units), each on the seed's own babbling (80 × 100 frames, paper 1's phase 1):

- ``4k``: the default; ``4k decay``, ``16k decay``, ``64k decay``: 4,000 / 16,000 / 64,000
  updates with the rate decaying from 0.01 to 0.001 in eight geometric steps (Adam's moments carried
  from one step to the next: one schedule, ``MTRNN.fit`` called once per step);
- ``16k decay, r = 0 / 0.25 / 0.75``: the closed-loop ratio of training (1 is teacher forcing;
  the default 0.5);
- ``16k decay, 40 fast``: twice the fast units.

Measured on the babbling the network trained on, teacher-forced (every recorded frame fed in),
on the frames the tablet read from frame 2 on, in mm of pen: ``pen_error`` (the pen readout
against the reading), ``consistency`` (the arm's forward kinematics of the joint readout against
the pen readout); and ``final_loss``. Beside them the linear AR(8) reference with the same
two-frame-old information (``../self-model-consistency/linear_reference.py``'s model), fitted by
least squares on the same 80 sequences and measured on the same frames (``linear``).
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace

import numpy as np
from devdraw.drawing.config import DrawingConfig
from devdraw.drawing.experiment import DrawingExperiment
from devdraw.machine import one_line
from devdraw.optim import OptimizerSettings

SEEDS = (100, 101, 102, 103, 104)
ORDER, HORIZON = 8, 2
CELLS = {
    "4k": dict(updates=4000, decay=False),
    "4k decay": dict(updates=4000),
    "16k decay": dict(updates=16000),
    "64k decay": dict(updates=64000),
    "16k decay, r = 0": dict(updates=16000, r=0.0),
    "16k decay, r = 0.25": dict(updates=16000, r=0.25),
    "16k decay, r = 0.75": dict(updates=16000, r=0.75),
    "16k decay, 40 fast": dict(updates=16000, n_fast=40),
}


def rms_mm(a: np.ndarray, b: np.ndarray, where: np.ndarray) -> float:
    return 1e3 * float(np.sqrt((((a - b) ** 2).sum(-1))[where].mean()))


def train(exp: DrawingExperiment, updates: int, decay: bool = True, r: float = 0.5):  # noqa: ANN201
    """The experiment's network trained on its babbling: ``updates`` Adam updates at 0.01, or
    decaying to 0.001 in eight steps."""
    net = exp.new_network(len(exp.x_))
    steps = 8 if decay else 1
    for i in range(steps):
        lr = 0.01 * 0.1 ** (i / (steps - 1)) if decay else 0.01
        net.fit(
            exp.x_,
            mask=exp.mask_,
            closed_loop=r,
            n_updates=updates // steps,
            optimizer=OptimizerSettings(lr=lr),
            progress=False,
        )
    return net


def measure_network(exp: DrawingExperiment, net) -> dict[str, float]:  # noqa: ANN001
    norm, fk, x, m = exp.normalizer(), exp.arm_.forward, exp.x_, exp.mask_
    _, reading, _ = exp.babbling_.sequences()
    seen = m[..., 2] > 0
    seen[:, :2] = False
    sd = net.state_dict()
    y = norm.inverse(
        np.array(
            net.generate(
                np.asarray(sd["u0_fast"]), np.asarray(sd["u0_slow"]), x.shape[1], x=x, mask=m, closed_loop=1.0
            ).outputs,
            dtype=np.float64,
        )
    )
    q, p = y[..., :2], y[..., 2:]
    qfk = np.stack([fk(a) for a in q])
    return {
        "pen_error": rms_mm(p, np.nan_to_num(reading), seen),
        "consistency": rms_mm(qfk, p, seen),
        "final_loss": float(net.history_[-1]),
    }


def measure_linear(exp: DrawingExperiment) -> dict[str, float]:
    """AR(ORDER) at horizon HORIZON fitted on all the babbling, measured on the same frames."""
    fk = exp.arm_.forward
    joints, reading, _ = exp.babbling_.sequences()
    pen = np.stack([fk(q) for q in joints])
    frames = np.concatenate([joints, pen], axis=-1)
    ts = np.arange(HORIZON + ORDER - 1, frames.shape[1])
    feats = np.concatenate(
        [frames[:, ts - HORIZON - k] for k in range(ORDER)] + [np.ones((len(frames), len(ts), 1))], -1
    )
    coef, *_ = np.linalg.lstsq(feats.reshape(-1, feats.shape[-1]), frames[:, ts].reshape(-1, 4), rcond=None)
    pred = (feats.reshape(-1, feats.shape[-1]) @ coef).reshape(frames[:, ts].shape)
    seen = exp.mask_[:, ts, 2] > 0
    qfk = np.stack([fk(a) for a in pred[..., :2]])
    return {
        "pen_error": rms_mm(pred[..., 2:], np.nan_to_num(reading[:, ts]), seen),
        "consistency": rms_mm(qfk, pred[..., 2:], seen),
    }


def prepared(config: DrawingConfig) -> DrawingExperiment:
    """An experiment of ``config`` with its body, its babbling and its training frames, untrained."""
    exp = DrawingExperiment(config)
    exp.build_body()
    exp.babble()
    exp.x_, exp.mask_ = exp.babbling_.dataset(exp.normalizer())
    return exp


def main() -> None:
    arm, path = sys.argv[1], sys.argv[2]
    out: dict = {"arm": arm, "seeds": list(SEEDS), "machine": one_line(), "cells": {}, "linear": {}}
    try:
        out = json.loads(open(path).read())  # resume: cells finished before are kept
    except (OSError, ValueError):
        pass
    base = DrawingConfig()
    for seed in SEEDS:
        done = [c for c in CELLS if str(seed) in out["cells"].get(c, {})]
        if len(done) == len(CELLS):
            continue
        exp = prepared(DrawingConfig(seed=seed, arm=arm))
        out["linear"][str(seed)] = measure_linear(exp)
        for name, c in CELLS.items():
            if name in done:
                continue
            e = exp
            if "n_fast" in c:
                e = prepared(replace(exp.config, network=replace(base.network, n_fast=c["n_fast"])))
            t0 = time.perf_counter()
            net = train(e, c["updates"], c.get("decay", True), c.get("r", 0.5))
            res = {**measure_network(e, net), "train_s": time.perf_counter() - t0}
            out["cells"].setdefault(name, {})[str(seed)] = res
            print(seed, name, json.dumps(res), flush=True)
            with open(path, "w") as fh:
                json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
