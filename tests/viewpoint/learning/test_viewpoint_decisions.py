"""Paper 2's imitation decisions with a margin (issue 10): the margin rule on distances and on the
designed trajectories, the visual templates (training cycles only, a decided cycle left out of its
own), the visual decision through a fake decoder, the combined decision, the rows and summaries
they give, the typed results with and without them (old files load), and the report's block."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw import ConfigError, ShapeError
from devdraw.io import jsonable
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.report import PAPER, Summary, format_table
from devdraw.viewpoint.learning.results import (
    UNDECIDED,
    ConditionSummary,
    DecisionInfo,
    DecisionSummary,
    Evaluation,
    Imitation,
    ImitationRow,
    beats_controls,
)
from devdraw.viewpoint.learning.training import cae_split
from support.viewpoint import TINY_CYCLE, cae_metrics, condition_summary, prediction, state_measures

KEYS = [("chick", "move-side"), ("chick", "move-up"), ("watering-can", "move-side"), ("watering-can", "move-up")]


# --- the margin rule --------------------------------------------------------------------------------


def test_keys_are_the_designed_trajectories_order():
    assert list(E.designed_trajectories(TINY_CYCLE.phase_steps, "canonical")) == KEYS
    assert E.DECISION_RATIO == 0.5


def test_the_margin_decides_each_factor_only_when_twice_as_near():
    d = np.array(
        [
            [0.0, 1.0, 1.0, 1.0],  # on a design: decided
            [1.0, 1.5, 4.0, 4.0],  # chick clearly (1 < 0.5 * 4); the action not (1 >= 0.5 * 1.5)
            [1.0, 2.0, 5.0, 5.0],  # exactly twice as near is not enough (strict)
            [0.99, 2.0, 5.0, 5.0],  # just more than twice: decided
            [3.0, 0.5, 4.0, 0.6],  # nearest chick/move-up; object rival watering-can/move-up 0.6, action rival 3.0
            [2.0, 2.0, 2.0, 2.0],  # all equal: nothing decided
            [0.0, 0.0, 1.0, 1.0],  # two designs coincide: the action cannot be told
            [np.nan, 1.0, 1.0, 1.0],  # a distance not finite: undecided
        ]
    )
    m = E.decide_with_margin(d, KEYS)
    assert m.objects == ["chick", "chick", "chick", "chick", UNDECIDED, UNDECIDED, "chick", UNDECIDED]
    assert m.actions == ["move-side", UNDECIDED, UNDECIDED, "move-side", "move-up", UNDECIDED, UNDECIDED, UNDECIDED]
    np.testing.assert_allclose(m.ratio[:7], [0.0, 1 / 1.5, 0.5, 0.495, 0.5 / 0.6, 1.0, 1.0])
    assert math.isnan(m.ratio[7]) and m.keys == KEYS
    # a looser rule decides more; the rule is a parameter, fixed by the caller, not chosen here
    assert E.decide_with_margin(d, KEYS, ratio=0.9).actions[1] == "move-side"
    with pytest.raises(ShapeError, match="distances"):
        E.decide_with_margin(d[:, :3], KEYS)
    with pytest.raises(ConfigError, match="ratio"):
        E.decide_with_margin(d, KEYS, ratio=1.0)


def _frames_with_arms(arms: list[np.ndarray], width: int = 11) -> np.ndarray:
    frames = np.zeros((len(arms), sum(TINY_CYCLE.phase_steps), width))
    for i, a in enumerate(arms):
        frames[i, :, E.ARM_COLUMNS] = a
    return frames


def test_a_design_is_decided_as_itself_and_the_midpoint_of_two_is_undecided():
    ps = TINY_CYCLE.phase_steps
    plans = E.designed_trajectories(ps, "canonical")
    on = E.joint_decision(_frames_with_arms(list(plans.values())), ps, handover="canonical")
    assert list(zip(on.objects, on.actions, strict=True)) == KEYS
    np.testing.assert_array_equal(on.ratio, 0.0)
    # exactly midway between two designs that differ in object and action: equal distances to both
    a, b = plans[("chick", "move-up")], plans[("watering-can", "move-side")]
    mid = E.joint_decision(_frames_with_arms([(a + b) / 2]), ps, handover="canonical")
    assert mid.objects == [UNDECIDED] and mid.actions == [UNDECIDED] and mid.ratio[0] == pytest.approx(1.0)
    # midway between the two actions of one toy: the action is undecided, whatever the object does
    c = plans[("chick", "move-side")]
    half = E.joint_decision(_frames_with_arms([(a + c) / 2]), ps, handover="canonical")
    assert half.actions == [UNDECIDED]
    # the margin's nearest key is the old decision's
    old = E.classify_robot_action(_frames_with_arms([0.7 * a + 0.3 * c]), ps, handover="canonical")
    new = E.joint_decision(_frames_with_arms([0.7 * a + 0.3 * c]), ps, handover="canonical")
    np.testing.assert_array_equal(old.distances, new.distances)
    assert new.actions[0] in (old.actions[0], UNDECIDED)


def test_the_combined_decision_is_the_common_answer():
    joints = ["move-up", "move-up", UNDECIDED, "move-side", UNDECIDED]
    vision = ["move-up", "move-side", "move-up", UNDECIDED, UNDECIDED]
    assert E.combine_decisions(joints, vision) == ["move-up", UNDECIDED, UNDECIDED, UNDECIDED, UNDECIDED]
    with pytest.raises(ShapeError, match="combined"):
        E.combine_decisions(joints, vision[:2])


# --- the visual templates and decision --------------------------------------------------------------

SHADE = {key: 40 + 50 * k for k, key in enumerate(KEYS)}  # uint8 grey level of each key's imitation: 40, 90, 140, 190


def _recordings(recordings: int = 2, positions: tuple[float, ...] = (120.0, 150.0)):
    """Recorded images (N, 24, 2, 3, 1) uint8: during the imitation each (object, action) shows its
    own grey level, plus 4 × recording + 2 × position index (so cycles differ); labels like a dataset's."""
    labels, images = [], []
    for o, a in KEYS:
        for j, p in enumerate(positions):
            for r in range(recordings):
                labels.append({"object": o, "action": a, "position": p, "recording": r})
                img = np.full((24, 2, 3, 1), 10, dtype=np.uint8)
                img[12:20] = SHADE[(o, a)] + 4 * r + 2 * j
                images.append(img)
    return np.stack(images), labels


def _unit(u: float) -> float:
    return u / 127.5 - 1.0


def test_visual_templates_are_the_mean_of_the_training_cycles_only():
    images, labels = _recordings()
    train, held = cae_split_of(labels)
    t = E.VisualTemplates.of(images, labels, train, TINY_CYCLE.phase_steps, stride=3)
    np.testing.assert_array_equal(t.steps, [12, 15, 18])
    assert t.keys == KEYS and t.counts.tolist() == [2, 2, 2, 2] and t.sums.shape == (4, 3, 2, 3, 1)
    # recording 0 at 120° and 150°: grey levels s and s + 2
    for k, key in enumerate(KEYS):
        np.testing.assert_allclose(t.template(k), _unit(SHADE[key] + 1), rtol=1e-6)
    # the recordings kept back (the test cycles) do not enter the templates; a training one does
    spoiled = images.copy()
    spoiled[held] = 255
    again = E.VisualTemplates.of(spoiled, labels, train, TINY_CYCLE.phase_steps, stride=3)
    np.testing.assert_array_equal(again.sums, t.sums)
    spoiled[train[0]] = 255
    assert not np.array_equal(
        E.VisualTemplates.of(spoiled, labels, train, TINY_CYCLE.phase_steps, stride=3).sums, t.sums
    )
    assert set(t.members) == {E.cycle_id(labels[i]) for i in train}
    # a training cycle left out of its own template; the others and a test cycle change nothing
    own = E.cycle_id(labels[train[0]])  # chick/move-side at 120°, recording 0: grey 40
    np.testing.assert_allclose(t.template(0, leave_out=own), _unit(SHADE[KEYS[0]] + 2), rtol=1e-6)
    np.testing.assert_array_equal(t.template(1, leave_out=own), t.template(1))
    np.testing.assert_array_equal(t.template(0, leave_out=E.cycle_id(labels[held[0]])), t.template(0))
    with pytest.raises(ConfigError, match=">= 2 training cycles"):
        E.VisualTemplates.of(images, labels, train[::2], TINY_CYCLE.phase_steps)
    with pytest.raises(ShapeError, match="uint8"):
        E.VisualTemplates.of(images.astype(np.float32), labels, train, TINY_CYCLE.phase_steps)
    with pytest.raises(ConfigError, match="stride"):
        E.visual_steps(TINY_CYCLE.phase_steps, 0)


def cae_split_of(labels: list[dict]) -> tuple[list[int], list[int]]:
    """:func:`cae_split` of a dataset with these labels."""

    class _Labels:
        def __init__(self, labels: list[dict]) -> None:
            self.labels = labels

        def __len__(self) -> int:
            return len(self.labels)

    return cae_split(_Labels(labels))  # type: ignore[arg-type]


class _GreyDecoder:
    """A fake CAE: one feature, decoded to a (2, 3, 1) image of that value; records each call."""

    def __init__(self) -> None:
        self.calls: list[tuple[tuple[int, ...], int]] = []

    def decode(self, features: np.ndarray, *, batch_size: int = 500) -> np.ndarray:
        f = np.asarray(features, dtype=np.float32)
        self.calls.append((f.shape, batch_size))
        return np.broadcast_to(f[..., :1, None, None], (*f.shape[:-1], 2, 3, 1)).copy()


def _eval_cycles(
    images: np.ndarray, labels: list[dict], grey: list[float], arms: list[tuple[str, str]]
) -> E.EvaluationCycles:
    """Evaluation cycles of the recordings ``labels``: arm joints on the designed trajectory
    ``arms[i]``, one visual feature, ``grey[i]`` (a uint8 level) during the whole cycle."""
    ps = TINY_CYCLE.phase_steps
    plans = E.designed_trajectories(ps, "canonical")
    frames = np.zeros((len(labels), sum(ps), 11), dtype=np.float32)
    for i, key in enumerate(arms):
        frames[i, :, E.ARM_COLUMNS] = plans[key]
        frames[i, :, 10] = _unit(grey[i])
    labs = [dict(lab, dataset="main") for lab in labels]
    conditions = ["trained_combination" if lab["recording"] == 0 else "untrained_combination" for lab in labs]
    return E.EvaluationCycles(frames, labs, conditions, np.zeros((len(labs), 3)))


def test_the_visual_decision_decodes_the_generated_features_and_leaves_the_cycle_out():
    images, labels = _recordings()
    train, held = cae_split_of(labels)
    t = E.VisualTemplates.of(images, labels, train, TINY_CYCLE.phase_steps, stride=2)
    dec = _GreyDecoder()
    vision = E.VisualDecider(dec, t, batch_size=8)
    pick = [held[0], held[3], train[0], held[5]]
    # generated features: chick/move-side's grey, watering-can/move-side's, midway between two keys, not finite
    grey = [SHADE[KEYS[0]] + 1, SHADE[KEYS[2]] + 1, (SHADE[KEYS[1]] + SHADE[KEYS[2]]) / 2 + 1, 0.0]
    cycles = _eval_cycles(images[pick], [labels[i] for i in pick], grey, [KEYS[0]] * 4)
    gen = cycles.frames.astype(np.float64)
    gen[3, 14, 10] = np.nan
    m = vision.decide(gen, cycles)
    assert m.objects[:3] == ["chick", "watering-can", UNDECIDED] and m.actions[:3] == [
        "move-side",
        "move-side",
        UNDECIDED,
    ]
    assert m.objects[3] == UNDECIDED and np.all(np.isnan(m.distances[3]))
    # decoded: 4 steps a cycle (12, 14, 16, 18), batches of 8 images = 2 cycles; the NaN cycle not at all
    assert [c[0] for c in dec.calls] == [(2, 4, 1), (1, 4, 1)] and vision.decoded_images == 12
    assert vision.decode_seconds >= 0.0 and vision.compare_seconds >= 0.0
    # the training cycle (chick/move-side 120°, recording 0, grey 40) is compared with its template
    # without itself: only the 150° cycle (grey 42) is left in it
    y = _unit((SHADE[KEYS[1]] + SHADE[KEYS[2]]) / 2 + 1)  # the midway grey of cycle 2, in [-1, 1]
    assert m.distances[2, 0] == pytest.approx((y - _unit(SHADE[KEYS[0]] + 2)) ** 2, rel=1e-5)
    assert m.distances[2, 0] != pytest.approx((y - _unit(SHADE[KEYS[0]] + 1)) ** 2, rel=1e-5)
    info = vision.info()
    assert info.visual_stride == 2 and info.visual_steps == 4 and info.decoded_images == 12 and info.ratio == 0.5
    assert info.template_cycles == {
        "chick/move-side": 2,
        "chick/move-up": 2,
        "watering-can/move-side": 2,
        "watering-can/move-up": 2,
    }
    with pytest.raises(ShapeError, match="generated frames"):
        vision.distances(gen[:, :, :10], cycles)
    with pytest.raises(ConfigError, match="batch_size"):
        E.VisualDecider(dec, t, batch_size=0)


class _FakeWorld:
    """Stands in for :func:`execute_imitation`: every toy is lifted."""

    def __call__(self, arm_joints, *, object, start, closed, config):
        return E.Execution(0.05, 0.0, 1.0, "move-up", np.zeros((2, 3)))


def test_rows_and_summaries_carry_each_decision(monkeypatch):
    monkeypatch.setattr(E.execution, "execute_imitation", _FakeWorld())
    images, labels = _recordings()
    train, held = cae_split_of(labels)
    vision = E.VisualDecider(_GreyDecoder(), E.VisualTemplates.of(images, labels, train, TINY_CYCLE.phase_steps))
    # four chick/move-side cycles kept back: joints and vision both right; joints right, vision the
    # other action; joints midway (undecided), vision right; both wrong the same way
    pick = [held[0]] * 4
    plans = E.designed_trajectories(TINY_CYCLE.phase_steps, "canonical")
    grey = [SHADE[KEYS[0]], SHADE[KEYS[1]], SHADE[KEYS[0]], SHADE[KEYS[3]]]
    cycles = _eval_cycles(images[pick], [labels[i] for i in pick], grey, [KEYS[0], KEYS[0], KEYS[0], KEYS[3]])
    gen = cycles.frames.astype(np.float64)
    gen[2, :, E.ARM_COLUMNS] = (plans[KEYS[0]] + plans[KEYS[3]]) / 2
    rows = E.imitation_rows(gen, cycles, TINY_CYCLE, vision=vision)
    assert [r.joint_action for r in rows] == ["move-side", "move-side", UNDECIDED, "move-up"]
    assert [r.visual_action for r in rows] == ["move-side", "move-up", "move-side", "move-up"]
    assert [r.combined_action for r in rows] == ["move-side", UNDECIDED, UNDECIDED, "move-up"]
    assert [r.combined_object for r in rows] == ["chick", "chick", UNDECIDED, "watering-can"]
    assert rows[0].decided_action == "move-side" and rows[0].action_correct  # the old decision, kept
    assert len(rows[0].visual_distances) == 4 and rows[0].joint_ratio == pytest.approx(0.0, abs=1e-9)
    csv = rows[0].csv_row()
    assert {"joint_action", "visual_object", "combined_action", "visual_ratio"} <= set(csv)
    assert "distances" not in csv and "visual_distances" not in csv
    s = ConditionSummary.of(rows)
    assert set(s.decisions) == {"joints", "vision", "combined"}
    assert s.decisions["joints"] == DecisionSummary(0.5, 0.5, 0.25, 0.25)
    assert s.decisions["vision"] == DecisionSummary(0.5, 0.75, 0.0, 0.0)
    assert s.decisions["combined"] == DecisionSummary(0.25, 0.5, 0.5, 0.25)
    # without a CAE: the joints' decision only, no visual or combined one
    plain = E.imitation_rows(gen, cycles, TINY_CYCLE)
    assert plain[0].visual_action is None and plain[0].combined_action is None and plain[0].joint_action == "move-side"
    assert set(ConditionSummary.of(plain).decisions) == {"joints"}
    with pytest.raises(ConfigError, match="modality"):
        rows[0].decision("smell")


# --- the typed results and the report -------------------------------------------------------------


def _summary(
    action: float, object: float, decisions: dict[str, DecisionSummary] | None = None, n: int = 20
) -> ConditionSummary:
    return condition_summary(action, object, n=n, decisions=decisions)


def _decisions(joint: float, vision: float, combined: float) -> dict[str, DecisionSummary]:
    return {
        "joints": DecisionSummary(joint, 0.5, 0.1, 0.4),
        "vision": DecisionSummary(vision, 0.6, 0.0, 0.2),
        "combined": DecisionSummary(combined, 0.35, 0.25, 0.6),
    }


INFO = DecisionInfo(
    ratio=0.5,
    visual_stride=4,
    visual_steps=40,
    template_cycles={"chick/move-up": 20},
    decoded_images=21120,
    decode_seconds=98.5,
    compare_seconds=12.0,
)


def _evaluation(decisions: bool) -> Evaluation:
    states = state_measures()
    d = _decisions(0.9, 0.8, 0.75) if decisions else None
    conditions = {"trained_combination": _summary(1.0, 0.9, d), "heldout_relation": _summary(0.7, 0.5, d)}
    imitation = Imitation(
        keys=KEYS,
        observe_steps=220,
        chance=dict(E.CHANCE),
        designed_separation={"x": 0.04},
        conditions=conditions,
        world_grip="true_plan",
        decision=INFO if decisions else None,
    )
    c = _decisions(0.5, 0.5, 0.3) if decisions else None
    controls = {
        "vision_removed": {"trained_combination": _summary(0.6, 0.5, c)},
        "untrained_network": {"trained_combination": _summary(0.5, 0.5, c)},
    }
    return Evaluation(prediction(), imitation, states, states, closed_loop=0.5, fig11_position=120.0, controls=controls)


def test_evaluations_round_trip_with_and_without_the_decisions():
    new = _evaluation(True)
    d = json.loads(json.dumps(jsonable(new.to_dict())))
    assert d["imitation"]["decision"]["decode_seconds"] == 98.5
    assert d["imitation"]["trained_combination"]["decisions"]["combined"]["action_undecided"] == 0.25
    assert Evaluation.from_dict(d) == new
    # a file from before the decisions with a margin: loads without them, and writes itself back unchanged
    old = _evaluation(False)
    d0 = json.loads(json.dumps(jsonable(old.to_dict())))
    assert "decision" not in d0["imitation"] and "decisions" not in d0["imitation"]["trained_combination"]
    back = Evaluation.from_dict(d0)
    assert (
        back == old
        and back.imitation.decision is None
        and back.imitation.conditions["trained_combination"].decisions == {}
    )
    assert json.loads(json.dumps(jsonable(back.to_dict()))) == d0
    # old rows construct without the new fields
    row = ImitationRow(
        0,
        "main",
        "trained_combination",
        "chick",
        "move-up",
        120.0,
        0,
        "chick",
        "move-up",
        True,
        True,
        True,
        True,
        0.01,
        "move-up",
        0.05,
        0.0,
        1.0,
        True,
        "move-up",
        True,
    )
    assert row.decision("joints") is None and math.isnan(row.visual_ratio)


def test_the_verdict_reads_the_combined_decision_where_there_is_one():
    real, ctl = _summary(1.0, 0.9, _decisions(0.9, 0.8, 0.75)), _summary(0.5, 0.5, _decisions(0.5, 0.5, 0.3))
    # combined action 15/20: Wilson low 0.53 > 0.3; combined object 0.35 (7/20): low 0.18 < 0.35
    assert beats_controls(real, {"a": ctl}, "combined_action") is True
    assert beats_controls(real, {"a": ctl}, "combined_object") is False
    assert beats_controls(_summary(1.0, 0.9), {"a": ctl}, "combined_action") is None  # not measured
    assert _evaluation(True).control_verdicts()["trained_combination"] == {
        "action": True,
        "object": True,
        "combined_action": True,
        "combined_object": False,
    }
    assert set(_evaluation(False).control_verdicts()["trained_combination"]) == {"action", "object"}


def _report(evaluation: Evaluation) -> str:
    return format_table(Summary("medium", dict(PAPER), cae_metrics(), evaluation, {}, None))


def test_the_report_shows_each_decision_per_condition():
    text = _report(_evaluation(True))
    block = text[text.index("Decisions with a margin") : text.index("Controls:")]
    assert (
        "at least twice as near" in block
        and "21120 images decoded in 98.5 s" in block
        and "1 imitation step in 4" in block
    )
    lines = block.splitlines()
    i = next(j for j, line in enumerate(lines) if line.strip().startswith("trained combination"))
    # 18/20 [70-97], 10/20 [30-70]; 16/20 [58-92], 12/20 [39-78]; 15/20 [53-89], 7/20 [18-57]
    assert lines[i].split()[2:] == ["joints", "90%", "[70–97]", "50%", "[30–70]", "10%", "/", "40%"]
    assert lines[i + 1].split() == ["vision", "80%", "[58–92]", "60%", "[39–78]", "0%", "/", "20%"]
    assert lines[i + 2].split() == ["combined", "75%", "[53–89]", "35%", "[18–57]", "25%", "/", "60%"]
    controls = text[text.index("Controls:") : text.index("Internal states")]
    row = next(line for line in controls.splitlines() if line.strip().startswith("action, combined"))
    assert row.split()[2:] == ["75%", "[53–89]", "30%", "30%", "yes"]
    plain = _report(_evaluation(False))
    assert "Decisions with a margin" not in plain and "action, combined" not in plain


def test_the_visual_stride_is_a_setting_of_the_run():
    from devdraw.viewpoint.learning.config import ViewpointConfig

    full, quick = ViewpointConfig.full(), ViewpointConfig.quick()
    assert full.visual_stride == 4 and quick.visual_stride == 1
    # 40 images of either profile's imitation (160 steps, 40 steps 4x faster)
    assert len(E.visual_steps(full.cycle.phase_steps, full.visual_stride)) == 40
    assert len(E.visual_steps(quick.cycle.phase_steps, quick.visual_stride)) == 40
    old = full.to_dict()
    del old["visual_stride"]  # a config.json from before: the default
    assert ViewpointConfig.from_dict(old) == full
    with pytest.raises(ConfigError, match="visual_stride"):
        ViewpointConfig(visual_stride=0)
