"""One tiny run of paper 1 (a few seconds): its phases, its typed results, the agent's round trip."""

from __future__ import annotations

import json
import math
import pickle
from dataclasses import asdict, replace

import numpy as np
import pytest
from devdraw import ConfigError, FormatError, NonFiniteError, ShapeError
from devdraw.arm import MotorModel, NaoArm
from devdraw.drawing.babbling import BabblingConfig
from devdraw.drawing.config import DrawingConfig, RecognitionSettings, RetrainSettings
from devdraw.drawing.experiment import DrawingExperiment
from devdraw.drawing.imitation import DrawingAgent, lead_commands
from devdraw.drawing.results import RunResult, Score
from devdraw.drawing.runs import run_drawing
from devdraw.drawing.shapes import SHAPES
from devdraw.io import jsonable
from devdraw.optim import OptimizerSettings
from devdraw.seeds import derive_seed


def tiny(**kw) -> DrawingConfig:
    return DrawingConfig.quick(
        babbling=BabblingConfig(n_sequences=12, n_steps=100),
        train_updates=120,
        recognition=RecognitionSettings(n_iterations=40),
        retrain=RetrainSettings(n_updates=20),
        rounds=2,
        **kw,
    )


def same_scores(a: Score, b: Score) -> bool:
    """Equal measure by measure, NaN equal to NaN."""
    return all(
        x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        for x, y in zip(asdict(a).values(), asdict(b).values(), strict=True)
    )


@pytest.fixture(scope="module")
def shared_experiment() -> DrawingExperiment:
    exp = DrawingExperiment(tiny(arm="right", seed=3))
    exp.run()
    return exp


@pytest.fixture
def experiment(shared_experiment: DrawingExperiment, unchanged) -> DrawingExperiment:
    """The module's one finished run, which no test may change (checked after each test)."""
    return unchanged(shared_experiment)


def test_quick_run_gives_finite_errors_for_every_shape_and_round(experiment):
    res = experiment.result()
    assert len(res.rounds) == 2
    for r, rec in enumerate(res.rounds):
        assert rec.round == r and list(rec.scores) == list(SHAPES) == list(rec.arrays)
        for name, s in rec.scores.items():
            assert s.shape == name
            for key in (
                "recognition_loss",
                "error_prediction_mm2",
                "error_demonstration_mm2",
                "chamfer_mm",
                "roundness",
            ):
                assert math.isfinite(getattr(s, key)), (r, name, key)
            assert 0.0 <= s.roundness <= 1.0
            if name.startswith("circle"):
                assert math.isnan(s.corner_sharpness)
            else:
                assert 0.0 <= s.corner_sharpness <= 1.0
    # The medial rule kept four of the six round-0 experiences for retraining; the model grew by them.
    assert len(res.rounds[0].selected) == 4 and set(res.rounds[0].selected) <= set(SHAPES)
    assert experiment.agent_.net.n_sequences == 12 + 4


def test_scores_are_the_attempts_measures_in_the_reported_units(experiment):
    last = experiment.rounds_[-1]
    rec = experiment.result().rounds[-1]
    for a in last.attempts:
        s = rec.scores[a.name]
        assert s.error_prediction_mm2 == pytest.approx(1e6 * a.error_prediction, rel=1e-15)
        assert s.chamfer_mm == pytest.approx(1e3 * a.chamfer, rel=1e-15)
        # Step 5's error is the mean squared distance between the reading and the prediction.
        ok = np.all(np.isfinite(a.reading), axis=1)
        mse = np.mean(np.sum((a.reading[ok] - a.predicted_pen[ok]) ** 2, axis=1))
        assert s.error_prediction_mm2 == pytest.approx(1e6 * mse, rel=1e-9)
        np.testing.assert_array_equal(rec.arrays[a.name].reading, a.reading)
        # The error budget: the commanded pen is the arm's forward kinematics of the commands.
        np.testing.assert_allclose(a.commanded_pen, experiment.agent_.arm.forward(a.commands), rtol=0, atol=1e-15)

        def rms(p: np.ndarray, q: np.ndarray) -> float:
            return float(np.sqrt(np.mean(np.sum((p - q) ** 2, axis=1))))

        assert s.rms_fit_mm == pytest.approx(1e3 * rms(a.predicted_pen, a.demonstration), rel=1e-9)
        assert (
            s.rms_consistency_mm == pytest.approx(1e3 * rms(a.commanded_pen, a.predicted_pen), rel=1e-9)
            and s.rms_consistency_mm > 0
        )
        assert s.rms_motor_mm == pytest.approx(1e3 * rms(a.pen, a.commanded_pen), rel=1e-9) and s.rms_motor_mm > 0


def test_recognition_on_babbling_beats_an_untrained_network(experiment):
    a = experiment.result().association
    assert a is not None and a.n_sequences >= 1
    assert a.trained.pen_loss < a.untrained.pen_loss
    assert a.trained.joint_mse_rad2 < a.untrained.joint_mse_rad2


def test_analysis_has_the_figure_data(experiment):
    a = experiment.analysis_
    assert a.names == list(SHAPES)
    assert a.shape_scores.shape == (6, 2)
    assert a.babble_scores.shape == (12 * 100, 2)
    assert a.grid.counts.sum() + a.grid.n_outside == 12 * 100
    assert set(a.familiarity) == set(SHAPES)
    assert 1 <= a.circle_pair_rank <= 15
    # Cs0 of the last round is what the PCA plane was fitted on: its scores are centred.
    np.testing.assert_allclose(a.shape_scores.mean(axis=0), 0.0, atol=1e-12)
    np.testing.assert_array_equal(a.cs0_by_round[-1], np.stack([x.u0_slow for x in experiment.rounds_[-1].attempts]))


def test_results_cross_processes_and_their_summary_is_plain_json(experiment):
    res = experiment.result()
    back = pickle.loads(pickle.dumps(res))
    assert isinstance(back, RunResult) and back.config == res.config
    assert all(same_scores(back.rounds[1].scores[n], res.rounds[1].scores[n]) for n in SHAPES)
    s = json.loads(json.dumps(jsonable(res.summary()), allow_nan=False))
    assert s["arm"] == "right" and s["seed"] == 3
    assert DrawingConfig.from_dict(s["config"]) == res.config
    assert [r["selected"] for r in s["rounds"]] == [r.selected for r in res.rounds]
    assert s["rounds"][0]["shapes"]["circle_R"]["roundness"] == res.rounds[0].scores["circle_R"].roundness
    assert s["association"]["trained_pen_loss"] == res.association.trained.pen_loss


def test_runs_are_deterministic_by_seed():
    cfg = replace(tiny(seed=5), rounds=1, retrain=RetrainSettings(n_updates=5))
    a = DrawingExperiment(cfg).run()
    b = DrawingExperiment(cfg).run()
    c = DrawingExperiment(replace(cfg, seed=6)).run()
    for name in SHAPES:
        np.testing.assert_array_equal(a.rounds[0].arrays[name].reading, b.rounds[0].arrays[name].reading)
        np.testing.assert_array_equal(a.rounds[0].arrays[name].u0_slow, b.rounds[0].arrays[name].u0_slow)
        assert same_scores(a.rounds[0].scores[name], b.rounds[0].scores[name])
    assert not np.allclose(a.rounds[0].arrays["circle_R"].commands, c.rounds[0].arrays["circle_R"].commands)


def test_agent_draws_any_trajectory_and_round_trips_through_save(experiment, tmp_path):
    agent = experiment.agent_
    reg = experiment.region()
    t = np.linspace(0, 1, 60)
    line = reg.center + 0.5 * reg.radius * np.column_stack([t - 0.5, 0.3 * (t - 0.5)])
    att = agent.draw(line, seed=2)
    assert att.name is None and att.commands.shape == (60, 2) and att.reading.shape == (60, 2)
    assert math.isfinite(att.error_prediction) and math.isnan(att.corner_sharpness)
    path = agent.save(tmp_path / "agent.npz")
    back = DrawingAgent.load(path)
    for k, v in agent.net.state_dict().items():
        np.testing.assert_array_equal(back.net.state_dict()[k], v)
    again = back.draw(line, seed=2)
    np.testing.assert_array_equal(att.commands, again.commands)
    np.testing.assert_array_equal(att.reading, again.reading)
    assert back.normalizer == agent.normalizer
    assert back.arm.to_dict() == agent.arm.to_dict()
    assert back.motor is not None and agent.motor is not None and back.motor.to_dict() == agent.motor.to_dict()
    assert back.recognition == agent.recognition
    (tmp_path / "junk.npz").write_bytes(b"not a file")
    with pytest.raises(FormatError, match="junk.npz is not a readable devdraw.drawing.agent file"):
        DrawingAgent.load(tmp_path / "junk.npz")
    with pytest.raises(FormatError, match="missing.npz does not exist"):
        DrawingAgent.load(tmp_path / "missing.npz")


def test_bad_input_gives_clear_errors(experiment):
    agent = experiment.agent_
    with pytest.raises(ShapeError, match="empty"):
        agent.draw(np.zeros((0, 2)))
    with pytest.raises(ShapeError, match=r"a pen trajectory must be \(T, 2\) metres .*, got shape \(1, 10, 3\)"):
        agent.draw(np.zeros((10, 3)))
    bad = np.zeros((10, 2))
    bad[4, 1] = np.nan
    with pytest.raises(NonFiniteError, match="pen trajectory holds NaN or infinity"):
        agent.draw(bad)
    with pytest.raises(ConfigError, match="known shapes"):
        agent.draw_all({"hexagon_R": np.zeros((10, 2))})
    with pytest.raises(ConfigError, match="arm"):
        DrawingExperiment(tiny(arm="middle")).run()
    with pytest.raises(ConfigError, match="arm"):
        run_drawing(arms=["middle"], seeds=1, base=tiny(), progress=False)
    with pytest.raises(ConfigError, match=r"unknown DrawingConfig settings: \['colour'\]"):
        DrawingConfig.from_dict({"arm": "right", "colour": "red"})
    with pytest.raises(ConfigError, match=r"unknown recognition settings: \['rate'\]"):
        DrawingConfig.from_dict({"recognition": {"rate": 0.1}})
    with pytest.raises(ConfigError, match="rate"):
        replace(tiny(), recognition=RecognitionSettings(optimizer=OptimizerSettings(lr=0.0))).validate()


def test_config_round_trips_through_dict():
    cfg = replace(
        tiny(arm="left", seed=2, motor={"lag": 0.1}, optimizer=OptimizerSettings(method="sgd", lr=0.5, lr_u0=0.1)),
        retrain=RetrainSettings(optimizer=OptimizerSettings(clip=1.0)),
    )
    assert DrawingConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    # a config written before the config tree held the network's settings flat; it loads into
    # ``network``, a key it lacks taking the default
    flat = {k: v for k, v in cfg.to_dict().items() if k != "network"}
    old = {**flat, "n_fast": 40, "n_slow": 8, "tau_io": 2.0, "tau_fast": 5.0, "tau_slow": 70.0, "io_start": "zero"}
    assert DrawingConfig.from_dict(old) == replace(cfg, network=replace(cfg.network, n_fast=40, io_start="zero"))
    with pytest.raises(ConfigError, match=r"network.n_io must be 4"):
        replace(cfg, network=replace(cfg.network, n_io=5)).validate()
    # The defaults (docs/deviations.md D1.1): Adam at 0.01 for training and retraining, 0.1 for recognition.
    d = DrawingConfig()
    assert d.optimizer == d.retrain.optimizer == OptimizerSettings(method="adam", lr=0.01)
    assert d.recognition.optimizer == OptimizerSettings(method="adam", lr=0.1)
    assert d.with_optimizer("adam") == d
    sgd = d.with_optimizer("sgd")
    assert {sgd.optimizer.method, sgd.retrain.optimizer.method, sgd.recognition.optimizer.method} == {"sgd"}
    assert sgd.optimizer.lr != sgd.optimizer.initial_state_lr  # separate rates α, β (eq. 4–5)
    assert replace(sgd, optimizer=d.optimizer, retrain=d.retrain, recognition=d.recognition) == d
    with pytest.raises(ConfigError, match="optimizer must be one of adam, sgd, got 'rmsprop'"):
        d.with_optimizer("rmsprop")


def test_the_self_models_change_size_training_and_recognition_only():
    d = DrawingConfig()
    assert d.with_self_model("paper") == d  # the defaults are paper 1's network (20 fast, 8 slow units)
    assert (d.network.n_fast, d.network.n_slow) == (20, 8)
    big = d.with_self_model("large")
    assert (big.network.n_fast, big.network.n_slow, big.train_updates, big.recognition.n_iterations) == (
        40,
        8,
        16000,
        1000,
    )
    assert replace(big, network=d.network, train_updates=d.train_updates, recognition=d.recognition) == d
    assert big.with_self_model("paper") == d
    sgd_big = d.with_optimizer("sgd").with_self_model("large")
    assert sgd_big.optimizer.method == "sgd" and sgd_big.recognition.optimizer.method == "sgd"
    with pytest.raises(ConfigError, match="self-model must be one of"):
        d.with_self_model("huge")


def test_the_untrained_control_is_no_other_runs_self_model():
    """The association check's control network once had the seed seed + 1: the next run's self-model."""
    exp = DrawingExperiment(tiny(seed=0))
    control = exp.new_network(1, seed=derive_seed(0, "association", "untrained network")).state_dict()
    for s in range(4):
        other = DrawingExperiment(tiny(seed=s)).new_network(1).state_dict()
        assert not any(np.array_equal(control[k], other[k]) for k in control if k.startswith("w"))


def test_the_nearest_initial_guess_picks_the_learned_state_that_generates_the_trajectory():
    """initial_guess="nearest": for a trajectory that learned state k itself generates (closed
    loop, as recognition runs), state k has zero error and must be the guess; "mean" gives the mean."""
    exp = DrawingExperiment(tiny(seed=5))
    agent = exp.train_self_model()
    sd = agent.net.state_dict()
    f, s = np.asarray(sd["u0_fast"], dtype=np.float64), np.asarray(sd["u0_slow"], dtype=np.float64)
    pens = np.stack([exp.demonstrations()[n] for n in ("circle_R", "square_L")])
    x, mask = agent._inputs(pens, [agent.start_pose(p[0]) for p in pens])
    picks = [7, 2]
    y = np.asarray(agent.net.generate(f[picks], s[picks], x.shape[1], x=x, mask=mask, closed_loop=0.0).outputs)
    x[:, 1:] = y[:, 1:]  # what states 7 and 2 generate from these starts
    near = DrawingAgent(
        agent.net, agent.normalizer, agent.arm, recognition=replace(agent.recognition, initial_guess="nearest")
    )
    f0, s0 = near._initial_guess(x, mask)
    np.testing.assert_array_equal(f0, f[picks])
    np.testing.assert_array_equal(s0, s[picks])
    mean = DrawingAgent(
        agent.net, agent.normalizer, agent.arm, recognition=replace(agent.recognition, initial_guess="mean")
    )
    m0, _ = mean._initial_guess(x, mask)
    np.testing.assert_allclose(m0, np.repeat(f.mean(axis=0, keepdims=True), 2, 0))


def test_a_one_frame_lead_cancels_the_motors_lag_on_a_ramp():
    """The motor's first-order lag (per frame q += a·(target − q), a = 1 − e^(−dt/lag)) trails
    a ramp of v per frame by v·(1 − a)/a once settled, about one frame at the default lag; led by
    one frame, the trail is v·(1 − a)/a − v."""
    arm, motor = NaoArm("right"), MotorModel().noiseless()
    a = 1.0 - math.exp(-1.0 / (motor.fps * motor.lag))
    v = np.deg2rad(0.3)  # rad per frame, inside the speed limit
    plan = np.deg2rad([-10.0, 40.0]) + v * np.arange(80)[:, None] * np.array([1.0, 1.0])
    for lead, trail in ((0, v * (1 - a) / a), (1, v * (1 - a) / a - v)):
        q = np.asarray(arm.execute(lead_commands(plan, lead), motor=motor, start=plan[0]).joints)
        np.testing.assert_allclose(plan[60:70] - q[60:70], trail, rtol=1e-6)
    np.testing.assert_array_equal(lead_commands(plan, 2)[-3:], plan[[-1, -1, -1]])
    with pytest.raises(ConfigError, match="command_lead"):
        lead_commands(plan, -1)


def test_the_agent_sends_the_plan_led_by_command_lead(experiment):
    """With ``command_lead`` = 1 the same plan is generated as with 0 and the motor gets it one
    frame early; the plan, and so the start jump and the commanded pen, do not change."""
    agent = experiment.agent_
    reg = experiment.region()
    t = np.linspace(0, 1, 60)
    line = reg.center + 0.5 * reg.radius * np.column_stack([t - 0.5, 0.3 * (t - 0.5)])

    def with_lead(k: int) -> DrawingAgent:
        return DrawingAgent(
            agent.net,
            agent.normalizer,
            agent.arm,
            motor=agent.motor,
            recognition=replace(agent.recognition, command_lead=k),
        )

    assert agent.recognition.command_lead == 1  # the default, chosen on validation seeds (D1.9)
    now, led = with_lead(0).draw(line, seed=2), with_lead(1).draw(line, seed=2)
    np.testing.assert_array_equal(led.commands, now.commands)
    seed = derive_seed(2, "execution", 0)
    np.testing.assert_array_equal(now.joints, agent.execute(now.commands, start=now.start_joints, seed=seed).joints)
    sent = lead_commands(led.commands, 1)
    np.testing.assert_array_equal(sent[:-1], now.commands[1:])
    np.testing.assert_array_equal(led.joints, agent.execute(sent, start=led.start_joints, seed=seed).joints)
    assert not np.array_equal(led.joints, now.joints)
    assert led.start_jump_deg == now.start_jump_deg
    with pytest.raises(ConfigError, match="command_lead"):
        RecognitionSettings(command_lead=-1).validate()
    # settings written before the key existed ran without a lead, and read back so
    old = {k: v for k, v in agent.recognition.to_dict().items() if k != "command_lead"}
    assert RecognitionSettings.from_dict(old).command_lead == 0
    assert RecognitionSettings.from_dict(agent.recognition.to_dict()) == agent.recognition


@pytest.mark.slow
def test_the_workers_draw_each_arms_figures_as_the_main_process_would(tmp_path):
    """run_drawing has the first run of each arm draw that arm's figures in its worker: the run
    folder then has every figure, listed once, byte for byte what write_figures draws from the
    returned results."""
    from devdraw.drawing.report import write_figures

    results, summary = run_drawing(seeds=2, base=tiny(), out=tmp_path / "run", processes=2, progress=False)
    (tmp_path / "again").mkdir()
    again = write_figures(results, tmp_path / "again")
    pngs = [f for f in summary["files"] if f.endswith(".png")]
    assert sorted(pngs) == sorted(p.name for p in again) and len(set(pngs)) == len(pngs) == 10
    for p in again:
        assert (tmp_path / "run" / p.name).read_bytes() == p.read_bytes(), p.name


def test_a_stage_called_before_the_one_it_needs_names_the_call_to_make_first():
    from devdraw import StageError
    from devdraw.drawing.config import DrawingConfig
    from devdraw.drawing.experiment import DrawingExperiment

    exp = DrawingExperiment(DrawingConfig.quick())
    with pytest.raises(StageError, match=r"call build_body\(\) first"):
        exp.region()
    with pytest.raises(StageError, match=r"call imitate\(\) first"):
        exp.analyze()
    with pytest.raises(StageError, match=r"call imitate\(\) first"):
        exp.result()
    with pytest.raises(StageError, match=r"call train_self_model\(\) first"):
        exp.association_check()
    exp.build_body()
    assert exp.region().radius > 0


def test_the_paper_condition_is_the_papers_three_choices():
    from devdraw.drawing.config import SGD_SETTINGS, DrawingConfig

    base = DrawingConfig()
    paper = base.paper_condition()
    assert paper.recognition.start == "rest" and paper.recognition.command_lead == 0
    assert paper.optimizer == SGD_SETTINGS["training"] and paper.retrain.optimizer == SGD_SETTINGS["training"]
    assert paper.recognition.optimizer == SGD_SETTINGS["recognition"]
    # everything else is the default's
    assert paper.network == base.network and paper.recognition.hold_start == base.recognition.hold_start
    assert paper.babbling == base.babbling and paper.recognition.initial_guess == base.recognition.initial_guess
