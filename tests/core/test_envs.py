"""Gymnasium environments: the API checker, seeding, a random-policy rollout, rendering, and the
stepped physics against the whole-trajectory execution the experiments use, byte for byte."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="needs the gym extra: pip install 'devdraw[gym]'")
import devdraw.envs  # noqa: F401  (registers devdraw/...)
from devdraw.arm import NaoArm
from devdraw.envs import DrawingTabletEnv
from gymnasium.utils.env_checker import check_env


# The checker recommends actions in [-1, 1]; these are joint targets in radians by design
# (gymnasium.wrappers.RescaleAction gives the normalised form). Every other warning fails.
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
@pytest.mark.parametrize("kwargs", [{}, {"target": "circle_R"}, {"side": "left", "target": "square_L"}])
def test_the_api_checker_passes(kwargs):
    check_env(DrawingTabletEnv(**kwargs), skip_render_check=True)


def test_a_random_policy_rollout_is_seeded_and_renders():
    def rollout(seed):
        env = gym.make("devdraw/DrawingTablet-v0", target="circle_R", max_steps=40, render_mode="rgb_array")
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        out, rewards, truncated = [obs["joints"]], [], False
        while not truncated:
            obs, r, terminated, truncated, _ = env.step(env.action_space.sample())
            assert not terminated and env.observation_space.contains(obs)
            out.append(obs["joints"])
            rewards.append(r)
        frame = env.render()
        env.close()
        return np.array(out), np.array(rewards), frame

    a, ra, frame = rollout(3)
    b, rb, _ = rollout(3)
    c, _, _ = rollout(4)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ra, rb)
    assert not np.array_equal(a, c)
    assert len(a) == 41 and np.all(ra <= 0)
    assert frame.dtype == np.uint8 and frame.shape == (320, 320, 3) and frame.std() > 0


def test_stepping_the_env_gives_the_experiments_execution_byte_for_byte():
    env = DrawingTabletEnv(target="triangle_R", max_steps=100)
    obs, info = env.reset(seed=11)
    arm = NaoArm("right")
    start = arm.inverse(env.path[0])
    # a smooth circle of joint targets (what a controller sends)
    t = np.linspace(0, 2 * np.pi, 60)
    targets = start + 0.15 * np.stack([np.sin(t), 1 - np.cos(t)], axis=1)
    frames = [obs]
    for q in targets:
        frames.append(env.step(q)[0])
    whole = arm.execute(
        np.vstack([start, targets]), motor=env.motor, tablet=env.tablet, seed=info["motor_seed"], start=start
    )
    np.testing.assert_array_equal(np.array([f["joints"] for f in frames]), whole.joints)
    np.testing.assert_array_equal(np.array([f["proximity"] for f in frames]), whole.in_proximity.astype(np.int64))
    seen = whole.in_proximity
    np.testing.assert_array_equal(np.array([f["pen"] for f in frames])[seen], whole.reading[seen])


def test_the_start_and_the_reward():
    env = DrawingTabletEnv(target="circle_R")
    obs, info = env.reset(seed=0)
    assert np.linalg.norm(info["pen_true"] - env.path[0]) < 1e-9  # the path's first point
    _, r, _, _, _ = env.step(obs["joints"])
    assert -0.002 < r <= 0.0
    obs, _ = env.reset(seed=0, options={"start": (-0.5, 1.0)})
    assert np.allclose(obs["joints"], (-0.5, 1.0))
    free = DrawingTabletEnv()
    free.reset(seed=0)
    assert free.step(free.action_space.sample())[1] == 0.0
    with pytest.raises(Exception, match="reset"):
        DrawingTabletEnv().step(np.zeros(2))
