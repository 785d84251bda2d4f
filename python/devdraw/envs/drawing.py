"""``devdraw/DrawingTablet-v0``: one NAO arm with a pen over paper 1's tablet, one frame a step.

Action: the joint targets (ShoulderRoll, ElbowRoll) in radians for the next frame (30 fps),
clipped into the joint limits by the motor, as :meth:`devdraw.arm.NaoArm.execute` does; the step
is :class:`devdraw.arm.ArmRun`'s, the one copy of the motor's physics (lag, speed limit, noise
that grows with outward speed, the pen's bounce), so a rollout and an execution of the same
targets with the same seed give the same frames.

Observation (a dict): ``joints`` (2,) the actual joints (rad); ``pen`` (2,) the tablet's reading
(m, tablet frame; the last reading is held while the pen is out of proximity, zeros before the
first); ``proximity`` 1 when the tablet senses the pen this frame, else 0.

With a target path (``target``: a paper-1 shape name such as ``"circle_R"``, placed at the tablet's
centre with radius ``target_radius``, or any (K, 2) array of points in metres), the reward is
minus the true pen tip's distance to the path (m), and the episode starts at the path's first
point; without one the reward is 0 and the arm starts over the tablet's centre. An episode is
truncated after ``max_steps`` steps; it never terminates on its own. ``render_mode="rgb_array"``
draws the tablet, the arm and the pen's trace.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from devdraw.arm import ArmFrame, ArmRun, MotorModel, NaoArm, PenTablet
from devdraw.errors import ConfigError, ShapeError

__all__ = ["DrawingTabletEnv"]


class DrawingTabletEnv(gym.Env[dict[str, Any], np.ndarray]):
    """Paper 1's drawing world as a Gymnasium environment (the module's docstring says what
    its actions, observations and reward are)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        *,
        side: str = "right",
        target: str | np.ndarray | None = None,
        target_radius: float = 0.025,
        max_steps: int = 300,
        motor: MotorModel | None = None,
        tablet: PenTablet | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if int(max_steps) < 1:
            raise ConfigError(f"max_steps must be >= 1, got {max_steps}")
        self.arm = NaoArm(side)
        self.motor = MotorModel() if motor is None else motor
        self.tablet = PenTablet.default() if tablet is None else tablet
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self.path = self._path(target, float(target_radius))
        lim = np.asarray(self.arm.limits, dtype=np.float64)
        self.action_space = spaces.Box(lim[:, 0], lim[:, 1], dtype=np.float64)
        (x0, x1), (y0, y1) = self.tablet.x_range, self.tablet.y_range
        self._pen_low, self._pen_high = np.array([x0, y0]), np.array([x1, y1])
        self.observation_space = spaces.Dict(
            {
                "joints": spaces.Box(lim[:, 0], lim[:, 1], dtype=np.float64),
                "pen": spaces.Box(self._pen_low, self._pen_high, dtype=np.float64),
                "proximity": spaces.Discrete(2),
            }
        )
        self._run: ArmRun | None = None
        self._trace: list[np.ndarray] = []
        self._pen = np.zeros(2)
        self._joints = np.zeros(2)

    def _path(self, target: str | np.ndarray | None, radius: float) -> np.ndarray | None:
        if target is None:
            return None
        if isinstance(target, str):
            from devdraw.drawing.shapes import demonstration

            return demonstration(target, center=(0.0, 0.0), radius=radius, n_steps=200)
        path = np.asarray(target, dtype=np.float64)
        if path.ndim != 2 or path.shape[1] != 2 or len(path) < 1 or not np.all(np.isfinite(path)):
            raise ShapeError(f"target must be a shape name or finite points of shape (K, 2), got {path.shape}")
        return path

    def _observe(self, f: ArmFrame) -> dict[str, Any]:
        self._joints = f.joints
        if f.in_proximity:
            self._pen = np.clip(f.reading, self._pen_low, self._pen_high)
        return {"joints": f.joints.copy(), "pen": self._pen.copy(), "proximity": np.int64(f.in_proximity)}

    def _reward(self, f: ArmFrame) -> float:
        if self.path is None:
            return 0.0
        return -float(np.min(np.linalg.norm(self.path - f.pen, axis=1)))

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """``options={"start": (q1, q2)}`` starts at that pose (radians) instead of the path's
        first point (or the tablet's centre)."""
        super().reset(seed=seed)
        options = options or {}
        if "start" in options:
            start = np.asarray(options["start"], dtype=np.float64)
        else:
            point = self.path[0] if self.path is not None else np.zeros(2)
            start = self.arm.inverse(point)
        motor_seed = int(self.np_random.integers(0, 2**63 - 1))
        self._run = self.arm.run(start, motor=self.motor, tablet=self.tablet, seed=motor_seed)
        self._pen = np.zeros(2)
        f = self._run.first
        self._trace = [f.pen]
        return self._observe(f), {"pen_true": f.pen, "pen_height": f.pen_height, "motor_seed": motor_seed}

    def step(self, action: np.ndarray) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        if self._run is None:
            raise ConfigError("call reset() before step()")
        f = self._run.step(np.asarray(action, dtype=np.float64))
        self._trace.append(f.pen)
        truncated = self._run.n_steps >= self.max_steps
        return self._observe(f), self._reward(f), False, truncated, {"pen_true": f.pen, "pen_height": f.pen_height}

    def render(self) -> np.ndarray | None:
        """The tablet (grey frame), the target path (light grey), the pen's trace (blue) and the
        arm (orange), seen from above with the robot at the bottom: (320, 320, 3) uint8."""
        if self.render_mode != "rgb_array":
            return None
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import Rectangle

        fig = Figure(figsize=(4, 4), dpi=80)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        (x0, x1), (y0, y1) = self.tablet.x_range, self.tablet.y_range
        ax.add_patch(Rectangle((y0, x0), y1 - y0, x1 - x0, fill=False, color="0.5"))
        if self.path is not None:
            ax.plot(self.path[:, 1], self.path[:, 0], color="0.75", lw=3)
        if self._trace:
            tr = np.asarray(self._trace)
            ax.plot(tr[:, 1], tr[:, 0], color="C0", lw=1.5)
            q = self._joints
            arm = np.array([self.arm.shoulder, self.arm.elbow(q), self.arm.forward(q)])
            ax.plot(arm[:, 1], arm[:, 0], color="C1", lw=3, marker="o")
        ax.set_aspect("equal")
        ax.invert_xaxis()  # y points left: the robot's view from behind, seen from above
        ax.set_axis_off()
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()
