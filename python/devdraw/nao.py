"""NAO V4/V5 constants (metres, radians, rad/s), read from the Rust arm crate where they are defined once.

``JOINT_LIMITS`` maps Aldebaran joint names to ``(min, max)``; :func:`head_pitch_limits` gives the
HeadPitch range allowed at a HeadYaw (the head would otherwise hit the shoulders).
"""

from __future__ import annotations

from devdraw._core import NAO as _NAO
from devdraw._core import head_pitch_limits

SHOULDER_OFFSET_Y: float = _NAO["SHOULDER_OFFSET_Y"]
SHOULDER_OFFSET_Z: float = _NAO["SHOULDER_OFFSET_Z"]
UPPER_ARM_LENGTH: float = _NAO["UPPER_ARM_LENGTH"]
ELBOW_OFFSET_Y: float = _NAO["ELBOW_OFFSET_Y"]
LOWER_ARM_LENGTH: float = _NAO["LOWER_ARM_LENGTH"]
HAND_OFFSET_X: float = _NAO["HAND_OFFSET_X"]
NECK_OFFSET_Z: float = _NAO["NECK_OFFSET_Z"]
TOP_CAMERA_POSITION: tuple[float, float, float] = tuple(_NAO["TOP_CAMERA_POSITION"])
TOP_CAMERA_PITCH: float = _NAO["TOP_CAMERA_PITCH"]
BOTTOM_CAMERA_POSITION: tuple[float, float, float] = tuple(_NAO["BOTTOM_CAMERA_POSITION"])
BOTTOM_CAMERA_PITCH: float = _NAO["BOTTOM_CAMERA_PITCH"]
CAMERA_HFOV: float = _NAO["CAMERA_HFOV"]
CAMERA_VFOV: float = _NAO["CAMERA_VFOV"]
CAMERA_RESOLUTION: tuple[int, int] = tuple(_NAO["CAMERA_RESOLUTION"])  # (width, height)
ROLL_JOINT_MAX_SPEED: float = _NAO["ROLL_JOINT_MAX_SPEED"]
SUSTAINED_SPEED_FRACTION: float = _NAO["SUSTAINED_SPEED_FRACTION"]
JOINT_LIMITS: dict[str, tuple[float, float]] = dict(_NAO["JOINT_LIMITS"])
HEAD_PITCH_LIMITS_DEG: tuple[tuple[float, float, float], ...] = tuple(
    tuple(r) for r in _NAO["HEAD_PITCH_LIMITS_DEG"]
)

__all__ = [name for name in dir() if name.isupper()] + ["head_pitch_limits"]
