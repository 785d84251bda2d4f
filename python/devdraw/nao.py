"""NAO V4/V5 constants (metres, radians, rad/s), read from the Rust arm crate where they are defined once.

``crates/planar_arm/src/nao.rs`` holds every value; the extension exports them all as one dict
(``devdraw._core.NAO``, built by iterating the crate's list, so the binding names none), and this
module gives each a Python type (a test checks that the two sets of names are the same).
``JOINT_LIMITS`` maps Aldebaran joint names to ``(min, max)``; :func:`head_pitch_limits` gives the
HeadPitch range allowed at a HeadYaw (the head would otherwise hit the shoulders).
"""

from __future__ import annotations

from typing import Any

from devdraw._core import NAO as _NAO
from devdraw._core import head_pitch_limits


def _number(name: str) -> float:
    return float(_NAO[name])


def _vector3(name: str) -> tuple[float, float, float]:
    x, y, z = _NAO[name]
    return (float(x), float(y), float(z))


def _row(r: Any) -> tuple[float, float, float]:
    a, b, c = r
    return (float(a), float(b), float(c))


SHOULDER_OFFSET_Y: float = _number("SHOULDER_OFFSET_Y")
SHOULDER_OFFSET_Z: float = _number("SHOULDER_OFFSET_Z")
UPPER_ARM_LENGTH: float = _number("UPPER_ARM_LENGTH")
ELBOW_OFFSET_Y: float = _number("ELBOW_OFFSET_Y")
LOWER_ARM_LENGTH: float = _number("LOWER_ARM_LENGTH")
HAND_OFFSET_X: float = _number("HAND_OFFSET_X")
NECK_OFFSET_Z: float = _number("NECK_OFFSET_Z")
TOP_CAMERA_POSITION: tuple[float, float, float] = _vector3("TOP_CAMERA_POSITION")
TOP_CAMERA_PITCH: float = _number("TOP_CAMERA_PITCH")
BOTTOM_CAMERA_POSITION: tuple[float, float, float] = _vector3("BOTTOM_CAMERA_POSITION")
BOTTOM_CAMERA_PITCH: float = _number("BOTTOM_CAMERA_PITCH")
CAMERA_HFOV: float = _number("CAMERA_HFOV")
CAMERA_VFOV: float = _number("CAMERA_VFOV")
CAMERA_RESOLUTION: tuple[int, int] = (int(_NAO["CAMERA_RESOLUTION"][0]), int(_NAO["CAMERA_RESOLUTION"][1]))
"""(width, height) in pixels."""
ROLL_JOINT_MAX_SPEED: float = _number("ROLL_JOINT_MAX_SPEED")
SUSTAINED_SPEED_FRACTION: float = _number("SUSTAINED_SPEED_FRACTION")
HAND_CONTACT_RADIUS: float = _number("HAND_CONTACT_RADIUS")
"""The NAO hand's contact circle in paper 2's world, metres (devdraw's value, no NAO source)."""
JOINT_LIMITS: dict[str, tuple[float, float]] = {
    name: (float(lo), float(hi)) for name, (lo, hi) in _NAO["JOINT_LIMITS"].items()
}
HEAD_PITCH_LIMITS_DEG: tuple[tuple[float, float, float], ...] = tuple(_row(r) for r in _NAO["HEAD_PITCH_LIMITS_DEG"])
"""Rows (HeadYaw, HeadPitch min, HeadPitch max), degrees."""

__all__ = [name for name in dir() if name.isupper() and not name.startswith("_")] + ["head_pitch_limits"]
