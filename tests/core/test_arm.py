"""The NAO planar arm, the pen tablet and the motor model (devdraw.arm)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from devdraw import nao
from devdraw.arm import DEFAULT_TABLET_CENTRE, Execution, MotorModel, NaoArm, PenTablet
from devdraw.errors import ConfigError, NonFiniteError, ShapeError, UnreachableError

MIRROR = np.array([1.0, -1.0])


def joint_grid(arm: NaoArm, n: int = 25) -> np.ndarray:
    (a0, a1), (b0, b1) = arm.limits
    q1, q2 = np.meshgrid(np.linspace(a0, a1, n), np.linspace(b0, b1, n), indexing="ij")
    return np.stack([q1, q2], axis=-1)  # (n, n, 2)


@pytest.fixture(params=["right", "left"])
def arm(request: pytest.FixtureRequest) -> NaoArm:
    return NaoArm(request.param)


def test_attributes_follow_the_nao_constants() -> None:
    right, left = NaoArm("right"), NaoArm("left")
    assert right.side == "right" and left.side == "left"
    assert right.joint_names == ("RShoulderRoll", "RElbowRoll")
    assert left.joint_names == ("LShoulderRoll", "LElbowRoll")
    np.testing.assert_allclose(right.limits[0], nao.JOINT_LIMITS["RShoulderRoll"], rtol=0, atol=0)
    np.testing.assert_allclose(left.limits[1], nao.JOINT_LIMITS["LElbowRoll"], rtol=0, atol=0)
    np.testing.assert_allclose(np.degrees(right.limits), [[-76.0, 18.0], [2.0, 88.5]])
    assert right.limits.shape == (2, 2) and right.pen_offset == (0.0, 0.0)
    assert right.tablet_centre == DEFAULT_TABLET_CENTRE
    np.testing.assert_allclose(right.shoulder, [-DEFAULT_TABLET_CENTRE[0], -0.098])


def test_forward_analytic_poses() -> None:
    right = NaoArm("right", tablet_centre=(0.0, 0.0))
    # Zero joints: the upper arm (105 mm, elbow 15 mm outward) and forearm + hand (113.7 mm)
    # point straight ahead.
    np.testing.assert_allclose(right.forward([0.0, 0.0]), [0.105 + 0.1137, -0.098 - 0.015])
    # ElbowRoll +90°: the forearm turns towards the midline (+y for the right arm).
    np.testing.assert_allclose(right.forward([0.0, np.pi / 2]), [0.105, -0.113 + 0.1137], atol=1e-15)
    # A pen 20 mm along the forearm and 10 mm towards the midline.
    pen = NaoArm("right", pen_offset=(0.02, 0.01), tablet_centre=(0.0, 0.0))
    np.testing.assert_allclose(pen.forward([0.0, 0.0]), [0.105 + 0.1337, -0.113 + 0.01])


def test_round_trip_over_the_joint_space(arm: NaoArm) -> None:
    q = joint_grid(arm)
    p = arm.forward(q)
    assert p.shape == q.shape
    back = arm.inverse(p)
    assert back.shape == q.shape
    np.testing.assert_allclose(back, q, atol=1e-7)
    assert arm.within_limits(back).all()
    np.testing.assert_allclose(arm.forward(back), p, atol=1e-12)


def test_round_trip_with_a_pen_offset() -> None:
    for side in ("right", "left"):
        arm = NaoArm(side, pen_offset=(0.025, -0.008))
        q = joint_grid(arm, 11)
        np.testing.assert_allclose(arm.inverse(arm.forward(q)), q, atol=1e-7)


def test_jacobian_matches_central_differences(arm: NaoArm) -> None:
    q = joint_grid(arm, 7).reshape(-1, 2)
    jac = arm.jacobian(q)
    assert jac.shape == (len(q), 2, 2)
    h = 1e-6
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = h
        fd = (arm.forward(q + dq) - arm.forward(q - dq)) / (2 * h)
        np.testing.assert_allclose(jac[:, :, j], fd, atol=1e-8)


def test_left_arm_mirrors_the_right() -> None:
    right = NaoArm("right", pen_offset=(0.03, 0.012))
    left = NaoArm("left", pen_offset=(0.03, 0.012))
    q = joint_grid(right, 13)
    np.testing.assert_allclose(left.forward(-q), right.forward(q) * MIRROR, atol=1e-15)
    np.testing.assert_allclose(left.limits, -right.limits[:, ::-1])
    assert left.within_limits(-q).all()
    p = right.forward(q)
    np.testing.assert_allclose(left.inverse(p * MIRROR), -q, atol=1e-7)


def test_limits_and_clip() -> None:
    arm = NaoArm("right")
    lim = arm.limits
    inside = lim.mean(axis=1)
    assert arm.within_limits(inside)
    assert arm.within_limits(lim[:, 0]) and arm.within_limits(lim[:, 1])
    assert not arm.within_limits(lim[:, 0] - 1e-9)
    assert arm.within_limits(np.zeros((3, 4, 2))).shape == (3, 4)
    clipped = arm.clip([[-5.0, 5.0], list(inside)])
    np.testing.assert_array_equal(clipped, [[lim[0, 0], lim[1, 1]], inside])


def test_unreachable_targets_raise() -> None:
    arm = NaoArm("right")
    with pytest.raises(UnreachableError, match="out of the right arm's reach"):
        arm.inverse([0.3, 0.0])
    # Within the links' span, but the right arm would have to cross far over the midline.
    with pytest.raises(UnreachableError, match="outside its joint limits"):
        arm.inverse(arm.shoulder + [0.05, 0.17])
    # An UnreachableError is also a ValueError; the message names the row that cannot be reached.
    with pytest.raises(ValueError, match=r"p\[1\]: pen target .* is out of the right arm's reach"):
        arm.inverse([[0.0, -0.06], [0.3, 0.0]])
    assert arm.reachable([[0.0, -0.06], [0.3, 0.0]]).tolist() == [True, False]


def test_bad_input_raises() -> None:
    with pytest.raises(ConfigError, match='side must be "right" or "left", got "middle"'):
        NaoArm("middle")
    with pytest.raises(ConfigError, match='side must be "right" or "left", got 1'):
        NaoArm(1)  # type: ignore[arg-type]
    arm = NaoArm()
    with pytest.raises(ShapeError, match=r"q must have shape \(\.\.\., 2\), got \(4, 3\)"):
        arm.forward(np.zeros((4, 3)))
    with pytest.raises(ShapeError, match=r"p must have shape \(\.\.\., 2\), got \(\)"):
        arm.inverse(0.1)
    with pytest.raises(NonFiniteError, match=r"q\[1\] must be finite, got NaN"):
        arm.forward([[0.0, 0.5], [np.nan, 0.5]])
    with pytest.raises(NonFiniteError, match=r"p\[0\] must be finite, got inf"):
        arm.inverse([np.inf, 0.0])
    with pytest.raises(ShapeError, match=r"pen_offset must be a pair of numbers, got shape \(3,\)"):
        NaoArm(pen_offset=(0.0, 0.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="tablet width must be finite and > 0, got -1"):
        PenTablet(width=-1.0)
    with pytest.raises(ConfigError, match="max_speed must be finite and > 0, got 0"):
        MotorModel(max_speed=0.0)
    with pytest.raises(ConfigError, match="lag must be finite and >= 0, got NaN"):
        MotorModel(lag=float("nan"))


def test_tablet_quantises_and_reads_only_in_proximity() -> None:
    tab = PenTablet.default()
    assert (tab.width, tab.height, tab.resolution) == (0.1472, 0.092, 1e-5)
    assert tab.x_range == (-0.046, 0.046) and tab.y_range == (-0.0736, 0.0736)
    assert tab.corners.shape == (4, 2) and tab.area == pytest.approx(0.1472 * 0.092)
    pen = np.array([[0.012345678, -0.033333333], [0.05, 0.0], [0.0, -0.08], [0.0, 0.0]])
    height = np.array([0.0, 0.0, 0.0, 0.006])
    reading, near = tab.read(pen, height=height)
    assert near.tolist() == [True, False, False, False]
    np.testing.assert_allclose(reading[0], [0.01235, -0.03333], atol=1e-12)
    assert np.isnan(reading[1:]).all()
    counts = (reading[0] - [tab.x_range[0], tab.y_range[0]]) / tab.resolution
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)
    assert tab.contains(pen).tolist() == [True, False, False, True]
    reading, near = tab.read(pen)  # pen on the surface
    assert near.tolist() == [True, False, False, True]
    with pytest.raises(ShapeError, match=r"height must be a number or have shape \(4,\), got \(3,\)"):
        tab.read(pen, height=np.zeros(3))


def targets_sweep(arm: NaoArm, frames: int = 150) -> np.ndarray:
    s = 1.0 if arm.side == "left" else -1.0
    t = np.linspace(0.0, 1.0, frames)
    return np.stack([s * (0.1 + 1.0 * t), -s * (0.5 + 0.4 * np.sin(6 * t))], axis=1)


def test_execution_is_deterministic_by_seed(arm: NaoArm) -> None:
    targets = targets_sweep(arm)
    a = arm.execute(targets, seed=11)
    b = arm.execute(targets, seed=11)
    c = arm.execute(targets, seed=12)
    assert isinstance(a, Execution) and len(a) == len(targets)
    for name in ("joints", "pen", "reading", "in_proximity", "pen_height"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.joints, c.joints)
    assert a.joints.shape == a.pen.shape == a.reading.shape == (len(targets), 2)
    assert a.in_proximity.dtype == np.bool_ and a.joints.dtype == np.float64
    np.testing.assert_allclose(a.pen, arm.forward(a.joints), atol=1e-15)


def test_reading_is_nan_exactly_out_of_proximity(arm: NaoArm) -> None:
    # A stroke from inside the active area (|y| < 73.6 mm) out past its side edge, and back.
    y = np.concatenate([np.linspace(0.02, 0.12, 60), np.linspace(0.12, 0.02, 60)])
    side = 1.0 if arm.side == "left" else -1.0
    targets = arm.inverse(np.stack([np.zeros_like(y), side * y], axis=1))
    e = arm.execute(targets, seed=2)
    assert e.in_proximity.any() and not e.in_proximity.all()
    np.testing.assert_array_equal(np.isnan(e.reading).any(axis=1), ~e.in_proximity)
    np.testing.assert_array_equal(np.isnan(e.reading).all(axis=1), ~e.in_proximity)
    tab = PenTablet.default()
    expect, near = tab.read(e.pen, height=e.pen_height)
    np.testing.assert_array_equal(near, e.in_proximity)
    np.testing.assert_array_equal(expect, e.reading)


def test_velocity_limit_and_joint_limits_are_respected(arm: NaoArm) -> None:
    motor = MotorModel(noise_sd=0.05, max_speed=3.0)
    flip = (np.arange(240) // 15) % 2 == 0
    targets = np.where(flip[:, None], [[3.0, 3.0]], [[-3.0, -3.0]])  # far outside the limits
    e = arm.execute(targets, motor=motor, seed=4)
    step = np.abs(np.diff(e.joints, axis=0)).max()
    assert step <= motor.max_speed / motor.fps + 1e-12
    assert step > 0.9 * motor.max_speed / motor.fps
    assert arm.within_limits(e.joints).all()


def test_noiseless_motor_follows_the_lag() -> None:
    arm = NaoArm("right")
    motor = MotorModel().noiseless()
    targets = np.array([[-0.4, 0.5]] + [[-0.4, 0.7]] * 60)
    e = arm.execute(targets, motor=motor)
    follow = 1 - np.exp(-1 / (motor.fps * motor.lag))
    assert e.joints[1, 1] - 0.5 == pytest.approx(0.2 * follow, abs=1e-12)
    np.testing.assert_allclose(e.joints[-1], [-0.4, 0.7], atol=1e-9)
    start = arm.execute(targets, motor=motor, start=(-0.3, 0.9))
    np.testing.assert_allclose(start.joints[0], [-0.3, 0.9])


def test_roughness_is_larger_moving_away_from_the_body(arm: NaoArm) -> None:
    s = 1.0 if arm.side == "left" else -1.0
    ramp = np.linspace(0.1, 1.1, 120)
    elbow = np.full(120, -0.6 * s)
    outward = np.stack([s * ramp, elbow], axis=1)
    inward = outward[::-1].copy()
    motor = MotorModel()
    big = PenTablet(width=1.0, height=1.0)  # never leave the area: only the bounce loses the pen

    def roughness(targets: np.ndarray) -> tuple[float, float]:
        noisy = arm.execute(targets, motor=motor, tablet=big, seed=5)
        clean = arm.execute(targets, motor=motor.noiseless(), tablet=big, seed=5)
        jitter = float(np.sqrt(((noisy.joints - clean.joints)[10:110] ** 2).mean()))
        return jitter, float(noisy.pen_height[10:110].mean())

    (jit_out, lift_out), (jit_in, lift_in) = roughness(outward), roughness(inward)
    assert jit_out > 3 * jit_in
    assert lift_out > 3 * lift_in


def test_execute_rejects_bad_targets() -> None:
    arm = NaoArm()
    with pytest.raises(ShapeError, match=r"targets must have shape \(T, 2\) with T >= 1, got \(0, 2\)"):
        arm.execute(np.zeros((0, 2)))
    with pytest.raises(ShapeError, match=r"targets must have shape \(T, 2\) with T >= 1, got \(5, 3\)"):
        arm.execute(np.zeros((5, 3)))
    with pytest.raises(ShapeError, match=r"targets must have shape \(T, 2\) with T >= 1, got \(4,\)"):
        arm.execute(np.zeros(4))
    with pytest.raises(NonFiniteError, match=r"targets\[1\] must be finite, got NaN"):
        arm.execute(np.array([[0.0, 0.5], [np.nan, 0.5]]))
    with pytest.raises(ConfigError, match="seed must be an integer from 0 to"):
        arm.execute(np.zeros((3, 2)), seed=-1)


def test_default_tablet_reach_fractions() -> None:
    right, left = NaoArm("right"), NaoArm("left")
    fr, fl = right.reach_fraction(), left.reach_fraction()
    assert fr == pytest.approx(fl, abs=1e-12)
    assert 0.50 < fr < 0.51
    # Placed in front of the right arm instead, it reaches most of the area.
    assert NaoArm("right", tablet_centre=(0.175, -0.1)).reach_fraction(samples=100) > 0.8


def test_settings_round_trip_through_json() -> None:
    arm = NaoArm("left", pen_offset=(0.01, 0.002), tablet_centre=(0.17, 0.01))
    back = NaoArm.from_dict(json.loads(json.dumps(arm.to_dict())))
    assert back.to_dict() == arm.to_dict()
    np.testing.assert_array_equal(back.forward([0.3, -0.5]), arm.forward([0.3, -0.5]))
    motor = MotorModel(lag=0.08, noise_sd=0.0)
    assert MotorModel.from_dict(json.loads(json.dumps(motor.to_dict()))) == motor
    tab = PenTablet(width=0.2, proximity_height=0.01)
    assert PenTablet.from_dict(json.loads(json.dumps(tab.to_dict()))).to_dict() == tab.to_dict()
    with pytest.raises(ConfigError, match=r"unknown MotorModel settings \['speed'\]"):
        MotorModel.from_dict({"speed": 1.0})
    with pytest.raises(ConfigError, match=r"unknown NaoArm settings \['colour'\]"):
        NaoArm.from_dict({"side": "right", "colour": "red"})


def test_motor_defaults_are_documented_values() -> None:
    m = MotorModel()
    assert m.fps == 30.0
    assert m.max_speed == pytest.approx(0.75 * 7.19)
    assert m.max_speed == pytest.approx(nao.ROLL_JOINT_MAX_SPEED * nao.SUSTAINED_SPEED_FRACTION)
    assert (m.lag, m.noise_sd, m.outward_roughness_sd) == (0.05, 0.0015, 0.012)
    assert (m.roughness_speed, m.lift_sd, m.outward_lift_sd) == (0.5, 0.0005, 0.005)


def test_python_nao_constants_are_exactly_the_cores() -> None:
    """devdraw.nao types each constant the crate defines, no more and no fewer, with its value."""
    from devdraw import _core

    ours = {k for k in nao.__all__ if k != "head_pitch_limits"}
    assert ours == set(_core.NAO)
    for name, value in _core.NAO.items():
        got = getattr(nao, name)
        if isinstance(value, dict):
            assert got == {k: tuple(v) for k, v in value.items()}, name
        elif isinstance(value, list):
            assert np.array_equal(np.asarray(got), np.asarray(value)), name
        else:
            assert got == value and isinstance(got, float), name


def test_head_pitch_limits_interpolate_the_table_and_clamp_the_yaw() -> None:
    rows = np.array(nao.HEAD_PITCH_LIMITS_DEG)
    for yaw_deg in (-100.0, -30.0, 10.0, 47.0, 119.0):
        lo, hi = nao.head_pitch_limits(np.radians(yaw_deg))
        assert np.degrees(lo) == pytest.approx(np.interp(yaw_deg, rows[:, 0], rows[:, 1]), abs=1e-9)
        assert np.degrees(hi) == pytest.approx(np.interp(yaw_deg, rows[:, 0], rows[:, 2]), abs=1e-9)
    assert nao.head_pitch_limits(np.radians(170.0)) == nao.head_pitch_limits(np.radians(119.52))
