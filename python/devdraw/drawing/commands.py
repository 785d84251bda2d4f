"""The ``devdraw drawing`` subcommand: paper 1 end to end, printing Table II."""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from devdraw.errors import ConfigError, DevdrawError
from devdraw.viz import add_rerun_argument, viewer_from_arg

__all__ = ["register", "main"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Adds ``drawing`` to the ``devdraw`` command."""
    p = subparsers.add_parser(
        "drawing",
        help="paper 1: a NAO learns to draw by body babbling and incremental imitation",
        description=(
            "Paper 1 end to end: body babbling, MTRNN self-model, incremental imitation of circle, "
            "triangle and square (clockwise and anticlockwise), figures and Table II (roundness of "
            "the drawn circles per arm), in one run folder."
        ),
    )
    p.add_argument("--arm", choices=["right", "left", "both"], default="both", help="which arm(s) draw (default both)")
    p.add_argument("--seeds", type=int, default=5, help="seeds per arm (default 5)")
    p.add_argument("--rounds", type=int, default=None, help="imitation rounds (default 3; 2 with --quick)")
    p.add_argument("--quick", action="store_true", help="a small configuration that finishes in seconds (for tests)")
    p.add_argument("--out", type=Path, default=None, help="run folder (default runs/drawing-<time>)")
    add_rerun_argument(p)
    p.add_argument("--processes", type=int, default=2, help="runs in parallel (default 2)")
    p.add_argument("--ablation", action="store_true",
                   help="also run the embodiment ablations (motor roughness, babbling range and distribution, start point)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=main)


def _config(args: argparse.Namespace) -> Any:
    from devdraw.drawing.experiment import DrawingConfig

    base = DrawingConfig.quick() if args.quick else DrawingConfig()
    if args.rounds is not None:
        if args.rounds < 1:
            raise ConfigError(f"--rounds must be ≥ 1, got {args.rounds}")
        base = replace(base, rounds=int(args.rounds))
    return base


def main(args: argparse.Namespace) -> int:
    """Runs the experiment the parsed ``args`` describe; returns the exit code (2 for bad settings)."""
    try:
        return _main(args)
    except DevdrawError as e:
        print(f"devdraw drawing: error: {e}", file=sys.stderr)
        return 2


def _main(args: argparse.Namespace) -> int:
    from devdraw.drawing.experiment import ABLATIONS, format_table2, run_drawing, write_ablation

    if args.seeds < 1:
        raise ConfigError(f"--seeds must be ≥ 1, got {args.seeds}")
    arms = ["right", "left"] if args.arm == "both" else [args.arm]
    base = _config(args)
    out = args.out or Path("runs") / time.strftime("drawing-%Y%m%d-%H%M%S")
    viewer = None
    if tuple(args.rerun)[0] != "off":
        viewer = viewer_from_arg(args.rerun, application_id="devdraw-drawing")
    try:
        replayed: set[str] = set()

        def log(r: Any) -> None:
            from devdraw.drawing.replay import log_run

            # Replay the babbling frame by frame for the first finished run of each arm only.
            log_run(viewer, r, live_babbling=r.arm not in replayed)
            replayed.add(r.arm)

        t0 = time.perf_counter()
        results, summary = run_drawing(arms=arms, seeds=args.seeds, base=base, out=out, processes=args.processes,
                                       progress=not args.no_progress, on_result=None if viewer is None else log,
                                       figures=not args.no_figures)
        wall = time.perf_counter() - t0
        if viewer is not None:
            from devdraw.drawing.replay import log_summary

            log_summary(viewer, results)
        print()
        print(format_table2(summary["table2"], title="Table II — roundness of drawn circles, final round (mean ± sd over seeds)"))
        print(format_table2(summary["table2_round0"], title="… and in round 0, before any retraining"))
        print(f"\n{len(results)} runs ({', '.join(arms)} arm × {args.seeds} seeds, {base.rounds} rounds) in {wall:.1f} s; "
              f"results in {out}/")
        if args.ablation:
            table = write_ablation(ABLATIONS, arms=arms, seeds=args.seeds, base=base, out=out / "ablation",
                                   processes=args.processes, progress=not args.no_progress)
            print("\nAblations (final round):")
            print(table)
    finally:
        if viewer is not None:
            viewer.close()
    return 0


if __name__ == "__main__":  # pragma: no cover
    ns = argparse.ArgumentParser()
    register(ns.add_subparsers())
    a = ns.parse_args(["drawing", *sys.argv[1:]])
    raise SystemExit(a.func(a))
