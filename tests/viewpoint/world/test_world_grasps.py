"""Paper 2's world: each toy has its own robot grasp (the chick low around its body from the
sides, the watering can high at its handle from above), so the object shows in the robot's
designed joints; the grasps still move the toys as designed in the contact world."""

from __future__ import annotations

import dataclasses

import devdraw
import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.world import physics as world
from devdraw.viewpoint.world import robot, scene, tasks

QUICK = world.CycleConfig.quick()


def _hand_heights(plan: tasks.RobotPlan, steps: tuple[int, int, int, int]) -> np.ndarray:
    """Heights (n_imit + 1, 2) of the left and right hands over the imitation phase, metres."""
    s0 = steps[0] + steps[1]
    arms = plan.arms[s0 : s0 + steps[2] + 1]
    return np.stack(
        [robot.arm_points(arms[:, 0:4], "left")[:, 3, 2], robot.arm_points(arms[:, 4:8], "right")[:, 3, 2]], axis=1
    )


def test_each_toy_has_its_grasp_and_their_hands_are_centimetres_apart() -> None:
    assert set(tasks.GRASPS) == set(scene.OBJECTS)
    assert tasks.GRASPS["chick"].approach == "side" and tasks.GRASPS["watering-can"].approach == "above"
    chick, can = tasks.grip_hands("chick"), tasks.grip_hands("watering-can")
    for a, b in zip(chick, can, strict=True):
        assert np.linalg.norm(a - b) >= 0.02  # metres
    assert can[0][2] - chick[0][2] > 0.03  # the can is held higher, near its top
    for left, right in (chick, can):  # left hand on the robot's left, both at one height
        assert left[1] > 0.03 > -0.03 > right[1] and left[2] == pytest.approx(right[2])


def test_hands_touch_the_outline_even_where_it_slants() -> None:
    """The grip's hand circles lie their radius + 1 mm from the toy's outline (a horizontal gap
    would cut into the can's rim below its slanted top)."""
    plane = tasks.robot_plane()
    for name in scene.OBJECTS:
        sil = tasks.silhouette(scene.object_model(name), tasks.OBJECT_YAW_ROBOT, plane.e_u)
        v = tasks.GRASPS[name].height
        for u in sil.beside(v, tasks.ROBOT_HAND_RADIUS + 0.001):
            assert sil.distance((u, v)) == pytest.approx(tasks.ROBOT_HAND_RADIUS + 0.001, abs=1e-6)
        assert sil.distance((0.0, 0.0)) == 0.0  # inside
    can = tasks.silhouette(scene.object_model("watering-can"), tasks.OBJECT_YAW_ROBOT, plane.e_u)
    v = tasks.GRASPS["watering-can"].height
    assert can.beside(v, 0.019)[1] - can.width_at(v)[1] > 0.019 + 0.005  # the rim below pushes the hand out


def test_the_can_is_approached_from_above_and_the_chick_from_the_sides() -> None:
    steps = QUICK.phase_steps
    n = steps[2]
    ready = int(np.ceil(0.08 * n))  # with the canonical hand-over the hands reach the toy's ready pose by then
    for handover in tasks.HANDOVERS:
        for name in scene.OBJECTS:
            plan = tasks.robot_plan(name, "move-side", steps, handover)
            z = _hand_heights(plan, steps)
            grip = tasks.grip_hands(name)[0][2]
            first_closed = int(np.argmax(plan.closed))
            np.testing.assert_allclose(z[first_closed], grip, atol=1e-3)
            start = ready if handover == "canonical" else 0
            if tasks.GRASPS[name].approach == "above":
                assert np.all(z[: int(0.08 * n)] > grip + 0.035)  # waiting above
            else:
                np.testing.assert_allclose(z[start : first_closed + 1], grip, atol=1e-3)  # level all the way in


def test_grasps_check_their_fields() -> None:
    ok = tasks.GRASPS["watering-can"]
    with pytest.raises(devdraw.ConfigError, match="approach"):
        dataclasses.replace(ok, approach="below")  # type: ignore[arg-type]
    with pytest.raises(devdraw.ConfigError, match="approach_height"):
        dataclasses.replace(ok, approach_height=-0.01)
    with pytest.raises(devdraw.ConfigError, match="approach_height"):
        dataclasses.replace(tasks.GRASPS["chick"], approach_height=0.02)
    with pytest.raises(TypeError, match="'mappingproxy' object does not support item assignment"):
        tasks.GRASPS["chick"] = ok  # type: ignore[index]


def test_the_object_shows_in_the_designed_joints() -> None:
    """Between the objects for one action the designed imitation joints differ by at least 0.005
    (scaled joints, MSE; 0.0001 when both toys were gripped alike), a good fraction of the
    difference between the actions."""
    sep = E.designed_separation(tasks.PHASE_STEPS, "canonical")
    for action in tasks.ACTIONS:
        assert sep[f"chick/{action} vs watering-can/{action}"] > 0.005
    between_actions = min(sep[f"{o}/move-side vs {o}/move-up"] for o in scene.OBJECTS)
    assert min(sep[f"chick/{a} vs watering-can/{a}"] for a in tasks.ACTIONS) > 0.25 * between_actions


@pytest.mark.parametrize("position", [120.0, 225.0])  # a trained relation and a held-out one
def test_designed_plans_move_the_toys_in_the_world(position: float) -> None:
    """Every object x action: the designed plan executed by the evaluation's world check, from
    where the passing left the toy, moves it as designed (lift 6 cm or slide 5 cm to the right)."""
    steps = QUICK.phase_steps
    s0, n = steps[0] + steps[1], steps[2]
    for name in scene.OBJECTS:
        for action in tasks.ACTIONS:
            plan = tasks.robot_plan(name, action, steps)
            q = np.zeros((len(plan.arms), len(robot.JOINT_NAMES)))
            q[:, 2:] = plan.arms
            arms = robot.scale_joints(q, dtype=np.float64)[s0 : s0 + n + 1, 2:]
            cycle = world.simulate_cycle(name, action, position, config=QUICK, render_images=False)
            ex = E.execute_imitation(
                arms, object=name, start=cycle.object_positions[s0], closed=plan.closed, config=QUICK
            )
            assert ex.motion == action, (name, action, ex.lift, ex.slide)
            if action == "move-up":
                assert ex.lift == pytest.approx(0.06, abs=0.003) and abs(ex.slide) < 0.005
            else:
                assert ex.slide == pytest.approx(-0.05, abs=0.003) and ex.lift < 0.005
            assert 0.3 < ex.grasped < 0.6  # held from the grip to the release only
