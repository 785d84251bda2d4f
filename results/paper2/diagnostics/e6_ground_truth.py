"""E6: ground-truth features in the CAE's place. Does the MTRNN compose unseen combinations when
its visual input is the scene's state instead of the CAE's ten features?

The ten visual features of every frame are replaced by
  O1: the toy's position in the world (x, y, z), its pixel position in the robot's camera (u, v)
      and the grasp state (held by the demonstrator, held by the robot: two ±0.9 channels) — 7;
  O2: O1 and the object's one-hot (2) and cos/sin of the demonstrator's relation (2) — 11;
each channel scaled to [−0.9, 0.9] by its range over the trained relations' recordings. The
MTRNN (the run's settings, inputs 10 joints + the new width) trains on the sequences drawn as the
run draws them (the same seeds, cycles and holds) for ``--updates`` updates (default 2,000, the
budget of ``examples/paper2-baselines.sh``, so its MTRNN run of the same seed, with the CAE's
features, is the reference), and is tested in the fair mode (head and the new features observed
through the passing, arms through the demonstration), the action decided from the generated arm
joints by the evaluation's own rows (``evaluation.imitation_rows``: the nearest designed
trajectory, as every run's ``action_accuracy``; the visual decision needs the CAE and is not made).

Reading, written before the numbers (the issue's): O1 composes (untrained combinations above the
CAE-feature reference and chance) and O2 does not: salient object/relation codes cause the
shortcut. Both compose: the CAE is the bottleneck. Neither: the MTRNN's objective.

    python results/paper2/diagnostics/e6_ground_truth.py RUN_FOLDER OUT_FOLDER [--variant o1|o2|cae|cae_codes]
        [--updates N] [--closed-loop R] [--reference REFERENCE_RUN]

``--closed-loop R`` trains (and tests) with the closed-loop ratio R instead of the run's (teacher
forcing, R = 1); ``--variant cae`` keeps the run's CAE features, so that a network trained by this
script at the same R is the reference (at R = 1 the MTRNN of ``../baselines/`` is).

Beside the accuracies, whether the network generates designed actions at all (``generation``, per
condition: how many cycles the margin decision of the arm joints decides, how many of those
rightly, and the imitation MSE over the robot's phase), and the same of REFERENCE_RUN's
``imitation.csv`` (the CAE-feature MTRNN of the same seed and budget) when given: an accuracy
below chance with nothing decided is no imitation, inverted or not.

RUN_FOLDER: a finished varied-world run (its dataset, CAE and config); OUT_FOLDER is made (its
stages resume). Writes OUT_FOLDER/e6.json and the per-cycle rows, OUT_FOLDER/imitation_e6.csv.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np
from devdraw.io import link_or_copy, read_json, save_npz, write_csv, write_json
from devdraw.machine import one_line
from devdraw.mtrnn import MTRNNConfig
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.experiment import ViewpointExperiment
from devdraw.viewpoint.learning.training import mtrnn_split
from devdraw.viewpoint.world.dataset import ViewpointDataset
from devdraw.viewpoint.world.scene import OBJECTS
from e6c_pool import paired_table, read  # the paired difference to a reference per condition (beside this file)
from network import rate  # the diagnostics' rate with its cluster-bootstrap interval (beside this file)

VARIANTS = ("o1", "o2", "cae", "cae_codes")
"""``cae``: the run's own CAE features, the reference retrained by this script at the same settings
(for ``--closed-loop`` below 1, where no run of ``../baselines/`` is the reference); ``cae_codes``:
the CAE's features and O2's object and relation codes (14 channels), the body's image kept."""


def raw_truth(ds: ViewpointDataset, variant: str) -> np.ndarray:
    """(N, T, F) the scene's state per frame, unscaled."""
    a = ds.arrays
    pos = np.asarray(a["object_positions"], dtype=np.float64)
    pix = np.asarray(a["object_pixels"], dtype=np.float64)
    g = np.asarray(a["grasped"])
    held = np.stack([g == 1, g == 2], axis=-1).astype(np.float64)
    parts = [pos, pix, held]
    if variant == "o2":
        parts.append(codes(ds))
    return np.concatenate(parts, axis=-1)


def codes(ds: ViewpointDataset) -> np.ndarray:
    """(N, T, 4) the object's one-hot and cos/sin of the demonstrator's relation, unscaled."""
    n, t = np.asarray(ds.arrays["grasped"]).shape
    obj = np.zeros((n, t, len(OBJECTS)))
    rel = np.zeros((n, t, 2))
    for i, lab in enumerate(ds.labels):
        obj[i, :, OBJECTS.index(lab["object"])] = 1.0
        th = np.deg2rad(float(lab["position"]))
        rel[i] = (np.cos(th), np.sin(th))
    return np.concatenate([obj, rel], axis=-1)


def scaled(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    span = np.where(hi > lo, hi - lo, 1.0)
    return (-0.9 + 1.8 * (x - lo) / span).astype(np.float32)


def generation(rows: list[dict]) -> dict[str, dict[str, float]]:
    """Per condition of ``rows`` (``imitation.csv``'s rows, read back or as written): cycles, how
    many the arm joints' margin decision decides and rightly, the mean imitation MSE, and the
    nearest designed trajectory's action against the shown one (``"shown -> decided"``: counts)."""
    out: dict[str, dict[str, float]] = {}
    for cond in sorted({str(r["condition"]) for r in rows}):
        rs = [r for r in rows if str(r["condition"]) == cond]
        decided = [r for r in rs if str(r["joint_action"]) != "undecided"]
        out[cond] = {
            "n": len(rs),
            "margin_decided": len(decided),
            "margin_correct": sum(str(r["joint_action"]) == str(r["action"]) for r in decided),
            "imitation_mse": float(np.mean([float(r["imitation_mse"]) for r in rs])),
            "nearest": dict(Counter(f"{r['action']} -> {r['decided_action']}" for r in rs)),
        }
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path)
    p.add_argument("out", type=Path)
    p.add_argument("--variant", choices=VARIANTS, default="o1")
    p.add_argument("--updates", type=int, default=2000)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument(
        "--closed-loop",
        type=float,
        default=None,
        help="the training's closed-loop ratio r (default the run's, 1: teacher forcing)",
    )
    p.add_argument("--reference", type=Path, default=None, help="a run folder whose imitation.csv to set beside")
    args = p.parse_args()
    run, out = args.run, args.out
    base = ViewpointConfig.from_dict(read_json(run / "config.json"))
    main_ds, held_ds = ViewpointDataset.load(run / "dataset"), ViewpointDataset.load(run / "dataset_heldout")
    if args.variant in ("cae", "cae_codes"):
        with np.load(run / "features.npz") as z:
            f_main, f_held = z["main"], z["heldout"]
        if args.variant == "cae_codes":
            c_main, c_held = codes(main_ds), codes(held_ds)
            lo, hi = c_main.reshape(-1, 4).min(0), c_main.reshape(-1, 4).max(0)
            f_main = np.concatenate([f_main, scaled(c_main, lo, hi)], axis=-1)
            f_held = np.concatenate([f_held, scaled(c_held, lo, hi)], axis=-1)
    else:
        t_main, t_held = raw_truth(main_ds, args.variant), raw_truth(held_ds, args.variant)
        lo, hi = t_main.reshape(-1, t_main.shape[-1]).min(0), t_main.reshape(-1, t_main.shape[-1]).max(0)
        f_main, f_held = scaled(t_main, lo, hi), scaled(t_held, lo, hi)
    r = base.mtrnn.closed_loop if args.closed_loop is None else args.closed_loop
    width = f_main.shape[-1]
    net = base.mtrnn.network
    cfg = replace(
        base,
        profile="custom",
        shuffled_control=False,
        n_threads=args.threads,
        mtrnn=replace(
            base.mtrnn,
            n_updates=args.updates,
            closed_loop=r,
            network=MTRNNConfig.seq2seq(
                10 + width, net.n_fast, net.n_slow, tau_fast=net.tau_fast, tau_slow=net.tau_slow
            ),
        ),
    )
    out.mkdir(parents=True, exist_ok=True)
    for f in ("dataset", "dataset_heldout", "cae.pt", "cae.done", "cae.json", "cae_examples.npz"):
        if not (out / f).exists():
            link_or_copy(run / f, out / f)
    if not (out / "features.npz").exists():  # the ground truth in the features' place: the stage is done
        save_npz(out / "features.npz", {"main": f_main, "heldout": f_held})
    exp = ViewpointExperiment(cfg, out, progress=False)
    exp._check_config()
    network = exp.mtrnn()
    cycles = E.EvaluationCycles.of(
        main_ds, held_ds, f_main, f_held, roles=mtrnn_split(main_ds, policy=cfg.mtrnn_recordings)
    )
    steps, sensors = cfg.observation_for("fair")
    ps = cfg.cycle.phase_steps
    gen = E.imitate(
        network, cycles.frames, ps, observe_steps=steps, sensor_steps=sensors, closed_loop=cfg.mtrnn.closed_loop
    )
    # the evaluation's own rows without the visual decision (it needs the CAE's features)
    rows = E.imitation_rows(np.asarray(gen.outputs, dtype=np.float64), cycles, cfg.cycle)
    conditions: dict[str, list[bool]] = {}
    for row in rows:
        conditions.setdefault(row.condition, []).append(row.action_correct)
    table = [row.csv_row() for row in rows]  # as imitation.csv writes them
    reference = differences = None
    if args.reference is not None:
        ref_rows = read(args.reference / "imitation.csv")
        reference = generation(ref_rows)
        differences = paired_table({base.seed: (table, ref_rows)})
    result = {
        "experiment": "E6",
        "variant": args.variant,
        "width": width,
        "run": str(run),
        "seed": base.seed,
        "updates": args.updates,
        "closed_loop": cfg.mtrnn.closed_loop,
        "training_seconds": read_json(out / "timings.json")["mtrnn"],  # the stage's own, over its invocations
        "final_loss": float(network.history_[-1]),
        "action_accuracy_fair": {k: rate(v) for k, v in conditions.items()},
        "generation": generation(table),
        "reference": str(args.reference) if args.reference else None,
        "reference_generation": reference,
        "difference_to_reference": differences,
        "machine": one_line(),
    }
    write_json(out / "e6.json", result)
    write_csv(out / "imitation_e6.csv", table)  # the per-cycle rows, for pooling seeds; imitation.csv's format
    print(json.dumps({k: v for k, v in result.items() if k != "machine"}, indent=1))


if __name__ == "__main__":
    main()
