"""``devdraw world`` (play one imitative interaction cycle) and ``devdraw dataset`` (build paper 2's
100-instance dataset).

Arguments are checked as they are parsed; errors later on (an existing ``--out``, a missing
pymunk) are :class:`~devdraw.DevdrawError` s that :func:`devdraw.cli.main` reports in one line.
This module imports neither pymunk nor the simulation until a command runs, so that
``devdraw --help`` works without the ``viewpoint`` extra.
"""

from __future__ import annotations

import argparse
import shutil
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from devdraw import nao, viz
from devdraw.arguments import non_negative_int, positive_int, worker_count
from devdraw.errors import ConfigError
from devdraw.viewpoint.world import robot
from devdraw.viewpoint.world.demonstrator import WORLD_NAMES
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.stream import log_cycle
from devdraw.viewpoint.world.tasks import ACTIONS, PHASES, TRAINED_POSITIONS, parse_position

__all__ = ["register", "log_cycle"]


def _check_sheet(sheet: str | None) -> None:
    """Makes the folder of ``--sheet`` now, before any simulation, so that a path that cannot be
    written fails first; a :class:`ConfigError` when it names a folder."""
    if sheet:
        path = Path(sheet)
        if path.is_dir():
            raise ConfigError(f"--sheet {path} is a folder; expected the name of a PNG file")
        path.parent.mkdir(parents=True, exist_ok=True)


def _world(args: argparse.Namespace) -> int:
    from devdraw.viewpoint.world.physics import CycleConfig, simulate_cycle  # needs pymunk

    _check_sheet(args.sheet)
    config = CycleConfig.of_world(args.world, camera=args.camera)
    config = config.quick_of() if args.quick else config
    started = time.perf_counter()
    cycle = simulate_cycle(
        args.object, args.action, args.position, recording=args.recording, seed=args.seed, config=config
    )
    elapsed = time.perf_counter() - started
    print(
        f"{cycle.object} {cycle.action} at {cycle.position:g} degrees: {len(cycle)} steps in {elapsed:.2f} s "
        f"({1000 * elapsed / len(cycle):.1f} ms a step with its image)"
    )
    for i, name in enumerate(PHASES):
        sel = cycle.phases == i
        p = cycle.object_positions[sel]
        travel = p.max(axis=0) - p.min(axis=0)
        off = np.abs(cycle.object_pixels[sel] - [0.5 * nao.CAMERA_RESOLUTION[0], 0.5 * nao.CAMERA_RESOLUTION[1]])
        print(
            f"  {name:14s} toy moves {travel[0] * 100:5.1f} x {travel[1] * 100:5.1f} x {travel[2] * 100:5.1f} cm; "
            f"centroid off centre by {off.mean():4.1f} px on average"
        )
    with viz.viewer_from_arg(args.rerun, application_id="devdraw_world", host=args.rerun_host) as viewer:
        log_cycle(viewer, cycle)
        if viewer.mode == "serve":
            print("serving the recording; press Ctrl-C to stop", flush=True)
            try:
                while True:
                    time.sleep(1.0)
            except KeyboardInterrupt:
                pass
    if args.sheet:
        from devdraw.viewpoint.world.figures import contact_sheet

        out = contact_sheet(
            args.sheet, object=cycle.object, action=cycle.action, position=cycle.position, seed=args.seed, config=config
        )
        print(f"contact sheet: {out}")
    return 0


def _dataset(args: argparse.Namespace) -> int:
    from devdraw.viewpoint.world.dataset import build_dataset, default_workers  # needs pymunk
    from devdraw.viewpoint.world.physics import CycleConfig

    _check_sheet(args.sheet)
    n_tasks = len(args.objects) * len(args.actions) * len(args.positions) * args.recordings
    workers = args.workers if args.workers is not None else default_workers(n_tasks)
    if args.format != "devdraw":
        if Path(args.out).exists() and not args.overwrite:
            raise ConfigError(f"{args.out} exists (--overwrite replaces it)")
        if args.test_recordings >= args.recordings:
            raise ConfigError(f"--test-recordings {args.test_recordings} leaves none of {args.recordings} to train on")
    # Other formats are exported from devdraw's own folder, built beside the target and removed.
    source = args.out if args.format == "devdraw" else Path(args.out).with_name(f".{Path(args.out).name}.source")
    started = time.perf_counter()
    ds = build_dataset(
        source,
        seed=args.seed,
        recordings=args.recordings,
        positions=args.positions,
        objects=args.objects,
        actions=args.actions,
        workers=workers,
        config=CycleConfig.of_world(args.world).quick_of() if args.quick else CycleConfig.of_world(args.world),
        overwrite=args.overwrite or args.format != "devdraw",
        progress=not args.no_progress,
    )
    elapsed = time.perf_counter() - started
    frames = len(ds) * len(ds.phases)
    size = ds.nbytes_on_disk()
    print(
        f"{len(ds)} instances x {len(ds.phases)} steps = {frames} frames in {elapsed:.1f} s "
        f"({1000 * elapsed / frames:.2f} ms a frame, {workers} worker(s)); {size / 1e9:.2f} GB at {ds.path}"
    )
    if args.format != "devdraw":
        from devdraw.viewpoint.world.export import export_dataset

        try:
            written = export_dataset(
                ds, args.out, args.format, test_recordings=args.test_recordings, overwrite=args.overwrite
            )
        finally:
            shutil.rmtree(source, ignore_errors=True)
        n_test = len(ds.labels) // args.recordings * args.test_recordings
        print(f"{args.format}: {len(ds) - n_test} train + {n_test} test recordings at {written}")
    if args.sheet:
        from devdraw.viewpoint.world.figures import contact_sheet

        print(f"contact sheet: {contact_sheet(args.sheet, seed=args.seed, config=ds.config)}")
    return 0


def _key(text: str) -> str:
    """A name as the world spells it: lower case, ``-`` for ``_`` (``Watering_Can`` is ``watering-can``)."""
    return text.strip().lower().replace("_", "-")


def _position(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"positional relation must be a number of degrees, got {text!r}") from None
    try:
        return parse_position(value)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _unique(values: tuple[str, ...] | tuple[float, ...], text: str) -> None:
    if not values:
        raise argparse.ArgumentTypeError(f"expected a comma-separated list, got {text!r}")
    if len(set(values)) != len(values):
        raise argparse.ArgumentTypeError(f"{text!r} names a value twice")


def _positions(text: str) -> tuple[float, ...]:
    values = tuple(_position(x) for x in text.split(",") if x.strip())
    _unique(values, text)
    return values


def _names(options: tuple[str, ...]) -> Callable[[str], tuple[str, ...]]:
    """The type of a comma-separated list of ``options``."""

    def parse(text: str) -> tuple[str, ...]:
        values = tuple(_key(x) for x in text.split(",") if x.strip())
        for v in values:
            if v not in options:
                raise argparse.ArgumentTypeError(f"invalid choice {v!r} (choose from {', '.join(options)})")
        _unique(values, text)
        return values

    parse.__name__ = "list"  # argparse names the type in its messages
    return parse


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``world`` and ``dataset`` subcommands."""
    p = subparsers.add_parser(
        "world",
        help="play one imitative interaction cycle of paper 2's world",
        description="Simulate one cycle (demonstration, passing, imitation, passing back) "
        "and stream the camera image, joints and a 3-D view to rerun.",
    )
    p.add_argument("--object", type=_key, choices=OBJECTS, default="chick", help="the toy (default chick)")
    p.add_argument("--action", type=_key, choices=ACTIONS, default="move-up", help="the action (default move-up)")
    p.add_argument(
        "--position",
        type=_position,
        default=180.0,
        metavar="DEG",
        help="positional relation in degrees, [0, 360) (180 = face to face)",
    )
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument(
        "--recording", type=non_negative_int, default=0, help="which recording (each draws its own arm noise)"
    )
    p.add_argument(
        "--camera", choices=robot.CAMERAS, default="bottom", help="head camera (the paper used the mouth one)"
    )
    p.add_argument("--quick", action="store_true", help="a 110-step cycle instead of 440")
    p.add_argument(
        "--world",
        choices=list(WORLD_NAMES),
        default="varied",
        help="varied (default: the demonstrator varies between recordings) or fixed (one demonstration replayed)",
    )
    p.add_argument("--sheet", metavar="PNG", help="also write a contact sheet")
    viz.add_rerun_argument(p)
    p.set_defaults(func=_world)

    d = subparsers.add_parser(
        "dataset",
        help="build paper 2's dataset (20 combinations x 5 recordings)",
        description="Simulate every object x action x positional relation, several recordings "
        "each, and save them (images, joints, labels) in a folder. The content "
        "depends on the seed, not on the number of workers.",
    )
    d.add_argument("--out", required=True, metavar="PATH", help="dataset folder to create (a file with --format hdf5)")
    d.add_argument("--seed", type=non_negative_int, default=0)
    d.add_argument("--recordings", type=positive_int, default=5, help="recordings of each combination (default 5)")
    d.add_argument(
        "--positions",
        type=_positions,
        default=TRAINED_POSITIONS,
        metavar="DEG,DEG,...",
        help="positional relations (default 120,150,180,210,240)",
    )
    d.add_argument(
        "--objects", type=_names(OBJECTS), default=OBJECTS, metavar="NAME,...", help="default: chick,watering-can"
    )
    d.add_argument(
        "--actions", type=_names(ACTIONS), default=ACTIONS, metavar="NAME,...", help="default: move-side,move-up"
    )
    d.add_argument(
        "--workers",
        type=worker_count,
        default=None,
        help="processes simulating in parallel (default: the usable cores, at most one per recording)",
    )
    d.add_argument("--quick", action="store_true", help="110-step cycles (for tests)")
    d.add_argument(
        "--world",
        choices=list(WORLD_NAMES),
        default="varied",
        help="varied (default: the demonstrator varies between recordings) or fixed (one demonstration replayed)",
    )
    d.add_argument(
        "--format",
        choices=["devdraw", "eipl", "hdf5"],
        default="devdraw",
        help="devdraw (default: a folder with a manifest), eipl (eipl's layout: train/ and test/ folders of .npy "
        "and joint_bounds.npy) or hdf5 (one file; needs h5py)",
    )
    d.add_argument(
        "--test-recordings",
        type=non_negative_int,
        default=1,
        metavar="K",
        help="eipl and hdf5: the last K recordings of each combination form the test split (default 1)",
    )
    d.add_argument("--overwrite", action="store_true", help="replace an existing dataset at DIR")
    d.add_argument("--no-progress", action="store_true", help="no progress bar")
    d.add_argument("--sheet", metavar="PNG", help="also write a contact sheet")
    d.set_defaults(func=_dataset)
