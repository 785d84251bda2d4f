"""``devdraw viewpoint``: paper 2's learning end to end, printing the paper's numbers beside devdraw's."""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from devdraw import viz
from devdraw.errors import DevdrawError

__all__ = ["register", "main", "log_imitations"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``viewpoint`` subcommand."""
    p = subparsers.add_parser(
        "viewpoint",
        help="paper 2: CAE + MTRNN seq2seq imitation across viewpoints, end to end",
        description=(
            "World -> dataset -> CAE (Table 1) -> visual features -> training sequences (Table 2) -> MTRNN "
            "(fast 180, slow 20) -> evaluation (prediction error, imitation of unseen demonstrations, internal "
            "states) -> figures, in one resumable run folder; prints the paper's numbers beside devdraw's."
        ),
    )
    prof = p.add_mutually_exclusive_group()
    prof.add_argument("--quick", action="store_true", help="small data and few updates: minutes on two cores")
    prof.add_argument("--full", action="store_true", help="the paper's sizes (default); hours on a CPU")
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="run folder (default runs/viewpoint-<profile>)")
    p.add_argument("--device", choices=["cpu", "cuda"], default="cpu", help="where the CAE trains (default cpu)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2, help="CPU threads for torch and the MTRNN (default 2)")
    p.add_argument("--workers", type=int, default=1, help="processes simulating the datasets (default 1)")
    p.add_argument("--cae-updates", type=int, default=None, help="override the CAE's number of updates")
    p.add_argument("--cae-lr", type=float, default=None, help="override the CAE's Adam rate (default 0.001; the paper's 0.01 collapses)")
    p.add_argument("--mtrnn-updates", type=int, default=None, help="override the MTRNN's number of updates")
    p.add_argument("--closed-loop", type=float, default=None, help="MTRNN training ratio r (default 0.5; 1 = teacher forcing)")
    p.add_argument("--mtrnn-lr", type=float, default=None, help="MTRNN Adam rate (default 0.002)")
    p.add_argument("--mtrnn-paper", action="store_true",
                   help="the paper's MTRNN training exactly: teacher forcing, Adam 0.01, no clipping")
    p.add_argument("--observe", choices=["demonstration", "pass_to_robot"], default=None,
                   help="imitation test: observe through the end of this phase, then generate (default pass_to_robot)")
    p.add_argument("--redo", nargs="+", default=[], metavar="STAGE",
                   help="recompute these stages and those after them (dataset cae features sequences mtrnn evaluation figures)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    viz.add_rerun_argument(p)
    p.set_defaults(func=main)


def _config(args: argparse.Namespace) -> Any:
    from devdraw.viewpoint.learning.experiment import ViewpointConfig

    cfg = ViewpointConfig.quick() if args.quick else ViewpointConfig.full()
    over: dict[str, Any] = {"seed": int(args.seed), "device": args.device, "n_threads": int(args.threads), "workers": int(args.workers)}
    if args.observe is not None:
        over["observe"] = args.observe
    cae = cfg.cae
    if args.cae_updates is not None:
        cae = replace(cae, n_updates=int(args.cae_updates))
    if args.cae_lr is not None:
        cae = replace(cae, lr=float(args.cae_lr))
    mt = cfg.mtrnn
    if args.mtrnn_paper:
        mt = replace(mt, lr=0.01, clip=None, closed_loop=1.0)
    if args.mtrnn_lr is not None:
        mt = replace(mt, lr=float(args.mtrnn_lr))
    if args.mtrnn_updates is not None:
        mt = replace(mt, n_updates=int(args.mtrnn_updates))
    if args.closed_loop is not None:
        mt = replace(mt, closed_loop=float(args.closed_loop))
    return replace(cfg, cae=cae, mtrnn=mt, **over)


def main(args: argparse.Namespace) -> int:
    """Runs the experiment the parsed ``args`` describe; returns the exit code (2 for bad settings)."""
    try:
        return _main(args)
    except DevdrawError as e:
        print(f"devdraw viewpoint: error: {e}", file=sys.stderr)
        return 2


def _main(args: argparse.Namespace) -> int:
    from devdraw.viewpoint.learning.experiment import ViewpointExperiment, format_table

    cfg = _config(args)
    out = args.out or Path("runs") / f"viewpoint-{cfg.profile}"
    exp = ViewpointExperiment(cfg, out, progress=not args.no_progress)
    t0 = time.perf_counter()
    summary = exp.run(redo=list(args.redo))
    wall = time.perf_counter() - t0
    print()
    print(format_table(summary))
    print(f"\nwall time of this invocation {wall:.0f} s; results in {out}/")
    with viz.viewer_from_arg(args.rerun, application_id="devdraw_viewpoint") as viewer:
        if viewer.enabled:
            log_imitations(viewer, out)
    return 0


def log_imitations(viewer: viz.Viewer, run: str | Path, *, n_cycles: int = 4) -> None:
    """Stream a few evaluated cycles of the run folder ``run``: per step the camera image, what the
    CAE makes of the network's generated features (its imagined view, after the observed part),
    and every recorded and generated channel."""
    import json

    from devdraw.viewpoint.learning.cae import CAE
    from devdraw.viewpoint.world.dataset import ViewpointDataset
    from devdraw.viewpoint.world.robot import JOINT_NAMES

    run = Path(run)
    with np.load(run / "states.npz") as f:
        gen, frames = f["generated"], f["frames"]
    with open(run / "evaluation.json", encoding="utf-8") as fh:
        observe = int(json.load(fh)["imitation"]["observe_steps"])
    main_ds = ViewpointDataset.load(run / "dataset")
    held_ds = ViewpointDataset.load(run / "dataset_heldout")
    cae = CAE.load(run / "cae.pt")
    picks = np.linspace(0, len(gen) - 1, n_cycles).round().astype(int)
    names = list(JOINT_NAMES) + [f"feature{j}" for j in range(frames.shape[2] - len(JOINT_NAMES))]
    for i in picks:
        inst = main_ds[int(i)] if i < len(main_ds) else held_ds[int(i) - len(main_ds)]
        tag = f"cycle{i:03d}_{inst.object}_{inst.action}_{inst.position:g}"
        imagined = cae.decode(gen[i, :, len(JOINT_NAMES) :])
        viewer.text(f"{tag}/label", f"{inst.object} {inst.action} at {inst.position:g} deg; generated from step {observe}")
        for t in range(len(frames[i])):
            viewer.set_time("step", t)
            viewer.image(f"{tag}/camera", inst.images[t])
            viewer.image(f"{tag}/imagined", np.clip(np.rint((imagined[t] + 1.0) * 127.5), 0, 255).astype(np.uint8))
            for j, n in enumerate(names):
                viewer.scalar(f"{tag}/recorded/{n}", float(frames[i, t, j]))
                viewer.scalar(f"{tag}/generated/{n}", float(gen[i, t, j]))
