"""The ideal controller of paper 1's drawing task: what each metric scores when the arm is sent the
exact inverse kinematics of the shown path, through the same motor model, with the same one-frame
command lead as the default, and scored by the same code (`Attempt.score`) as the MTRNN's drawings.

It bounds what any self-model can reach through this motor (the motor's lag, speed limit, noise and
the pen's bounce remain), so a metric the MTRNN scores near this row is pinned by the motor, and an
RMS error above it is the model's. Run with the noiseless motor too (--noiseless) to see what the
noise alone costs. Seeds 0-9, both arms, the default config otherwise.

    python results/paper1/ideal-controller/run.py [--noiseless] > results/paper1/ideal-controller/<name>.json
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
from devdraw.drawing.config import DrawingConfig
from devdraw.drawing.experiment import DrawingExperiment
from devdraw.drawing.imitation import Attempt, lead_commands
from devdraw.drawing.shapes import SHAPES
from devdraw.machine import one_line
from devdraw.seeds import derive_seed


def ideal(arm: str, seed: int, noiseless: bool) -> dict[str, dict[str, float]]:
    exp = DrawingExperiment(DrawingConfig(arm=arm, seed=seed))
    arm_, motor, tablet = exp.build_body()
    motor = motor.noiseless() if noiseless else motor
    lead = exp.config.recognition.command_lead
    out = {}
    for i, (name, path) in enumerate(exp.demonstrations().items()):
        commands = arm_.inverse(path)
        ex = arm_.execute(
            lead_commands(commands, lead),
            motor=motor,
            tablet=tablet,
            seed=derive_seed(seed, "ideal", i),
            start=commands[0],
        )
        a = Attempt(
            name=name,
            demonstration=path,
            u0_fast=np.zeros(0),
            u0_slow=np.zeros(0),
            recognition_loss=0.0,
            commands=commands,
            predicted_pen=path,
            joints=ex.joints,
            pen=ex.pen,
            reading=ex.reading,
            in_proximity=ex.in_proximity,
            start_joints=commands[0],
            commanded_pen=arm_.forward(commands),
        ).score()
        out[name] = {
            "rms_mm": 1e3 * math.sqrt(a.error_demonstration),
            "chamfer_mm": 1e3 * a.chamfer,
            "roundness": a.roundness,
            "corner_sharpness": a.corner_sharpness,
            "proximity": a.proximity,
        }
    return out


def _median(values: list[float]) -> float:
    """The median of the finite values (NaN when none: a circle has no corner sharpness)."""
    finite = [v for v in values if math.isfinite(v)]
    return float(np.median(finite)) if finite else float("nan")


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--noiseless", action="store_true")
    args = p.parse_args()
    runs = {f"{arm}/{seed}": ideal(arm, seed, args.noiseless) for arm in ("right", "left") for seed in range(10)}
    summary: dict[str, dict[str, dict[str, float]]] = {}
    for arm in ("right", "left"):
        summary[arm] = {}
        for shape in SHAPES:
            vals = [runs[f"{arm}/{s}"][shape] for s in range(10)]
            summary[arm][shape] = {k: _median([v[k] for v in vals]) for k in vals[0]}
    print(
        json.dumps(
            {
                "machine": one_line(),
                "motor": "noiseless" if args.noiseless else "default",
                "seeds": list(range(10)),
                "median_over_seeds": summary,
                "runs": runs,
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
