"""Where the imitation test starts the network: the mean of the learned initial states (the
evaluation's default) against a warm-up, a trained cycle and a hold observed before the test cycle
(as three of a training sequence's four slots start), and, with ``--shared``, against a network
trained with one initial state shared by every training sequence (``MTRNN.fit(...,
shared_initial_state=True)``: same settings, same initial weights, checkpointed in
``mtrnn_shared.npz`` beside the run's own network, resumable), started from that state. The choice
is made on the validation recordings (the recordings of the trained combinations kept back for
choosing settings); the other conditions are reported, never used to choose.

Rule, written before it was run: a start other than the mean state is adopted if its action
accuracy on the validation recordings, in the fair mode, exceeds the mean state's by at least one
recording in ten (the higher of them if both do); on a tie or less the mean state stays. (The
shared state's condition and its place in this rule were written on 2026-12-24, before any network
with a shared state had been trained.) The warm-up cycle: the first training recording (in the
dataset's order) of the trained combination (chick, move-side) at 120°, observed in full, then a
hold of the middle training hold length (its last frame repeated). Also reported: how many
distinct arm motions each start performs (the nearest designed trajectory), the "one action
whatever it is shown" collapse.

    python results/paper2/start-state/run.py RUN_FOLDER [--shared]

Writes start_state.json in RUN_FOLDER and beside this file (named after the run folder).
"""

from __future__ import annotations

import collections
import json
import sys
import time
from pathlib import Path

import numpy as np
from devdraw.io import read_json
from devdraw.machine import one_line
from devdraw.mtrnn import MTRNN
from devdraw.seeds import derive_seed
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.experiment import ViewpointExperiment
from devdraw.viewpoint.learning.training import cae_split, mtrnn_split, train_mtrnn

MARGIN = 0.10  # another start must beat the mean state on validation by a tenth of the recordings


def shared_network(exp: ViewpointExperiment, run: Path) -> MTRNN:
    """The run's MTRNN trained again from the same initial weights with one initial state shared
    by every training sequence (resumes from ``mtrnn_shared.npz``)."""
    cfg = exp.config
    return train_mtrnn(
        exp.sequences()["train"],
        settings=cfg.mtrnn,
        seed=derive_seed(cfg.seed, "mtrnn"),
        n_threads=cfg.n_threads,
        checkpoint=run / "mtrnn_shared.npz",
        progress=False,
        shared_initial_state=True,
    )


def main() -> None:
    run = Path(sys.argv[1])
    shared = "--shared" in sys.argv[2:]
    cfg = ViewpointConfig.from_dict(read_json(run / "config.json"))
    exp = ViewpointExperiment(cfg, run, progress=False, log=None)
    t0 = time.perf_counter()
    main_ds, held = exp.dataset()
    roles = mtrnn_split(main_ds, policy=cfg.mtrnn_recordings)
    cycles = E.EvaluationCycles.of(main_ds, held, *exp.features(), roles=roles)
    net = exp.mtrnn()
    ps, r = cfg.cycle.phase_steps, float(cfg.mtrnn.closed_loop)
    steps, sensors = cfg.observation_for("fair")
    train = set(roles["train"])
    first = next(
        i
        for i, lab in enumerate(main_ds.labels)
        if i in train and (lab["object"], lab["action"], lab["position"]) == ("chick", "move-side", 120.0)
    )
    hold = (cfg.hold[0] + cfg.hold[1]) // 2
    cyc = cycles.frames[first]
    warmup = np.concatenate([cyc, np.repeat(cyc[-1:], hold, axis=0)])
    vision = E.VisualDecider(
        exp.cae(),
        E.VisualTemplates.of(main_ds.images, main_ds.labels, cae_split(main_ds)[0], ps, stride=cfg.visual_stride),
    )
    reference = E.reference_executions(cycles, cfg.cycle)
    result: dict[str, object] = {
        "machine": one_line(),
        "run": str(run),
        "warmup_cycle": main_ds.labels[first],
        "warmup_hold_steps": hold,
        "mode": "fair",
    }
    starts: list[tuple[str, object, np.ndarray | None]] = [("mean initial state", net, None), ("warm-up", net, warmup)]
    if shared:
        starts.append(("shared initial state", shared_network(exp, run), None))
    for name, network, w in starts:
        out = E.imitate(network, cycles.frames, ps, observe_steps=steps, sensor_steps=sensors, closed_loop=r, warmup=w)
        rows = E.imitation_rows(
            np.asarray(out.outputs, dtype=np.float64), cycles, cfg.cycle, vision=vision, reference=reference
        )
        per: dict[str, dict[str, float]] = {}
        for cond in sorted({row.condition for row in rows}):
            sel = [row for row in rows if row.condition == cond]
            per[cond] = {
                "n": len(sel),
                "action": float(np.mean([x.action_correct for x in sel])),
                "object": float(np.mean([x.object_correct for x in sel])),
                "world": float(np.mean([x.world_correct for x in sel])),
            }
        test = [
            row for row in rows if row.condition in ("trained_combination", "untrained_combination", "heldout_relation")
        ]
        motions = collections.Counter(f"{row.decided_object}/{row.decided_action}" for row in test)
        result[name] = {"conditions": per, "decided_trajectories_in_test_cycles": dict(motions)}
    val = {name: result[name]["conditions"].get("validation") for name, _, _ in starts}  # type: ignore[index]
    if val["mean initial state"] is None:
        result["chosen_on_validation"] = "none: the run has no validation recordings"
    else:
        base = val["mean initial state"]["action"]
        better = {k: v["action"] for k, v in val.items() if k != "mean initial state" and v["action"] >= base + MARGIN}
        result["chosen_on_validation"] = max(better, key=better.__getitem__) if better else "mean initial state"
    result["seconds"] = round(time.perf_counter() - t0, 1)
    text = json.dumps(result, indent=2, default=str) + "\n"
    (run / "start_state.json").write_text(text)
    Path(__file__).with_name(f"start_state-{run.name}.json").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
