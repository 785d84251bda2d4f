"""``devdraw sweep SPEC``: every run of a TOML spec on a local process pool or on Ray, resumable,
aggregated into one table with intervals (see :mod:`devdraw.sweep`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from devdraw.arguments import worker_count
from devdraw.sweep.backends import BACKENDS, make_backend
from devdraw.sweep.spec import cell_key, load_spec

__all__ = ["register", "main"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds ``sweep`` to the ``devdraw`` command."""
    p = subparsers.add_parser(
        "sweep",
        help="many runs of either paper from a TOML spec (seeds x grid x variants), on a process pool or Ray",
        description=(
            "Expands SPEC (a TOML file: experiment, profile, seeds, grid, variants, metrics, resources; see "
            "examples/*.toml) into runs, runs those without a finished result (each in its own folder, exactly what "
            "the single-run command does), and writes the aggregated table (sweep.csv, sweep.json, summary.md, plots) "
            "with mean, sd and 95%% intervals per cell. Kill it at any point and run the same command: it goes on."
        ),
    )
    p.add_argument("spec", type=Path, help="the sweep spec (TOML)")
    p.add_argument(
        "--out", type=Path, default=None, metavar="DIR", help="sweep folder (default runs/sweep-<spec name>)"
    )
    p.add_argument(
        "--backend",
        choices=list(BACKENDS),
        default="ray",
        help="ray (default: a local Ray instance, or the cluster at --address; needs pip install 'devdraw[ray]') "
        "or local (a process pool on this machine)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="join this Ray cluster ('auto', 'host:6379' or 'ray://host:10001') instead of starting a local instance",
    )
    p.add_argument(
        "--storage",
        type=Path,
        default=None,
        metavar="PATH",
        help="where the runs' own folders go (default DIR/runs); on a cluster a path every node shares",
    )
    p.add_argument(
        "--processes",
        type=worker_count,
        default=None,
        help="local: runs at once (default: usable cores / resources.cpus); ray: CPUs of the local instance",
    )
    p.add_argument(
        "--redo",
        nargs="+",
        default=[],
        metavar="STAGE",
        help="viewpoint only: every run recomputes these stages and those after them, finished runs included "
        "(e.g. --redo evaluation: evaluate again with the current code, keeping the trained networks)",
    )
    p.add_argument(
        "--refresh",
        action="store_true",
        help="viewpoint only: run the finished runs too, computing only the stages they lack (one added since, "
        "e.g. the shuffled-demonstration control, and those after it); nothing they finished is redone",
    )
    p.add_argument(
        "--report",
        action="store_true",
        help="run nothing: write the table of the runs finished so far (safe beside a running sweep)",
    )
    p.add_argument("--dry-run", action="store_true", help="list the runs and cells, run nothing")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    """Runs the sweep the parsed ``args`` describe; returns 0, or 1 when a run failed."""
    from devdraw.sweep.experiments import experiment
    from devdraw.sweep.runner import run_sweep

    spec = load_spec(args.spec)
    out: Path = args.out or Path("runs") / f"sweep-{spec.name}"
    if args.dry_run:
        runs = spec.runs()
        exp = experiment(spec.experiment)
        configs = [exp.config(spec, r) for r in runs]
        cells = list(dict.fromkeys(cell_key(r.cell) for r in runs))
        print(
            f"{spec.name}: {len(runs)} runs of {spec.experiment} (profile {spec.profile}), {len(cells)} cells x "
            f"{len(spec.seeds)} seeds; each asks for {spec.resources.cpus} CPU(s), {spec.resources.gpus:g} GPU(s)"
        )
        if exp.upstream_key is not None:
            groups = len({exp.upstream_key(c) for c in configs})
            print(
                f"  the first stages (dataset, CAE, features) are computed {groups} time(s) "
                "and shared by the runs of each group"
            )
        for c in cells:
            print(f"  {c}")
        return 0
    backend = make_backend(
        "local" if args.report else args.backend,
        address=None if args.report else args.address,
        processes=args.processes,
    )
    try:
        outcome = run_sweep(
            spec,
            out,
            backend=backend,
            storage=args.storage,
            progress=not args.no_progress,
            redo=tuple(args.redo),
            refresh=args.refresh,
            report_only=args.report,
        )
    finally:
        backend.close()
    print()
    print((out / "summary.md").read_text(encoding="utf-8"))
    print(
        f"{outcome.finished} runs finished now, {outcome.skipped} before, {len(outcome.failed)} failed; "
        f"{outcome.wall_time_s:.0f} s; results in {out}/"
    )
    return 1 if outcome.failed else 0
