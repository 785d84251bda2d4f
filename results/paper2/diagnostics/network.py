"""Diagnostics that read a finished run's networks: E2 (state probes), E4 (conflict splice), E8 (the
paper's prediction error by phase) and the nearest-neighbour baseline, all in the fair mode (head
and vision observed through the passing, arms through the demonstration), on the run's own
evaluation cycles. The rules below were written before the numbers.

E2. Where is the action of an unseen combination in the network's states? The slow context at
steps 160 (the demonstration's end) and 220 (the robot's start) and the fast context at 160, of
the network and of the shuffled-demonstration control, during the fair-mode imitation. A logistic
probe (devdraw.analysis.transfer_probe) of the action is fitted on the trained combinations'
cycles (test recordings and the recordings the MTRNN trained on) and tested on the untrained
combinations, scored against two labels: the demonstrated action, and Table 2's pairing (the
action Table 2 trains with the shown object at that relation, the other one). Trained and paired
agree on every training cycle, so the probe can only tell them apart where they differ. Reading:
decodable (demonstrated, > 70 %) at 160 but not at 220: the passing overwrites it; decodable at
220 but the robot performs the paired action: the decoder ignores it; at the pairing (> 70 %) at
160: the encoder recalls the trained combination of the shown object and relation instead of
abstracting the action.

E4. Which segment drives the performed action? Each untrained-combination and trained test cycle
is spliced: its demonstration (steps 0-159) joined to the passing and the rest (steps 160-) of
the recording of the same object and relation with the other action (same recording number),
observed in the fair mode. Reported: the fraction of spliced cycles whose performed action (the
nearest designed trajectory) is the demonstration's, and the fraction that is the rest's. In the
varied world the passing no longer carries the action, so a network that imitates follows the
demonstration.

E8. The paper's own measure, localised: teacher-forced one-step prediction error (inputs observed
throughout, from the mean initial state) per phase, on trained and untrained combinations' cycles,
network against shuffled control; and the cosine between the generated and the designed change of
the arm joints over the first 20 steps of the robot's action (fair mode), per condition.

Nearest-neighbour baseline. The robot action of the nearest training recording (the MTRNN's
training recordings) in the fair mode's observed frames (head and vision to step 219, arms to step
159; mean squared distance): a prototype recaller. If the MTRNN's accuracies match it, the MTRNN is
recalling prototypes.

    python results/paper2/diagnostics/network.py RUN_FOLDER

Writes network.json beside this file (and in the run folder).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
from devdraw.analysis import transfer_probe
from devdraw.io import read_json
from devdraw.machine import one_line
from devdraw.stats import cluster_bootstrap_interval
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.experiment import ViewpointExperiment
from devdraw.viewpoint.learning.sequences import TABLE2
from devdraw.viewpoint.learning.training import mtrnn_split
from devdraw.viewpoint.world.tasks import ACTIONS

PHASE_NAMES = ("demonstration", "pass_to_robot", "imitation", "pass_back")


def other(action: str) -> str:
    return ACTIONS[1 - ACTIONS.index(action)]


def paired_action(obj: str, position: float) -> str | None:
    """The action Table 2 trains with ``obj`` at ``position`` (None at a held-out relation)."""
    for (a, p), o in TABLE2.items():
        if p == position and o == obj:
            return a
    return None


def rate(hits: list[bool]) -> dict[str, float]:
    if not hits:
        return {"n": 0}
    lo, hi = cluster_bootstrap_interval([int(h) for h in hits], [1] * len(hits))
    return {"n": len(hits), "rate": float(np.mean(hits)), "low": lo, "high": hi}


def main() -> None:
    run = Path(sys.argv[1])
    t0 = time.perf_counter()
    cfg = ViewpointConfig.from_dict(read_json(run / "config.json"))
    exp = ViewpointExperiment(cfg, run, progress=False, log=None)
    main_ds, held = exp.dataset()
    roles = mtrnn_split(main_ds, policy=cfg.mtrnn_recordings)
    cycles = E.EvaluationCycles.of(main_ds, held, *exp.features(), roles=roles)
    nets = {"network": exp.mtrnn(), "shuffled control": exp.mtrnn_shuffled()}
    ps, r = cfg.cycle.phase_steps, float(cfg.mtrnn.closed_loop)
    nd, npass, ni, _ = E.phase_bounds(ps)
    steps, sensors = cfg.observation_for("fair")
    labels, cond = cycles.labels, cycles.conditions
    out: dict[str, object] = {"machine": one_line(), "run": str(run), "world": cfg.cycle.world}

    # E2 -----------------------------------------------------------------------------------------
    train_idx = [i for i, c in enumerate(cond) if c in ("trained_combination", "seen_recording")]
    test_idx = [i for i, c in enumerate(cond) if c == "untrained_combination"]
    e2: dict[str, dict] = {}
    for name, net in nets.items():
        if net is None:
            continue
        o = E.imitate(net, cycles.frames, ps, observe_steps=steps, sensor_steps=sensors, closed_loop=r)
        slow, fast = np.asarray(o.slow, dtype=np.float64), np.asarray(o.fast, dtype=np.float64)
        for state, x in (
            ("slow at 160", slow[:, nd]),
            ("slow at 220", slow[:, nd + npass]),
            ("fast at 160", fast[:, nd]),
        ):
            pred = transfer_probe(x[train_idx], [labels[i]["action"] for i in train_idx], x[test_idx])
            shown = [p == labels[i]["action"] for p, i in zip(pred, test_idx, strict=True)]
            paired = [
                p == paired_action(labels[i]["object"], labels[i]["position"])
                for p, i in zip(pred, test_idx, strict=True)
            ]
            e2[f"{name}: {state}"] = {"demonstrated action": rate(shown), "Table 2's pairing": rate(paired)}
        performed = E.classify_robot_action(np.asarray(o.outputs, dtype=np.float64), ps, handover=cfg.cycle.handover)
        e2[f"{name}: performed (nearest designed trajectory)"] = {
            "demonstrated action": rate([performed.actions[i] == labels[i]["action"] for i in test_idx]),
            "Table 2's pairing": rate(
                [performed.actions[i] == paired_action(labels[i]["object"], labels[i]["position"]) for i in test_idx]
            ),
        }
    out["E2"] = e2

    # E4 -----------------------------------------------------------------------------------------
    index = {
        (lab["dataset"], lab["object"], lab["action"], lab["position"], lab["recording"]): i
        for i, lab in enumerate(labels)
    }
    e4: dict[str, dict] = {}
    for group in ("untrained_combination", "trained_combination", "heldout_relation"):
        pairs = []
        for i, c in enumerate(cond):
            lab = labels[i]
            j = index.get((lab["dataset"], lab["object"], other(lab["action"]), lab["position"], lab["recording"]))
            if c == group and j is not None:
                pairs.append((i, j))
        if not pairs:
            continue
        spliced = np.stack([np.concatenate([cycles.frames[i, :nd], cycles.frames[j, nd:]]) for i, j in pairs])
        for name, net in nets.items():
            if net is None:
                continue
            o = E.imitate(net, spliced, ps, observe_steps=steps, sensor_steps=sensors, closed_loop=r)
            d = E.classify_robot_action(np.asarray(o.outputs, dtype=np.float64), ps, handover=cfg.cycle.handover)
            e4[f"{name}: {group}"] = {
                "follows the demonstration": rate(
                    [d.actions[k] == labels[i]["action"] for k, (i, _) in enumerate(pairs)]
                ),
                "follows the rest": rate([d.actions[k] == labels[j]["action"] for k, (_, j) in enumerate(pairs)]),
            }
    out["E4"] = e4

    # E8 -----------------------------------------------------------------------------------------
    bounds = np.cumsum([0, *ps])
    plans = E.designed_trajectories(ps, cfg.cycle.handover)
    e8: dict[str, dict] = {}
    for name, net in nets.items():
        if net is None:
            continue
        f0, s0 = E.mean_initial_state(net, len(cycles))
        tf = net.forward(cycles.frames, closed_loop=1.0, u0_fast=f0, u0_slow=s0)
        err = (np.asarray(tf.outputs, dtype=np.float64)[:, 1:] - cycles.frames[:, 1:]) ** 2
        gen = E.imitate(net, cycles.frames, ps, observe_steps=steps, sensor_steps=sensors, closed_loop=r)
        g = np.asarray(gen.outputs, dtype=np.float64)
        s, k = nd + npass, 20
        for group in ("trained_combination", "untrained_combination", "heldout_relation"):
            sel = [i for i, c in enumerate(cond) if c == group]
            per_phase = {
                ph: float(err[sel, max(bounds[q] - 1, 0) : bounds[q + 1] - 1].mean())
                for q, ph in enumerate(PHASE_NAMES)
            }
            cos = []
            for i in sel:
                designed = plans[(labels[i]["object"], labels[i]["action"])]
                a = (g[i, s + k, E.ARM_COLUMNS] - g[i, s, E.ARM_COLUMNS]).ravel()
                b = (designed[s + k] - designed[s]).ravel()
                cos.append(float(a @ b / max(np.linalg.norm(a) * np.linalg.norm(b), 1e-12)))
            e8[f"{name}: {group}"] = {
                "teacher-forced MSE per phase": per_phase,
                "early arm-change cosine, median": float(np.median(cos)),
                "n": len(sel),
            }
    out["E8"] = e8

    # nearest neighbour --------------------------------------------------------------------------
    mask = E.observation_mask(1, ps, cycles.frames.shape[2], observe_steps=steps, sensor_steps=sensors)[0].astype(bool)
    train = roles["train"]
    flat = cycles.frames[:, mask]
    nn: dict[str, dict] = {}
    for group in ("trained_combination", "untrained_combination", "heldout_relation"):
        sel = [i for i, c in enumerate(cond) if c == group]
        d = ((flat[sel][:, None, :] - flat[train][None, :, :]) ** 2).mean(axis=2)
        nearest = [train[int(j)] for j in np.argmin(d, axis=1)]
        nn[group] = {
            "action": rate([labels[j]["action"] == labels[i]["action"] for i, j in zip(sel, nearest, strict=True)]),
            "object": rate([labels[j]["object"] == labels[i]["object"] for i, j in zip(sel, nearest, strict=True)]),
        }
    out["nearest neighbour"] = nn
    out["seconds"] = round(time.perf_counter() - t0, 1)
    text = json.dumps(out, indent=2) + "\n"
    (run / "diagnostics_network.json").write_text(text)
    Path(__file__).with_name("network.json").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
