"""Paper 2's claims judged by their fixed rules: each rule on hand-made summaries whose verdict is
known (just above and just below each threshold), the pooling over runs, the controls, the
profiles that cannot be judged, the table, and the sweep's claims file."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw import ConfigError
from devdraw.io import jsonable
from devdraw.viewpoint.learning import claims as C
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.report import PAPER, Summary, format_table
from devdraw.viewpoint.learning.results import (
    ConditionSummary,
    Dispersion,
    Evaluation,
    Imitation,
    ImitationMode,
    PredictionStats,
    ReconstructionStats,
    Separation,
    SplitPrediction,
    StateMeasures,
)
from support import REPO_ROOT
from support.viewpoint import cae_metrics, condition_summary


def _states(
    silhouette: float, *, neighbours: float = 0.9, end_over_start: float = 0.2, position_at_robot_step: float = 0.0
) -> StateMeasures:
    sep = Separation(
        silhouette, 1.0, 0.25, 40.0, silhouette, silhouette
    )  # the probe at 100 %: what the rule must not read
    pos = Separation(position_at_robot_step, 0.9, 0.2, 40.0, position_at_robot_step, position_at_robot_step)
    return StateMeasures(
        sep,
        neighbours,
        sep,
        sep,
        sep,
        sep,
        sep,
        sep,
        pos,
        sep,
        sep,
        Dispersion(1.0, 2.0, 3.0, 2.0 * end_over_start, end_over_start),
    )


def _run(
    *,
    conditions: dict[str, ConditionSummary] | None = None,
    controls: dict[str, dict[str, ConditionSummary]] | None = None,
    states: StateMeasures | None = None,
    untrained_states: StateMeasures | None = None,
    profile: str = "medium",
    cae: tuple[float, float, float] = (0.012, 0.013, 0.12),
    prediction: tuple[float, float, float] = (0.0014, 0.0016, 0.002),
) -> Summary:
    cond = (
        conditions
        if conditions is not None
        else {
            "trained_combination": condition_summary(1.0, 1.0),
            "untrained_combination": condition_summary(0.9, 0.9),
            "heldout_relation": condition_summary(0.5, 0.5),
        }
    )
    ctl = (
        controls
        if controls is not None
        else {name: {k: condition_summary(0.5, 0.5) for k in cond} for name in E.CONTROLS}
    )
    trained, untrained, hold = prediction

    def split(worst: float) -> SplitPrediction:
        return SplitPrediction(
            PredictionStats(worst / 2, worst, worst / 4, 20),
            PredictionStats(worst / 3, worst / 2, worst / 5, 20),
            PredictionStats(hold / 2, hold, hold / 4, 20),
        )

    pred = {
        "train": split(trained),
        "test_trained": split(trained),
        "test_untrained": split(untrained),
        "test_heldout": split(untrained),
    }
    imitation = Imitation(
        keys=[("chick", "move-up")],
        observe_steps=220,
        chance=dict(E.CHANCE),
        designed_separation={"x": 0.04},
        conditions=cond,
        world_grip="true_plan",
    )
    st = states or _states(0.5)
    ev = Evaluation(
        pred,
        imitation,
        st,
        untrained_states or _states(0.1, neighbours=0.4),
        closed_loop=0.5,
        fig11_position=120.0,
        controls=ctl,
    )
    t, u, b = cae
    groups = {
        "trained": ReconstructionStats(t / 2, t * 2, t, 100, b),
        "untrained_recording": ReconstructionStats(u / 2, u * 2, u, 100, b),
    }
    return Summary(profile, dict(PAPER), cae_metrics(groups), ev, {}, None)


def _verdicts(*runs: Summary) -> dict[str, C.ClaimVerdict]:
    return {v.claim.key: v for v in C.judge(list(runs))}


def test_every_claim_is_judged_and_a_good_run_reproduces_what_it_should():
    v = _verdicts(_run())
    assert list(v) == [c.key for c in C.CLAIMS] and all(x.verdict in C.VERDICTS for x in v.values())
    reproduced = {k for k, x in v.items() if x.verdict == "reproduced"}
    # everything but the held-out relations (at chance, 50 %)
    assert reproduced == {c.key for c in C.CLAIMS} - {"imitation_heldout_relations"}
    assert "not above chance" in v["imitation_heldout_relations"].reason
    assert "action 100 % [84–100] of 20" in v["imitation_trained_new_recordings"].measured


def test_imitation_needs_the_wilson_lower_bound_above_chance_and_every_control():
    # 16/20: Wilson [0.584, 0.919] above chance; 15/20: [0.531, 0.888]; 14/20: [0.481, 0.855] not
    def untrained(action: float, object: float, control_action: float = 0.5) -> C.ClaimVerdict:
        cond = {
            "trained_combination": condition_summary(1, 1),
            "untrained_combination": condition_summary(action, object),
        }
        ctl = {name: {k: condition_summary(0.5, 0.5) for k in cond} for name in E.CONTROLS}
        ctl["head_removed"]["untrained_combination"] = condition_summary(control_action, 0.5)
        return _verdicts(_run(conditions=cond, controls=ctl))["imitation_untrained_combinations"]

    assert untrained(0.8, 0.8).verdict == "reproduced"
    assert untrained(0.75, 0.75).verdict == "reproduced"
    low = untrained(0.7, 0.9)
    assert low.verdict == "not reproduced" and low.reason == "the action is not above chance"
    below = untrained(0.2, 0.9)  # 4/20: Wilson [0.08, 0.42], below chance
    assert below.verdict == "not reproduced" and "pairs with the shown object" in below.reason
    beaten = untrained(0.8, 0.8, control_action=0.6)  # 0.584 is not above the head-removed control's 0.6
    assert beaten.verdict == "not reproduced" and "the action does not beat head removed" in beaten.reason
    assert untrained(0.8, 0.8, control_action=0.55).verdict == "reproduced"
    # without controls nothing rules out the shortcuts
    no_controls = _verdicts(_run(controls={}))["imitation_untrained_combinations"]
    assert no_controls.verdict == "not testable here" and "no controls" in no_controls.reason
    # a condition a run lacks cannot be judged
    only = _verdicts(_run(conditions={"trained_combination": condition_summary(1, 1)}))["imitation_heldout_relations"]
    assert only.verdict == "not testable here"


def test_runs_pool_their_cycles_and_their_controls():
    # 14/20 alone is not above chance ([0.481, 0.855]); 3 runs × 14/20 = 42/60 is ([0.574, 0.801])
    cond = {
        "trained_combination": condition_summary(0.7, 0.7),
        "untrained_combination": condition_summary(0.7, 0.7),
        "heldout_relation": condition_summary(0.7, 0.7),
    }
    one = _run(conditions=cond)
    assert _verdicts(one)["imitation_trained_new_recordings"].verdict == "not reproduced"
    pooled = _verdicts(one, one, one)["imitation_trained_new_recordings"]
    assert pooled.verdict == "reproduced" and pooled.n_runs == 3 and "of 60" in pooled.measured
    # a control pooled to 0.6 over its runs (0.5, 0.5, 0.8): 0.574 does not beat it
    ctl_hi = {name: {k: condition_summary(0.5, 0.5) for k in cond} for name in E.CONTROLS}
    ctl_hi["vision_removed"]["trained_combination"] = condition_summary(0.8, 0.5)
    mixed = _verdicts(one, one, _run(conditions=cond, controls=ctl_hi))["imitation_trained_new_recordings"]
    assert mixed.verdict == "not reproduced" and "vision removed 60 %" in mixed.measured
    # only the controls every run has count
    partial = {name: per for name, per in one.evaluation.controls.items() if name != "demonstration_shuffled"}
    fewer = _run(conditions=cond, controls=partial)
    assert "demonstration shuffled" not in _verdicts(one, fewer)["imitation_trained_new_recordings"].measured


def test_separation_reads_the_silhouette_against_the_untrained_network_not_the_saturated_probe():
    def fig9(mine: float, theirs: float) -> C.ClaimVerdict:
        return _verdicts(_run(states=_states(mine), untrained_states=_states(theirs, neighbours=0.4)))[
            "fig9_slow_combination"
        ]

    assert fig9(0.30, 0.19).verdict == "reproduced"
    assert fig9(0.24, 0.0).verdict == "not reproduced" and "below 0.25" in fig9(0.24, 0.0).reason
    assert fig9(0.30, 0.25).verdict == "not reproduced" and "untrained network" in fig9(0.30, 0.25).reason
    # the visual features have no untrained control: the level alone
    assert (
        _verdicts(_run(states=_states(0.26), untrained_states=_states(0.9)))["fig5a_features_position"].verdict
        == "reproduced"
    )
    # Fig. 10's relation "not shown": the separation rule's failure
    shown = _verdicts(_run(states=_states(0.5, position_at_robot_step=0.3)))["fig10_fast_no_position"]
    assert shown.verdict == "not reproduced" and _verdicts(_run())["fig10_fast_no_position"].verdict == "reproduced"


def test_the_cae_prediction_neighbour_and_convergence_rules():
    def claim(key: str, **kw: object) -> str:
        return _verdicts(_run(**kw))[key].verdict  # type: ignore[arg-type]

    assert claim("cae_untrained_images", cae=(0.012, 0.015, 0.12)) == "reproduced"  # 1.25 ×
    assert claim("cae_untrained_images", cae=(0.012, 0.0151, 0.12)) == "not reproduced"
    assert claim("cae_untrained_images", cae=(0.012, 0.012, 0.04)) == "not reproduced"  # not far below the mean image
    assert claim("prediction_untrained_combinations", prediction=(0.0014, 0.0021, 0.003)) == "reproduced"  # 1.5 ×
    assert claim("prediction_untrained_combinations", prediction=(0.0014, 0.00211, 0.003)) == "not reproduced"
    assert (
        claim("prediction_untrained_combinations", prediction=(0.0014, 0.0016, 0.0015)) == "not reproduced"
    )  # above hold-last
    untrained = _states(0.1, neighbours=0.4)
    assert (
        claim("fig7_heldout_between", states=_states(0.5, neighbours=0.5), untrained_states=untrained) == "reproduced"
    )
    assert (
        claim(
            "fig7_heldout_between", states=_states(0.5, neighbours=0.49), untrained_states=_states(0.1, neighbours=0.0)
        )
        == "not reproduced"
    )
    inputs = _verdicts(_run(states=_states(0.5, neighbours=0.9), untrained_states=_states(0.1, neighbours=1.0)))[
        "fig7_heldout_between"
    ]
    assert inputs.verdict == "not reproduced" and "from the inputs" in inputs.reason
    assert claim("fig11_same_point", states=_states(0.5, end_over_start=0.5)) == "reproduced"
    assert claim("fig11_same_point", states=_states(0.5, end_over_start=0.51)) == "not reproduced"


def test_smoke_tests_are_not_judged_and_a_cell_shares_its_profile():
    quick = _verdicts(_run(profile="quick"))
    assert {v.verdict for v in quick.values()} == {"not testable here"}
    assert "quick run" in quick["cae_untrained_images"].reason
    with pytest.raises(ConfigError, match="share a profile"):
        C.judge([_run(), _run(profile="full")])
    with pytest.raises(ConfigError, match="at least one run"):
        C.judge([])


def test_the_verdicts_as_a_table_and_as_json():
    verdicts = C.judge([_run(), _run()])
    text = C.claims_markdown(verdicts)
    assert text.startswith("### Paper 2's claims (2 run(s))")
    rows = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line][1:]
    assert len(rows) == len(C.CLAIMS) and sum("**reproduced**" in r for r in rows) == len(C.CLAIMS) - 1
    assert "Rules (fixed in advance" in text and "silhouette ≥ 0.25" in text
    d = json.loads(json.dumps(jsonable([v.to_dict() for v in verdicts])))
    assert d[0]["key"] == "cae_untrained_images" and d[0]["n_runs"] == 2 and d[0]["verdict"] == "reproduced"


def _two_modes(
    run: Summary,
    *,
    demonstration: dict[str, ConditionSummary],
    demonstration_controls: dict[str, dict[str, ConditionSummary]] | None = None,
) -> Summary:
    """``run`` (its main mode: through the passing) tested again through the demonstration only."""
    ev = run.evaluation
    im = dataclasses.replace(ev.imitation, observe_steps=160, conditions=demonstration)
    ctl = (
        demonstration_controls
        if demonstration_controls is not None
        else {name: {k: condition_summary(0.5, 0.5) for k in demonstration} for name in E.CONTROLS}
    )
    other = {"demonstration": ImitationMode("demonstration", im, ctl)}
    return dataclasses.replace(run, evaluation=dataclasses.replace(ev, observe="pass_to_robot", other_modes=other))


def test_the_two_mode_rule_reproduces_an_imitation_claim_only_if_both_modes_do():
    good = {
        "trained_combination": condition_summary(1.0, 1.0),
        "untrained_combination": condition_summary(0.9, 0.9),
        "heldout_relation": condition_summary(0.5, 0.5),
    }
    weak = {**good, "trained_combination": condition_summary(0.6, 1.0)}  # 12/20: not above chance
    both = _verdicts(_two_modes(_run(conditions=good), demonstration=good))
    v = both["imitation_trained_new_recordings"]
    assert v.verdict == "reproduced" and v.reason.startswith("in both observation modes")
    assert (
        "observed through the demonstration and the passing: action 100 %" in v.measured
        and "observed through the demonstration only: action 100 %" in v.measured
    )
    # reproduced through the passing, not through the demonstration: not reproduced, and the reason says where
    one = _verdicts(_two_modes(_run(conditions=good), demonstration=weak))["imitation_trained_new_recordings"]
    assert one.verdict == "not reproduced"
    assert "observed through the demonstration only: not reproduced, the action is not above chance" in one.reason
    # and the other way round
    other = _verdicts(_two_modes(_run(conditions=weak), demonstration=good))["imitation_trained_new_recordings"]
    assert (
        other.verdict == "not reproduced"
        and "observed through the demonstration and the passing: not reproduced" in other.reason
    )
    # a control that beats the network in the second mode only
    ctl = {name: {k: condition_summary(0.5, 0.5) for k in good} for name in E.CONTROLS}
    ctl["demonstration_shuffled"]["untrained_combination"] = condition_summary(0.9, 0.5)
    shortcut = _verdicts(_two_modes(_run(conditions=good), demonstration=good, demonstration_controls=ctl))
    assert shortcut["imitation_untrained_combinations"].verdict == "not reproduced"
    assert "does not beat demonstration shuffled" in shortcut["imitation_untrained_combinations"].reason
    assert shortcut["imitation_trained_new_recordings"].verdict == "reproduced"
    # runs from before the rule have one mode and are judged in it alone, as they were
    assert (
        _verdicts(_run(conditions=good))["imitation_trained_new_recordings"].reason == "above chance and every control"
    )
    # a cell mixing them judges the second mode on the runs that have it, and says so
    mixed = _verdicts(_run(conditions=good), _two_modes(_run(conditions=good), demonstration=weak))[
        "imitation_trained_new_recordings"
    ]
    assert mixed.verdict == "not reproduced" and "(1 of 2 runs)" in mixed.measured and "of 40" in mixed.measured
    assert mixed.measured.startswith(
        "observed through the demonstration and the passing: "
    )  # the older run's mode is its cell's
    demo_main = _run(conditions=good)
    demo_main = dataclasses.replace(
        demo_main, evaluation=dataclasses.replace(demo_main.evaluation, observe="demonstration")
    )
    with pytest.raises(ConfigError, match="share their observation mode"):
        C.judge([demo_main, _two_modes(_run(conditions=good), demonstration=good)])


def test_a_second_mode_round_trips_and_cannot_repeat_the_main_one():
    s = _two_modes(_run(), demonstration={"trained_combination": condition_summary(0.7, 0.6)})
    d = json.loads(json.dumps(jsonable(s.to_dict())))
    back = Summary.from_dict(d)
    assert jsonable(back.to_dict()) == d
    assert list(back.evaluation.modes()) == ["pass_to_robot", "demonstration"]
    assert back.evaluation.other_modes["demonstration"].imitation.conditions[
        "trained_combination"
    ].action_accuracy == pytest.approx(0.7)
    assert "observed to step 160, through the demonstration only" in format_table(back)
    with pytest.raises(ConfigError, match="repeat the main one"):
        dataclasses.replace(s.evaluation, observe="demonstration")
    assert list(_run().evaluation.modes()) == ["main"]  # a file from before observe was recorded


def test_a_summary_round_trips_through_its_json():
    s = _run()
    d = json.loads(json.dumps(jsonable(s.to_dict())))
    back = Summary.from_dict(d)
    assert jsonable(back.to_dict()) == d and back.profile == "medium"
    assert dataclasses.replace(back, timings={"cae": 1.0}).timings == {"cae": 1.0}


def _contains(big: object, small: object, where: str = "") -> None:
    if isinstance(small, dict):
        assert isinstance(big, dict), where
        for k, v in small.items():
            assert k in big, f"{where}.{k}"
            _contains(big[k], v, f"{where}.{k}")
    else:
        assert big == small, where


def test_the_committed_medium_runs_load_and_are_judged():
    """The summaries the medium sweep committed (results/sweeps/paper2-medium) read back through
    Summary.from_dict unchanged, and every claim gets a verdict on them."""
    files = sorted((REPO_ROOT / "results" / "sweeps" / "paper2-medium").glob("runs/*/*/seed*/summary.json"))
    if not files:
        pytest.skip("no committed medium runs in this checkout")
    for f in files:
        d = json.loads(f.read_text())
        s = Summary.from_dict(d)
        once = jsonable(C.summary_file(s))
        assert jsonable(C.summary_file(Summary.from_dict(once))) == once
        _contains(
            once, {k: v for k, v in d.items() if k != "claims"}
        )  # what the file had, unchanged (newer fields added; the claims judged again)
        verdicts = C.judge([s])
        assert len(verdicts) == len(C.CLAIMS) and all(v.verdict in C.VERDICTS for v in verdicts)
        # a medium run measures every claim; files from before the principal-component planes lack Fig. 8's
        assert all(v.measured != "–" for v in verdicts if not v.claim.key.startswith("fig8"))


def test_the_verdict_matrix_puts_groups_side_by_side():
    good, weak = C.judge([_run(), _run()]), C.judge([_run(states=_states(0.1))])
    text = C.verdict_matrix({"good": good, "weak": weak})
    lines = text.splitlines()
    assert lines[0] == "| claim | paper | good (2 runs) | weak (1 run) |"
    cells = [line.strip("| ").split(" | ") for line in lines[2:]]
    assert [c[0] for c in cells] == [c.paper for c in C.CLAIMS]
    fig9 = next(i for i, c in enumerate(C.CLAIMS) if c.key == "fig9_slow_combination")
    assert cells[fig9][2:] == ["**reproduced**", "not reproduced"]
    with pytest.raises(ConfigError, match="at least one group"):
        C.verdict_matrix({})


def _write_run(folder: Path, summary: Summary, config: dict | None = None) -> Path:
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text(json.dumps(jsonable(summary.to_dict())))
    (folder / "config.json").write_text(json.dumps(config or {"profile": "medium", "seed": 0}))
    return folder


def test_devdraw_claims_pools_the_runs_of_a_group_and_refuses_bad_groups(tmp_path, capsys):
    from devdraw.cli import main

    for seed in range(2):
        _write_run(
            tmp_path / "sweep" / "cell" / f"seed{seed}",
            _run(),
            {"profile": "medium", "seed": seed, "mtrnn": {"lr": 0.002}},
        )
    # the same settings in the config tree's layout (a run made after it) pool with the flat ones
    from devdraw.viewpoint.learning.settings import MTRNNSettings

    tree = MTRNNSettings.from_dict({"lr": 0.002}).to_dict()
    assert "lr" not in tree and tree["optimizer"]["lr"] == 0.002
    _write_run(tmp_path / "sweep" / "cell" / "seed2", _run(), {"profile": "medium", "seed": 2, "mtrnn": tree})
    other = _write_run(tmp_path / "other", _run(), {"profile": "medium", "seed": 2, "mtrnn": {"lr": 0.01}})
    single = _write_run(tmp_path / "single", _run(states=_states(0.1)))
    (tmp_path / "empty").mkdir()
    out = tmp_path / "claims.md"
    assert main(["claims", f"cell={tmp_path / 'sweep'}", str(single), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "| claim | paper | cell (3 runs) | single (1 run) |" in printed
    d = json.loads(out.with_suffix(".json").read_text())
    assert list(d) == ["cell", "single"] and len(d["cell"]["runs"]) == 3
    assert all(v["n_runs"] == 3 for v in d["cell"]["verdicts"])
    assert "### cell (3 run(s))" in out.read_text()
    for args, message in (
        (["claims", str(tmp_path / "empty")], "no finished viewpoint run"),
        (["claims", str(tmp_path / "nowhere")], "no such folder"),
        (["claims", f"a={single}", f"a={single}"], "two groups are labelled 'a'"),
        (["claims", f"a={single},{single}"], "named twice"),
        (["claims", f"a={tmp_path / 'sweep'},{other}"], "differs from"),
    ):
        assert main(args) == 2
        assert message in capsys.readouterr().err


def _clustered(action: float, object: float, *, demonstrations: int, per: int) -> ConditionSummary:
    """A condition of ``demonstrations`` demonstrations of ``per`` recordings each, every
    recording of a demonstration with the same outcome (the first ones right)."""
    right_a, right_o = round(action * demonstrations), round(object * demonstrations)
    clusters = [[per, per * (i < right_a), per * (i < right_o)] for i in range(demonstrations)]
    return dataclasses.replace(
        condition_summary(right_a / demonstrations, right_o / demonstrations, n=demonstrations * per),
        demonstrations=clusters,
    )


def _fair(run: Summary, *, sensitivity: dict[str, ConditionSummary]) -> Summary:
    """``run`` with the fair mode as its main mode and a pass_to_robot test as sensitivity analysis."""
    ev = run.evaluation
    im = dataclasses.replace(ev.imitation, observe_steps=220, conditions=sensitivity)
    ctl = {name: {k: condition_summary(0.5, 0.5) for k in sensitivity} for name in E.CONTROLS}
    main = dataclasses.replace(ev.imitation, observe_steps=160, sensor_steps=220)
    return dataclasses.replace(
        run,
        evaluation=dataclasses.replace(
            ev, imitation=main, observe="fair", other_modes={"pass_to_robot": ImitationMode("pass_to_robot", im, ctl)}
        ),
    )


def test_replicas_do_not_make_an_imitation_claim():
    """Eight of ten demonstrations right, each recorded five times: Wilson on 50 recordings would
    put the lower bound above chance; the cluster bootstrap over the ten demonstrations does not,
    and the measured text gives the effective n."""
    replicated = {
        "trained_combination": _clustered(0.8, 0.8, demonstrations=10, per=5),
        "untrained_combination": _clustered(0.8, 0.8, demonstrations=10, per=5),
        "heldout_relation": _clustered(0.8, 0.8, demonstrations=10, per=5),
    }
    from devdraw.stats import wilson_interval

    assert wilson_interval(40, 50)[0] > 0.6  # counted as 50 trials: clearly above chance and the controls
    v = _verdicts(_run(conditions=replicated))["imitation_trained_new_recordings"]
    assert v.verdict == "not reproduced" and "of 50 recordings, 10 demonstrations (cluster bootstrap)" in v.measured
    independent = {k: _clustered(0.8, 0.8, demonstrations=50, per=1) for k in replicated}
    assert _verdicts(_run(conditions=independent))["imitation_trained_new_recordings"].verdict == "reproduced"


def test_the_fair_mode_alone_decides_and_the_other_modes_are_reported_beside_it():
    good = {
        k: _clustered(1.0, 1.0, demonstrations=30, per=1)
        for k in ("trained_combination", "untrained_combination", "heldout_relation")
    }
    weak = {k: condition_summary(0.5, 0.5) for k in good}
    v = _verdicts(_fair(_run(conditions=good), sensitivity=weak))["imitation_trained_new_recordings"]
    assert v.verdict == "reproduced" and "sensitivity, not judged" in v.reason
    assert v.measured.startswith(
        "observed head and vision through the passing, arms through the demonstration: action 100 %"
    )
    bad = _verdicts(_fair(_run(conditions=weak), sensitivity=good))["imitation_trained_new_recordings"]
    assert bad.verdict == "not reproduced"
    table = format_table(_fair(_run(conditions=good), sensitivity=weak))
    assert (
        "arms observed to step 160, head and vision to step 220" in table
        and "30 recordings of 30 demonstrations" in table
    )
    assert "a sensitivity analysis: the fair mode alone decides the claims" in table


def test_the_committed_verdicts_are_what_the_code_judges_on_the_committed_runs():
    """results/paper2-claims.json records each group's runs and verdicts: judged again from those
    runs' committed summary.json by today's rules, every verdict, number and reason is the same."""
    root = REPO_ROOT
    committed = json.loads((root / "results" / "paper2-claims.json").read_text())
    assert committed, "no committed verdicts"
    for label, group in committed.items():
        runs = [Summary.from_dict(json.loads((root / r / "summary.json").read_text())) for r in group["runs"]]
        again = [jsonable(v.to_dict()) for v in C.judge(runs)]
        assert again == group["verdicts"], label
