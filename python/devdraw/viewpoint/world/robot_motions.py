"""The robot's pre-designed arm trajectories in paper 2's cycle (the same at every positional
relation): each toy's grasp (:data:`GRASPS`), where the hands hold it (:func:`grip_hands`), how the
demonstration joins the passing (:data:`HANDOVERS`), and the whole cycle's arms from inverse
kinematics of the hands' keyframes (:func:`robot_plan`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Literal

import numpy as np

from devdraw import nao
from devdraw.errors import ConfigError
from devdraw.viewpoint.world import robot
from devdraw.viewpoint.world.keyframes import Keyframes, closed_flags, keyframe_path
from devdraw.viewpoint.world.names import PHASE_STEPS, parse_action, parse_object
from devdraw.viewpoint.world.planes import OBJECT_YAW_ROBOT, robot_plane, silhouette
from devdraw.viewpoint.world.scene import OBJECTS, object_model

__all__ = [
    "ROBOT_HAND_RADIUS",
    "Grasp",
    "GRASPS",
    "grip_hands",
    "RobotPlan",
    "HandKeys",
    "HANDOVERS",
    "robot_plan",
]

ROBOT_HAND_RADIUS = nao.HAND_CONTACT_RADIUS
"""Radius of the NAO hand's contact circle (the grey hand capsule), metres: devdraw's own value,
defined once with the NAO constants (``devdraw.nao.HAND_CONTACT_RADIUS``)."""

_SIDE_DISTANCE_ROBOT = 0.05
_LIFT_ROBOT = 0.06
_READY_GAP = 0.035
_GRIP_GAP = 0.001
_REST_HANDS = (np.array([0.15, 0.13, 0.025]), np.array([0.15, -0.13, 0.025]))
_POSTURE = {"left": np.array([0.6, 0.1, -0.5, -1.0]), "right": np.array([0.6, -0.1, 0.5, 1.0])}


@dataclass(frozen=True)
class Grasp:
    """How the robot's two hands hold a toy in its imitation plane (:func:`robot_plane`).

    The hands close on either side of the toy's outline in the plane at ``height`` (v, metres
    above the toy's origin, the centre of its bounding box; negative is below it). ``approach``:
    ``"side"``, the hands wait at the grip height beside the toy and close in sideways;
    ``"above"``, they wait ``approach_height`` metres above the grip, come down beside the toy,
    then close in (and go back up after letting go). ``holds`` says in words what they hold.
    """

    height: float
    approach: Literal["side", "above"]
    approach_height: float
    holds: str

    def __post_init__(self) -> None:
        if self.approach not in ("side", "above"):
            raise ConfigError(f"a grasp approaches from the 'side' or from 'above', got {self.approach!r}")
        if not all(np.isfinite([self.height, self.approach_height])):
            raise ConfigError("a grasp's height and approach height must be finite")
        if self.approach_height < 0 or (self.approach == "side" and self.approach_height != 0):
            raise ConfigError(
                f"approach_height must be >= 0 (and 0 for a side approach), "
                f"got {self.approach_height} for {self.approach!r}"
            )


GRASPS: Mapping[str, Grasp] = MappingProxyType(
    {
        "chick": Grasp(
            height=-0.0111,
            approach="side",
            approach_height=0.0,
            holds="its round body 1.1 cm below its centre, where it is widest (6.5 cm across)",
        ),
        "watering-can": Grasp(
            height=0.028,
            approach="above",
            approach_height=0.04,
            holds=(
                "its top at the handle's height, 3 mm above the lid: the hands meet its body's top rim under the handle"
            ),
        ),
    }
)
"""Each toy's grasp, by object name: the chick around its body, low and from the sides; the
watering can high, at its handle, from above (a handle cannot be hooked in the planar contact
model, so the hands close at the handle's height on the can's top rim: see ``docs/world.md``)."""


def grip_hands(
    object_name: str, gap: float = _GRIP_GAP, du: float = 0.0, dv: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """World positions (3,) of the robot's left and right hands around the toy resting at its spot,
    by the toy's grasp (:data:`GRASPS`): ``gap`` metres between each hand's contact circle and the
    toy's outline (1 mm when gripping; the circles' centres at the grasp's height), shifted by
    ``du`` along the robot's left and ``dv`` up."""
    name = parse_object(object_name)
    height = GRASPS[name].height
    plane = robot_plane()
    sil = silhouette(object_model(name), OBJECT_YAW_ROBOT, plane.e_u)
    u_min, u_max = sil.beside(height, ROBOT_HAND_RADIUS + gap)
    v = -sil.bottom + height
    left = plane.to_world(np.array([u_max + du, v + dv]))
    right = plane.to_world(np.array([u_min + du, v + dv]))
    return left, right


@dataclass(frozen=True)
class RobotPlan:
    """The robot's planned arms for a whole cycle (without noise).

    ``arms`` (T + 1, 8) radians: the eight arm joints (JOINT_NAMES[2:]) at every step boundary of
    the cycle; ``closed`` (phase_steps[2],) bool: whether the hands grip during each step of the
    imitation.
    """

    arms: np.ndarray
    closed: np.ndarray


HandKeys = list[tuple[float, tuple[np.ndarray, np.ndarray]]]
"""Keyframes of both robot hands: (fraction of the phase, (left hand (3,), right hand (3,)) metres)."""


def _ik_path(
    keys_left: Keyframes, keys_right: Keyframes, n_steps: int, start: dict[str, np.ndarray]
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Joint angles (n + 1, 8) for both hands' keyframe paths, solved keyframe by keyframe (each
    warm-started from the last, from the postures ``start`` by side) and then along the whole
    path from the joint-space blend; and the last posture of each side."""
    cols = []
    end = {}
    for side, keys in (("left", keys_left), ("right", keys_right)):
        q_prev = start[side]
        q_keys = []
        for _, target in keys:
            q_prev = robot.arm_ik(np.asarray(target, dtype=np.float64)[None], side, rest=q_prev)[0]
            q_keys.append(q_prev)
        guess = keyframe_path(n_steps, [(f, q) for (f, _), q in zip(keys, q_keys, strict=True)])
        targets = keyframe_path(n_steps, keys)
        q = robot.arm_ik(targets, side, rest=guess)
        cols.append(q)
        end[side] = q[-1]
    return np.concatenate(cols, axis=1), end


HANDOVERS: tuple[str, ...] = ("canonical", "continuous")
"""How the demonstration joins the passing (:attr:`~devdraw.viewpoint.world.physics.CycleConfig.handover`):
``"canonical"``, the passing starts from the toy's designed start whatever the demonstration did,
and the robot waits for the toy in one receiving pose for both toys (the paper recorded the phases
separately); ``"continuous"``, the passing starts where the demonstration left the toy and the
robot's hands wait in each toy's own ready pose (the fixed world)."""


def _receiving_pose(ready: dict[str, tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """One pose of both hands that waits for every toy: each hand as far out as the farthest of
    the toys' ready poses (along the robot's left for the left hand, right for the right) and as
    high as the highest, so it can come down and in to any toy's ready pose."""
    lefts = np.array([p[0] for p in ready.values()])
    rights = np.array([p[1] for p in ready.values()])
    left = np.array([lefts[:, 0].mean(), lefts[:, 1].max(), lefts[:, 2].max()])
    right = np.array([rights[:, 0].mean(), rights[:, 1].min(), rights[:, 2].max()])
    return left, right


@lru_cache(maxsize=64)
def robot_plan(
    object_name: str, action: str, phase_steps: tuple[int, int, int, int] = PHASE_STEPS, handover: str = "canonical"
) -> RobotPlan:
    """The robot's pre-designed arm trajectories for a toy and an action (the same at every
    positional relation), by the toy's grasp (:data:`GRASPS`).

    Rest: hands on the table near its edge. While the toy is passed, the hands come to the pose
    they wait in: with the ``"canonical"`` handover (:data:`HANDOVERS`) one receiving pose for
    every toy (:func:`_receiving_pose`), from which the imitation first brings them to this toy's
    ready pose; with ``"continuous"`` this toy's ready pose itself: 3.5 cm out from either side of
    the toy at the grasp's height (a side approach) or also ``approach_height`` above it (from
    above). In the imitation they come down (from above) and close in on the toy, grip it
    (closed), slide it 5 cm to the robot's right (``move-side``) or lift it 6 cm, hold it and put
    it down (``move-up``), let go and open out (and go back up); while it is taken back they
    return to rest.
    """
    name = parse_object(object_name)
    action = parse_action(action)
    if handover not in HANDOVERS:
        raise ConfigError(f"handover must be one of {', '.join(HANDOVERS)}, got {handover!r}")
    grasp = GRASPS[name]
    n_demo, n_pass, n_imit, n_back = phase_steps
    above = grasp.approach_height

    def hands(gap: float, du: float = 0.0, dv: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        return grip_hands(name, gap, du, dv)

    ready = hands(_READY_GAP, 0.0, above)  # where the hands wait: beside the toy, or above that
    beside = hands(_READY_GAP)  # out from the toy at the grip's height
    grip = hands(_GRIP_GAP)
    rest = _REST_HANDS
    start = {}
    for i, side in enumerate(("left", "right")):
        start[side] = robot.arm_ik(rest[i][None], side, rest=_POSTURE[side])[0]
    demo = np.repeat(np.concatenate([start["left"], start["right"]])[None], n_demo, axis=0)

    def split(keys: HandKeys) -> tuple[Keyframes, Keyframes]:
        return [(f, p[0]) for f, p in keys], [(f, p[1]) for f, p in keys]

    if handover == "canonical":
        wait = _receiving_pose({o: grip_hands(o, _READY_GAP, 0.0, GRASPS[o].approach_height) for o in OBJECTS})
    else:
        wait = ready
    keys_pass: HandKeys = [(0.0, rest), (0.35, rest), (0.75, wait), (1.0, wait)]
    q_pass, end = _ik_path(*split(keys_pass), n_pass, start)
    # the approach: from above the hands first come down beside the toy, then close in
    approach: HandKeys = (
        [(0.0, wait), (0.08, ready)] + ([(0.16, beside)] if above > 0 else []) + [(0.22, grip), (0.30, grip)]
    )
    if action == "move-side":
        d = -_SIDE_DISTANCE_ROBOT
        keys_imit: HandKeys = approach + [
            (0.62, hands(_GRIP_GAP, d)),
            (0.68, hands(_GRIP_GAP, d)),
            (0.76, hands(_READY_GAP, d)),
        ]
        if above > 0:
            keys_imit += [(0.84, hands(_READY_GAP, d, above))]
        keys_imit += [(1.0, keys_imit[-1][1])]
        close, open_ = 0.24, 0.66
    else:
        up = _LIFT_ROBOT
        keys_imit = approach + [
            (0.45, hands(_GRIP_GAP, 0.0, up)),
            (0.58, hands(_GRIP_GAP, 0.0, up)),
            (0.72, hands(_GRIP_GAP, 0.0, 0.001)),
            (0.76, hands(_GRIP_GAP, 0.0, 0.001)),
        ]
        if above > 0:
            keys_imit += [(0.80, beside)]
        keys_imit += [(0.84 if above == 0 else 0.88, ready), (1.0, ready)]
        close, open_ = 0.24, 0.75
    q_imit, end = _ik_path(*split(keys_imit), n_imit, end)
    last = keys_imit[-1][1]
    keys_back: HandKeys = [(0.0, last), (0.10, last), (0.45, rest), (1.0, rest)]
    q_back, _ = _ik_path(*split(keys_back), n_back, end)
    arms = np.concatenate([demo, q_pass[:-1], q_imit[:-1], q_back], axis=0)
    arms.setflags(write=False)
    closed = closed_flags(n_imit, close, open_)
    closed.setflags(write=False)
    return RobotPlan(arms=arms, closed=closed)
