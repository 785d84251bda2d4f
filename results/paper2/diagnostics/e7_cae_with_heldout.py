"""E7, second part: a CAE that has seen the held-out viewpoints. Is the paper's §5 failure at
untrained relations the CAE's?

The CAE is trained again, from the run's seed and settings, on the run's CAE training recordings
(every recording of the trained relations but the last, as always) **and every recording of the
held-out relations** (135°, 165°, 195°, 225°), as many updates as the run's CAE. The MTRNN still
never sees a held-out relation: its sequences, settings and seeds are the run's, trained for
``--mtrnn-updates`` (default 2,000, the budget of ``examples/paper2-baselines.sh``, so that
study's MTRNN of the same seed, with the usual CAE, is the reference), and the whole evaluation
runs as in any run (``summary.json`` in OUT_FOLDER), without the shuffled-demonstration control.

Reading, written before the numbers (the issue's): if the held-out relations' prediction error
then beats holding the last frame, and their imitation rises above the reference's, the failure
at untrained relations is the CAE's (as the paper itself suspects); if neither moves, the CAE's
viewpoint coverage is not the bottleneck.

    python results/paper2/diagnostics/e7_cae_with_heldout.py RUN_FOLDER OUT_FOLDER [--mtrnn-updates N] [--threads N]

Resumable (the CAE and the MTRNN from their checkpoints). Needs about 4 GB of disk for the
joined images while the CAE trains (removed after). Writes OUT_FOLDER/e7b.json.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from devdraw.io import link_or_copy, read_json, write_json
from devdraw.machine import one_line
from devdraw.seeds import derive_seed
from devdraw.viewpoint.learning.cae import CAE
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.experiment import ViewpointExperiment
from devdraw.viewpoint.learning.training import cae_split
from devdraw.viewpoint.world.dataset import ViewpointDataset


def joined_images(main: ViewpointDataset, held: ViewpointDataset, instances: list[int], path: Path) -> np.ndarray:
    """The CAE's training recordings of ``main`` then every recording of ``held``, as one uint8
    memory map at ``path`` (written once)."""
    n = len(instances) + len(held)
    shape = (n, *main.images.shape[1:])
    if path.exists():
        arr = np.load(path, mmap_mode="r")
        if arr.shape == shape:
            return arr
    tmp = path.with_suffix(".partial.npy")
    out = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.uint8, shape=shape)
    for k, i in enumerate(instances):
        out[k] = main.images[i]
    for k in range(len(held)):
        out[len(instances) + k] = held.images[k]
    out.flush()
    del out
    tmp.rename(path)
    return np.load(path, mmap_mode="r")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path)
    p.add_argument("out", type=Path)
    p.add_argument("--mtrnn-updates", type=int, default=2000)
    p.add_argument("--threads", type=int, default=2)
    args = p.parse_args()
    run, out = args.run, args.out
    base = ViewpointConfig.from_dict(read_json(run / "config.json"))
    cfg = replace(
        base,
        profile="custom",
        shuffled_control=False,
        n_threads=args.threads,
        mtrnn=replace(base.mtrnn, n_updates=args.mtrnn_updates),
    )
    out.mkdir(parents=True, exist_ok=True)
    exp = ViewpointExperiment(cfg, out, progress=False)
    exp._check_config()  # the folder is this run's before anything is put into it
    for f in ("dataset", "dataset_heldout"):
        if not (out / f).exists():
            link_or_copy(run / f, out / f)
    main_ds, held_ds = ViewpointDataset.load(out / "dataset"), ViewpointDataset.load(out / "dataset_heldout")
    train, _ = cae_split(main_ds)
    s = cfg.cae
    if not (out / "cae.done").exists():
        images = joined_images(main_ds, held_ds, train, out / "cae_images.npy")
        ckpt = out / "cae.pt"
        if ckpt.exists():
            cae = CAE.load(ckpt, n_threads=cfg.n_threads, precision=s.precision)
        else:
            cae = CAE(seed=derive_seed(cfg.seed, "cae"), n_threads=cfg.n_threads, precision=s.precision)
        todo = int(s.n_updates) - cae.n_updates_
        if todo > 0:
            cae.fit(
                images,
                n_updates=todo,
                batch_size=int(s.batch_size),
                window=int(s.window),
                optimizer=s.optimizer,
                eta=float(s.eta),
                progress=False,
                checkpoint=ckpt,
                checkpoint_every=int(s.checkpoint_every),
            )
        write_json(out / "cae.done", {"n_updates": cae.n_updates_, "seconds": cae.seconds_})
        (out / "cae_images.npy").unlink()
    write_json(
        out / "cae_note.json",
        {
            "note": "the CAE of this folder trained on the run's CAE training recordings and every held-out "
            "relation's recording (E7, second part); config.json's cae settings are its settings, not its data",
            "cae_training_recordings": {"trained relations": len(train), "held-out relations": len(held_ds)},
            "run": str(run),
        },
    )
    summary = exp.run()
    ev = summary.evaluation
    held = ev.prediction["test_heldout"]
    result = {
        "experiment": "E7, second part",
        "run": str(run),
        "seed": cfg.seed,
        "mtrnn_updates": args.mtrnn_updates,
        "heldout_prediction_worst": held.errors.worst,
        "heldout_hold_last_worst": held.hold_last_baseline.worst,
        "heldout_prediction_mean": held.errors.mean,
        "heldout_hold_last_mean": held.hold_last_baseline.mean,
        "action_accuracy_fair": {k: {"n": v.n, "rate": v.action_accuracy} for k, v in ev.imitation.conditions.items()},
        "reference": "the MTRNN of the same seed and budget with the run's CAE: results/paper2/baselines/",
        "machine": one_line(),
    }
    write_json(out / "e7b.json", result)
    print(json.dumps({k: v for k, v in result.items() if k != "machine"}, indent=1))


if __name__ == "__main__":
    main()
