"""``devdraw viewpoint``: paper 2's learning end to end, printing the paper's numbers beside devdraw's;
``devdraw claims``: paper 2's claims judged on finished run folders, groups side by side.

Imports without torch or pymunk (``devdraw --help`` works on a core install); running the command
needs the ``viewpoint`` extra, and says so in one line when it is missing. Bad arguments are
refused at parse time; every other error is reported by :func:`devdraw.cli.main`.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from devdraw import viz
from devdraw.arguments import (
    add_override_arguments,
    apply_override_arguments,
    fraction,
    non_negative_int,
    positive_float,
    worker_count,
)
from devdraw.errors import ConfigError
from devdraw.viewpoint.learning import OBSERVE, RUNTIME_KEYS, STAGES
from devdraw.viewpoint.learning.models import MODELS
from devdraw.viewpoint.learning.settings import PRECISIONS, CAESettings, MTRNNSettings
from devdraw.viewpoint.world.demonstrator import WORLD_NAMES

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.config import ViewpointConfig

_CAE, _MTRNN = CAESettings(), MTRNNSettings()  # the defaults the help names: each written once, in settings.py

__all__ = ["register", "main", "claims_main", "claim_groups", "log_imitations"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``viewpoint`` subcommand."""
    p = subparsers.add_parser(
        "viewpoint",
        help="paper 2: CAE + MTRNN seq2seq imitation across viewpoints, end to end",
        description=(
            "World -> dataset -> CAE (Table 1) -> visual features -> training sequences (Table 2) -> MTRNN "
            "(fast 180, slow 20) -> evaluation (prediction error, imitation of unseen demonstrations, internal "
            "states) -> figures, in one resumable run folder; prints the paper's numbers beside devdraw's. "
            "Needs the viewpoint extra: pip install 'devdraw[viewpoint]'."
        ),
    )
    prof = p.add_mutually_exclusive_group()
    prof.add_argument("--quick", action="store_true", help="small data and few updates: minutes on two cores")
    prof.add_argument(
        "--medium",
        action="store_true",
        help="the paper's cycles and data with a fifth of the updates: about half an hour on two cores",
    )
    prof.add_argument("--full", action="store_true", help="the paper's sizes: about 2 h on two cores, more on a laptop")
    p.add_argument(
        "--out", type=Path, default=None, metavar="DIR", help="run folder (default runs/viewpoint-<profile>)"
    )
    p.add_argument(
        "--device", choices=["cpu", "cuda"], default="cpu", help="where the CAE and a gated --model train (default cpu)"
    )
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--threads", type=worker_count, default=2, help="CPU threads for torch and the MTRNN (default 2)")
    p.add_argument(
        "--workers",
        type=worker_count,
        default=None,
        help="processes simulating the datasets (default: the usable cores; the recordings do not depend on it)",
    )
    p.add_argument("--cae-updates", type=non_negative_int, default=None, help="override the CAE's number of updates")
    p.add_argument(
        "--cae-lr",
        type=positive_float,
        default=None,
        help=f"override the CAE's Adam rate (default {_CAE.optimizer.lr:g}; the paper's 0.01 collapses)",
    )
    p.add_argument(
        "--cae-precision",
        choices=PRECISIONS,
        default=None,
        help=f"the CAE's convolutions (default {_CAE.precision}): float32, auto (bfloat16 where the CPU has AMX or "
        "AVX-512-BF16: about 1.5x faster there), bfloat16",
    )
    p.add_argument(
        "--mtrnn-updates", type=non_negative_int, default=None, help="override the MTRNN's number of updates"
    )
    p.add_argument(
        "--closed-loop",
        type=fraction,
        default=None,
        help=f"MTRNN training ratio r (default {_MTRNN.closed_loop:g}; 1 = teacher forcing, chosen on validation data)",
    )
    p.add_argument(
        "--mtrnn-lr", type=positive_float, default=None, help=f"MTRNN Adam rate (default {_MTRNN.optimizer.lr:g})"
    )
    p.add_argument(
        "--mtrnn-clip",
        type=_clip,
        default=None,
        metavar="NORM|none",
        help=f"MTRNN gradient-norm clipping (default {_MTRNN.optimizer.clip or 'none'}; "
        "none: no clipping, as the paper)",
    )
    p.add_argument(
        "--mtrnn-paper",
        action="store_true",
        help="the paper's MTRNN training exactly: teacher forcing, "
        f"Adam {MTRNNSettings.paper().optimizer.lr:g}, no clipping",
    )
    p.add_argument(
        "--model",
        choices=list(MODELS),
        default=None,
        help="the recurrent network: mtrnn (default, the paper's), or a baseline its section 5 names, on the same "
        "sequences with the same optimiser and evaluation: ctrnn (the MTRNN with one timescale, Rust), lstm or "
        "gru (torch, sized to the MTRNN's weights; several times slower per update on a CPU); or nearest, no "
        "network: the training cycle nearest to the observed frames, generated whole (a prototype recaller)",
    )
    p.add_argument(
        "--shuffled-control",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="also train the control network on demonstrations shuffled between cycles (default: on; "
        "a second MTRNN training, as long as the first)",
    )
    p.add_argument(
        "--observe",
        choices=list(OBSERVE),
        default=None,
        help="the imitation test's main mode: fair (default: head and vision through the passing, the arms "
        "through the demonstration), or every channel through the demonstration or the passing; "
        "every mode is also evaluated",
    )
    p.add_argument(
        "--world",
        choices=list(WORLD_NAMES),
        default=None,
        help="varied (default: a demonstrator who varies between recordings, the canonical hand-over) or "
        "fixed (one demonstration replayed by every recording: the world of the earlier runs)",
    )
    p.add_argument(
        "--reuse",
        type=Path,
        default=None,
        metavar="RUN",
        help="take the dataset, CAE and features from the run folder RUN (its settings before the MTRNN must be "
        "these) instead of computing them",
    )
    p.add_argument(
        "--redo",
        nargs="+",
        default=[],
        metavar="STAGE",
        choices=STAGES,
        help=f"recompute these stages and those after them ({' '.join(STAGES)})",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_override_arguments(p)
    p.add_argument(
        "--estimate",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="first measure and print how long the remaining stages will take (default: with --medium and --full)",
    )
    viz.add_rerun_argument(p)
    p.set_defaults(func=main)

    c = subparsers.add_parser(
        "claims",
        help="paper 2's claims judged on finished viewpoint runs, one column per group of runs",
        description=(
            "Judges paper 2's claims (devdraw.viewpoint.learning.claims, rules fixed in advance) on each GROUP of "
            "finished viewpoint run folders, the runs of a group pooled (its seeds of the same settings), and prints "
            "the verdicts side by side. Reads only the runs' summary.json and config.json; needs no extra."
        ),
    )
    c.add_argument(
        "groups",
        nargs="+",
        metavar="[LABEL=]FOLDER[,FOLDER...]",
        help="a group of runs: run folders, or folders whose run folders (every folder below with a "
        "summary.json and a config.json) are all taken; LABEL names its column (default: the folder names)",
    )
    c.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE.md",
        help="also write the table and each group's verdicts with their numbers here, and FILE.json beside it",
    )
    c.set_defaults(func=claims_main)


def _mtrnn_settings(base: MTRNNSettings, args: argparse.Namespace) -> MTRNNSettings:
    mt = MTRNNSettings.paper(base) if args.mtrnn_paper else base
    if args.mtrnn_lr is not None:
        mt = replace(mt, optimizer=mt.optimizer.with_(lr=args.mtrnn_lr))
    if args.mtrnn_updates is not None:
        mt = replace(mt, n_updates=args.mtrnn_updates)
    if args.closed_loop is not None:
        mt = replace(mt, closed_loop=args.closed_loop)
    if args.mtrnn_clip is not None:
        mt = replace(mt, optimizer=mt.optimizer.with_(clip=None if args.mtrnn_clip == "none" else args.mtrnn_clip))
    return mt


def _clip(text: str) -> float | str:
    """``--mtrnn-clip``: a number > 0, or "none" (no clipping)."""
    if text.strip().lower() == "none":
        return "none"
    try:
        return positive_float(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected a number > 0 or none, got {text!r}") from None


def config_from_args(args: argparse.Namespace) -> ViewpointConfig:
    """The :class:`~devdraw.viewpoint.learning.config.ViewpointConfig` the parsed ``args`` describe."""
    from devdraw.viewpoint.learning.config import ViewpointConfig  # the world: the viewpoint extra

    if not (args.quick or args.medium or args.full):
        raise ConfigError(
            "choose a profile: --quick (a smoke test, a few minutes), --medium (the paper's data with a fifth "
            "of the updates, about an hour) or --full (the paper's, about 2 h on two cores)"
        )
    cfg = ViewpointConfig.quick() if args.quick else ViewpointConfig.medium() if args.medium else ViewpointConfig.full()
    over: dict[str, Any] = {"seed": args.seed, "device": args.device, "n_threads": args.threads}
    if args.workers is not None:
        over["workers"] = args.workers
    else:
        from devdraw.viewpoint.world.dataset import default_workers

        over["workers"] = default_workers(cfg.n_cycles[0])
    if args.observe is not None:
        over["observe"] = args.observe
    if args.world is not None:
        from devdraw.viewpoint.world.cycle_config import CycleConfig

        over["cycle"] = CycleConfig.of_world(args.world, phase_steps=cfg.cycle.phase_steps)
    if args.shuffled_control is not None:
        over["shuffled_control"] = args.shuffled_control
    if args.model is not None:
        over["model"] = args.model
    cae = cfg.cae
    if args.cae_updates is not None:
        cae = replace(cae, n_updates=args.cae_updates)
    if args.cae_lr is not None:
        cae = replace(cae, optimizer=cae.optimizer.with_(lr=args.cae_lr))
    if args.cae_precision is not None:
        cae = replace(cae, precision=args.cae_precision)
    return apply_override_arguments(replace(cfg, cae=cae, mtrnn=_mtrnn_settings(cfg.mtrnn, args), **over), args)


def main(args: argparse.Namespace) -> int:
    """Runs the experiment the parsed ``args`` describe and prints its table; returns 0."""
    from devdraw.viewpoint.learning.experiment import ViewpointExperiment
    from devdraw.viewpoint.learning.report import format_table

    cfg = config_from_args(args)
    out = args.out or Path("runs") / f"viewpoint-{cfg.profile}"
    if args.reuse is not None and not (args.reuse / "config.json").exists():
        raise ConfigError(f"--reuse {args.reuse}: not the folder of a viewpoint run (no config.json)")
    exp = ViewpointExperiment(cfg, out, progress=not args.no_progress, upstream=args.reuse)
    t0 = time.perf_counter()
    estimate = cfg.profile in ("medium", "full") if args.estimate is None else args.estimate
    summary = exp.run(redo=list(args.redo), estimate=estimate)
    wall = time.perf_counter() - t0
    print()
    print(format_table(summary))
    print(f"\nwall time of this invocation {wall:.0f} s; results in {out}/")
    with viz.viewer_from_arg(args.rerun, application_id="devdraw_viewpoint", host=args.rerun_host) as viewer:
        if viewer.enabled:
            log_imitations(viewer, out)
    return 0


def _run_folders(folder: Path) -> list[Path]:
    """``folder`` itself if it is a finished viewpoint run (summary.json and config.json), else every
    such folder below it, sorted; a :class:`~devdraw.ConfigError` when there is none."""
    if not folder.is_dir():
        raise ConfigError(f"{folder}: no such folder")
    if (folder / "summary.json").is_file() and (folder / "config.json").is_file():
        return [folder]
    runs = sorted(p.parent for p in folder.rglob("summary.json") if (p.parent / "config.json").is_file())
    if not runs:
        raise ConfigError(f"{folder}: no finished viewpoint run in it (a folder with summary.json and config.json)")
    return runs


def claim_groups(specs: list[str]) -> dict[str, list[Path]]:
    """``[LABEL=]FOLDER[,FOLDER...]`` arguments as {label: run folders}, in the order given; labels
    must differ."""
    groups: dict[str, list[Path]] = {}
    for spec in specs:
        label, eq, rest = spec.partition("=")
        if not eq:
            label, rest = "", spec
        folders = [Path(f) for f in rest.split(",") if f]
        if not folders:
            raise ConfigError(f"{spec!r}: no folder given")
        label = label.strip() or ", ".join(f.name or str(f) for f in folders)
        if label in groups:
            raise ConfigError(f"two groups are labelled {label!r}")
        runs = [r for f in folders for r in _run_folders(f)]
        if len(set(runs)) != len(runs):
            raise ConfigError(f"{label}: a run folder is named twice")
        _same_settings(label, runs)
        groups[label] = runs
    return groups


_PER_RUN = frozenset({"seed", *RUNTIME_KEYS})
"""Settings the runs of one group may differ in: the seed, and what does not change a run's numbers."""


def _settings_of(run: Path) -> dict[str, Any]:
    """What ``run`` ran with, as a run folder compares itself to a config
    (:meth:`~devdraw.viewpoint.learning.config.ViewpointConfig.runtime_free` of its decoded
    ``config.json``: an older file's layout upgraded, a key it lacks at its meaning then); the
    config is plain data, so this needs no extra."""
    from devdraw.io import jsonable, read_json
    from devdraw.viewpoint.learning.config import ViewpointConfig

    return jsonable(ViewpointConfig.from_dict(read_json(run / "config.json")).runtime_free())


def _same_settings(label: str, runs: list[Path]) -> None:
    """A :class:`~devdraw.ConfigError` unless every run of a group has the first run's settings,
    apart from :data:`_PER_RUN`: a group pools the seeds of one setting, never two settings."""
    first = _settings_of(runs[0])
    for r in runs[1:]:
        other = _settings_of(r)
        differ = sorted(k for k in (set(first) | set(other)) - _PER_RUN if first.get(k) != other.get(k))
        if differ:
            raise ConfigError(
                f"{label}: {r} differs from {runs[0]} in {', '.join(differ)}; give each setting its own group"
            )


def claims_main(args: argparse.Namespace) -> int:
    """Judges the claims on each group of ``args.groups``, prints the verdict matrix (and writes
    it with every group's numbers to ``args.out``); returns 0."""
    from devdraw.io import read_json, write_json, write_text
    from devdraw.viewpoint.learning.claims import claims_markdown, judge, verdict_matrix
    from devdraw.viewpoint.learning.report import Summary

    groups = claim_groups(list(args.groups))
    verdicts = {}
    for label, runs in groups.items():
        try:
            verdicts[label] = judge([Summary.from_dict(read_json(r / "summary.json")) for r in runs])
        except (KeyError, TypeError) as e:
            raise ConfigError(f"{label}: a summary.json there is not a viewpoint run's ({e})") from None
    matrix = verdict_matrix(verdicts)
    print(matrix, end="")
    if args.out is not None:
        parts = [
            "# Paper 2's claims",
            "",
            "Judged by `devdraw claims` (`devdraw.viewpoint.learning.claims`) on these runs:",
            "",
        ]
        parts += [f"- **{label}**: " + ", ".join(f"`{r}`" for r in runs) for label, runs in groups.items()]
        parts += ["", matrix] + [claims_markdown(v, title=label) for label, v in verdicts.items()]
        write_text(args.out, "\n".join(parts))
        write_json(
            args.out.with_suffix(".json"),
            {
                label: {"runs": [str(r) for r in groups[label]], "verdicts": [v.to_dict() for v in vs]}
                for label, vs in verdicts.items()
            },
        )
        print(f"\nwritten to {args.out} and {args.out.with_suffix('.json')}")
    return 0


def log_imitations(viewer: viz.Viewer, run: str | Path, *, n_cycles: int = 4) -> None:
    """Stream a few evaluated cycles of the run folder ``run``: per step the camera image, what the
    CAE makes of the network's generated features (its imagined view, after the observed part),
    and every recorded and generated channel."""
    from devdraw.io import read_json
    from devdraw.viewpoint.learning.cae import CAE
    from devdraw.viewpoint.learning.results import Evaluation
    from devdraw.viewpoint.world.dataset import ViewpointDataset
    from devdraw.viewpoint.world.robot import JOINT_NAMES

    run = Path(run)
    with np.load(run / "states.npz") as f:
        gen, frames = f["generated"], f["frames"]
    observe = Evaluation.from_dict(read_json(run / "evaluation.json")).imitation.observe_steps
    main_ds = ViewpointDataset.load(run / "dataset")
    held_ds = ViewpointDataset.load(run / "dataset_heldout")
    cae = CAE.load(run / "cae.pt")
    picks = np.linspace(0, len(gen) - 1, n_cycles).round().astype(int)
    names = list(JOINT_NAMES) + [f"feature{j}" for j in range(frames.shape[2] - len(JOINT_NAMES))]
    for i in picks:
        inst = main_ds[int(i)] if i < len(main_ds) else held_ds[int(i) - len(main_ds)]
        tag = f"cycle{i:03d}_{inst.object}_{inst.action}_{inst.position:g}"
        imagined = cae.decode(gen[i, :, len(JOINT_NAMES) :])
        viewer.text(
            f"{tag}/label", f"{inst.object} {inst.action} at {inst.position:g} deg; generated from step {observe}"
        )
        for t in range(len(frames[i])):
            viewer.set_time("step", t)
            viewer.image(f"{tag}/camera", inst.images[t])
            viewer.image(f"{tag}/imagined", np.clip(np.rint((imagined[t] + 1.0) * 127.5), 0, 255).astype(np.uint8))
            for j, n in enumerate(names):
                viewer.scalar(f"{tag}/recorded/{n}", float(frames[i, t, j]))
                viewer.scalar(f"{tag}/generated/{n}", float(gen[i, t, j]))
