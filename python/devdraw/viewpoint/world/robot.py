"""The NAO of paper 2: two 4-DOF arms, a 2-DOF head and its camera, in the robot's torso frame.

Frames and units: the torso frame (Aldebaran's), x forward, y to the robot's left, z up, metres and
radians. Every NAO number comes from :mod:`devdraw.nao` (defined once in the Rust arm crate).

The ten recorded joints, in this order (:data:`JOINT_NAMES`)::

    HeadYaw, HeadPitch,
    LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll,
    RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll

Arm chain (Aldebaran's documentation): the shoulder sits at (0, ±SHOULDER_OFFSET_Y,
SHOULDER_OFFSET_Z); ShoulderPitch turns about y (positive lowers the arm), ShoulderRoll about z,
the elbow sits at (UPPER_ARM_LENGTH, ±ELBOW_OFFSET_Y, 0) further on, ElbowYaw turns about the upper
arm's x axis, ElbowRoll about z, the wrist is LOWER_ARM_LENGTH and the hand frame HAND_OFFSET_X
further along x. The head turns HeadYaw about z at (0, 0, NECK_OFFSET_Z), then HeadPitch about y
(positive looks down); a camera sits at its position in the head frame, pitched down by its pitch.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from devdraw import nao
from devdraw.errors import ConfigError, ShapeError, UnreachableError

__all__ = [
    "JOINT_NAMES",
    "ARM_JOINTS",
    "CAMERAS",
    "joint_limits",
    "scale_joints",
    "unscale_joints",
    "clip_joints",
    "arm_points",
    "arm_ik",
    "head_rotation",
    "CameraPose",
    "camera_pose",
    "clamp_head",
]

JOINT_NAMES: tuple[str, ...] = (
    "HeadYaw",
    "HeadPitch",
    "LShoulderPitch",
    "LShoulderRoll",
    "LElbowYaw",
    "LElbowRoll",
    "RShoulderPitch",
    "RShoulderRoll",
    "RElbowYaw",
    "RElbowRoll",
)
"""The ten recorded joints, in the order of every joint array in this package."""

ARM_JOINTS: dict[str, slice] = {"left": slice(2, 6), "right": slice(6, 10)}
"""Where each arm's four joints (ShoulderPitch, ShoulderRoll, ElbowYaw, ElbowRoll) sit in a joint row."""

CAMERAS: tuple[str, ...] = ("bottom", "top")
"""NAO's two head cameras: ``bottom`` (the mouth, paper 2's camera) and ``top`` (the forehead)."""


@lru_cache(maxsize=1)
def joint_limits() -> np.ndarray:
    """Limits of the ten joints, shape (10, 2) float64 radians, rows (min, max) in JOINT_NAMES order."""
    lim = np.array([nao.JOINT_LIMITS[n] for n in JOINT_NAMES], dtype=np.float64)
    lim.setflags(write=False)
    return lim


def _check_joints(q: np.ndarray, name: str) -> np.ndarray:
    q = np.asarray(q)
    if q.ndim == 0 or q.shape[-1] != len(JOINT_NAMES):
        raise ShapeError(f"{name} must end in a dimension of {len(JOINT_NAMES)} joints, got shape {q.shape}")
    return q


def scale_joints(q: np.ndarray, *, dtype: type = np.float32) -> np.ndarray:
    """Scale joint angles (..., 10) radians to [-1, 1] by their limits (paper 2, section 3.2).

    ``-1`` is a joint's lower limit and ``+1`` its upper limit; the result has ``dtype``.
    """
    q = _check_joints(q, "joint angles")
    lim = joint_limits()
    return (2.0 * (q - lim[:, 0]) / (lim[:, 1] - lim[:, 0]) - 1.0).astype(dtype)


def unscale_joints(s: np.ndarray) -> np.ndarray:
    """Invert :func:`scale_joints`: values (..., 10) in [-1, 1] to radians, float64."""
    s = _check_joints(s, "scaled joints")
    lim = joint_limits()
    return lim[:, 0] + (np.asarray(s, dtype=np.float64) + 1.0) * 0.5 * (lim[:, 1] - lim[:, 0])


def clip_joints(q: np.ndarray) -> np.ndarray:
    """Clip joint angles (..., 10) radians into their limits; HeadPitch also into its yaw-dependent range."""
    q = np.array(_check_joints(q, "joint angles"), dtype=np.float64)
    lim = joint_limits()
    q = np.clip(q, lim[:, 0], lim[:, 1])
    flat = q.reshape(-1, len(JOINT_NAMES))
    for row in flat:
        lo, hi = nao.head_pitch_limits(float(row[0]))
        row[1] = min(max(row[1], lo), hi)
    return flat.reshape(q.shape)


def _rot_x(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def _rot_y(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _rot_z(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _side_sign(side: str) -> float:
    if side == "left":
        return 1.0
    if side == "right":
        return -1.0
    raise ConfigError(f"unknown arm side {side!r}; expected 'left' or 'right'")


def arm_points(q_arm: np.ndarray, side: str) -> np.ndarray:
    """Forward kinematics of one 4-DOF arm.

    ``q_arm`` (..., 4) radians: ShoulderPitch, ShoulderRoll, ElbowYaw, ElbowRoll of the ``side``
    ("left" or "right") arm. Returns (..., 4, 3) metres in the torso frame: shoulder, elbow, wrist
    and hand-frame positions.
    """
    q = np.asarray(q_arm, dtype=np.float64)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ShapeError(f"arm joints must end in a dimension of 4, got shape {q.shape}")
    sign = _side_sign(side)
    shoulder = np.array([0.0, sign * nao.SHOULDER_OFFSET_Y, nao.SHOULDER_OFFSET_Z])
    r_upper = _rot_y(q[..., 0]) @ _rot_z(q[..., 1])
    elbow = shoulder + r_upper @ np.array([nao.UPPER_ARM_LENGTH, sign * nao.ELBOW_OFFSET_Y, 0.0])
    r_lower = r_upper @ _rot_x(q[..., 2]) @ _rot_z(q[..., 3])
    x_lower = r_lower[..., :, 0]
    wrist = elbow + nao.LOWER_ARM_LENGTH * x_lower
    hand = wrist + nao.HAND_OFFSET_X * x_lower
    shoulder_b = np.broadcast_to(shoulder, elbow.shape)
    return np.stack([shoulder_b, elbow, wrist, hand], axis=-2)


def _arm_limits(side: str) -> np.ndarray:
    prefix = "L" if side == "left" else "R"
    names = ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll")
    return np.array([nao.JOINT_LIMITS[prefix + n] for n in names], dtype=np.float64)


def arm_ik(
    targets: np.ndarray,
    side: str,
    *,
    rest: np.ndarray,
    iterations: int = 60,
    tolerance: float = 1e-4,
) -> np.ndarray:
    """Joint angles that put one arm's hand frame on each target (inverse kinematics).

    ``targets`` (T, 3) metres in the torso frame; ``rest`` (4,) the posture the solution leans
    towards in the arm's redundant direction (four joints, three coordinates), and the start of
    the iteration. Damped least squares on all targets at once, inside the joint limits.
    Returns (T, 4) radians. Raises :class:`~devdraw.UnreachableError` when a target stays farther
    than ``tolerance`` metres from the hand.
    """
    x = np.asarray(targets, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3 or len(x) == 0:
        raise ShapeError(f"targets must have shape (T, 3) with T >= 1, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise UnreachableError("IK targets hold NaN or infinity")
    lim = _arm_limits(side)
    rest = np.clip(np.asarray(rest, dtype=np.float64), lim[:, 0], lim[:, 1])
    q = np.broadcast_to(rest, (len(x), 4)).copy()
    eps = 1e-6
    damping = 1e-3
    posture_gain = 0.1
    for _ in range(iterations):
        hand = arm_points(q, side)[:, 3]
        err = x - hand
        if np.max(np.linalg.norm(err, axis=1)) < tolerance * 0.1:
            break
        jac = np.empty((len(x), 3, 4))
        for j in range(4):
            dq = q.copy()
            dq[:, j] += eps
            jac[:, :, j] = (arm_points(dq, side)[:, 3] - hand) / eps
        jjt = jac @ np.swapaxes(jac, 1, 2) + damping**2 * np.eye(3)
        pinv = np.swapaxes(jac, 1, 2) @ np.linalg.inv(jjt)  # (T, 4, 3)
        step = (pinv @ err[:, :, None])[:, :, 0]
        null = np.eye(4) - pinv @ jac
        step += posture_gain * (null @ (rest - q)[:, :, None])[:, :, 0]
        q = np.clip(q + step, lim[:, 0], lim[:, 1])
    miss = np.linalg.norm(x - arm_points(q, side)[:, 3], axis=1)
    if np.max(miss) > tolerance:
        worst = int(np.argmax(miss))
        raise UnreachableError(
            f"{side} hand cannot reach {x[worst].round(4).tolist()} m within the joint limits "
            f"(misses by {miss[worst] * 1000:.1f} mm)"
        )
    return q


def head_rotation(head_yaw: float | np.ndarray, head_pitch: float | np.ndarray) -> np.ndarray:
    """Rotation (..., 3, 3) of the head frame in the torso frame: Rz(HeadYaw) Ry(HeadPitch)."""
    return _rot_z(np.asarray(head_yaw, dtype=np.float64)) @ _rot_y(np.asarray(head_pitch, dtype=np.float64))


@dataclass(frozen=True)
class CameraPose:
    """A camera's pose in the torso frame.

    ``position`` (3,) metres; ``rotation`` (3, 3) whose columns are the camera's forward (optical
    axis), left and up directions in the torso frame.
    """

    position: np.ndarray
    rotation: np.ndarray


def _camera_constants(camera: str) -> tuple[np.ndarray, float]:
    if camera == "bottom":
        return np.asarray(nao.BOTTOM_CAMERA_POSITION, dtype=np.float64), nao.BOTTOM_CAMERA_PITCH
    if camera == "top":
        return np.asarray(nao.TOP_CAMERA_POSITION, dtype=np.float64), nao.TOP_CAMERA_PITCH
    raise ConfigError(f"unknown camera {camera!r}; expected one of {CAMERAS}")


def camera_pose(head_yaw: float, head_pitch: float, *, camera: str = "bottom") -> CameraPose:
    """Pose of a head camera (``"bottom"`` or ``"top"``) for head joints in radians."""
    offset, pitch = _camera_constants(camera)
    r_head = head_rotation(head_yaw, head_pitch)
    position = np.array([0.0, 0.0, nao.NECK_OFFSET_Z]) + r_head @ offset
    rotation = r_head @ _rot_y(np.asarray(pitch))
    return CameraPose(position=position, rotation=rotation)


def clamp_head(head_yaw: float, head_pitch: float) -> tuple[float, float]:
    """Clamp head joints (radians) into HeadYaw's limits and HeadPitch's yaw-dependent limits."""
    lo, hi = nao.JOINT_LIMITS["HeadYaw"]
    yaw = min(max(float(head_yaw), lo), hi)
    plo, phi = nao.head_pitch_limits(yaw)
    return yaw, min(max(float(head_pitch), plo), phi)
