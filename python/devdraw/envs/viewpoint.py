"""``devdraw/Viewpoint-v0``: paper 2's imitative interaction cycle, one recorded step (400 ms) a step.

An episode is one cycle of :class:`devdraw.viewpoint.world.physics.CycleRun`, the same loop that
records paper 2's datasets: the demonstrator shows an action on a toy, passes it to the robot, the
robot acts on it, the demonstrator takes it back. The demonstration is scripted by ``reset``'s
options (``object``, ``action``, ``position``: the positional relation in degrees, ``recording``,
``base_seed``, the dataset's base seed); an option left out is drawn from the environment's
generator (seeded by ``reset(seed=...)``): one of the two toys, one of the two actions, one of the
trained relations, recording 0.

Action (9,): the robot's eight arm joints (radians, ``JOINT_NAMES[2:]``) at the end of the step,
clipped into their limits, and a grip command (the hands grip while it is ≥ 0.5; it matters only in
the imitation phase, the one phase in which the robot's hands touch the toy).

Observation (a dict): ``image`` (120, 160, 3) uint8, the head camera; ``joints`` (10,) radians,
the head (which the neck's PID turns to follow the toy) and the arms. ``info`` gives the
combination, the step, the phase and, where the imitation phase ends, the toy's ``lift`` and
``slide`` and the ``motion`` they amount to (the rule of paper 2's world check,
:func:`devdraw.viewpoint.learning.evaluation.motion_of`).

Reward: 1 at the step that ends the imitation phase if the toy moved as the demonstrated action
(lifted for move-up, slid for move-side), else 0; the episode terminates after the cycle's last
step. Fed the recording's arms and grip (``CycleRun.recording_arms``, ``recording_grip``) an
episode's observations are the recorded cycle's frames byte for byte (tested).
``render_mode="rgb_array"`` returns the head camera's image.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from devdraw.errors import ConfigError, ShapeError
from devdraw.viewpoint.learning.evaluation import motion_of
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.physics import CycleConfig, CycleRun
from devdraw.viewpoint.world.scene import OBJECTS

__all__ = ["ViewpointEnv"]

_OPTIONS = ("object", "action", "position", "recording", "base_seed")


class ViewpointEnv(gym.Env[dict[str, Any], np.ndarray]):
    """Paper 2's world as a Gymnasium environment (the module's docstring says what its actions,
    observations and reward are). ``config``: the cycle (default the varied world at the paper's
    length; ``CycleConfig.quick()`` is four times shorter); ``world``: a named world
    (``"varied"`` or ``"fixed"``) instead of ``config``."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2.5}

    def __init__(
        self, *, config: CycleConfig | None = None, world: str | None = None, render_mode: str | None = None
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if config is not None and world is not None:
            raise ConfigError("give a config or a world, not both")
        self.config = config if config is not None else CycleConfig.of_world(world or "varied")
        self.render_mode = render_mode
        lim = robot.joint_limits()
        self.action_space = spaces.Box(np.append(lim[2:, 0], 0.0), np.append(lim[2:, 1], 1.0), dtype=np.float64)
        h, w = 120, 160
        self.observation_space = spaces.Dict(
            {
                "image": spaces.Box(0, 255, (h, w, 3), dtype=np.uint8),
                "joints": spaces.Box(lim[:, 0], lim[:, 1], dtype=np.float64),
            }
        )
        self._run: CycleRun | None = None

    @property
    def run(self) -> CycleRun:
        """The cycle under way (after :meth:`reset`)."""
        if self._run is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        return self._run

    def _observation(self) -> dict[str, Any]:
        run = self.run
        assert run.image is not None  # the environment always renders
        return {"image": run.image, "joints": run.joints.copy()}

    def _info(self) -> dict[str, Any]:
        run = self.run
        return {
            "object": run.object,
            "action": run.action,
            "position": run.position,
            "recording": run.recording,
            "base_seed": run.seed,
            "step": run.k,
            "phase": tasks.PHASES[run.phase],
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        opts = dict(options or {})
        unknown = set(opts) - set(_OPTIONS)
        if unknown:
            raise ConfigError(f"unknown reset options {sorted(unknown)}; expected some of {', '.join(_OPTIONS)}")
        rng = self.np_random
        obj = opts.get("object", OBJECTS[int(rng.integers(len(OBJECTS)))])
        action = opts.get("action", tasks.ACTIONS[int(rng.integers(len(tasks.ACTIONS)))])
        position = opts.get("position", tasks.TRAINED_POSITIONS[int(rng.integers(len(tasks.TRAINED_POSITIONS)))])
        base_seed = int(opts["base_seed"]) if "base_seed" in opts else int(rng.integers(2**31))
        self._run = CycleRun(
            obj,
            action,
            position,
            recording=int(opts.get("recording", 0)),
            seed=base_seed,
            config=self.config,
            final_frame=True,
        )
        return self._observation(), self._info()

    def step(self, action: np.ndarray) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        run = self.run
        if run.done:
            raise gym.error.ResetNeeded("the cycle is over: call reset()")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (9,):
            raise ShapeError(f"an action is 8 arm joints and a grip command, (9,), got shape {a.shape}")
        ending_imitation = run.phase == 2 and run.k + 1 == sum(self.config.phase_steps[:3])
        run.step(a[:8], bool(a[8] >= 0.5))
        reward = 0.0
        info = self._info()
        if ending_imitation:
            path = np.asarray(run.imitation_path)
            lift, slide = float(path[:, 1].max() - path[0, 1]), float(path[-1, 0] - path[0, 0])
            motion = motion_of(lift, slide)
            info.update(lift=lift, slide=slide, motion=motion)
            reward = float(motion == run.action)
        return self._observation(), reward, run.done, False, info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return self._observation()["image"].copy()
