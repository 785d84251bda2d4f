from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from devdraw import ConfigError, FormatError, NonFiniteError, ShapeError
from devdraw.drawing.babbling import BabblingConfig
from devdraw.drawing.experiment import DrawingConfig, DrawingExperiment, run_drawing, table2
from devdraw.drawing.imitation import DrawingAgent, RecognitionSettings, RetrainSettings
from devdraw.drawing.shapes import SHAPES


def tiny(**kw) -> DrawingConfig:
    return DrawingConfig.quick(
        babbling=BabblingConfig(n_sequences=12, n_steps=100),
        train_updates=120,
        recognition=RecognitionSettings(n_iterations=40),
        retrain=RetrainSettings(n_updates=20),
        rounds=2,
        **kw,
    )


@pytest.fixture(scope="module")
def experiment() -> DrawingExperiment:
    exp = DrawingExperiment(tiny(arm="right", seed=3))
    exp.run()
    return exp


def test_quick_run_gives_finite_errors_for_every_shape_and_round(experiment):
    res = experiment.result()
    assert len(res.scores) == 2
    for r in range(2):
        assert list(res.scores[r]) == list(SHAPES)
        for name, s in res.scores[r].items():
            for key in ("recognition_loss", "error_prediction_mm2", "error_demonstration_mm2", "chamfer_mm", "roundness"):
                assert math.isfinite(s[key]), (r, name, key)
            assert 0.0 <= s["roundness"] <= 1.0
            if name.startswith("circle"):
                assert math.isnan(s["corner_sharpness"])
            else:
                assert 0.0 <= s["corner_sharpness"] <= 1.0
    # The medial rule kept four of the six round-0 experiences for retraining.
    assert len(res.selected[0]) == 4
    assert experiment.agent_.net.n_sequences == 12 + 4


def test_recognition_on_babbling_beats_an_untrained_network(experiment):
    a = experiment.result().association
    assert a["n_sequences"] >= 1
    assert a["trained_pen_loss"] < a["untrained_pen_loss"]
    assert a["trained_joint_mse_rad2"] < a["untrained_joint_mse_rad2"]


def test_analysis_has_the_figure_data(experiment):
    a = experiment.analysis_
    assert a["shape_scores"].shape == (6, 2)
    assert a["babble_scores"].shape == (12 * 100, 2)
    assert a["grid"].counts.sum() + a["grid"].n_outside == 12 * 100
    assert set(a["familiarity"]) == set(SHAPES)
    json.dumps(experiment.result().summary(), default=float)


def test_runs_are_deterministic_by_seed():
    cfg = replace(tiny(seed=5), rounds=1, retrain=RetrainSettings(n_updates=5))
    a = DrawingExperiment(cfg).run()
    b = DrawingExperiment(cfg).run()
    c = DrawingExperiment(replace(cfg, seed=6)).run()
    for name in SHAPES:
        np.testing.assert_array_equal(a.rounds[0][name]["reading"], b.rounds[0][name]["reading"])
        np.testing.assert_array_equal(a.rounds[0][name]["u0_slow"], b.rounds[0][name]["u0_slow"])
    assert a.scores == b.scores
    assert not np.allclose(a.rounds[0]["circle_R"]["commands"], c.rounds[0]["circle_R"]["commands"])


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
    again = back.draw(line, seed=2)
    np.testing.assert_array_equal(att.commands, again.commands)
    np.testing.assert_array_equal(att.reading, again.reading)
    assert back.normalizer == agent.normalizer
    assert back.arm.to_dict() == agent.arm.to_dict()
    assert back.motor.to_dict() == agent.motor.to_dict()
    (tmp_path / "junk.npz").write_bytes(b"not a file")
    with pytest.raises(FormatError):
        DrawingAgent.load(tmp_path / "junk.npz")


def test_bad_input_gives_clear_errors(experiment):
    agent = experiment.agent_
    with pytest.raises(ShapeError, match="empty"):
        agent.draw(np.zeros((0, 2)))
    with pytest.raises(ShapeError):
        agent.draw(np.zeros((10, 3)))
    bad = np.zeros((10, 2))
    bad[4, 1] = np.nan
    with pytest.raises(NonFiniteError):
        agent.draw(bad)
    with pytest.raises(ConfigError, match="known shapes"):
        agent.draw_all({"hexagon_R": np.zeros((10, 2))})
    with pytest.raises(ConfigError, match="arm"):
        DrawingExperiment(tiny(arm="middle")).run()
    with pytest.raises(ConfigError, match="arm"):
        run_drawing(arms=["middle"], seeds=1, base=tiny(), progress=False)
    with pytest.raises(ConfigError):
        DrawingConfig.from_dict({"arm": "right", "colour": "red"})


def test_config_round_trips_through_dict():
    cfg = tiny(arm="left", seed=2, motor={"lag": 0.1})
    assert DrawingConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg


def test_table2_aggregates_runs(experiment):
    res = experiment.result()
    t = table2([res])
    assert set(t) == {"right"}
    cw = t["right"]["clockwise"]
    assert cw["n"] == 1 and cw["sd"] == 0.0 and cw["paper"] == 0.663
    assert cw["mean"] == pytest.approx(res.scores[-1]["circle_R"]["roundness"])
