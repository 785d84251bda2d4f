"""The imitative interaction cycle of paper 2 (section 3.1): phases, names, and the designed motions.

One cycle: (i) the demonstrator shows an action on a toy (``demonstration``), (ii) hands the toy
to the robot (``pass_to_robot``), (iii) the robot performs the same action (``imitation``), and
(iv) the demonstrator takes the toy back (``pass_back``): 160 + 60 + 160 + 60 = 440 steps of
400 ms. Actions: ``move-side`` slides the toy along the table; ``move-up`` lifts it, holds it and
puts it down.

The motions are designed as keyframes over a phase (fractions of the phase, so shorter phases
give the same motions faster), for the demonstrator's right hand and for the robot's two hands;
the robot's joint trajectories come from inverse kinematics of its hand keyframes and do not
depend on the positional relation (the paper's pre-designed arm trajectories). The contact
physics of each phase runs in :mod:`devdraw.viewpoint.world.physics`.

One module per idea, every name of :data:`__all__` importable from here:
:mod:`~devdraw.viewpoint.world.names` (the actions, phases, step counts and relations, and their
parsers), :mod:`~devdraw.viewpoint.world.planes` (the action planes and a toy's outline in them),
:mod:`~devdraw.viewpoint.world.keyframes` (keyframed paths, :class:`HandTrack`),
:mod:`~devdraw.viewpoint.world.demonstrator_motions` (the demonstrator's hand in the demonstration
and the passing) and :mod:`~devdraw.viewpoint.world.robot_motions` (the robot's grasps, hand-overs
and planned arms).
"""

from __future__ import annotations

from devdraw.viewpoint.world.demonstrator_motions import (
    DEMONSTRATOR_HAND_RADIUS,
    demonstration_track,
    demonstrator_rest,
    pass_track,
)
from devdraw.viewpoint.world.keyframes import HandTrack, closed_flags, keyframe_path
from devdraw.viewpoint.world.keyframes import Keyframes as Keyframes
from devdraw.viewpoint.world.names import (
    ACTIONS,
    HELD_OUT_POSITIONS,
    PHASE_STEPS,
    PHASES,
    STEP_SECONDS,
    TRAINED_POSITIONS,
    parse_action,
    parse_object,
    parse_position,
)
from devdraw.viewpoint.world.planes import OBJECT_YAW_ROBOT as OBJECT_YAW_ROBOT
from devdraw.viewpoint.world.planes import Plane, silhouette
from devdraw.viewpoint.world.planes import Silhouette as Silhouette
from devdraw.viewpoint.world.planes import demonstration_plane as demonstration_plane
from devdraw.viewpoint.world.planes import object_yaw_demonstration as object_yaw_demonstration
from devdraw.viewpoint.world.planes import robot_plane as robot_plane
from devdraw.viewpoint.world.robot_motions import (
    GRASPS,
    HANDOVERS,
    ROBOT_HAND_RADIUS,
    Grasp,
    RobotPlan,
    grip_hands,
    robot_plan,
)
from devdraw.viewpoint.world.robot_motions import HandKeys as HandKeys
from devdraw.viewpoint.world.scene import OBJECTS

__all__ = [
    "OBJECTS",
    "ACTIONS",
    "PHASES",
    "PHASE_STEPS",
    "STEP_SECONDS",
    "TRAINED_POSITIONS",
    "HELD_OUT_POSITIONS",
    "DEMONSTRATOR_HAND_RADIUS",
    "ROBOT_HAND_RADIUS",
    "parse_object",
    "parse_action",
    "parse_position",
    "Plane",
    "HandTrack",
    "silhouette",
    "keyframe_path",
    "closed_flags",
    "demonstration_track",
    "pass_track",
    "demonstrator_rest",
    "Grasp",
    "GRASPS",
    "grip_hands",
    "RobotPlan",
    "HANDOVERS",
    "robot_plan",
]
