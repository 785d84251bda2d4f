"""The ``devdraw drawing`` subcommand: paper 1 end to end, printing Table II.

Arguments are checked when they are parsed; a :class:`~devdraw.DevdrawError` raised while running
is reported by :func:`devdraw.cli.main` as one line.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from devdraw.arguments import add_override_arguments, apply_override_arguments, bounded_int, positive_int, worker_count
from devdraw.drawing.ablation import ABLATIONS, write_ablation
from devdraw.drawing.config import OPTIMIZER_METHODS, SELF_MODELS, DrawingConfig
from devdraw.drawing.replay import log_layout, log_run, log_summary
from devdraw.drawing.report import format_table2, table2
from devdraw.drawing.results import RunResult
from devdraw.drawing.runs import run_drawing
from devdraw.errors import ConfigError
from devdraw.pool import default_workers
from devdraw.viz import Viewer, add_rerun_argument, viewer_from_arg

__all__ = ["register", "main"]

MAX_SEEDS = 10_000
"""The most seeds per arm ``--seeds`` takes (each is a whole run)."""


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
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
    p.add_argument("--seeds", type=bounded_int(1, MAX_SEEDS), default=5, help="seeds per arm (default 5)")
    p.add_argument(
        "--rounds",
        type=positive_int,
        default=None,
        help=f"imitation rounds (default {DrawingConfig().rounds}; {DrawingConfig.quick().rounds} with --quick)",
    )
    p.add_argument(
        "--optimizer",
        choices=list(OPTIMIZER_METHODS),
        default="adam",
        help="training, recognition and retraining by Adam (default) or by paper 1's plain gradient descent (sgd)",
    )
    p.add_argument(
        "--self-model",
        choices=list(SELF_MODELS),
        default="paper",
        help="paper: paper 1's {} fast units, {:,} training updates, {:,} recognition iterations (default); "
        "large: {}, {:,} and {:,} (drawings closer to the shown shapes, about 5x the time)".format(
            *_self_model_sizes("paper"), *_self_model_sizes("large")
        ),
    )
    p.add_argument(
        "--paper",
        action="store_true",
        help="paper 1's own condition: recognition from the pen only, no command lead, gradient descent "
        "(the default deviates in these three, each justified in docs/deviations.md)",
    )
    p.add_argument("--quick", action="store_true", help="a small configuration that finishes in seconds (for tests)")
    p.add_argument("--out", type=Path, default=None, help="run folder (default runs/drawing-<time>)")
    add_rerun_argument(p)
    p.add_argument(
        "--processes",
        type=worker_count,
        default=default_workers(),
        help=f"runs in parallel (default: the usable cores, {default_workers()} here)",
    )
    p.add_argument(
        "--ablation",
        action="store_true",
        help="also run the ablations: embodiment (motor roughness, babbling range and distribution, start point) and "
        "the self-model's budget (fast units, training, babbling, recognition, retraining; these cost up to 3x a run)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_override_arguments(p)
    p.set_defaults(func=main)


def _self_model_sizes(size: str) -> tuple[int, int, int]:
    """The fast units, training updates and recognition iterations of the self-model ``size``."""
    c = DrawingConfig().with_self_model(size)
    return c.network.n_fast, c.train_updates, c.recognition.n_iterations


def _config(args: argparse.Namespace) -> DrawingConfig:
    base = DrawingConfig.quick() if args.quick else DrawingConfig()
    if args.self_model != "paper":
        if args.quick:
            raise ConfigError("--quick has its own small self-model; it does not combine with --self-model")
        base = base.with_self_model(args.self_model)
    if args.paper:
        if args.optimizer != "adam":
            raise ConfigError("--paper sets paper 1's gradient descent itself; it does not combine with --optimizer")
        base = base.paper_condition()
    elif args.optimizer != "adam":
        base = base.with_optimizer(args.optimizer)
    base = base if args.rounds is None else replace(base, rounds=args.rounds)
    cfg = apply_override_arguments(base, args)
    cfg.validate()
    return cfg


def _replayer(viewer: Viewer) -> Callable[[RunResult], None]:
    """Logs each finished run to ``viewer``, replaying babbling frame by frame for the first
    finished run of each arm only."""
    replayed: set[str] = set()

    def log(r: RunResult) -> None:
        log_run(viewer, r, live_babbling=r.arm not in replayed)
        replayed.add(r.arm)

    return log


def main(args: argparse.Namespace) -> int:
    """Runs the experiment the parsed ``args`` describe; returns the exit code."""
    arms = ["right", "left"] if args.arm == "both" else [args.arm]
    base = _config(args)
    out: Path = args.out or Path("runs") / time.strftime("drawing-%Y%m%d-%H%M%S")
    viewer = viewer_from_arg(args.rerun, application_id="devdraw-drawing", host=args.rerun_host)
    log_layout(viewer, arms)
    try:
        t0 = time.perf_counter()
        results, _ = run_drawing(
            arms=arms,
            seeds=args.seeds,
            base=base,
            out=out,
            processes=args.processes,
            progress=not args.no_progress,
            on_result=_replayer(viewer) if viewer.enabled else None,
            figures=not args.no_figures,
        )
        wall = time.perf_counter() - t0
        log_summary(viewer, results)
        print()
        print(
            format_table2(
                table2(results), title="Table II — roundness of drawn circles, final round (mean ± sd over seeds)"
            )
        )
        print(format_table2(table2(results, round_index=0), title="… and in round 0, before any retraining"))
        print(
            f"\n{len(results)} runs ({', '.join(arms)} arm × {args.seeds} seeds, {base.rounds} rounds) "
            f"in {wall:.1f} s; results in {out}/"
        )
        if args.ablation:
            text = write_ablation(
                ABLATIONS,
                arms=arms,
                seeds=args.seeds,
                base=base,
                out=out / "ablation",
                processes=args.processes,
                progress=not args.no_progress,
            )
            print("\nAblations (final round):")
            print(text)
    finally:
        viewer.close()
    return 0
