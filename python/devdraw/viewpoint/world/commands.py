"""``devdraw world`` (play one imitative interaction cycle) and ``devdraw dataset`` (build paper 2's
100-instance dataset)."""

from __future__ import annotations

import argparse
import time

import numpy as np

from devdraw import nao, viz
from devdraw.viewpoint.world import robot
from devdraw.viewpoint.world.render import Box, Capsule, Cylinder, Disk, Ellipsoid, Primitive
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import ACTIONS, PHASES, TRAINED_POSITIONS, parse_position
from devdraw.viewpoint.world.physics import Cycle, CycleConfig, simulate_cycle

__all__ = ["register", "log_cycle"]

# rerun's pinhole looks along +z with x right and y down; the NAO camera frame is forward, left, up
_FLU_TO_RDF = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def _log_primitives(viewer: viz.Viewer, path: str, prims: list[Primitive]) -> None:
    groups: dict[type, list[Primitive]] = {}
    for p in prims:
        groups.setdefault(type(p), []).append(p)
    for kind, ps in groups.items():
        colors = np.array([p.color for p in ps])
        if kind is Ellipsoid:
            viewer.ellipsoids3d(f"{path}/ellipsoids", centers=np.array([p.center for p in ps]),
                                half_sizes=np.array([p.half_sizes for p in ps]),
                                rotations=np.array([p.rotation for p in ps]), colors=colors)
        elif kind is Box:
            viewer.boxes3d(f"{path}/boxes", centers=np.array([p.center for p in ps]),
                           half_sizes=np.array([p.half_sizes for p in ps]),
                           rotations=np.array([p.rotation for p in ps]), colors=colors)
        elif kind is Capsule:
            viewer.capsules3d(f"{path}/capsules", starts=np.array([p.a for p in ps]), ends=np.array([p.b for p in ps]),
                              radii=np.array([p.radius for p in ps]), colors=colors)
        elif kind is Cylinder:
            viewer.cylinders3d(f"{path}/cylinders", starts=np.array([p.a for p in ps]), ends=np.array([p.b for p in ps]),
                               radii=np.array([p.radius for p in ps]), colors=colors)
        elif kind is Disk:
            c = np.array([p.center for p in ps])
            viewer.cylinders3d(f"{path}/discs", starts=c - [0.0, 0.0, 0.02], ends=c,
                               radii=np.array([p.radius for p in ps]), colors=colors)


def log_cycle(viewer: viz.Viewer, cycle: Cycle) -> None:
    """Stream a cycle to ``viewer``: per step the camera image, the ten joints, the phase, and a
    3-D view of the room (table, toy, demonstrator, the robot's arms and camera)."""
    if not viewer.enabled:
        return
    w, h = nao.CAMERA_RESOLUTION
    fx = 0.5 * w / np.tan(0.5 * nao.CAMERA_HFOV)
    fy = 0.5 * h / np.tan(0.5 * nao.CAMERA_VFOV)
    images = cycle.images
    last_phase = -1
    for k in range(len(cycle)):
        viewer.set_time("step", k)
        viewer.set_time("time", seconds=k * cycle.config.step_seconds)
        if cycle.phases[k] != last_phase:
            last_phase = int(cycle.phases[k])
            viewer.text("phase", f"{PHASES[last_phase]} (step {k})")
        for name, value in zip(robot.JOINT_NAMES, cycle.joints[k], strict=True):
            viewer.scalar(f"joints/{name}", float(value))
        scene = cycle.scene(k)
        _log_primitives(viewer, "world/room", scene.primitives)
        cam = cycle.camera(k)
        viewer.pinhole("world/camera", position=cam.position, rotation=cam.rotation @ _FLU_TO_RDF.T,
                       width=int(w), height=int(h), focal_length=(float(fx), float(fy)))
        img = images[k] if images is not None else cycle.render(k)
        viewer.image("world/camera/image", img)
        viewer.image("camera", img)
        viewer.points2d("camera/object_centroid", cycle.object_pixels[k][None], colors=[[255, 0, 255]], radii=[1.5])
        viewer.points3d("world/object_centre", cycle.object_positions[k][None], colors=[[255, 0, 255]], radii=[0.004])


def _world(args: argparse.Namespace) -> int:
    config = CycleConfig.quick(camera=args.camera) if args.quick else CycleConfig(camera=args.camera)
    started = time.perf_counter()
    cycle = simulate_cycle(args.object, args.action, args.position, recording=args.recording, seed=args.seed, config=config)
    elapsed = time.perf_counter() - started
    print(f"{cycle.object} {cycle.action} at {cycle.position:g} degrees: {len(cycle)} steps in {elapsed:.2f} s "
          f"({1000 * elapsed / len(cycle):.1f} ms a step with its image)")
    for i, name in enumerate(PHASES):
        sel = cycle.phases == i
        p = cycle.object_positions[sel]
        travel = p.max(axis=0) - p.min(axis=0)
        off = np.abs(cycle.object_pixels[sel] - [0.5 * nao.CAMERA_RESOLUTION[0], 0.5 * nao.CAMERA_RESOLUTION[1]])
        print(f"  {name:14s} toy moves {travel[0] * 100:5.1f} x {travel[1] * 100:5.1f} x {travel[2] * 100:5.1f} cm; "
              f"centroid off centre by {off.mean():4.1f} px on average")
    with viz.viewer_from_arg(args.rerun, application_id="devdraw_world") as viewer:
        log_cycle(viewer, cycle)
        if viewer.mode == "serve":
            print("serving the recording; press Ctrl-C to stop")
            try:
                while True:
                    time.sleep(1.0)
            except KeyboardInterrupt:
                pass
    if args.sheet:
        from devdraw.viewpoint.world.figures import contact_sheet

        out = contact_sheet(args.sheet, object=cycle.object, action=cycle.action, position=cycle.position,
                            seed=args.seed, config=config)
        print(f"contact sheet: {out}")
    return 0


def _position(text: str) -> float:
    try:
        return parse_position(float(text))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc


def _positions(text: str) -> tuple[float, ...]:
    try:
        return tuple(parse_position(float(x)) for x in text.split(",") if x.strip())
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc


def _dataset(args: argparse.Namespace) -> int:
    from devdraw.viewpoint.world.dataset import build_dataset

    started = time.perf_counter()
    ds = build_dataset(args.out, seed=args.seed, recordings=args.recordings, positions=args.positions,
                       objects=args.objects, actions=args.actions, quick=args.quick, workers=args.workers,
                       overwrite=args.overwrite, progress=not args.no_progress)
    elapsed = time.perf_counter() - started
    frames = len(ds) * len(ds.phases)
    size = ds.nbytes_on_disk()
    print(f"{len(ds)} instances x {len(ds.phases)} steps = {frames} frames in {elapsed:.1f} s "
          f"({1000 * elapsed / frames:.2f} ms a frame, {args.workers} worker(s)); {size / 1e9:.2f} GB at {ds.path}")
    if args.sheet:
        from devdraw.viewpoint.world.figures import contact_sheet

        print(f"contact sheet: {contact_sheet(args.sheet, seed=args.seed, config=ds.config)}")
    return 0


def _choice(options: tuple[str, ...]):  # noqa: ANN202
    def parse(text: str) -> str:
        key = text.strip().lower().replace("_", "-")
        if key not in options:
            raise argparse.ArgumentTypeError(f"invalid choice {text!r} (choose from {', '.join(options)})")
        return key

    return parse


def _names(options: tuple[str, ...]):  # noqa: ANN202
    one = _choice(options)

    def parse(text: str) -> tuple[str, ...]:
        return tuple(one(x) for x in text.split(",") if x.strip())

    return parse


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``world`` and ``dataset`` subcommands."""
    p = subparsers.add_parser("world", help="play one imitative interaction cycle of paper 2's world",
                              description="Simulate one cycle (demonstration, passing, imitation, passing back) "
                                          "and stream the camera image, joints and a 3-D view to rerun.")
    p.add_argument("--object", type=_choice(OBJECTS), default="chick", help="chick or watering-can")
    p.add_argument("--action", type=_choice(ACTIONS), default="move-up", help="move-side or move-up")
    p.add_argument("--position", type=_position, default=180.0, help="positional relation in degrees, [0, 360) (180 = face to face)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--recording", type=int, default=0, help="which recording (each draws its own arm noise)")
    p.add_argument("--camera", choices=robot.CAMERAS, default="bottom", help="head camera (the paper used the mouth one)")
    p.add_argument("--quick", action="store_true", help="a 110-step cycle instead of 440")
    p.add_argument("--sheet", metavar="PNG", help="also write a contact sheet")
    viz.add_rerun_argument(p)
    p.set_defaults(func=_world)

    d = subparsers.add_parser("dataset", help="build paper 2's dataset (20 combinations x 5 recordings)",
                              description="Simulate every object x action x positional relation, several recordings "
                                          "each, and save them (images, joints, labels) in a folder.")
    d.add_argument("--out", required=True, metavar="DIR", help="dataset folder to create")
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--recordings", type=int, default=5)
    d.add_argument("--positions", type=_positions, default=TRAINED_POSITIONS, metavar="DEG,DEG,...",
                   help="positional relations (default 120,150,180,210,240)")
    d.add_argument("--objects", type=_names(OBJECTS), default=OBJECTS, metavar="NAME,...", help="default: chick,watering-can")
    d.add_argument("--actions", type=_names(ACTIONS), default=ACTIONS, metavar="NAME,...", help="default: move-side,move-up")
    d.add_argument("--workers", type=int, default=1, help="processes simulating in parallel")
    d.add_argument("--quick", action="store_true", help="110-step cycles (for tests)")
    d.add_argument("--overwrite", action="store_true", help="replace an existing dataset at DIR")
    d.add_argument("--no-progress", action="store_true", help="no progress bar")
    d.add_argument("--sheet", metavar="PNG", help="also write a contact sheet")
    d.set_defaults(func=_dataset)
