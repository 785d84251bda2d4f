"""The varied world: a demonstrator who differs from recording to recording, a hand-over that
gives nothing away, and the fixed world of the earlier runs kept as a named option."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw.errors import ConfigError
from devdraw.viewpoint.world import physics as world
from devdraw.viewpoint.world import tasks
from devdraw.viewpoint.world.demonstrator import NOMINAL, DemonstratorVariation, Performance
from devdraw.viewpoint.world.scene import OBJECTS

QUICK = world.CycleConfig.quick()
FIXED_QUICK = world.CycleConfig.of_world("fixed").quick_of()


def _hand_rms(a: world.Cycle, b: world.Cycle) -> float:
    """RMS distance (metres) between two cycles' demonstrator right hands over the demonstration,
    step by step (timing included)."""
    n = a.config.phase_steps[0]
    d = a.demonstrator_hands[:n, 0] - b.demonstrator_hands[:n, 0]
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def _path_distance(a: world.Cycle, b: world.Cycle) -> float:
    """The shapes of two demonstrations: the symmetric mean nearest-point distance (metres)
    between the demonstrator's right-hand paths, each relative to where its toy started (timing
    and the toy's start left out)."""
    n = a.config.phase_steps[0]
    p = a.demonstrator_hands[:n, 0] - a.object_positions[0]
    q = b.demonstrator_hands[:n, 0] - b.object_positions[0]
    d = np.linalg.norm(p[:, None] - q[None], axis=2)
    return float(0.5 * (d.min(axis=1).mean() + d.min(axis=0).mean()))


def test_the_worlds_are_named_and_old_configs_read_as_the_fixed_world() -> None:
    assert world.CycleConfig().world == "varied" and QUICK.world == "varied"
    fixed = world.CycleConfig.of_world("fixed")
    assert fixed.world == "fixed" and fixed.demonstrator is None and fixed.handover == "continuous"
    assert world.CycleConfig.from_dict(QUICK.to_dict()) == QUICK
    assert world.CycleConfig.from_dict(fixed.to_dict()) == fixed
    old = {k: v for k, v in fixed.to_dict().items() if k not in ("demonstrator", "handover", "pixel_noise")}
    assert world.CycleConfig.from_dict(old) == fixed  # a config.json written before the variation
    assert dataclasses.replace(QUICK, pixel_noise=1.0).world == "custom"
    with pytest.raises(ConfigError, match="unknown world"):
        world.CycleConfig.of_world("wobbly")
    with pytest.raises(ConfigError, match="handover"):
        world.CycleConfig(handover="thrown")
    with pytest.raises(ConfigError, match="pixel_noise"):
        world.CycleConfig(pixel_noise=-1.0)
    with pytest.raises(ConfigError, match="at least 8 steps"):
        world.CycleConfig(phase_steps=(8, 4, 8, 4))
    assert world.CycleConfig(phase_steps=(8, 4, 8, 4), demonstrator=None).world == "custom"


def test_performance_warp_is_monotone_and_the_nominal_one_is_the_identity() -> None:
    f = np.linspace(0.0, 1.0, 101)
    assert [NOMINAL.warp(x) for x in f] == list(f)  # bit for bit: the fixed world stays as it was
    for p in (
        Performance(onset=0.04, speed=0.85),
        Performance(onset=-0.04, speed=1.15),
        Performance(onset=0.04, speed=1.15),
    ):
        w = np.array([p.warp(x) for x in f])
        assert np.all(np.diff(w) > 0) and p.warp(0.98) <= 0.995 + 1e-12 and w[0] == 0.0
    with pytest.raises(ConfigError, match="speed"):
        Performance(speed=3.0)
    with pytest.raises(ConfigError, match="amplitude"):
        DemonstratorVariation(amplitude=(1.2, 0.8))
    with pytest.raises(ConfigError, match="stance"):
        DemonstratorVariation(stance=20.0)


def test_variation_round_trips_and_draws_the_same_way_for_every_label() -> None:
    v = DemonstratorVariation()
    assert DemonstratorVariation.from_dict(v.to_dict()) == v
    a = v.draw(np.random.default_rng(3))
    b = v.draw(np.random.default_rng(3))
    assert a == b and a != v.draw(np.random.default_rng(4))
    with pytest.raises(ConfigError, match="unknown"):
        DemonstratorVariation.from_dict({"wobble": 1.0})


def test_recordings_of_one_combination_differ_and_the_actions_stay_apart() -> None:
    """Issue: two recordings of a combination differ on the demonstrator's hand path by at least
    a tenth of what separates the two actions there, and the actions stay apart."""
    rec = {
        (a, r): world.simulate_cycle("chick", a, 150.0, recording=r, config=QUICK, render_images=False)
        for a in tasks.ACTIONS
        for r in range(3)
    }
    within = [_hand_rms(rec[(a, 0)], rec[(a, r)]) for a in tasks.ACTIONS for r in (1, 2)]
    between = [_hand_rms(rec[("move-side", r)], rec[("move-up", s)]) for r in range(3) for s in range(3)]
    assert min(within) >= 0.1 * np.mean(between)
    shape_within = [_path_distance(rec[(a, 0)], rec[(a, r)]) for a in tasks.ACTIONS for r in (1, 2)]
    shape_between = [_path_distance(rec[("move-side", r)], rec[("move-up", s)]) for r in range(3) for s in range(3)]
    assert np.median(shape_within) < 0.6 * np.median(shape_between)  # the actions' paths stay apart
    for a in tasks.ACTIONS:  # every recording still performs its action on the toy
        for r in range(3):
            c = rec[(a, r)]
            n = c.config.phase_steps[0]
            lift = c.object_positions[:n, 2].max() - c.object_positions[0, 2]
            slide = np.linalg.norm(c.object_positions[n - 1, :2] - c.object_positions[0, :2])
            assert (lift > 0.04 and slide < 0.02) if a == "move-up" else (slide > 0.04 and lift < 0.01)


def test_the_fixed_world_replays_one_demonstration() -> None:
    a = world.simulate_cycle("chick", "move-up", 150.0, recording=0, config=FIXED_QUICK, render_images=False)
    b = world.simulate_cycle("chick", "move-up", 150.0, recording=1, config=FIXED_QUICK, render_images=False)
    before = FIXED_QUICK.phase_steps[0] + FIXED_QUICK.phase_steps[1]  # until the robot's noisy arms touch the toy
    np.testing.assert_array_equal(a.demonstrator_hands[:before], b.demonstrator_hands[:before])
    np.testing.assert_array_equal(a.joints[:before, :2], b.joints[:before, :2])  # the head tracks one toy path
    assert not np.array_equal(a.joints[:, 2:], b.joints[:, 2:])  # the robot's arm noise differs


def test_the_canonical_hand_over_carries_neither_action_nor_object() -> None:
    """The robot's designed arms before its action are one pose for every toy and action, and the
    passing (toy, head) is the same whatever action was shown."""
    steps = QUICK.phase_steps
    before = steps[0] + steps[1]
    plans = {
        (o, a): tasks.robot_plan(o, a, steps, "canonical").arms[: before + 1] for o in OBJECTS for a in tasks.ACTIONS
    }
    first = next(iter(plans.values()))
    for arms in plans.values():
        np.testing.assert_array_equal(arms, first)
    continuous = [tasks.robot_plan(o, "move-up", steps, "continuous").arms[before] for o in OBJECTS]
    assert not np.allclose(continuous[0], continuous[1])  # the old world's ready pose tells the toy
    cfg = dataclasses.replace(QUICK, demonstrator=None, pixel_noise=0.0)  # one demonstrator: compare the actions alone
    side = world.simulate_cycle("watering-can", "move-side", 195.0, config=cfg, render_images=False)
    up = world.simulate_cycle("watering-can", "move-up", 195.0, config=cfg, render_images=False)
    sl = slice(steps[0], before)
    np.testing.assert_array_equal(side.joints[sl, :2], up.joints[sl, :2])
    np.testing.assert_array_equal(side.object_positions[sl], up.object_positions[sl])
    old = dataclasses.replace(cfg, handover="continuous")
    side0 = world.simulate_cycle("watering-can", "move-side", 195.0, config=old, render_images=False)
    up0 = world.simulate_cycle("watering-can", "move-up", 195.0, config=old, render_images=False)
    assert np.abs(side0.object_positions[sl] - up0.object_positions[sl]).max() > 0.02  # where the old passing started


def test_the_robot_still_performs_each_action_after_the_common_receiving_pose() -> None:
    for o in OBJECTS:
        for a in tasks.ACTIONS:
            c = world.simulate_cycle(o, a, 180.0, config=QUICK, render_images=False)
            nd, npass, ni, _ = c.config.phase_steps
            s0, s1 = nd + npass, nd + npass + ni
            assert np.any(c.grasped[s0:s1] == world.GRASP_ROBOT), (o, a)
            lift = c.object_positions[s0:s1, 2].max() - c.object_positions[s0, 2]
            slide = np.linalg.norm(c.object_positions[s1 - 1, :2] - c.object_positions[s0, :2])
            assert (lift > 0.03) if a == "move-up" else (slide > 0.03 and lift < 0.01), (o, a, lift, slide)


def test_pixel_noise_is_seeded_and_has_its_spread() -> None:
    tiny = dataclasses.replace(QUICK, phase_steps=(8, 8, 8, 8))
    a = world.simulate_cycle("chick", "move-up", 180.0, config=tiny)
    b = world.simulate_cycle("chick", "move-up", 180.0, config=tiny)
    np.testing.assert_array_equal(a.images, b.images)
    clean = a.render(0).astype(np.float64)
    d = a.images[0].astype(np.float64) - clean
    inside = (clean > 10) & (clean < 245)  # away from the clipping at 0 and 255
    assert np.std(d[inside]) == pytest.approx(tiny.pixel_noise, rel=0.1)
