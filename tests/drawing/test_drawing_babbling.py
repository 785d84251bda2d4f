from __future__ import annotations

import numpy as np
import pytest
from devdraw import ConfigError
from devdraw.arm import MotorModel, NaoArm, PenTablet
from devdraw.drawing.babbling import BabblingConfig, babble, command_chain, joint_box
from devdraw.drawing.normalize import Normalizer


@pytest.fixture(scope="module")
def arm() -> NaoArm:
    return NaoArm("right")


def test_commands_move_at_constant_speed_between_random_targets(arm):
    cfg = BabblingConfig(n_sequences=10, n_steps=50, speed=0.6)
    commands, targets = command_chain(arm, cfg, fps=30.0, seed=3)
    assert commands.shape == (500, 2)
    box = joint_box(arm, cfg, PenTablet.default())
    assert np.all(targets >= box[:, 0] - 1e-12) and np.all(targets <= box[:, 1] + 1e-12)
    step = np.linalg.norm(np.diff(commands, axis=0), axis=1)
    # Each frame advances 0.6/30 rad along the polyline of targets; a frame that turns at a
    # target covers less straight-line distance, never more.
    assert np.all(step <= 0.6 / 30 + 1e-12)
    assert np.median(step) == pytest.approx(0.6 / 30, rel=1e-9)
    # Every target but possibly the last is reached exactly by the command chain's path.
    assert len(targets) > 3
    assert np.allclose(commands[0], targets[0])


def test_a_pause_holds_each_reached_target_and_changes_nothing_else(arm):
    """With pause k the command stays k + 1 frames on every target it reaches (k more than the
    frame it arrives), and moves at full speed, without turning, between them; the targets are
    the same random draws, visited in the same order."""
    cfg = BabblingConfig(n_sequences=10, n_steps=50, speed=0.6)
    free, t_free = command_chain(arm, cfg, fps=30.0, seed=3)
    held, t_held = command_chain(arm, BabblingConfig(n_sequences=10, n_steps=50, speed=0.6, pause=4), fps=30.0, seed=3)
    assert held.shape == free.shape and len(t_held) < len(t_free)
    np.testing.assert_array_equal(t_held, t_free[: len(t_held)])
    still = np.r_[0, (np.linalg.norm(np.diff(held, axis=0), axis=1) == 0).astype(int), 0]
    starts, ends = np.flatnonzero(np.diff(still) == 1), np.flatnonzero(np.diff(still) == -1)
    lengths = ends - starts  # runs of zero steps
    assert len(lengths) >= 3 and np.all(lengths[:-1] == 4)  # 4 zero steps: 5 frames on the target
    step = np.linalg.norm(np.diff(held, axis=0), axis=1)
    assert np.all(step <= 0.6 / 30 + 1e-12) and np.median(step[step > 0]) == pytest.approx(0.6 / 30, rel=1e-9)
    for target in t_held[1:-1]:
        at = np.flatnonzero(np.all(held == target, axis=1))
        assert len(at) == 5 and np.all(np.diff(at) == 1)


def _turns(arm: NaoArm, targets: np.ndarray) -> np.ndarray:
    """+1 where the pen, arriving at a target, turns left (anticlockwise) to the next one, −1 right."""
    pen = np.asarray(arm.forward(targets), dtype=np.float64)
    a, b = pen[1:-1] - pen[:-2], pen[2:] - pen[1:-1]
    return np.sign(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def test_a_turning_bias_turns_the_pen_its_way_and_zero_is_the_papers_chain(arm):
    """b = 0 is the paper's chain to the bit; b = ±1 turns the pen left (right) at every target
    where a random target allows it; b = 0.5 at about 3 in 4; the speed and the targets' box are
    unchanged."""
    cfg = BabblingConfig(n_sequences=20, n_steps=100, speed=0.6)
    paper, t_paper = command_chain(arm, cfg, fps=30.0, seed=3)
    same, t_same = command_chain(arm, BabblingConfig(n_sequences=20, n_steps=100, speed=0.6, turning_bias=0.0), seed=3)
    np.testing.assert_array_equal(same, paper)
    np.testing.assert_array_equal(t_same, t_paper)
    assert abs(np.mean(_turns(arm, t_paper) > 0) - 0.5) < 0.12  # the paper's: no preference (seeds 0-4: 0.45-0.64)
    box = joint_box(arm, cfg, PenTablet.default())
    for b, lo, hi in ((1.0, 0.97, 1.0), (-1.0, 0.0, 0.03), (0.5, 0.62, 0.88)):
        commands, targets = command_chain(
            arm, BabblingConfig(n_sequences=20, n_steps=100, speed=0.6, turning_bias=b), seed=3
        )
        left = np.mean(_turns(arm, targets) > 0)
        assert lo <= left <= hi, (b, left)
        assert np.all(targets >= box[:, 0] - 1e-12) and np.all(targets <= box[:, 1] + 1e-12)
        step = np.linalg.norm(np.diff(commands, axis=0), axis=1)
        assert np.all(step <= 0.6 / 30 + 1e-12) and np.median(step) == pytest.approx(0.6 / 30, rel=1e-9)


def test_joint_box_covers_the_tablet_part_of_the_limits(arm):
    tablet = PenTablet.default()
    box = joint_box(arm, BabblingConfig(box="tablet"), tablet)
    full = joint_box(arm, BabblingConfig(box="limits"), tablet)
    np.testing.assert_allclose(full, arm.limits)
    assert np.all(box[:, 0] >= full[:, 0]) and np.all(box[:, 1] <= full[:, 1])
    assert box[0, 1] - box[0, 0] < full[0, 1] - full[0, 0]
    # Poses in the box put the pen on the tablet far more often than poses in the full range.
    rng = np.random.default_rng(0)
    frac = [
        tablet.contains(arm.forward(b[:, 0] + rng.random((4000, 2)) * (b[:, 1] - b[:, 0]))).mean() for b in (box, full)
    ]
    assert frac[0] > 1.5 * frac[1]


def test_babbling_cuts_the_chain_and_masks_missing_readings(arm):
    cfg = BabblingConfig(n_sequences=6, n_steps=40)
    b = babble(arm, cfg, motor=MotorModel(), tablet=PenTablet.default(), seed=1)
    joints, reading, prox = b.sequences()
    assert joints.shape == (6, 40, 2) and reading.shape == (6, 40, 2) and prox.shape == (6, 40)
    np.testing.assert_array_equal(joints.reshape(-1, 2), b.joints)
    assert not prox.all() and prox.any()
    np.testing.assert_array_equal(np.isnan(reading).any(-1), ~prox)
    t = PenTablet.default()
    norm = Normalizer.for_arm(arm.limits, (t.x_range[0], t.y_range[0]), (t.x_range[1], t.y_range[1]))
    x, mask = b.dataset(norm)
    assert x.shape == (6, 40, 4) and np.all(np.isfinite(x))
    np.testing.assert_array_equal(mask[..., 2] == 0, ~prox)
    assert np.all(mask[..., :2] == 1)
    # Where observed, the data lie inside the sigmoid's range.
    assert np.all((x[mask > 0] > 0.0) & (x[mask > 0] < 1.0))
    np.testing.assert_allclose(norm.inverse(x)[..., :2], joints, atol=1e-12)


def test_babbling_is_seeded(arm):
    cfg = BabblingConfig(n_sequences=3, n_steps=30)
    a = babble(arm, cfg, seed=5)
    b = babble(arm, cfg, seed=5)
    c = babble(arm, cfg, seed=6)
    np.testing.assert_array_equal(a.joints, b.joints)
    np.testing.assert_array_equal(a.reading, b.reading)
    assert not np.allclose(a.joints, c.joints)


def test_pen_uniform_babbling_stays_on_the_tablet(arm):
    tablet = PenTablet.default()
    commands, targets = command_chain(
        arm, BabblingConfig(n_sequences=4, n_steps=100, distribution="pen"), tablet=tablet, seed=0
    )
    assert tablet.contains(arm.forward(targets)).all()


def test_bad_babbling_settings(arm):
    for bad, message in (
        (BabblingConfig(speed=0.0), r"babbling speed must be positive \(rad/s\), got 0.0"),
        (BabblingConfig(distribution="gauss"), "babbling distribution must be 'joint' or 'pen', got 'gauss'"),
        (BabblingConfig(box="room"), "babbling box must be 'tablet' or 'limits', got 'room'"),
        (BabblingConfig(n_sequences=0), "need n_sequences ≥ 1 and n_steps ≥ 2, got 0, 100"),
        (BabblingConfig(margin=0.6), r"babbling margin must lie in \[0, 0.5\), got 0.6"),
        (BabblingConfig(pause=-1), "babbling pause must be an integer ≥ 0, got -1"),
        (BabblingConfig(turning_bias=1.5), r"babbling turning_bias must lie in \[-1, 1\], got 1.5"),
    ):
        with pytest.raises(ConfigError, match=message):
            babble(arm, bad)


def test_normalizer_round_trip_and_errors():
    n = Normalizer(np.array([0.0, -1.0]), np.array([2.0, 1.0]))
    x = np.array([[0.0, -1.0], [2.0, 1.0], [1.0, 0.0]])
    np.testing.assert_allclose(n.transform(x), [[0.1, 0.1], [0.9, 0.9], [0.5, 0.5]])
    np.testing.assert_allclose(n.inverse(n.transform(x)), x)
    assert Normalizer.from_dict(n.to_dict()) == n
    assert n.channels(slice(1, 2)) == Normalizer(np.array([-1.0]), np.array([1.0]))
    with pytest.raises(ConfigError, match=r"every high must exceed its low: low=\[1\.\], high=\[0\.\]"):
        Normalizer(np.array([1.0]), np.array([0.0]))
    with pytest.raises(ValueError, match=r"last axis must have 2 channels, got shape \(3, 3\)"):
        n.transform(np.zeros((3, 3)))
