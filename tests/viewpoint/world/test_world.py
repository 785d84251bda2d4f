"""Paper 2's world: NAO kinematics, the renderer, contact physics, the neck PID and whole cycles.

The whole-cycle tests use quick (110-step) or tiny (48-step) cycles; the paper's 440-step cycle
is checked once, in a test marked slow."""

from __future__ import annotations

import dataclasses
import json
import math

import devdraw
import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw import nao, viz
from devdraw.viewpoint.world import physics as world
from devdraw.viewpoint.world import robot, scene, tasks
from devdraw.viewpoint.world.render import Box, Camera, Capsule, Cylinder, Disk, Ellipsoid, Scene, render
from devdraw.viewpoint.world.stream import log_primitives
from support.viewpoint import SHORT_CYCLE

QUICK = world.CycleConfig.quick()
W, H = nao.CAMERA_RESOLUTION


@pytest.fixture(scope="module")
def shared_cycles() -> dict:
    """Quick cycles without images for every object x action at 180 degrees, plus one at 120."""
    out = {}
    for obj in scene.OBJECTS:
        for act in tasks.ACTIONS:
            out[(obj, act, 180.0)] = world.simulate_cycle(obj, act, 180.0, config=QUICK, render_images=False)
    out[("chick", "move-side", 120.0)] = world.simulate_cycle(
        "chick", "move-side", 120.0, config=QUICK, render_images=False
    )
    return out


@pytest.fixture
def cycles(shared_cycles: dict, unchanged) -> dict:
    """The module's ``shared_cycles``, which no test may change (checked after each test)."""
    return unchanged(shared_cycles)


# --- kinematics --------------------------------------------------------------------------------


def test_arm_zero_pose_points_straight_forward() -> None:
    pts = robot.arm_points(np.zeros(4), "left")
    y = nao.SHOULDER_OFFSET_Y + nao.ELBOW_OFFSET_Y
    reach = nao.UPPER_ARM_LENGTH + nao.LOWER_ARM_LENGTH + nao.HAND_OFFSET_X
    np.testing.assert_allclose(pts[0], [0.0, nao.SHOULDER_OFFSET_Y, nao.SHOULDER_OFFSET_Z])
    np.testing.assert_allclose(pts[3], [reach, y, nao.SHOULDER_OFFSET_Z], atol=1e-12)


def test_shoulder_pitch_lowers_the_arm_and_arms_mirror() -> None:
    down = robot.arm_points(np.array([math.pi / 2, 0.0, 0.0, 0.0]), "left")[3]
    assert down[2] < nao.SHOULDER_OFFSET_Z - 0.2 and abs(down[0]) < 1e-9
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = rng.uniform(-1.0, 1.0, 4)
        left = robot.arm_points(q, "left")
        right = robot.arm_points(q * [1, -1, -1, -1], "right")
        np.testing.assert_allclose(right * [1, -1, 1], left, atol=1e-12)


def test_arm_ik_recovers_reachable_hands() -> None:
    lim = robot._arm_limits("left")
    q = np.array([[0.5, 0.2, -0.6, -1.0], [0.7, 0.0, -0.4, -1.2], [0.3, 0.4, -0.8, -0.7]])
    assert np.all((q >= lim[:, 0]) & (q <= lim[:, 1]))
    hands = robot.arm_points(q, "left")[:, 3]
    sol = robot.arm_ik(hands, "left", rest=np.array([0.6, 0.1, -0.5, -1.0]))
    np.testing.assert_allclose(robot.arm_points(sol, "left")[:, 3], hands, atol=1e-4)
    with pytest.raises(devdraw.UnreachableError, match=r"left hand cannot reach \[0\.5, 0\.1, 0\.1\] m within"):
        robot.arm_ik(np.array([[0.5, 0.1, 0.1]]), "left", rest=np.zeros(4))


def test_camera_pose_and_joint_scaling() -> None:
    pose = robot.camera_pose(0.0, 0.0, camera="bottom")
    np.testing.assert_allclose(pose.position, np.array([0, 0, nao.NECK_OFFSET_Z]) + nao.BOTTOM_CAMERA_POSITION)
    assert pose.rotation[2, 0] == pytest.approx(-math.sin(nao.BOTTOM_CAMERA_PITCH))  # looks down
    yawed = robot.camera_pose(0.5, 0.0).rotation[:, 0]
    assert math.atan2(yawed[1], yawed[0]) == pytest.approx(0.5)
    lim = robot.joint_limits()
    np.testing.assert_allclose(robot.scale_joints(lim[:, 0]), -1.0)
    np.testing.assert_allclose(robot.scale_joints(lim[:, 1]), 1.0)
    q = np.random.default_rng(0).uniform(lim[:, 0], lim[:, 1], (5, 10))
    np.testing.assert_allclose(robot.unscale_joints(robot.scale_joints(q, dtype=np.float64)), q)
    with pytest.raises(devdraw.ShapeError, match=r"must end in a dimension of 10 joints, got shape \(9,\)"):
        robot.scale_joints(np.zeros(9))


# --- the renderer ------------------------------------------------------------------------------


def _camera() -> Camera:
    return Camera(np.zeros(3), np.eye(3), W, H, nao.CAMERA_HFOV, nao.CAMERA_VFOV)


def test_sphere_projects_where_and_as_large_as_a_pinhole_says() -> None:
    cam = _camera()
    fx, fy = cam.focal
    d, r = 0.5, 0.05
    centre = np.array([d, 0.1, -0.05])
    img, lab = render(Scene([Ellipsoid(centre, np.full(3, r), np.eye(3), (1.0, 0.0, 0.0), 7)]), cam, return_labels=True)
    ys, xs = np.nonzero(lab == 7)
    (u, v), _ = cam.project(centre[None])[0][0], None
    assert abs(xs.mean() + 0.5 - u) < 0.5 and abs(ys.mean() + 0.5 - v) < 0.5
    # the image of a sphere at distance D is close to a disc of radius f tan(asin(r / D))
    dist = np.linalg.norm(centre)
    expected_area = math.pi * (fx * math.tan(math.asin(r / dist))) * (fy * math.tan(math.asin(r / dist)))
    assert abs(len(xs) - expected_area) / expected_area < 0.08
    assert img[ys, xs, 0].min() > img[ys, xs, 1].max()  # red


def test_nearer_surface_occludes_and_every_primitive_draws() -> None:
    cam = _camera()
    near = Ellipsoid(np.array([0.3, 0.0, 0.0]), np.full(3, 0.02), np.eye(3), (0, 1, 0), 2)
    far = Box(np.array([0.6, 0.0, 0.0]), np.array([0.05, 0.08, 0.06]), np.eye(3), (0, 0, 1), 3)
    for order in ([near, far], [far, near]):
        _, lab = render(Scene(list(order)), cam, return_labels=True)
        assert lab[H // 2, W // 2] == 2  # the nearer sphere, whichever is drawn first
        assert (lab == 3).sum() > 0
    prims = [
        Capsule(np.array([0.5, 0.1, -0.05]), np.array([0.5, 0.1, 0.05]), 0.01, (1, 1, 1), 4),
        Cylinder(np.array([0.5, -0.1, -0.05]), np.array([0.5, -0.1, 0.05]), 0.02, (1, 1, 1), 5),
        Disk(np.array([0.5, 0.0, -0.1]), 0.2, (1, 1, 1), 6),
    ]
    _, lab = render(Scene(prims), cam, return_labels=True)
    ys, xs = np.nonzero(lab == 4)
    assert xs.mean() < W / 2 - 10  # +y (left in the world) is left in the image
    ys, xs = np.nonzero(lab == 5)
    assert xs.mean() > W / 2 + 10
    assert (lab == 6).sum() > 100 and np.nonzero(lab == 6)[0].min() > H / 2  # the disc lies below


def test_every_kind_of_primitive_streams_to_rerun(tmp_path) -> None:
    c = world.simulate_cycle("watering-can", "move-up", 180.0, config=SHORT_CYCLE, render_images=False)
    path = tmp_path / "scene.rrd"
    with viz.Viewer("save", path=path) as viewer:
        log_primitives(viewer, "room", c.scene(0).primitives)  # a toy of cylinders and capsules, a person
    entities = viz.read_recording_entities(path)
    assert {f"/room/{k}" for k in ("ellipsoids", "boxes", "capsules", "cylinders", "discs")} <= set(entities)


# --- contact physics ---------------------------------------------------------------------------


def _phase(
    hand_path: np.ndarray, closed: np.ndarray, start_v: float | None = None
) -> tuple[world.PhaseResult, tasks.Silhouette]:
    model = scene.object_model("watering-can")
    plane = tasks.Plane(origin=np.array([0.36, 0.0, 0.0]), e_u=np.array([0.0, 1.0, 0.0]))
    sil = tasks.silhouette(model, 0.0, plane.e_u)
    v0 = -sil.bottom if start_v is None else start_v
    track = tasks.HandTrack(plane.to_world(hand_path), closed, tasks.DEMONSTRATOR_HAND_RADIUS)
    res = world.simulate_phase(
        silhouette=sil, mass=model.mass, plane=plane, start=(0.0, v0, 0.0), hands=[track], step_seconds=0.4, substeps=20
    )
    return res, sil


def test_toy_rests_and_falls_onto_the_table() -> None:
    n = 10
    away = np.tile([0.2, 0.02], (n + 1, 1))
    res, sil = _phase(away, np.zeros(n, bool))
    np.testing.assert_allclose(res.poses[-1, :2], [0.0, -sil.bottom], atol=5e-4)  # metres
    assert abs(res.poses[-1, 2]) < 2e-3  # radians
    res, sil = _phase(away, np.zeros(n, bool), start_v=-sil.bottom + 0.05)
    assert res.poses[-1, 1] == pytest.approx(-sil.bottom, abs=5e-4)  # dropped 5 cm, lands on the table
    assert not res.grasped.any()


def test_closed_hand_lifts_and_releases_the_toy() -> None:
    n = 40
    model = scene.object_model("watering-can")
    sil = tasks.silhouette(model, 0.0, np.array([0.0, 1.0, 0.0]))
    touch = -sil.bottom + sil.top_at(0.0) + tasks.DEMONSTRATOR_HAND_RADIUS + 0.0005
    path = tasks.keyframe_path(
        n, [(0.0, [0.0, touch]), (0.2, [0.0, touch]), (0.5, [0.0, touch + 0.06]), (1.0, [0.0, touch + 0.06])]
    )
    closed = tasks.closed_flags(n, 0.1, 0.75)
    res, _ = _phase(path, closed)
    k = 4  # samples per step
    lifted = res.poses[int(0.7 * n) * k, 1]
    assert lifted == pytest.approx(-sil.bottom + 0.06, abs=2e-3)
    assert res.grasped[int(0.2 * n) : int(0.7 * n)].all() and not res.grasped[-1]
    assert res.poses[-1, 1] == pytest.approx(-sil.bottom, abs=1e-3)  # let go: it fell back
    # an open hand passing over the top does not carry it
    res, _ = _phase(path, np.zeros(n, bool))
    assert abs(res.poses[-1, 1] + sil.bottom) < 1e-3 and not res.grasped.any()


# --- whole cycles ------------------------------------------------------------------------------


def _travel(cycle: world.Cycle, phase: int) -> tuple[float, float]:
    p = cycle.object_positions[cycle.phases == phase]
    horizontal = np.linalg.norm(p[:, :2] - p[0, :2], axis=1).max()
    vertical = p[:, 2].max() - p[:, 2].min()
    return float(horizontal), float(vertical)


@pytest.mark.parametrize("obj", scene.OBJECTS)
def test_move_side_is_horizontal_and_move_up_vertical(cycles: dict, obj: str) -> None:
    for phase in (0, 2):  # the demonstrator's action and the robot's imitation
        h, v = _travel(cycles[(obj, "move-side", 180.0)], phase)
        assert h > 0.04 and v < 0.005, (phase, h, v)
        h, v = _travel(cycles[(obj, "move-up", 180.0)], phase)
        assert v > 0.05 and h < 0.005, (phase, h, v)
    h, v = _travel(cycles[("chick", "move-side", 120.0)], 0)
    assert h > 0.06 and v < 0.005


def test_who_holds_the_toy_and_where_it_goes(cycles: dict) -> None:
    c = cycles[("chick", "move-up", 180.0)]
    for phase, who in (
        (0, world.GRASP_DEMONSTRATOR),
        (1, world.GRASP_DEMONSTRATOR),
        (2, world.GRASP_ROBOT),
        (3, world.GRASP_DEMONSTRATOR),
    ):
        held = c.grasped[c.phases == phase]
        assert (held == who).sum() > 0.2 * len(held) and set(np.unique(held)) <= {0, who}
    imit = c.object_positions[c.phases == 2]
    np.testing.assert_allclose(imit[0, :2], scene.ROBOT_WORKSPOT, atol=0.01)  # handed to the robot
    np.testing.assert_allclose(c.object_positions[-1, :2], c.object_positions[0, :2], atol=0.01)  # and back


def test_pid_keeps_the_toy_centred(cycles: dict) -> None:
    for c in cycles.values():
        err = np.linalg.norm(c.object_pixels - [W / 2, H / 2], axis=1)
        assert np.median(err) < 2.0 and err.max() < 15.0  # quick cycles move four times faster
    # in the rendered image: the toy's pixels are centred once the PID has settled
    c = world.simulate_cycle("watering-can", "move-side", 135.0, config=QUICK, render_images=False)
    for k in (0, 3):
        _, lab = c.render(k, return_labels=True)
        ys, xs = np.nonzero(lab == scene.LABEL_OBJECT)
        assert len(xs) > 50
        assert abs(xs.mean() + 0.5 - W / 2) < 2.5 and abs(ys.mean() + 0.5 - H / 2) < 2.5
    assert c.joints[0, 0] < 0  # the demonstrator sits to the robot's front-right: the head turns right


def test_head_stays_within_its_limits(cycles: dict) -> None:
    for c in cycles.values():
        yaw, pitch = c.joints[:, 0], c.joints[:, 1]
        lo, hi = nao.JOINT_LIMITS["HeadYaw"]
        assert np.all((yaw >= lo) & (yaw <= hi))
        bounds = np.array([nao.head_pitch_limits(float(y)) for y in yaw])
        assert np.all(pitch >= bounds[:, 0] - 1e-12) and np.all(pitch <= bounds[:, 1] + 1e-12)


def test_images_differ_across_relations_and_objects() -> None:
    frames = {}
    for obj in scene.OBJECTS:
        for pos in (120.0, 180.0, 240.0):
            c = world.simulate_cycle(obj, "move-up", pos, config=QUICK, render_images=False)
            frames[(obj, pos)] = c.render(0, return_labels=True)
            assert (frames[(obj, pos)][1] == scene.LABEL_DEMONSTRATOR).sum() > 200  # the demonstrator is seen
    for obj in scene.OBJECTS:
        a, b, c = (frames[(obj, p)][0].astype(float) for p in (120.0, 180.0, 240.0))
        assert np.abs(a - b).mean() > 8 and np.abs(c - b).mean() > 8 and np.abs(a - c).mean() > 8
    means = {}
    for obj in scene.OBJECTS:
        img, lab = frames[(obj, 180.0)]
        means[obj] = img[lab == scene.LABEL_OBJECT].astype(float).mean(axis=0)
    assert means["chick"][0] > means["chick"][2] + 80  # yellow
    assert means["watering-can"][2] > means["watering-can"][0] + 80  # blue


def _check_cycle(c: world.Cycle, steps: tuple[int, int, int, int]) -> None:
    t = sum(steps)
    assert len(c) == t and c.joints.shape == (t, 10) and c.joints.dtype == np.float64
    assert [int((c.phases == i).sum()) for i in range(4)] == list(steps)
    assert np.all(np.diff(c.phases) >= 0)  # the phases come in order
    lim = robot.joint_limits()
    assert np.all(c.joints >= lim[:, 0]) and np.all(c.joints <= lim[:, 1])
    assert c.object_positions.shape == (t, 3) and c.object_pixels.shape == (t, 2) and c.grasped.dtype == np.int8
    assert c.object_rotations.shape == (t, 3, 3) and c.demonstrator_hands.shape == (t, 2, 3)
    np.testing.assert_allclose(
        c.object_rotations @ np.swapaxes(c.object_rotations, 1, 2), np.broadcast_to(np.eye(3), (t, 3, 3)), atol=1e-9
    )


def test_cycle_shapes_ranges_and_dtypes() -> None:
    q = world.simulate_cycle("chick", "move-side", 165.0, config=QUICK)
    _check_cycle(q, QUICK.phase_steps)
    assert q.images is not None and q.images.shape == (110, H, W, 3) and q.images.dtype == np.uint8
    noise = q.images[7].astype(np.float64) - q.render(7)  # the recorded image is the rendered step, with pixel noise
    assert (
        np.abs(noise).max() <= 8 * QUICK.pixel_noise and 0.5 * QUICK.pixel_noise < noise.std() < 1.5 * QUICK.pixel_noise
    )
    f = world.simulate_cycle("chick", "move-side", 165.0, config=world.CycleConfig.of_world("fixed").quick_of())
    np.testing.assert_array_equal(f.images[7], f.render(7))  # the fixed world's images are noise-free
    assert (q.object, q.action, q.position) == ("chick", "move-side", 165.0)


@pytest.mark.slow
def test_the_default_cycle_is_the_papers_440_steps() -> None:
    c = world.simulate_cycle("chick", "move-side", 165.0, render_images=False)
    _check_cycle(c, (160, 60, 160, 60))
    assert c.images is None


def test_config_round_trips_and_quick_takes_overrides() -> None:
    c = world.CycleConfig.quick(camera="top", noise_variance=2e-4)
    assert c.phase_steps == (40, 15, 40, 15) and c.camera == "top" and c.noise_variance == 2e-4
    assert world.CycleConfig.from_dict(json.loads(json.dumps(c.to_dict()))) == c
    with pytest.raises(devdraw.ConfigError, match="unknown camera 'nose'"):
        world.CycleConfig.quick(camera="nose")


def test_arm_noise_has_the_configured_variance() -> None:
    plan = tasks.robot_plan("watering-can", "move-up", QUICK.phase_steps)
    for variance in (1e-4, 4e-4):
        config = dataclasses.replace(QUICK, noise_variance=variance)
        c = world.simulate_cycle("watering-can", "move-up", 210.0, config=config, render_images=False)
        noise = c.joints[:, 2:] - plan.arms[:-1]
        assert noise.var() == pytest.approx(variance, rel=0.15)
        assert abs(noise.mean()) < 0.1 * math.sqrt(variance)
    quiet = dataclasses.replace(QUICK, noise_variance=0.0)
    c = world.simulate_cycle("watering-can", "move-up", 210.0, config=quiet, render_images=False)
    np.testing.assert_array_equal(c.joints[:, 2:], plan.arms[:-1])  # no noise: the designed trajectories


def test_same_seed_same_cycle() -> None:
    a = world.simulate_cycle("chick", "move-up", 195.0, config=SHORT_CYCLE, seed=3)
    # another cycle in between
    world.simulate_cycle("watering-can", "move-side", 150.0, config=SHORT_CYCLE, seed=3, render_images=False)
    b = world.simulate_cycle("chick", "move-up", 195.0, config=SHORT_CYCLE, seed=3)
    assert a.images is not None and b.images is not None
    np.testing.assert_array_equal(a.images, b.images)
    np.testing.assert_array_equal(a.joints, b.joints)
    np.testing.assert_array_equal(a.object_positions, b.object_positions)
    for other in ({"recording": 1}, {"seed": 4}):
        c = world.simulate_cycle(
            "chick", "move-up", 195.0, config=SHORT_CYCLE, render_images=False, **{"seed": 3, **other}
        )
        assert not np.array_equal(a.joints[:, 2:], c.joints[:, 2:])


def test_each_recording_has_its_own_seed() -> None:
    seeds = {
        tuple(world.cycle_seed(s, o, a, p, r).generate_state(4))
        for s in (0, 1)
        for o in scene.OBJECTS
        for a in tasks.ACTIONS
        for p in (150.0, 150.5, 210.0)
        for r in (0, 1)
    }
    assert len(seeds) == 2 * 2 * 2 * 3 * 2


def test_bad_input_gives_clear_errors() -> None:
    with pytest.raises(devdraw.ConfigError, match="unknown object"):
        world.simulate_cycle("duck", "move-up", 180.0)
    with pytest.raises(ValueError, match="unknown action"):
        world.simulate_cycle("chick", "throw", 180.0)
    for bad in (-1.0, 360.0, 400.0, float("nan"), "north"):
        with pytest.raises(devdraw.ConfigError, match="positional relation"):
            world.simulate_cycle("chick", "move-up", bad)
    with pytest.raises(devdraw.ConfigError, match=r"phase_steps must be four counts of at least 4 steps, got \(160,"):
        world.CycleConfig(phase_steps=(160, 60, 160))
    with pytest.raises(devdraw.ConfigError, match="unknown camera 'nose'"):
        world.CycleConfig(camera="nose")
    with pytest.raises(devdraw.ConfigError, match="recording must be >= 0, got -1"):
        world.simulate_cycle("chick", "move-up", 180.0, recording=-1)
    assert tasks.parse_object("Watering_Can") == "watering-can"
