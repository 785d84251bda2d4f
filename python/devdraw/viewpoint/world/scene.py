"""The room of paper 2: the table, the two toys, the demonstrator's body, and the layout.

World frame = the robot's torso frame (x forward, y left, z up, metres). The table is a round
table whose top is level with the torso origin; the robot sits at its edge. The demonstrator sits
around the same table at a positional relation theta: measured counterclockwise (seen from
above) around the table centre from the robot, so 180 degrees is face to face and 120 degrees sits
to the robot's front-right. The demonstrator works at a spot in front of themselves on the table;
the robot works at a spot in front of itself.

The toys are built from analytic primitives in their own frame (x the way they face, y left,
z up, origin at the centre of their bounding box); :func:`object_primitives` places them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Literal

import numpy as np

from devdraw.errors import ConfigError
from devdraw.viewpoint.world.render import Box, Capsule, Cylinder, Disk, Ellipsoid, Primitive

__all__ = [
    "OBJECTS",
    "LABEL_TABLE",
    "LABEL_OBJECT",
    "LABEL_DEMONSTRATOR",
    "LABEL_ROBOT",
    "TABLE_CENTER",
    "TABLE_RADIUS",
    "TABLE_HEIGHT",
    "ROBOT_WORKSPOT",
    "EllipsoidPart",
    "SegmentPart",
    "ToyPart",
    "ObjectModel",
    "object_model",
    "object_primitives",
    "table_primitive",
    "demonstrator_frame",
    "DemonstratorPose",
    "demonstrator_primitives",
    "robot_arm_primitives",
    "rot_z",
    "rot_axis",
]

OBJECTS: tuple[str, ...] = ("chick", "watering-can")
"""The two manipulated toys of paper 2."""

LABEL_TABLE = 1
LABEL_OBJECT = 2
LABEL_DEMONSTRATOR = 3
LABEL_ROBOT = 4

TABLE_CENTER = np.array([0.36, 0.0])
"""Centre of the round table (x, y), metres."""
TABLE_RADIUS = 0.26
"""Radius of the table top, metres: its near edge is 0.10 m in front of the robot's torso."""
TABLE_HEIGHT = 0.0
"""Height of the table top, metres (level with the torso origin: the robot sits at the table)."""
ROBOT_WORKSPOT = np.array([0.16, 0.0])
"""Where the robot receives, manipulates and hands back the toy (x, y), metres."""
DEMONSTRATOR_WORK_RADIUS = 0.13
"""The demonstrator's work spot lies this far from the table centre towards them, metres."""
DEMONSTRATOR_HIP_RADIUS = 0.38
"""The demonstrator's hips sit this far from the table centre, metres."""

_TABLE_COLOR = (0.76, 0.60, 0.40)
_SHIRT = (0.58, 0.20, 0.22)
_SKIN = (0.93, 0.74, 0.62)
_HAIR = (0.22, 0.15, 0.10)
_NAO_WHITE = (0.93, 0.93, 0.92)
_NAO_GREY = (0.55, 0.56, 0.60)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross is slow on single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.sqrt(v @ v)), 1e-9)


def rot_z(angle: float) -> np.ndarray:
    """Rotation (3, 3) by ``angle`` radians about the vertical axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_axis(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation (3, 3) by ``angle`` radians about the unit vector ``axis`` (3,) (Rodrigues)."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * (kx @ kx)


# --- the toys ------------------------------------------------------------------------------------


Point3 = tuple[float, float, float]
Color = tuple[float, float, float]


@dataclass(frozen=True)
class EllipsoidPart:
    """An ellipsoid of a toy, axis-aligned in the toy's frame: ``center`` and ``half_sizes``
    metres, ``color`` RGB in [0, 1]."""

    center: Point3
    half_sizes: Point3
    color: Color


@dataclass(frozen=True)
class SegmentPart:
    """A capsule or a capped cylinder of a toy: its axis from ``a`` to ``b`` (metres, in the
    toy's frame), ``radius`` metres, ``color`` RGB in [0, 1]."""

    kind: Literal["capsule", "cylinder"]
    a: Point3
    b: Point3
    radius: float
    color: Color


ToyPart = EllipsoidPart | SegmentPart


@dataclass(frozen=True)
class ObjectModel:
    """A toy: its parts in its own frame, its mass, and points on its surface.

    ``parts`` in metres in the toy's frame. ``surface`` (K, 3): points on the toy's surface (for
    its silhouette in an action plane). ``mass`` in kg. ``half_height``: the toy's bottom lies
    at z = -half_height in its frame.
    """

    name: str
    parts: tuple[ToyPart, ...]
    mass: float
    surface: np.ndarray
    half_height: float
    color: tuple[float, float, float]


def _sample_surface(parts: tuple[ToyPart, ...]) -> np.ndarray:
    # Fibonacci directions: an even spread of points over a sphere
    n = 64
    i = np.arange(n) + 0.5
    phi = np.arccos(1.0 - 2.0 * i / n)
    th = np.pi * (1.0 + 5**0.5) * i
    sphere = np.stack([np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)], axis=1)
    ring = np.stack(
        [np.cos(np.linspace(0, 2 * np.pi, 24, endpoint=False)), np.sin(np.linspace(0, 2 * np.pi, 24, endpoint=False))],
        1,
    )
    pts = []
    for part in parts:
        if isinstance(part, EllipsoidPart):
            pts.append(np.asarray(part.center) + sphere * np.asarray(part.half_sizes))
            continue
        a, b, r = np.asarray(part.a), np.asarray(part.b), part.radius
        if part.kind == "capsule":
            for s in np.linspace(0.0, 1.0, 5):
                pts.append(a + s * (b - a) + r * sphere[::4])
        else:
            axis = (b - a) / np.linalg.norm(b - a)
            e1 = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(axis, e1)
            rim = r * (ring[:, :1] * e1 + ring[:, 1:] * e2)
            pts.append(a + rim)
            pts.append(b + rim)
    return np.concatenate(pts, axis=0)


@cache
def object_model(name: str) -> ObjectModel:
    """The model of a toy: ``"chick"`` (yellow, round, with a beak) or ``"watering-can"`` (blue,
    a cylinder with a spout and a handle over the top). Both are about 6 cm wide and 8 cm tall."""
    if name == "chick":
        yellow, dark, orange, black = (0.98, 0.82, 0.12), (0.88, 0.66, 0.08), (1.0, 0.48, 0.05), (0.05, 0.05, 0.05)
        parts: tuple[ToyPart, ...] = (
            EllipsoidPart((-0.006, 0.0, -0.010), (0.034, 0.029, 0.027), yellow),  # body
            EllipsoidPart((0.016, 0.0, 0.021), (0.018, 0.018, 0.017), yellow),  # head
            EllipsoidPart((0.037, 0.0, 0.019), (0.010, 0.006, 0.004), orange),  # beak
            EllipsoidPart((0.029, 0.010, 0.027), (0.0035, 0.0035, 0.0035), black),  # eyes
            EllipsoidPart((0.029, -0.010, 0.027), (0.0035, 0.0035, 0.0035), black),
            EllipsoidPart((-0.008, 0.026, -0.006), (0.020, 0.007, 0.014), dark),  # wings
            EllipsoidPart((-0.008, -0.026, -0.006), (0.020, 0.007, 0.014), dark),
            EllipsoidPart((-0.039, 0.0, 0.004), (0.009, 0.008, 0.010), dark),  # tail
            SegmentPart("cylinder", (-0.004, 0.0, -0.037), (-0.004, 0.0, -0.029), 0.021, orange),  # feet: a flat base
        )
        mass, half_height, color = 0.04, 0.037, yellow
    elif name == "watering-can":
        blue, dark = (0.16, 0.45, 0.90), (0.08, 0.25, 0.60)
        parts = (
            SegmentPart("cylinder", (-0.008, 0.0, -0.040), (-0.008, 0.0, 0.020), 0.030, blue),  # body
            SegmentPart("cylinder", (-0.008, 0.0, 0.020), (-0.008, 0.0, 0.025), 0.022, dark),  # lid
            SegmentPart("capsule", (0.014, 0.0, -0.022), (0.056, 0.0, 0.020), 0.006, blue),  # spout
            SegmentPart("cylinder", (0.053, 0.0, 0.017), (0.061, 0.0, 0.025), 0.011, dark),  # rose
            SegmentPart("capsule", (-0.036, 0.0, 0.010), (-0.030, 0.0, 0.035), 0.005, dark),  # handle
            SegmentPart("capsule", (-0.030, 0.0, 0.035), (0.006, 0.0, 0.036), 0.005, dark),
            SegmentPart("capsule", (0.006, 0.0, 0.036), (0.010, 0.0, 0.024), 0.005, dark),
        )
        mass, half_height, color = 0.08, 0.040, blue
    else:
        raise ConfigError(f"unknown object {name!r}; expected one of {OBJECTS}")
    return ObjectModel(
        name=name, parts=parts, mass=mass, surface=_sample_surface(parts), half_height=half_height, color=color
    )


def object_primitives(model: ObjectModel, position: np.ndarray, rotation: np.ndarray) -> list[Primitive]:
    """The toy's primitives placed at ``position`` (3,) with ``rotation`` (3, 3) (toy frame -> world)."""
    p = np.asarray(position, dtype=np.float64)
    r = np.asarray(rotation, dtype=np.float64)
    out: list[Primitive] = []
    for part in model.parts:
        if isinstance(part, EllipsoidPart):
            out.append(
                Ellipsoid(p + r @ np.asarray(part.center), np.asarray(part.half_sizes), r, part.color, LABEL_OBJECT)
            )
        elif part.kind == "capsule":
            out.append(
                Capsule(p + r @ np.asarray(part.a), p + r @ np.asarray(part.b), part.radius, part.color, LABEL_OBJECT)
            )
        else:
            out.append(
                Cylinder(p + r @ np.asarray(part.a), p + r @ np.asarray(part.b), part.radius, part.color, LABEL_OBJECT)
            )
    return out


def table_primitive() -> Disk:
    """The table top."""
    return Disk(
        np.array([TABLE_CENTER[0], TABLE_CENTER[1], TABLE_HEIGHT]), TABLE_RADIUS, _TABLE_COLOR, LABEL_TABLE, True
    )


# --- the demonstrator ----------------------------------------------------------------------------

_TORSO_LENGTH = 0.50  # hip to shoulder line
_SHOULDER_HALF_WIDTH = 0.19
_UPPER_ARM = 0.29
_FOREARM = 0.27
_HIP_DEPTH = 0.16  # hips below the table top (seated)
_WRIST_BACK = 0.07  # wrist behind the hand centre


def demonstrator_frame(theta_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where the demonstrator sits for a positional relation ``theta_deg`` degrees.

    Returns (hip (3,), facing (3,), right (3,)): the hip centre, the horizontal unit vector the
    demonstrator faces (towards the table centre) and their right-hand side.
    """
    th = np.deg2rad(theta_deg)
    out = np.array([-np.cos(th), -np.sin(th), 0.0])  # from the table centre towards the demonstrator
    hip = np.array([TABLE_CENTER[0], TABLE_CENTER[1], TABLE_HEIGHT - _HIP_DEPTH]) + DEMONSTRATOR_HIP_RADIUS * out
    facing = -out
    right = _cross(facing, np.array([0.0, 0.0, 1.0]))
    return hip, facing, right


def demonstrator_workspot(theta_deg: float) -> np.ndarray:
    """The demonstrator's work spot (x, y) on the table, metres."""
    th = np.deg2rad(theta_deg)
    return TABLE_CENTER + DEMONSTRATOR_WORK_RADIUS * np.array([-np.cos(th), -np.sin(th)])


@dataclass(frozen=True)
class DemonstratorPose:
    """The demonstrator's body at one step: joint positions (3,) in metres and the lean (radians)."""

    hip: np.ndarray
    neck: np.ndarray
    right_shoulder: np.ndarray
    right_elbow: np.ndarray
    right_wrist: np.ndarray
    right_hand: np.ndarray
    left_shoulder: np.ndarray
    left_elbow: np.ndarray
    left_wrist: np.ndarray
    left_hand: np.ndarray
    facing: np.ndarray
    right: np.ndarray
    lean: float


def _elbow(shoulder: np.ndarray, wrist: np.ndarray, pole: np.ndarray) -> np.ndarray:
    """Elbow of a two-link arm reaching from shoulder to wrist, bending towards ``pole``."""
    d = wrist - shoulder
    dist = float(np.linalg.norm(d))
    reach = _UPPER_ARM + _FOREARM
    u = d / max(dist, 1e-9)
    dist = min(dist, reach * 0.999)
    a = (_UPPER_ARM**2 - _FOREARM**2 + dist**2) / (2.0 * dist)
    b = np.sqrt(max(_UPPER_ARM**2 - a * a, 0.0))
    side = pole - (pole @ u) * u
    side /= max(np.linalg.norm(side), 1e-9)
    return shoulder + a * u + b * side


def _wrist(hand: np.ndarray, shoulder: np.ndarray) -> np.ndarray:
    back = shoulder - hand
    back[2] = 0.0
    back /= max(np.linalg.norm(back), 1e-9)
    return hand + _WRIST_BACK * back + np.array([0.0, 0.0, 0.015])


def demonstrator_pose(theta_deg: float, right_hand: np.ndarray, left_hand: np.ndarray) -> DemonstratorPose:
    """The demonstrator's body for hand positions (3,) metres: the torso leans forward about the
    hips just as far as the right hand needs to stay within reach."""
    hip, facing, right = demonstrator_frame(theta_deg)
    up = np.array([0.0, 0.0, 1.0])
    reach = 0.97 * (_UPPER_ARM + _FOREARM)
    lean = 0.0
    for lean in np.linspace(0.0, 1.0, 41):
        axis_up = np.cos(lean) * up + np.sin(lean) * facing
        shoulder = hip + _TORSO_LENGTH * axis_up + _SHOULDER_HALF_WIDTH * right
        if np.linalg.norm(_wrist(right_hand.copy(), shoulder) - shoulder) <= reach:
            break
    axis_up = np.cos(lean) * up + np.sin(lean) * facing
    neck = hip + _TORSO_LENGTH * axis_up
    rs, ls = neck + _SHOULDER_HALF_WIDTH * right, neck - _SHOULDER_HALF_WIDTH * right
    rw, lw = _wrist(right_hand.copy(), rs), _wrist(left_hand.copy(), ls)
    re = _elbow(rs, rw, -up + 0.6 * right)
    le = _elbow(ls, lw, -up - 0.6 * right)
    return DemonstratorPose(
        hip,
        neck,
        rs,
        re,
        rw,
        np.asarray(right_hand, float),
        ls,
        le,
        lw,
        np.asarray(left_hand, float),
        facing,
        right,
        float(lean),
    )


def demonstrator_primitives(pose: DemonstratorPose) -> list[Primitive]:
    """The demonstrator's torso, head, arms and hands as primitives."""
    up = np.array([0.0, 0.0, 1.0])
    axis_up = _unit(pose.neck - pose.hip)
    fwd = _unit(_cross(axis_up, pose.right))  # the facing direction, tilted with the lean
    torso_rot = np.stack([fwd, -pose.right, axis_up], axis=1)
    torso_c = pose.hip + 0.5 * (pose.neck - pose.hip) - 0.02 * axis_up
    head_c = pose.neck + 0.14 * axis_up + 0.02 * fwd
    hair_c = head_c + 0.025 * axis_up - 0.02 * fwd
    out: list[Primitive] = [
        Box(torso_c, np.array([0.09, 0.17, 0.5 * _TORSO_LENGTH - 0.01]), torso_rot, _SHIRT, LABEL_DEMONSTRATOR),
        Ellipsoid(head_c, np.array([0.085, 0.075, 0.10]), torso_rot, _SKIN, LABEL_DEMONSTRATOR),
        Ellipsoid(hair_c, np.array([0.085, 0.08, 0.09]), torso_rot, _HAIR, LABEL_DEMONSTRATOR),
    ]
    for s, e, w, h in (
        (pose.right_shoulder, pose.right_elbow, pose.right_wrist, pose.right_hand),
        (pose.left_shoulder, pose.left_elbow, pose.left_wrist, pose.left_hand),
    ):
        out.append(Capsule(s, e, 0.042, _SHIRT, LABEL_DEMONSTRATOR))
        out.append(Capsule(e, w, 0.030, _SKIN, LABEL_DEMONSTRATOR))
        along = _unit(h - w)
        side = _unit(_cross(up, along))
        hand_rot = np.stack([along, side, _cross(along, side)], axis=1)
        out.append(Ellipsoid(h + 0.01 * along, np.array([0.048, 0.040, 0.020]), hand_rot, _SKIN, LABEL_DEMONSTRATOR))
    return out


# --- the robot's own arms ------------------------------------------------------------------------


def robot_arm_primitives(points: np.ndarray) -> list[Primitive]:
    """The robot's arms as capsules, from :func:`devdraw.viewpoint.world.robot.arm_points` of both arms:
    ``points`` (2, 4, 3) or (4, 3): shoulder, elbow, wrist, hand of each arm, metres."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 4, 3)
    out: list[Primitive] = []
    for s, e, w, h in pts:
        out.append(Capsule(s, e, 0.030, _NAO_WHITE, LABEL_ROBOT))
        out.append(Capsule(e, w, 0.025, _NAO_WHITE, LABEL_ROBOT))
        tip = h + 0.012 * (h - w) / max(np.linalg.norm(h - w), 1e-9)
        out.append(Capsule(w, tip, 0.018, _NAO_GREY, LABEL_ROBOT))
    return out
