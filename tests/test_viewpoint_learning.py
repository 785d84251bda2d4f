"""Paper 2's learning and evaluation: silhouette and probes, frames, the imitation decision and its
execution in the world, prediction errors, and a tiny end-to-end run through the real pipeline
(losses fall, imitation beats chance, stages resume, the command line)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from devdraw import ConfigError, ShapeError
from devdraw.analysis import linear_probe_accuracy, silhouette_samples, silhouette_score
from devdraw.cli import main as cli_main
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.world import tasks
from devdraw.viewpoint.learning.experiment import STAGES, ViewpointConfig, ViewpointExperiment, format_table
from devdraw.viewpoint.learning.training import CAESettings, MTRNNSettings, new_mtrnn, sensorimotor_frames, train_mtrnn
from devdraw.viewpoint.learning.sequences import build_sequences
from devdraw.viewpoint.world.physics import CycleConfig

TINY_CYCLE = CycleConfig(phase_steps=(8, 4, 8, 4))  # 24 steps: the paper's motions, fast


# --- analysis -------------------------------------------------------------------------------------


def test_silhouette_against_a_hand_computation():
    x = np.array([[0.0], [1.0], [5.0], [7.0]])
    labels = ["a", "a", "b", "b"]
    # point 0: a = 1, b = (5 + 7) / 2 = 6 -> 5/6; point 1: a = 1, b = 5 -> 4/5
    # point 2: a = 2, b = 4.5 -> 2.5/4.5; point 3: a = 2, b = 6.5 -> 4.5/6.5
    want = [5 / 6, 4 / 5, 2.5 / 4.5, 4.5 / 6.5]
    np.testing.assert_allclose(silhouette_samples(x, labels), want, rtol=1e-12)
    assert silhouette_score(x, labels) == pytest.approx(np.mean(want))
    # a singleton cluster scores 0; mixed-up clusters score below 0
    assert silhouette_samples(np.array([[0.0], [1.0], [9.0]]), [0, 0, 1])[2] == 0.0
    assert silhouette_score(x, ["a", "b", "a", "b"]) < 0
    with pytest.raises(ConfigError):
        silhouette_score(x, ["a"] * 4)
    with pytest.raises(ShapeError):
        silhouette_score(x, ["a", "b"])


def test_linear_probe_separates_what_is_separable_only():
    rng = np.random.default_rng(0)
    y = np.repeat(["left", "mid", "right"], 30)
    x = rng.normal(size=(90, 6))
    x += np.repeat([-2.0, 0.0, 2.0], 30)[:, None]  # means 4.9 sd apart along the diagonal
    for clf in ("logistic", "centroid"):
        r = linear_probe_accuracy(x, y, classifier=clf, seed=1)
        assert r.accuracy > 0.97 and r.chance == pytest.approx(1 / 3) and r.fold_accuracies.shape == (5,)
    noise = linear_probe_accuracy(rng.normal(size=(90, 6)), y, seed=1)
    assert noise.accuracy < 0.6
    a = linear_probe_accuracy(x, y, seed=3)
    b = linear_probe_accuracy(x, y, seed=3)
    np.testing.assert_array_equal(a.fold_accuracies, b.fold_accuracies)
    with pytest.raises(ConfigError):
        linear_probe_accuracy(x, y, classifier="svm")
    with pytest.raises(ConfigError):
        linear_probe_accuracy(x, ["a"] * 90)


# --- the imitation decision and the world ------------------------------------------------------------


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[ViewpointExperiment, dict]:
    """A whole run at toy size: 2 relations (120°, 150°: each of the four object × action pairs is
    trained at one of them and untrained at the other) + 165° held out; the Table-1 CAE for a few
    updates; a small MTRNN."""
    cfg = ViewpointConfig(
        profile="custom", seed=3, cycle=TINY_CYCLE, recordings=1, positions=(120.0, 150.0),
        heldout_recordings=1, heldout_positions=(165.0,),
        cae=CAESettings(n_updates=6, batch_size=8, window=4, checkpoint_every=3),
        mtrnn=MTRNNSettings(n_fast=30, n_slow=6, tau_slow=16.0, n_updates=400, checkpoint_every=200),
        n_sequences=8, n_test_sequences=3, hold=(2, 6), feature_stride=3,
    )  # fmt: skip
    exp = ViewpointExperiment(cfg, tmp_path_factory.mktemp("vp") / "run", progress=False, log=None)
    return exp, exp.run()


def test_recorded_joints_are_classified_and_move_the_toy_as_demonstrated(tiny_run):
    exp, _ = tiny_run
    main, _ = exp.dataset()
    ps = main.config.phase_steps
    frames = main.joints(scaled=True)
    d = E.classify_robot_action(frames, ps)
    assert d.actions == [lab["action"] for lab in main.labels]
    assert d.objects == [lab["object"] for lab in main.labels]
    assert d.distances.shape == (len(main), 4)


def test_execution_in_the_world_reproduces_the_recording():
    from devdraw.viewpoint.world.robot import scale_joints
    from devdraw.viewpoint.world.physics import simulate_cycle

    cfg = CycleConfig.quick()  # 40-step imitation: slow enough to grip
    s0 = 55
    for action in ("move-up", "move-side"):
        cyc = simulate_cycle("chick", action, 180.0, seed=1, config=cfg, render_images=False)
        arms = scale_joints(cyc.joints[s0 : s0 + 41])[:, 2:]
        closed = tasks.robot_plan("chick", action, cfg.phase_steps).closed
        ex = E.execute_imitation(arms, object="chick", start=cyc.object_positions[s0], closed=closed, config=cfg)
        assert ex.motion == action
        rec = cyc.object_positions[s0 : s0 + 40]
        assert ex.lift == pytest.approx(rec[:, 2].max() - rec[0, 2], abs=0.005)
        # arms frozen at their start: the toy stays where it is
        still = E.execute_imitation(np.repeat(arms[:1], 41, axis=0), object="chick", start=cyc.object_positions[s0],
                                    closed=closed, config=cfg)  # fmt: skip
        assert still.motion == "none"
    with pytest.raises(ShapeError):
        E.execute_imitation(arms[:-1], object="chick", start=cyc.object_positions[s0], closed=closed, config=cfg)
    assert E.motion_of(0.05, 0.0) == "move-up" and E.motion_of(0.0, -0.05) == "move-side" and E.motion_of(0.0, 0.0) == "none"


def test_prediction_errors_are_eq_5_6_per_sequence():
    rng = np.random.default_rng(0)
    x = np.tanh(rng.normal(size=(6, 20, 12))).astype(np.float32)
    labels = [{"object": o, "action": a, "position": p} for o, a, p in
              [("chick", "move-side", 120.0), ("watering-can", "move-up", 120.0), ("chick", "move-up", 150.0),
               ("watering-can", "move-side", 150.0), ("chick", "move-up", 120.0), ("chick", "move-side", 150.0)]]  # fmt: skip
    seqs = build_sequences(x, labels, n_sequences=3, tasks_per_sequence=2, hold=(1, 4), seed=0)
    net = new_mtrnn(12, 3, MTRNNSettings(n_fast=8, n_slow=3), seed=0)
    errs = E.prediction_errors(net, seqs, trained=True)
    for s in range(3):
        n = int(seqs.lengths[s])
        y = net.forward(seqs.x[s : s + 1, :n], u0_fast=net.state_dict()["u0_fast"][s : s + 1],
                        u0_slow=net.state_dict()["u0_slow"][s : s + 1]).outputs[0]  # fmt: skip
        assert errs[s] == pytest.approx(np.mean((y[1:] - seqs.x[s, 1:n]) ** 2), rel=1e-5)
    hold = E.hold_last_errors(seqs)
    n = int(seqs.lengths[0])
    assert hold[0] == pytest.approx(np.mean((seqs.x[0, 1:n] - seqs.x[0, : n - 1]) ** 2), rel=1e-6)
    with pytest.raises(ShapeError):
        train_mtrnn(seqs, settings=MTRNNSettings(n_updates=1), n_in=20)


# --- end to end ---------------------------------------------------------------------------------


def test_tiny_run_learns_and_imitates_better_than_chance(tiny_run):
    exp, summary = tiny_run
    out = exp.out
    cae = exp.cae()
    assert cae.n_updates_ == 6 and cae.mse_history_[-2:].mean() < cae.mse_history_[:2].mean()
    net = exp.mtrnn()
    assert net.n_updates_ == 400 and net.history_[-20:].mean() < 0.3 * net.history_[:5].mean()
    ev = summary["evaluation"]
    pred = ev["prediction"]
    # the network predicts better than "nothing changes"
    assert pred["train"]["mean"] < pred["train"]["hold_last_baseline"]["mean"]
    im = ev["imitation"]
    n_all = sum(im[c]["n"] for c in ("trained_combination", "untrained_combination", "heldout_relation"))
    correct = sum(im[c]["action_accuracy"] * im[c]["n"] for c in ("trained_combination", "untrained_combination", "heldout_relation"))
    assert n_all == 12
    assert correct / n_all > 0.5 + 1e-9  # the imitated action beats chance (50 %)
    for name in ("fig4_cae_reconstructions", "fig7_fast_demo_end", "fig11_slow_trajectories", "imitation_accuracy"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000
    for f in ("summary.json", "evaluation.json", "imitation.csv", "prediction.csv", "cae.json", "timings.json"):
        assert (out / f).exists()
    rows = (out / "imitation.csv").read_text().splitlines()
    assert len(rows) == 13 and rows[0].startswith("index,dataset,condition")
    text = format_table(summary)
    assert "0.0141" in text and "0.00164" in text and "action" in text


def test_a_finished_run_resumes_without_recomputing(tiny_run):
    exp, summary = tiny_run
    before = {s: exp.done(s) for s in STAGES}
    assert all(before.values())
    again = ViewpointExperiment(exp.config, exp.out, progress=False, log=None)
    s2 = again.run()
    assert again.timings == {}  # nothing was recomputed
    assert s2["evaluation"] == json.loads(json.dumps(summary["evaluation"]))
    other = ViewpointConfig.quick()
    with pytest.raises(ConfigError, match="other settings"):
        ViewpointExperiment(other, exp.out, progress=False, log=None).run()
    with pytest.raises(ConfigError, match="unknown stage"):
        again.run(redo=["nonsense"])


def test_mtrnn_training_is_deterministic_and_resumes(tiny_run, tmp_path):
    exp, _ = tiny_run
    seqs = exp.sequences()["train"]
    s = MTRNNSettings(n_fast=12, n_slow=4, n_updates=30, checkpoint_every=10)
    a = train_mtrnn(seqs, settings=s, seed=5, progress=False)
    b = train_mtrnn(seqs, settings=s, seed=5, progress=False)
    np.testing.assert_array_equal(a.history_, b.history_)
    ckpt = tmp_path / "m.npz"
    train_mtrnn(seqs, settings=MTRNNSettings(n_fast=12, n_slow=4, n_updates=10), seed=5, checkpoint=ckpt, progress=False)
    c = train_mtrnn(seqs, settings=s, seed=5, checkpoint=ckpt, progress=False)
    assert c.n_updates_ == 30
    np.testing.assert_allclose(c.history_, a.history_, rtol=1e-6)


def test_frames_and_features_must_fit(tiny_run):
    exp, _ = tiny_run
    main, _ = exp.dataset()
    f, _ = exp.features()
    x = sensorimotor_frames(main, f, n_features=10)
    assert x.shape == (len(main), 24, 20) and np.abs(x).max() <= 1.0
    with pytest.raises(ShapeError, match="width 10"):
        sensorimotor_frames(main, f[..., :7], n_features=10)
    with pytest.raises(ShapeError):
        sensorimotor_frames(main, f[:-1])
    with pytest.raises(ShapeError, match="24, 32, 3|120, 160, 3"):
        exp.cae().encode(np.zeros((2, 60, 80, 3), dtype=np.uint8))


def test_command_line(capsys, tmp_path):
    with pytest.raises(SystemExit):
        cli_main(["viewpoint", "--help"])
    assert "--quick" in capsys.readouterr().out
    assert cli_main(["viewpoint", "--quick", "--out", str(tmp_path / "r"), "--redo", "bogus"]) == 2
    assert "unknown stage" in capsys.readouterr().err
