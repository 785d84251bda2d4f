"""devdraw/Viewpoint-v0: the recording's arms stepped through the environment give the recorded
cycle byte for byte (the one loop of paper 2's world), the API checker, seeding, the reward of the
world check, and bad actions and options."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="needs the gym extra: pip install 'devdraw[gym]'")
pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
import devdraw.envs  # noqa: F401  (registers devdraw/...)
from devdraw.envs.viewpoint import ViewpointEnv
from devdraw.errors import ConfigError, ShapeError
from devdraw.viewpoint.world.physics import CycleConfig, CycleRun, simulate_cycle
from gymnasium.utils.env_checker import check_env

QUICK = CycleConfig.quick()


def _replay(env: ViewpointEnv, options: dict) -> tuple[list[dict], list[float], list[dict]]:
    """The recording's own arms and grip, stepped through ``env``."""
    obs, info = env.reset(options=options)
    rec = CycleRun(
        options["object"],
        options["action"],
        options["position"],
        recording=options["recording"],
        seed=options["base_seed"],
        config=env.config,
        render_images=False,
    )
    arms, grip = rec.recording_arms(), rec.recording_grip()
    frames, rewards, infos = [obs], [], [info]
    for k in range(rec.total):
        obs, reward, terminated, truncated, info = env.step(np.append(arms[k + 1], float(grip[k])))
        assert terminated == (k == rec.total - 1) and not truncated
        frames.append(obs)
        rewards.append(reward)
        infos.append(info)
    return frames, rewards, infos


@pytest.mark.parametrize(
    ("world", "combination"),
    [("varied", ("chick", "move-side", 120.0, 1)), ("fixed", ("watering-can", "move-up", 300.0, 0))],
)
def test_the_recordings_arms_through_the_env_give_the_recorded_cycle_byte_for_byte(world, combination):
    obj, action, position, recording = combination
    config = CycleConfig.of_world(world).quick_of()
    env = ViewpointEnv(config=config)
    options = {"object": obj, "action": action, "position": position, "recording": recording, "base_seed": 7}
    frames, rewards, infos = _replay(env, options)
    cycle = simulate_cycle(obj, action, position, recording=recording, seed=7, config=config)
    T = len(cycle)
    assert len(frames) == T + 1  # and the state after the cycle
    np.testing.assert_array_equal(np.stack([f["image"] for f in frames[:T]]), cycle.images)
    np.testing.assert_array_equal(np.stack([f["joints"] for f in frames[:T]]), cycle.joints)
    assert [i["phase"] for i in infos[:T]] == [
        ("demonstration", "pass_to_robot", "imitation", "pass_back")[p] for p in cycle.phases
    ]
    # the recorded imitation performs the demonstrated action: the world check pays 1, once
    end = [i for i in infos if "motion" in i]
    assert len(end) == 1 and end[0]["motion"] == action and end[0]["step"] == sum(config.phase_steps[:3])
    assert sum(rewards) == 1.0


def test_a_robot_that_keeps_still_earns_nothing():
    env = ViewpointEnv(config=QUICK)
    obs, _ = env.reset(seed=0, options={"object": "chick", "action": "move-up"})
    still = np.append(obs["joints"][2:], 1.0)  # grips, but never moves its arms
    total, infos = 0.0, []
    for _ in range(QUICK.total_steps):
        obs, reward, terminated, _, info = env.step(still)
        total += reward
        infos.append(info)
    assert terminated and total == 0.0
    (end,) = [i for i in infos if "motion" in i]
    assert end["motion"] == "none" and abs(end["lift"]) < 0.01


@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
def test_the_api_checker_passes():
    check_env(ViewpointEnv(config=QUICK), skip_render_check=True)


def test_reset_is_seeded_and_make_registers_it():
    env = gym.make("devdraw/Viewpoint-v0", config=QUICK, render_mode="rgb_array")
    a, ia = env.reset(seed=5)
    b, ib = env.reset(seed=5)
    assert ia == ib
    np.testing.assert_array_equal(a["image"], b["image"])
    others = [env.reset(seed=s)[1] for s in range(6, 12)]
    assert any(o != ia for o in others)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    env.close()


def test_bad_actions_and_options_are_one_line_errors():
    env = ViewpointEnv(config=QUICK)
    with pytest.raises(gym.error.ResetNeeded, match="call reset"):
        env.step(np.zeros(9))
    env.reset(seed=0)
    with pytest.raises(ShapeError, match=r"8 arm joints and a grip command, \(9,\)"):
        env.step(np.zeros(8))
    with pytest.raises(ConfigError, match="unknown reset options"):
        env.reset(options={"obj": "chick"})
    with pytest.raises(ConfigError, match="unknown object"):
        env.reset(options={"object": "teapot"})
    with pytest.raises(ConfigError, match="a config or a world"):
        ViewpointEnv(config=QUICK, world="fixed")
