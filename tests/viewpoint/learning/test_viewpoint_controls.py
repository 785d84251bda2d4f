"""Paper 2's imitation controls and its world check: the control transforms (only the observed
steps, only the removed channels, the training mean), the controls run through the same imitation
test, the world check gripping on the true plan's schedule, the verdict against the controls, the
typed results with and without controls (old files load), and the report's control block."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw import ConfigError, ShapeError
from devdraw.errors import DivergenceError
from devdraw.io import jsonable
from devdraw.mtrnn import MTRNNConfig, MTRNNOutput
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.claims import summary_file
from devdraw.viewpoint.learning.report import PAPER, Summary, format_table
from devdraw.viewpoint.learning.results import (
    ConditionSummary,
    Evaluation,
    Imitation,
    beats_controls,
)
from devdraw.viewpoint.learning.sequences import build_sequences, shuffle_demonstrations
from devdraw.viewpoint.learning.settings import MTRNNSettings
from devdraw.viewpoint.learning.training import new_mtrnn
from devdraw.viewpoint.world import tasks
from support.viewpoint import TINY_CYCLE, cae_metrics, condition_summary, prediction, state_measures

OBSERVE = 12  # the demonstration and the passing


# --- the control transforms ---------------------------------------------------------------------


def test_removing_channels_changes_only_the_observed_steps_of_those_channels():
    rng = np.random.default_rng(0)
    frames = rng.uniform(-1, 1, (3, 24, 14)).astype(np.float32)
    before = frames.copy()
    mean = rng.uniform(-1, 1, 14)
    for name, cols in (("vision_removed", list(range(10, 14))), ("head_removed", [0, 1])):
        x = E.control_frames(name, frames, mean, observe_steps=OBSERVE)
        assert x.dtype == frames.dtype and x.shape == frames.shape
        np.testing.assert_array_equal(frames, before)  # a copy: the cycles are not touched
        np.testing.assert_allclose(
            x[:, :OBSERVE, cols], np.broadcast_to(mean[cols], (3, OBSERVE, len(cols))), rtol=1e-6
        )
        others = [j for j in range(14) if j not in cols]
        np.testing.assert_array_equal(x[:, :OBSERVE, others], frames[:, :OBSERVE, others])
        np.testing.assert_array_equal(x[:, OBSERVE:], frames[:, OBSERVE:])  # generated steps: as recorded
    assert E.INPUT_CONTROLS["vision_removed"] == slice(10, None) and E.INPUT_CONTROLS["head_removed"] == slice(0, 2)
    assert E.CONTROLS == ("vision_removed", "head_removed", "untrained_network", "demonstration_shuffled")
    with pytest.raises(ConfigError, match="input control"):
        E.control_frames("untrained_network", frames, mean, observe_steps=OBSERVE)
    with pytest.raises(ShapeError, match="one value per channel"):
        E.control_frames("vision_removed", frames, mean[:10], observe_steps=OBSERVE)
    with pytest.raises(ConfigError, match="observe_steps"):
        E.control_frames("head_removed", frames, mean, observe_steps=0)
    with pytest.raises(ShapeError, match="select no channel"):
        E.remove_channels(frames[..., :10], E.VISION_COLUMNS, mean[:10], observe_steps=OBSERVE)
    with pytest.raises(ShapeError, match="cycles, steps, width"):
        E.remove_channels(frames[0], E.HEAD_COLUMNS, mean, observe_steps=OBSERVE)


def test_the_training_mean_is_over_the_real_steps_of_the_training_sequences():
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, (6, 24, 14)).astype(np.float32)
    labels = [
        {"object": o, "action": a, "position": p}
        for o, a, p in [
            ("chick", "move-side", 120.0),
            ("watering-can", "move-up", 120.0),
            ("chick", "move-up", 150.0),
            ("watering-can", "move-side", 150.0),
            ("chick", "move-up", 120.0),
            ("chick", "move-side", 150.0),
        ]
    ]
    seqs = build_sequences(x, labels, n_sequences=4, tasks_per_sequence=2, hold=(1, 9), seed=0)
    assert len(set(seqs.lengths.tolist())) > 1  # some sequences are padded
    real = np.concatenate([seqs.x[s, : int(n)] for s, n in enumerate(seqs.lengths)])
    np.testing.assert_allclose(E.training_mean(seqs), real.astype(np.float64).mean(axis=0), rtol=1e-12)
    # padding (mask 0) does not count, whatever it holds
    pad = seqs.mask == 0
    spoiled = dataclasses.replace(seqs, x=np.where(pad, np.float32(50.0), seqs.x))
    np.testing.assert_allclose(E.training_mean(spoiled), E.training_mean(seqs), rtol=1e-12)
    with pytest.raises(ShapeError, match="one shape"):
        E.training_mean(dataclasses.replace(seqs, mask=seqs.mask[:, :-1]))


def test_shuffled_demonstrations_permute_only_the_demonstration_phase_of_the_given_cycles():
    """Each given cycle's first demo_steps steps are some given cycle's demonstration, each used
    exactly once (a permutation); every later step and every other cycle is untouched; seeded."""
    rng = np.random.default_rng(2)
    x = rng.uniform(-1, 1, (9, 24, 14)).astype(np.float32)
    train = [0, 2, 3, 5, 6, 8]
    demo = TINY_CYCLE.phase_steps[0]
    out = shuffle_demonstrations(x, train, demo_steps=demo, seed=7)
    assert out.dtype == x.dtype and out.shape == x.shape and out is not x
    np.testing.assert_array_equal(out[:, demo:], x[:, demo:])
    others = [i for i in range(9) if i not in train]
    np.testing.assert_array_equal(out[others], x[others])
    source = [next(j for j in train if np.array_equal(out[i, :demo], x[j, :demo])) for i in train]
    assert sorted(source) == train  # a permutation of the given cycles' demonstrations
    assert source != train  # this seed moves some (a permutation of 6 keeps all 6 with probability 1/720)
    np.testing.assert_array_equal(shuffle_demonstrations(x, train, demo_steps=demo, seed=7), out)
    assert not np.array_equal(shuffle_demonstrations(x, train, demo_steps=demo, seed=8), out)
    # over many seeds, a cycle's demonstration is any given cycle's with the same frequency
    counts = np.zeros((len(train), len(train)))
    for seed in range(600):
        o = shuffle_demonstrations(x, train, demo_steps=demo, seed=seed)
        for a, i in enumerate(train):
            counts[a, train.index(next(j for j in train if np.array_equal(o[i, :demo], x[j, :demo])))] += 1
    assert counts.min() > 600 / 6 * 0.5 and counts.max() < 600 / 6 * 1.5  # ~100 each; binomial sd ~9
    with pytest.raises(ConfigError, match="at least two"):
        shuffle_demonstrations(x, [3], demo_steps=demo, seed=0)
    with pytest.raises(ConfigError, match="at least two"):
        shuffle_demonstrations(x, [3, 9], demo_steps=demo, seed=0)
    with pytest.raises(ConfigError, match="demo_steps"):
        shuffle_demonstrations(x, train, demo_steps=24, seed=0)
    with pytest.raises(ShapeError, match="cycles, steps, width"):
        shuffle_demonstrations(x[0], train, demo_steps=demo, seed=0)


def _cycles(actions: list[str], arms_of: list[tuple[str, str]]) -> E.EvaluationCycles:
    """Cycles of TINY_CYCLE labelled chick/``actions[i]`` at 120°, whose arm joints follow the
    designed trajectory ``arms_of[i]`` (object, action); 14 channels."""
    ps = TINY_CYCLE.phase_steps
    plans = E.designed_trajectories(ps, "canonical")
    frames = np.zeros((len(actions), sum(ps), 14), dtype=np.float32)
    for i, key in enumerate(arms_of):
        frames[i, :, E.ARM_COLUMNS] = plans[key]
        frames[i, :, 10:] = 0.1 * (i + 1)
    labels = [{"object": "chick", "action": a, "position": 120.0, "recording": 0, "dataset": "main"} for a in actions]
    conditions = ["trained_combination" if a == "move-side" else "untrained_combination" for a in actions]
    return E.EvaluationCycles(frames, labels, conditions, np.zeros((len(actions), 3)))


class _FakeWorld:
    """Stands in for :func:`execute_imitation`: records each call's grip schedule and returns the
    demonstrated motion; raises :class:`DivergenceError` for joints listed in ``diverge``."""

    def __init__(self, diverge: list[np.ndarray] | None = None) -> None:
        self.closed: list[np.ndarray] = []
        self.diverge = diverge or []

    def __call__(self, arm_joints, *, object, start, closed, config):
        self.closed.append(np.asarray(closed).copy())
        if any(np.array_equal(arm_joints, d) for d in self.diverge):
            raise DivergenceError("the contact simulation diverged (the toy left the table)")
        return E.Execution(0.05, 0.0, 1.0, "move-up", np.zeros((2, 3)))


def test_the_world_check_grips_on_the_true_plan_not_the_decided_one(monkeypatch):
    ps = TINY_CYCLE.phase_steps
    true_up = tasks.robot_plan("chick", "move-up", ps).closed
    side = tasks.robot_plan("chick", "move-side", ps).closed
    assert not np.array_equal(true_up, side)  # else this test could not tell them apart
    # a move-up demonstration whose generated joints are the move-side trajectory: decided wrong
    cycles = _cycles(["move-up"], [("chick", "move-side")])
    world = _FakeWorld()
    monkeypatch.setattr(E.execution, "execute_imitation", world)
    (row,) = E.imitation_rows(cycles.frames.astype(np.float64), cycles, TINY_CYCLE)
    assert row.decided_action == "move-side" and not row.action_correct
    assert len(world.closed) == 2  # the generated joints, then the recorded ones
    for closed in world.closed:
        np.testing.assert_array_equal(closed, true_up)
    im = E.evaluate_imitation(
        [row], phase_steps=ps, handover="canonical", observe_steps=OBSERVE, heldout_positions=[165.0], replicas=False
    )
    assert im.world_grip == E.WORLD_GRIP == "true_plan" and im.to_dict()["world_grip"] == "true_plan"
    with pytest.raises(ShapeError, match="do not match"):
        E.imitation_rows(cycles.frames[:, :-1], cycles, TINY_CYCLE)


def test_a_diverging_execution_of_generated_joints_is_a_failure(monkeypatch):
    ps = TINY_CYCLE.phase_steps
    s0, ni = ps[0] + ps[1], ps[2]
    cycles = _cycles(["move-up"], [("chick", "move-up")])
    generated = cycles.frames.astype(np.float64).copy()
    generated[:, s0:, E.ARM_COLUMNS] *= 0.5
    monkeypatch.setattr(
        E.execution, "execute_imitation", _FakeWorld(diverge=[generated[0, s0 : s0 + ni + 1, E.ARM_COLUMNS]])
    )
    (row,) = E.imitation_rows(generated, cycles, TINY_CYCLE)
    assert row.world_motion == "diverged" and not row.world_correct and np.isnan(row.world_lift_m)
    assert row.reference_motion == "move-up" and row.reference_correct  # the recorded joints ran
    # the recorded joints diverging is not a failure of the imitation but an error
    monkeypatch.setattr(
        E.execution, "execute_imitation", _FakeWorld(diverge=[cycles.frames[0, s0 : s0 + ni + 1, E.ARM_COLUMNS]])
    )
    with pytest.raises(DivergenceError, match=r"the contact simulation diverged \(the toy left the table\)"):
        E.imitation_rows(generated, cycles, TINY_CYCLE)


def test_each_control_runs_through_the_same_imitation_test(monkeypatch):
    """The input controls feed the trained network the cycles with their channels at the training
    mean while observed; the untrained network runs on the unaltered cycles; every control's rows
    are scored against the recorded cycles."""
    cycles = _cycles(["move-side", "move-up"], [("chick", "move-side"), ("chick", "move-up")])
    settings = MTRNNSettings(network=MTRNNConfig.seq2seq(14, 8, 3))
    net, untrained = new_mtrnn(2, settings, seed=0), new_mtrnn(1, settings, seed=1)
    mean = np.linspace(-0.5, 0.5, 14)
    fed: list[tuple[object, np.ndarray]] = []
    real_imitate = E.imitate

    def spy(n, frames, phase_steps, *, observe_steps=None, sensor_steps=None, closed_loop=1.0):
        fed.append((n, np.asarray(frames).copy()))
        return real_imitate(
            n, frames, phase_steps, observe_steps=observe_steps, sensor_steps=sensor_steps, closed_loop=closed_loop
        )

    monkeypatch.setattr(E.controls, "imitate", spy)  # where control_imitation_rows looks it up
    monkeypatch.setattr(E.execution, "execute_imitation", _FakeWorld())
    rows = E.control_imitation_rows(
        net, untrained, cycles, train_mean=mean, config=TINY_CYCLE, observe_steps=OBSERVE, closed_loop=0.5
    )
    assert list(rows) == [c for c in E.CONTROLS if c != "demonstration_shuffled"]  # no shuffled network given
    assert all(len(r) == 2 for r in rows.values())
    (n_v, x_v), (n_h, x_h), (n_u, x_u) = fed
    assert n_v is net and n_h is net and n_u is untrained
    np.testing.assert_array_equal(x_v, E.control_frames("vision_removed", cycles.frames, mean, observe_steps=OBSERVE))
    np.testing.assert_array_equal(x_h, E.control_frames("head_removed", cycles.frames, mean, observe_steps=OBSERVE))
    np.testing.assert_array_equal(x_u, cycles.frames)
    assert not np.array_equal(x_v, cycles.frames) and not np.array_equal(x_h, cycles.frames)
    # the decision is on the network's generation, the truth the recorded cycles
    gen = np.asarray(
        real_imitate(net, x_v, TINY_CYCLE.phase_steps, observe_steps=OBSERVE, closed_loop=0.5).outputs, dtype=np.float64
    )
    d = E.classify_robot_action(gen, TINY_CYCLE.phase_steps, handover="canonical")
    assert [r.decided_action for r in rows["vision_removed"]] == d.actions
    assert [r.action for r in rows["vision_removed"]] == ["move-side", "move-up"]
    assert all(r.recorded_action_correct for rs in rows.values() for r in rs)
    # a given imitation of the untrained network is used, not recomputed
    fed.clear()
    out0 = real_imitate(untrained, cycles.frames, TINY_CYCLE.phase_steps, observe_steps=OBSERVE, closed_loop=0.5)
    again = E.control_imitation_rows(
        net,
        untrained,
        cycles,
        train_mean=mean,
        config=TINY_CYCLE,
        observe_steps=OBSERVE,
        closed_loop=0.5,
        untrained_output=out0,
    )
    assert len(fed) == 2 and again["untrained_network"] == rows["untrained_network"]
    assert isinstance(out0, MTRNNOutput)
    # the shuffled-demonstration network, where given, runs on the unaltered cycles
    fed.clear()
    shuffled = new_mtrnn(2, settings, seed=2)
    with_shuffled = E.control_imitation_rows(
        net,
        untrained,
        cycles,
        train_mean=mean,
        config=TINY_CYCLE,
        observe_steps=OBSERVE,
        closed_loop=0.5,
        shuffled=shuffled,
    )
    assert list(with_shuffled) == list(E.CONTROLS)
    n_s, x_s = fed[-1]
    assert n_s is shuffled and len(fed) == 4
    np.testing.assert_array_equal(x_s, cycles.frames)
    gen_s = np.asarray(
        real_imitate(shuffled, cycles.frames, TINY_CYCLE.phase_steps, observe_steps=OBSERVE, closed_loop=0.5).outputs
    )
    assert [r.decided_action for r in with_shuffled["demonstration_shuffled"]] == E.classify_robot_action(
        np.asarray(gen_s, dtype=np.float64), TINY_CYCLE.phase_steps, handover="canonical"
    ).actions


# --- the verdict and the typed results -----------------------------------------------------------


def test_the_network_beats_the_controls_only_with_its_interval_above_every_control():
    real = condition_summary(1.0, 0.7)  # 20/20: Wilson 95 % [0.839, 1]; 14/20: [0.481, 0.855]
    assert beats_controls(real, {"a": condition_summary(0.8, 0.45), "b": condition_summary(0.5, 0.5)}, "action") is True
    assert (
        beats_controls(real, {"a": condition_summary(0.8, 0.45), "b": condition_summary(0.85, 0.5)}, "action") is False
    )
    assert beats_controls(real, {"a": condition_summary(0.5, 0.45)}, "object") is True
    assert beats_controls(real, {"a": condition_summary(0.5, 0.5)}, "object") is False
    assert beats_controls(real, {}, "action") is None
    # none right of 50 beats nothing: a control at 0 % is not beaten by a network at 0 %
    assert (
        beats_controls(condition_summary(0.0, 0.0, n=50), {"a": condition_summary(0.0, 0.0, n=50)}, "action") is False
    )
    assert (
        beats_controls(condition_summary(1.0, 1.0, n=3), {"a": condition_summary(0.5, 0.5)}, "action") is False
    )  # 3/3: [0.44, 1]
    with pytest.raises(ConfigError, match="measure"):
        beats_controls(real, {"a": real}, "both")


def _evaluation(controls: dict[str, dict[str, ConditionSummary]]) -> Evaluation:
    states = state_measures()
    # Wilson 95 %: 20/20 [0.84, 1], 18/20 [0.70, 0.97], 12/20 [0.39, 0.78]
    conditions = {
        "trained_combination": condition_summary(1.0, 0.9),
        "untrained_combination": condition_summary(0.9, 0.6),
    }
    imitation = Imitation(
        keys=[("chick", "move-up")],
        observe_steps=220,
        chance=dict(E.CHANCE),
        designed_separation={"x": 0.04},
        conditions=conditions,
        world_grip="true_plan",
    )
    return Evaluation(prediction(), imitation, states, states, closed_loop=0.5, fig11_position=120.0, controls=controls)


CONTROLS = {
    "vision_removed": {
        "trained_combination": condition_summary(0.55, 0.5),
        "untrained_combination": condition_summary(0.5, 0.45),
    },
    "head_removed": {
        "trained_combination": condition_summary(0.8, 0.45),
        "untrained_combination": condition_summary(0.75, 0.4),
    },
    "untrained_network": {
        "trained_combination": condition_summary(0.5, 0.5),
        "untrained_combination": condition_summary(0.5, 0.5),
    },
}


def test_evaluations_round_trip_with_and_without_controls():
    with_controls = _evaluation(CONTROLS)
    d = json.loads(json.dumps(jsonable(with_controls.to_dict())))
    assert set(d["controls"]) == set(CONTROLS) and d["imitation"]["world_grip"] == "true_plan"
    assert Evaluation.from_dict(d) == with_controls
    without = _evaluation({})
    d0 = json.loads(json.dumps(jsonable(without.to_dict())))
    assert "controls" not in d0 and Evaluation.from_dict(d0) == without and without.control_verdicts() == {}
    # a file written before the controls and the grip record: loads, with the grip it had
    del d0["imitation"]["world_grip"]
    old = Evaluation.from_dict(d0)
    assert old.controls == {} and old.imitation.world_grip == "decided"
    with pytest.raises(ConfigError, match="world_grip"):
        dataclasses.replace(without.imitation, world_grip="chosen")
    # trained: action 0.84 > 0.8 (head removed), object 0.70 > 0.5; untrained: action 0.70 < 0.75
    # (head removed), object 0.39 < 0.5 (untrained network)
    assert with_controls.control_verdicts() == {
        "trained_combination": {"action": True, "object": True},
        "untrained_combination": {"action": False, "object": False},
    }


def _report(evaluation: Evaluation, profile: str = "medium") -> Summary:
    return Summary(profile, dict(PAPER), cae_metrics(), evaluation, {}, None)


def test_the_report_sets_the_network_beside_each_control():
    text = format_table(_report(_evaluation(CONTROLS)))
    block = text[text.index("Controls:") : text.index("Internal states")]
    assert (
        "vision removed" in block and "head removed" in block and "untrained network" in block and "beats all" in block
    )
    lines = block.splitlines()
    trained = next(i for i, line in enumerate(lines) if line.strip().startswith("trained combination"))
    action, object_, world = lines[trained : trained + 3]
    assert action.split()[2:] == ["action", "100%", "[84–100]", "55%", "80%", "50%", "yes"]
    assert object_.split() == ["object", "90%", "[70–97]", "50%", "45%", "50%", "yes"]
    assert world.split()[:2] == ["toy", "moved"] and world.split()[-1] == "–"
    untrained = next(line for line in lines if line.strip().startswith("untrained combination"))
    assert untrained.split()[2:] == ["action", "90%", "[70–97]", "50%", "75%", "50%", "no"]
    assert lines[lines.index(untrained) + 1].split() == ["object", "60%", "[39–78]", "45%", "40%", "50%", "no"]
    assert "gripping on the true plan's schedule" in text
    # a medium run is not the paper's experiment; a run without controls has no block
    assert "medium run" in text and "not the paper's experiment" in text and "0.0141" not in text
    plain = format_table(_report(_evaluation({}), profile="full"))
    assert "Controls:" not in plain and "0.0141" in plain
    assert summary_file(_report(_evaluation(CONTROLS)))["control_verdicts"]["trained_combination"] == {
        "action": True,
        "object": True,
    }


def test_the_fair_mode_observes_the_arms_through_the_demonstration_and_the_rest_through_the_passing():
    m = E.observation_mask(2, TINY_CYCLE.phase_steps, 14, observe_steps=8, sensor_steps=12)
    arms = np.zeros(14, dtype=bool)
    arms[E.ARM_COLUMNS] = True
    assert np.all(m[:, :8]) and not np.any(m[:, 12:])
    assert np.all(m[:, 8:12][:, :, ~arms]) and not np.any(m[:, 8:12][:, :, arms])
    np.testing.assert_array_equal(E.observation_mask(2, TINY_CYCLE.phase_steps, 14, observe_steps=8)[:, 8:], 0.0)
    with pytest.raises(ConfigError, match="sensor_steps must lie"):
        E.observation_mask(2, TINY_CYCLE.phase_steps, 14, observe_steps=8, sensor_steps=99)


def test_a_warm_up_is_the_forward_pass_over_it_and_the_cycle_joined():
    from devdraw import MTRNN, MTRNNConfig

    rng = np.random.default_rng(5)
    net = MTRNN(MTRNNConfig.seq2seq(14, 12, 4), n_sequences=3, seed=2, dtype="float64")
    frames = rng.uniform(-0.5, 0.5, (2, 24, 14))
    warm = rng.uniform(-0.5, 0.5, (7, 14))
    out = E.imitate(net, frames, TINY_CYCLE.phase_steps, observe_steps=8, sensor_steps=12, warmup=warm)
    joined = np.concatenate([np.broadcast_to(warm, (2, 7, 14)), frames], axis=1)
    mask = np.concatenate(
        [np.ones((2, 7, 14)), E.observation_mask(2, TINY_CYCLE.phase_steps, 14, observe_steps=8, sensor_steps=12)],
        axis=1,
    )
    f0, s0 = E.mean_initial_state(net, 2)
    ref = net.forward(joined, mask=mask, u0_fast=f0, u0_slow=s0)
    np.testing.assert_array_equal(out.outputs, ref.outputs[:, 7:])
    np.testing.assert_array_equal(out.slow, ref.slow[:, 7:])
    with pytest.raises(ShapeError, match="warmup"):
        E.imitate(net, frames, TINY_CYCLE.phase_steps, warmup=warm[:, :3])
