"""The robot's neck PID in paper 2's world (:class:`Neck`): it turns the head so the toy's centroid
(the centre of its bounding box) stays at the image centre: on the centroid's image offset, as
horizontal and vertical angles, at 10 Hz, within HeadYaw's limits and HeadPitch's yaw-dependent
limits (no integration while saturated)."""

from __future__ import annotations

import math

import numpy as np

from devdraw import nao
from devdraw.viewpoint.world import robot
from devdraw.viewpoint.world.cycle_config import PIDGains

__all__ = ["Neck"]


class Neck:
    """Projects a point into the head camera and runs the PID, with plain floats (it runs often)."""

    def __init__(self, camera: str, gains: PIDGains, dt: float) -> None:
        offset = nao.BOTTOM_CAMERA_POSITION if camera == "bottom" else nao.TOP_CAMERA_POSITION
        self.offset = tuple(float(x) for x in offset)
        self.cam_pitch = float(nao.BOTTOM_CAMERA_PITCH if camera == "bottom" else nao.TOP_CAMERA_PITCH)
        self.gains = gains
        self.dt = dt
        self.yaw = 0.0
        self.pitch = 0.0
        self.integral = [0.0, 0.0]
        self.previous: list[float] | None = None

    def angles(self, p: np.ndarray) -> tuple[float, float]:
        """Horizontal and vertical angles (left and up positive) of a world point in the camera."""
        x, y, z = float(p[0]), float(p[1]), float(p[2]) - nao.NECK_OFFSET_Z
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        x, y = cy * x + sy * y, -sy * x + cy * y  # undo HeadYaw
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        x, z = cp * x - sp * z, sp * x + cp * z  # undo HeadPitch (about y)
        x, y, z = x - self.offset[0], y - self.offset[1], z - self.offset[2]
        cc, sc = math.cos(self.cam_pitch), math.sin(self.cam_pitch)
        x, z = cc * x - sc * z, sc * x + cc * z  # undo the camera's pitch
        return math.atan2(y, x), math.atan2(z, x)

    def pixel(self, p: np.ndarray) -> tuple[float, float]:
        """Where the world point ``p`` (3,) appears in the image with the head as it is now: (u
        right, v down) pixels."""
        w, h = nao.CAMERA_RESOLUTION
        fx = 0.5 * w / math.tan(0.5 * nao.CAMERA_HFOV)
        fy = 0.5 * h / math.tan(0.5 * nao.CAMERA_VFOV)
        a_h, a_v = self.angles(p)
        return (0.5 * w - fx * math.tan(a_h), 0.5 * h - fy * math.tan(a_v))

    def update(self, target: np.ndarray) -> None:
        """One PID step towards centring ``target`` (3,)."""
        g = self.gains
        e = self.angles(target)
        d = [0.0, 0.0] if self.previous is None else [(e[i] - self.previous[i]) / self.dt for i in range(2)]
        self.previous = [e[0], e[1]]
        rate = []
        for i in range(2):
            r = g.kp * e[i] + g.ki * (self.integral[i] + e[i] * self.dt) + g.kd * d[i]
            rate.append(max(-g.max_speed, min(g.max_speed, r)))
        yaw = self.yaw + rate[0] * self.dt
        pitch = self.pitch - rate[1] * self.dt  # the object above the centre: look up (pitch down)
        cy, cp = robot.clamp_head(yaw, pitch)
        if cy == yaw:
            self.integral[0] += e[0] * self.dt
        if cp == pitch:
            self.integral[1] += e[1] * self.dt
        self.yaw, self.pitch = cy, cp

    def settle(self, target: np.ndarray, iterations: int = 200) -> None:
        """Run the PID on a still target until it has settled; then forget its history."""
        for _ in range(iterations):
            self.update(target)
        self.integral = [0.0, 0.0]
        self.previous = None
