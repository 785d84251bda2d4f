"""Paper 2's learning and evaluation: silhouette and probes, the internal-state measures, the typed
results, prediction errors, the MTRNN learning far beyond its baselines, the imitation decision and
its execution in the world, the command line, the learning layer without torch, and (slow) a tiny
end-to-end run through the real pipeline (it learns and imitates far beyond its baselines, stages
resume)."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw import ConfigError, ShapeError, StageError
from devdraw.analysis import PCA, linear_probe_accuracy, silhouette_samples, silhouette_score
from devdraw.cli import build_parser
from devdraw.cli import main as cli_main
from devdraw.io import jsonable
from devdraw.mtrnn import MTRNNConfig, MTRNNOutput
from devdraw.optim import OptimizerSettings
from devdraw.overrides import merge
from devdraw.seeds import derive_seed
from devdraw.viewpoint.learning import STAGES
from devdraw.viewpoint.learning import analysis as A
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.commands import config_from_args
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.experiment import ViewpointExperiment
from devdraw.viewpoint.learning.report import format_table
from devdraw.viewpoint.learning.results import Dispersion, Evaluation, Separation, StateMeasures
from devdraw.viewpoint.learning.sequences import SequenceSet, build_sequences
from devdraw.viewpoint.learning.settings import CAESettings, MTRNNSettings
from devdraw.viewpoint.learning.training import cae_split, new_mtrnn, sensorimotor_frames, train_mtrnn
from devdraw.viewpoint.world import tasks
from devdraw.viewpoint.world.physics import CycleConfig
from support import PACKAGE_PARENT
from support.viewpoint import TINY_CYCLE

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
    with pytest.raises(ConfigError, match="silhouette needs 2 to N-1 = 3 clusters, got 1"):
        silhouette_score(x, ["a"] * 4)
    with pytest.raises(ShapeError, match="2 labels for 4 samples"):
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
    with pytest.raises(ConfigError, match="classifier must be 'logistic' or 'centroid', got 'svm'"):
        linear_probe_accuracy(x, y, classifier="svm")
    with pytest.raises(ConfigError, match="a probe needs at least two different labels"):
        linear_probe_accuracy(x, ["a"] * 90)


def test_separation_neighbours_and_dispersion():
    rng = np.random.default_rng(0)
    y = np.repeat([120.0, 150.0, 180.0], 12)
    x = rng.normal(scale=0.1, size=(36, 4)) + y[:, None] / 30.0  # clusters 1 apart, spread 0.1
    s = A.separation(x, list(y), seed=0)
    assert isinstance(s, Separation) and s.n == 36.0
    assert s.silhouette > 0.8 and s.probe_accuracy == 1.0 and s.chance == pytest.approx(1 / 3)
    shuffled = A.separation(x, list(rng.permutation(y)), seed=0)
    assert shuffled.silhouette < 0.1 and shuffled.probe_accuracy < 0.7
    assert all(math.isnan(v) for v in (A.separation(x, ["a"] * 36).silhouette, A.separation(x[:3], [1, 2, 3]).chance))
    # centroids near 4, 5, 6: a 135° state at 4.4 lies nearest 120° (a neighbour), one at 5.9 nearest 180° (not one);
    # a 165° state at 5.1 lies nearest 150° (a neighbour)
    near, far, mid = np.full(4, 4.4), np.full(4, 5.9), np.full(4, 5.1)
    assert A.heldout_neighbours(x, y, np.stack([near, mid]), [135.0, 165.0]) == 1.0
    assert A.heldout_neighbours(x, y, np.stack([far, mid]), [135.0, 165.0]) == 0.5
    # mean pairwise distance of a 3-4-5 triangle's corners
    assert A.dispersion(np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])) == pytest.approx(4.0)
    assert A.dispersion(np.zeros((1, 3))) == 0.0


def test_principal_component_planes_show_what_the_figures_show():
    """Labels that differ only along the third direction of variance: clustered in the plane of
    PCs 3-4, not in that of PCs 1-2 (devdraw.analysis.PCA, whose third component is that axis)."""
    rng = np.random.default_rng(0)
    n = 200
    lab = np.repeat([0, 1], n // 2)
    x = np.zeros((n, 6))
    x[:, 0] = rng.normal(0, 10.0, n)  # PC1, PC2: large variance, no label
    x[:, 1] = rng.normal(0, 8.0, n)
    x[:, 2] = np.where(lab == 0, -3.0, 3.0) + rng.normal(0, 0.3, n)  # PC3: the label (variance ~9)
    x[:, 3] = rng.normal(0, 1.0, n)
    x[:, 4:] = rng.normal(0, 0.1, (n, 2))
    pcs = PCA(4).fit_transform(x)
    assert abs(np.corrcoef(pcs[:, 2], x[:, 2])[0, 1]) > 0.99  # sample covariances mix the axes a little
    sep = A.separation(x, list(lab))
    assert sep.silhouette_pc34 > 0.7 and abs(sep.silhouette_pc12) < 0.1
    # the same planes by hand
    assert sep.silhouette_pc34 == silhouette_score(pcs[:, 2:4], list(lab)) and sep.silhouette_pc12 == silhouette_score(
        pcs[:, :2], list(lab)
    )
    three = A.separation(x[:, :3], list(lab))  # three dimensions: no plane of PCs 3-4
    assert math.isnan(three.silhouette_pc12) and math.isnan(three.silhouette_pc34) and math.isfinite(three.silhouette)


def test_context_snapshots_index_the_phases():
    ps = (5, 3, 6, 2)
    t = sum(ps)
    fast = np.arange(2 * t * 3, dtype=np.float64).reshape(2, t, 3)
    slow = -fast[..., :2]
    out = MTRNNOutput(outputs=np.zeros((2, t, 1)), fast=fast, slow=slow, loss=0.0)
    snaps = A.context_snapshots(out, ps)
    np.testing.assert_array_equal(snaps["fast_demo_end"], fast[:, 5])  # all 5 demonstration frames consumed
    np.testing.assert_array_equal(snaps["slow_robot_start"], slow[:, 8])
    np.testing.assert_array_equal(snaps["fast_robot_step"], fast[:, 8 + 3])  # the middle of the 6-step imitation
    assert A.trajectory_marks(ps) == {
        "demonstration_start": 0,
        "robot_start": 8,
        "pass_back_start": 14,
        "cycle_end": 15,
    }
    with pytest.raises(ConfigError, match=r"robot_step must lie in \[0, 6\), got 6"):
        A.context_snapshots(out, ps, robot_step=6)


def test_results_round_trip_through_json_with_nan_as_null():
    sep = Separation(0.5, 1.0, 0.25, 40.0)
    nan_sep = Separation(math.nan, math.nan, math.nan, 3.0)
    st = StateMeasures(
        sep, math.nan, sep, nan_sep, sep, sep, sep, sep, sep, sep, sep, Dispersion(1.0, 2.0, 3.0, 4.0, 2.0)
    )
    text = json.dumps(jsonable(st.to_dict()))
    assert '"silhouette": null' in text and '"fig7_heldout_between_neighbours": null' in text
    back = StateMeasures.from_dict(json.loads(text))
    assert back.fig8_slow_demo_end_action == sep and math.isnan(back.fig8_slow_demo_end_object.silhouette)
    assert back.fig11_dispersion == st.fig11_dispersion and math.isnan(back.fig7_heldout_between_neighbours)
    assert json.dumps(jsonable(back.to_dict())) == text


# --- prediction and learning --------------------------------------------------------------------


def _synthetic_cycles(t: int = 24) -> tuple[np.ndarray, list[dict]]:
    """Eight 'cycles' (one per object × action × relation 120°/150°) of 12 smooth channels whose
    frequency depends on the action and object and whose phase on the relation."""
    labels = [
        {"object": o, "action": a, "position": p}
        for o in ("chick", "watering-can")
        for a in ("move-side", "move-up")
        for p in (120.0, 150.0)
    ]
    s = np.arange(t) / t
    x = np.zeros((len(labels), t, 12), np.float32)
    for i, lab in enumerate(labels):
        f = 1 + (lab["action"] == "move-up") + 0.5 * (lab["object"] == "chick")
        x[i] = 0.8 * np.sin(2 * np.pi * f * s[:, None] + lab["position"] / 180 * np.pi + 0.4 * np.arange(12))
    return x, labels


def _synthetic_sequences(seed: int = 0) -> SequenceSet:
    x, labels = _synthetic_cycles()
    return build_sequences(x, labels, n_sequences=6, tasks_per_sequence=2, hold=(2, 4), seed=seed)


def test_prediction_errors_are_eq_5_6_per_sequence():
    rng = np.random.default_rng(0)
    x = np.tanh(rng.normal(size=(6, 20, 12))).astype(np.float32)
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
    seqs = build_sequences(x, labels, n_sequences=3, tasks_per_sequence=2, hold=(1, 4), seed=0)
    net = new_mtrnn(3, MTRNNSettings(network=MTRNNConfig.seq2seq(12, 8, 3)), seed=0)
    errs = E.prediction_errors(net, seqs, trained=True)
    for s in range(3):
        n = int(seqs.lengths[s])
        y = net.forward(
            seqs.x[s : s + 1, :n],
            u0_fast=net.state_dict()["u0_fast"][s : s + 1],
            u0_slow=net.state_dict()["u0_slow"][s : s + 1],
        ).outputs[0]
        assert errs[s] == pytest.approx(np.mean((y[1:] - seqs.x[s, 1:n]) ** 2), rel=1e-5)
    hold = E.hold_last_errors(seqs)
    n = int(seqs.lengths[0])
    assert hold[0] == pytest.approx(np.mean((seqs.x[0, 1:n] - seqs.x[0, : n - 1]) ** 2), rel=1e-6)
    stats, per_seq = E.evaluate_prediction(net, {"train": seqs}, closed_loop=0.5)
    assert stats["train"].errors.worst == pytest.approx(per_seq["train"].max()) and stats["train"].errors.n == 3
    assert stats["train"].hold_last_baseline.mean == pytest.approx(hold.mean())
    assert stats["train"].one_step.mean == pytest.approx(errs.mean())  # r = 1: the errors above
    with pytest.raises(
        ShapeError, match=r"sequence frames have width 12, but the network \(mtrnn.network.n_io\) takes 20"
    ):
        train_mtrnn(seqs, settings=MTRNNSettings(n_updates=1))


def test_mtrnn_learns_far_beyond_its_baselines():
    """Training must cut the prediction error far below both "nothing changes" (hold-last) and
    the same network untrained: margins of 3.5× and 6× over what five seeds give, so kernel-level
    float differences cannot decide the verdict, while a training that learns nothing fails it."""
    seqs = _synthetic_sequences()
    s = MTRNNSettings(
        network=MTRNNConfig.seq2seq(12, 24, 4, tau_slow=8.0),
        optimizer=OptimizerSettings(lr=0.01),
        n_updates=300,
        closed_loop=1.0,
    )
    net = train_mtrnn(seqs, settings=s, seed=0, progress=False)
    assert net.n_updates_ == 300
    trained = E.prediction_errors(net, seqs, trained=True).mean()
    untrained = E.prediction_errors(new_mtrnn(len(seqs), s, seed=0), seqs, trained=True).mean()
    hold_last = E.hold_last_errors(seqs).mean()
    assert trained < 0.25 * hold_last  # five seeds: 0.03-0.07
    assert trained < 0.1 * untrained  # five seeds: 0.007-0.017


def test_mtrnn_training_is_deterministic_and_resumes(tmp_path):
    seqs = _synthetic_sequences(1)
    small = MTRNNConfig.seq2seq(12, 12, 4)
    s = MTRNNSettings(network=small, n_updates=30, checkpoint_every=10)
    a = train_mtrnn(seqs, settings=s, seed=5, progress=False)
    b = train_mtrnn(seqs, settings=s, seed=5, progress=False)
    np.testing.assert_array_equal(a.history_, b.history_)
    ckpt = tmp_path / "m.npz"
    train_mtrnn(seqs, settings=MTRNNSettings(network=small, n_updates=10), seed=5, checkpoint=ckpt, progress=False)
    c = train_mtrnn(seqs, settings=s, seed=5, checkpoint=ckpt, progress=False)
    assert c.n_updates_ == 30
    np.testing.assert_allclose(c.history_, a.history_, rtol=1e-6)


def test_settings_and_their_optimizers():
    from devdraw.viewpoint.learning.cae import CAEConfig
    from devdraw.viewpoint.learning.settings import FRAME_WIDTH
    from devdraw.viewpoint.learning.training import N_JOINTS

    assert MTRNNSettings().network.n_in == FRAME_WIDTH == N_JOINTS + CAEConfig.paper().n_features
    d = MTRNNSettings()
    assert (d.closed_loop, d.optimizer.lr, d.optimizer.clip) == (1.0, 0.002, 0.02)  # chosen on validation (D2.9)
    nine = MTRNNConfig.seq2seq(20, 9, 20)
    paper = MTRNNSettings.paper(MTRNNSettings(n_updates=7, network=nine))
    assert (paper.optimizer, paper.closed_loop, paper.n_updates, paper.network) == (OptimizerSettings(), 1.0, 7, nine)
    assert MTRNNSettings.paper().optimizer.lr == 0.01 == OptimizerSettings().lr  # the paper's alpha, written once
    assert MTRNNSettings.paper().optimizer.clip is None
    assert CAESettings().optimizer.lr == 0.001 and CAESettings().optimizer.method == "adam"
    for bad, message in (
        ({"optimizer": {"betas": [0.9, 1.5]}}, r"betas must lie in \[0, 1\), got \(0.9, 1.5\)"),
        ({"optimizer": {"clip": -1.0}}, "clip must be a finite number > 0, got -1.0"),
        ({"closed_loop": 2.0}, r"closed_loop must lie in \[0, 1\], got 2.0"),
        ({"network": {"preset": "drawing"}}, "paper 2's network must be a seq2seq MTRNNConfig"),
    ):
        with pytest.raises(ConfigError, match=message):
            merge(MTRNNSettings(), bad)
    with pytest.raises(ConfigError, match="the CAE's lr must be > 0 and eta >= 0, got 0.0"):
        CAESettings(optimizer=OptimizerSettings(lr=0.0))
    cfg = ViewpointConfig.quick(seed=4)
    assert ViewpointConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg


# --- the imitation decision and the world ------------------------------------------------------------


@pytest.mark.slow
def test_execution_in_the_world_reproduces_the_recording():
    from devdraw.viewpoint.world.physics import simulate_cycle
    from devdraw.viewpoint.world.robot import scale_joints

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
        still = E.execute_imitation(
            np.repeat(arms[:1], 41, axis=0), object="chick", start=cyc.object_positions[s0], closed=closed, config=cfg
        )
        assert still.motion == "none"
    with pytest.raises(ShapeError, match=r"arm_joints must have shape \(41, 8\), got \(40, 8\)"):
        E.execute_imitation(arms[:-1], object="chick", start=cyc.object_positions[s0], closed=closed, config=cfg)
    assert (
        E.motion_of(0.05, 0.0) == "move-up"
        and E.motion_of(0.0, -0.05) == "move-side"
        and E.motion_of(0.0, 0.0) == "none"
    )


def test_designed_trajectories_are_classified_as_themselves():
    ps = TINY_CYCLE.phase_steps
    plans = E.designed_trajectories(ps, "canonical")
    frames = np.zeros((4, sum(ps), 20))
    for i, arms in enumerate(plans.values()):
        frames[i, :, E.ARM_COLUMNS] = arms
    d = E.classify_robot_action(frames, ps, handover="canonical")
    assert list(zip(d.objects, d.actions, strict=True)) == list(plans)
    np.testing.assert_allclose(np.diag(d.distances), 0.0, atol=1e-15)
    sep = E.designed_separation(ps, "canonical")
    assert len(sep) == 6 and min(sep.values()) > 0.0


# --- the command line and the install ------------------------------------------------------------


def _parse(*argv: str):
    return build_parser().parse_args(["viewpoint", *argv])


def test_command_line(capsys, tmp_path):
    with pytest.raises(SystemExit, match="^0$"):
        cli_main(["viewpoint", "--help"])
    assert "--quick" in capsys.readouterr().out
    for bad in (
        ["--redo", "bogus"],
        ["--threads", "0"],
        ["--closed-loop", "1.5"],
        ["--mtrnn-lr", "-1"],
        ["--mtrnn-clip", "0"],
        ["--mtrnn-clip", "off"],
        ["--seed", "-2"],
    ):
        with pytest.raises(SystemExit, match="^2$") as e:
            cli_main(["viewpoint", "--quick", "--out", str(tmp_path / "r"), *bad])
        assert e.value.code == 2
        assert "error: argument" in capsys.readouterr().err  # refused by the parser, before anything runs
    assert not (tmp_path / "r").exists()
    quick = ViewpointConfig.quick()
    cfg = config_from_args(_parse("--quick", "--mtrnn-paper", "--mtrnn-updates", "9", "--seed", "3"))
    assert cfg.mtrnn == MTRNNSettings.paper(quick.mtrnn, n_updates=9) and cfg.seed == 3 and cfg.cae == quick.cae
    assert cfg.shuffled_control and not config_from_args(_parse("--quick", "--no-shuffled-control")).shuffled_control
    assert config_from_args(_parse("--quick", "--mtrnn-clip", "none")).mtrnn.optimizer.clip is None
    cfg = config_from_args(_parse("--quick", "--closed-loop", "1", "--mtrnn-lr", "0.002", "--mtrnn-clip", "0.5"))
    assert cfg.mtrnn == dataclasses.replace(
        quick.mtrnn, closed_loop=1.0, optimizer=quick.mtrnn.optimizer.with_(lr=0.002, clip=0.5)
    )
    with pytest.raises(ConfigError, match="shuffled_control"):
        ViewpointConfig.quick(shuffled_control="yes")
    # a folder holding another run: one line on stderr, exit code 2 (devdraw.cli reports it)
    other = tmp_path / "other"
    other.mkdir()
    (other / "config.json").write_text(json.dumps(ViewpointConfig.full().to_dict()))
    assert cli_main(["viewpoint", "--quick", "--out", str(other), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "other settings" in err and len(err.strip().splitlines()) == 1
    # --reuse names a folder that holds no run: one line, nothing written
    assert (
        cli_main(
            [
                "viewpoint",
                "--quick",
                "--out",
                str(tmp_path / "r2"),
                "--reuse",
                str(tmp_path / "nothing"),
                "--no-progress",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert (
        "--reuse" in err
        and "no config.json" in err
        and len(err.strip().splitlines()) == 1
        and not (tmp_path / "r2").exists()
    )


def test_the_medium_profile_keeps_the_papers_data_with_fewer_updates(capsys):
    medium, full = ViewpointConfig.medium(), ViewpointConfig.full()
    assert medium.profile == "medium" and medium.cycle == full.cycle and medium.cycle.phase_steps == (160, 60, 160, 60)
    same = (
        "recordings",
        "heldout_recordings",
        "positions",
        "heldout_positions",
        "n_sequences",
        "n_test_sequences",
        "tasks_per_sequence",
        "hold",
        "observe",
        "feature_stride",
    )
    assert all(getattr(medium, k) == getattr(full, k) for k in same) and medium.n_cycles == full.n_cycles
    assert medium.cae == dataclasses.replace(full.cae, n_updates=1500)
    assert medium.mtrnn == dataclasses.replace(full.mtrnn, n_updates=2000)
    assert ViewpointConfig.from_dict(json.loads(json.dumps(medium.to_dict()))) == medium
    assert ViewpointConfig.medium(seed=5).seed == 5
    with pytest.raises(ConfigError, match="profile must be one of quick, medium, full, custom"):
        ViewpointConfig(profile="large")
    cfg = config_from_args(_parse("--medium", "--seed", "2", "--workers", "1"))
    assert cfg == ViewpointConfig.medium(seed=2, workers=1)
    cfg = config_from_args(_parse("--medium", "--mtrnn-paper", "--workers", "1"))
    assert cfg.mtrnn == MTRNNSettings.paper(medium.mtrnn) and cfg.mtrnn.n_updates == 2000 and cfg.cae == medium.cae
    for clash in (["--medium", "--quick"], ["--medium", "--full"]):
        with pytest.raises(SystemExit, match="^2$") as e:
            _parse(*clash)
        assert e.value.code == 2 and "not allowed with argument" in capsys.readouterr().err


def test_the_learning_layer_imports_without_torch():
    """torch is the viewpoint extra: without it the learning modules import, ``--help`` works, and
    the CAE says in one line which extra to install."""
    code = (
        "import sys; sys.modules['torch'] = None\n"
        "import devdraw.viewpoint.learning.experiment, devdraw.viewpoint.learning.commands\n"
        "import devdraw.viewpoint.learning.report, devdraw.viewpoint.learning.figures\n"
        "from devdraw.errors import MissingExtraError\n"
        "try:\n    import devdraw.viewpoint.learning.cae\nexcept MissingExtraError as e:\n    print('MISSING', e)\n"
        "from devdraw.cli import main\n"
        "try:\n    main(['viewpoint', '--help'])\nexcept SystemExit as e:\n    print('HELP', e.code)\n"
    )
    # The devdraw under test: the source tree in a checkout, site-packages after `pip install` (CI).
    env = {"PYTHONPATH": str(PACKAGE_PARENT), "PATH": "/usr/bin:/bin"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "MISSING paper 2's CAE needs torch" in r.stdout and "pip install 'devdraw[viewpoint]'" in r.stdout
    assert "HELP 0" in r.stdout and "--mtrnn-paper" in r.stdout


def test_figures_and_summary_before_the_evaluation_name_the_call_to_make_first(tmp_path):
    exp = ViewpointExperiment(ViewpointConfig.quick(), tmp_path / "run", progress=False, log=None)
    first = r"ViewpointExperiment: call evaluation\(\) first \(or run\(\)\)"
    with pytest.raises(StageError, match=first):
        exp.figures()
    with pytest.raises(StageError, match=first):
        exp.summary()
    assert not (tmp_path / "run").exists()  # refused before anything is written


# --- end to end (slow) -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def _tiny_run_once(tmp_path_factory: pytest.TempPathFactory):
    """A whole run at toy size: 2 relations (120°, 150°: each of the four object × action pairs is
    trained at one of them and untrained at the other) + 165° held out; the Table-1 CAE for a few
    updates; a small MTRNN. Run once for the module; tests take it through ``tiny_run``."""
    cfg = ViewpointConfig(
        profile="custom",
        seed=3,
        cycle=TINY_CYCLE,
        recordings=1,
        positions=(120.0, 150.0),
        heldout_recordings=1,
        heldout_positions=(165.0,),
        cae=CAESettings(n_updates=6, batch_size=8, window=4, checkpoint_every=3),
        mtrnn=MTRNNSettings(network=MTRNNConfig.seq2seq(20, 30, 6, tau_slow=16.0), n_updates=400, checkpoint_every=200),
        n_sequences=8,
        n_test_sequences=3,
        hold=(2, 6),
        feature_stride=3,
        visual_stride=1,
    )
    exp = ViewpointExperiment(cfg, tmp_path_factory.mktemp("vp") / "run", progress=False, log=None)
    return exp, exp.run()


@pytest.fixture
def tiny_run(_tiny_run_once, copy_of):
    """(experiment, summary) of the module's tiny run, the experiment over a copy of the run folder
    of its own for each test: a test that resumes, redoes a stage, rewrites a file or lends the
    run's stages to another run changes its copy, not what the next test reads."""
    exp, summary = _tiny_run_once
    return ViewpointExperiment(exp.config, copy_of(exp.out), progress=False, log=None), summary


@pytest.mark.slow
def test_tiny_run_learns_and_imitates_far_beyond_its_baselines(tiny_run):
    """Continuous measures with wide margins (the comments give the range over root seeds 3, 4 and
    11, with the seed streams before and after they were named), never a count of 12 right or wrong
    decisions: a verdict float noise cannot cross, which a pipeline that does not learn fails."""
    exp, summary = tiny_run
    cae = exp.cae()
    assert cae.n_updates_ == 6 and cae.mse_history_[-2:].mean() < cae.mse_history_[:2].mean()
    net = exp.mtrnn()
    assert net.n_updates_ == 400 and net.history_[-20:].mean() < 0.1 * net.history_[:5].mean()  # 0.02-0.04
    ev = summary.evaluation
    train = ev.prediction["train"]
    assert train.errors.mean < 0.75 * train.hold_last_baseline.mean  # 0.46-0.54
    seqs = exp.sequences()["train"]
    untrained = E.prediction_errors(
        new_mtrnn(len(seqs), exp.config.mtrnn, seed=123), seqs, closed_loop=0.5, trained=True
    )
    assert train.errors.mean < 0.1 * untrained.mean()  # 0.017-0.037
    # the imitation, generated closed loop after the passing, against the untrained network and the mean frame
    with np.load(exp.out / "states.npz") as f:
        generated, frames = f["generated"].astype(np.float64), f["frames"].astype(np.float64)
    ps = TINY_CYCLE.phase_steps
    imit = slice(ps[0] + ps[1], ps[0] + ps[1] + ps[2])
    err = np.mean((generated[:, imit] - frames[:, imit]) ** 2)
    control = new_mtrnn(1, exp.config.mtrnn, seed=123)
    err0 = np.mean((E.imitate(control, frames, ps, closed_loop=0.5).outputs[:, imit] - frames[:, imit]) ** 2)
    assert err < 0.25 * err0  # 0.06-0.14
    assert err < 0.6 * np.mean((frames.mean(axis=(0, 1)) - frames[:, imit]) ** 2)  # 0.15-0.33
    im = ev.imitation
    assert sum(c.n for c in im.conditions.values()) == 12 and set(im.conditions) == {
        "trained_combination",
        "untrained_combination",
        "heldout_relation",
    }
    assert im.world_grip == "true_plan"


@pytest.mark.slow
def test_tiny_run_decides_from_joints_and_from_decoded_vision(tiny_run):
    """Every condition, the network's and each control's, has the decisions with a margin by
    joints, by vision and combined; the visual one is recomputed here from the trained CAE and
    the templates of the CAE's training recordings; the combined one is the common answer."""
    exp, summary = tiny_run
    c, im = exp.config, summary.evaluation.imitation
    for per in [im.conditions, *summary.evaluation.controls.values()]:
        for s in per.values():
            assert set(s.decisions) == {"joints", "vision", "combined"}
            for d in s.decisions.values():
                assert (
                    0.0 <= d.action_accuracy + d.action_undecided <= 1.0
                    and 0.0 <= d.object_accuracy + d.object_undecided <= 1.0
                )
    info = im.decision
    assert info is not None and info.ratio == E.DECISION_RATIO and info.visual_stride == 1 and info.visual_steps == 8
    assert (
        info.decoded_images == 3 * 5 * 12 * 8 and info.decode_seconds > 0.0
    )  # 3 observation modes x (network + 4 controls), 12 cycles, 8 steps
    assert sum(info.template_cycles.values()) == 8  # one recording: every cycle at the trained relations
    main, held = exp.dataset()
    cycles = E.EvaluationCycles.of(main, held, *exp.features())
    with np.load(exp.out / "states.npz") as f:
        generated, visual = f["generated"].astype(np.float64), f["decision_visual_distances"]
        assert f["decision_joint_distances"].shape == (12, 4) and list(f["decision_keys"]) == [
            f"{o}/{a}" for o, a in im.keys
        ]
    templates = E.VisualTemplates.of(main.images, main.labels, cae_split(main)[0], c.cycle.phase_steps, stride=1)
    again = E.VisualDecider(exp.cae(), templates).decide(generated, cycles)
    np.testing.assert_allclose(again.distances, visual, rtol=1e-4)
    header, *lines = (exp.out / "imitation.csv").read_text().splitlines()
    cols = header.split(",")
    assert {
        "joint_action",
        "joint_object",
        "visual_action",
        "visual_object",
        "combined_action",
        "combined_object",
    } <= set(cols)
    for line in lines:
        row = dict(zip(cols, line.split(","), strict=True))
        for f in ("action", "object"):
            j, v = row[f"joint_{f}"], row[f"visual_{f}"]
            assert row[f"combined_{f}"] == (j if j == v and j != E.UNDECIDED else E.UNDECIDED)
    assert [row.split(",")[cols.index("visual_action")] for row in lines] == again.actions
    text = format_table(summary)
    assert "Decisions with a margin" in text and "combined" in text and "images decoded in" in text


@pytest.mark.slow
def test_tiny_run_controls_are_each_controls_imitation_test(tiny_run):
    """evaluation.json's controls are the imitation test of each control, recomputed here: the
    trained network fed the cycles with vision or head channels at the *training* mean while
    observed, the untrained control network and the network trained on shuffled demonstrations."""
    exp, summary = tiny_run
    c = exp.config
    ev = summary.evaluation
    assert list(ev.controls) == list(E.CONTROLS)
    assert all(set(per) == set(ev.imitation.conditions) for per in ev.controls.values())
    assert sum(s.n for s in ev.controls["vision_removed"].values()) == 12
    main, held = exp.dataset()
    cycles = E.EvaluationCycles.of(main, held, *exp.features())
    untrained = new_mtrnn(
        1,
        c.mtrnn,
        seed=derive_seed(c.seed, "mtrnn", "untrained control"),
        n_threads=c.n_threads,
    )
    steps, sensors = c.observation_for(c.observe)
    kw = dict(config=c.cycle, observe_steps=steps, sensor_steps=sensors, closed_loop=c.mtrnn.closed_loop)
    train_mean = E.training_mean(exp.sequences()["train"])
    templates = E.VisualTemplates.of(
        main.images, main.labels, cae_split(main)[0], c.cycle.phase_steps, stride=c.visual_stride
    )
    kw["vision"] = E.VisualDecider(exp.cae(), templates)
    rows = E.control_imitation_rows(
        exp.mtrnn(), untrained, cycles, train_mean=train_mean, shuffled=exp.mtrnn_shuffled(), **kw
    )
    assert list(rows) == list(E.CONTROLS)
    for name, rs in rows.items():
        mine = {
            k: v.to_dict()
            for k, v in E.condition_summaries(
                rs, heldout_positions=c.heldout_positions, replicas=c.cycle.demonstrator is None
            ).items()
        }
        assert jsonable(mine) == jsonable({k: v.to_dict() for k, v in ev.controls[name].items()}), name
    # the mean of the test cycles is not what the controls used
    test_mean = cycles.frames.astype(np.float64).mean(axis=(0, 1))
    assert not np.allclose(test_mean[10:], train_mean[10:], atol=1e-4)
    other = E.control_imitation_rows(exp.mtrnn(), untrained, cycles, train_mean=test_mean, **kw)["vision_removed"]
    assert [r.imitation_mse for r in other] != [r.imitation_mse for r in rows["vision_removed"]]
    csv = (exp.out / "imitation_controls.csv").read_text().splitlines()
    assert len(csv) == 1 + 4 * 12 and csv[0].startswith("control,index,dataset,condition")
    assert {line.split(",")[0] for line in csv[1:]} == set(E.CONTROLS)


@pytest.mark.slow
def test_tiny_run_is_tested_in_both_observation_modes(tiny_run):
    """The imitation test and its controls run again observing the demonstration only: the same
    decisions and world check on rows recomputed here at the other observation length, with their
    own CSV files and a block of the report; the internal states stay the main mode's."""
    exp, summary = tiny_run
    c, ev = exp.config, summary.evaluation
    ps = c.cycle.phase_steps
    assert ev.observe == c.observe == "fair" and list(ev.modes()) == ["fair", "demonstration", "pass_to_robot"]
    assert ev.imitation.observe_steps == ps[0] and ev.imitation.sensor_steps == ps[0] + ps[1]  # the fair mode
    other = ev.other_modes["demonstration"]
    assert (
        other.imitation.observe_steps == ps[0] == c.observe_steps_for("demonstration")
        and other.imitation.sensor_steps is None
    )
    assert list(other.controls) == list(E.CONTROLS) and set(other.imitation.conditions) == set(ev.imitation.conditions)
    main, held = exp.dataset()
    cycles = E.EvaluationCycles.of(main, held, *exp.features())
    templates = E.VisualTemplates.of(main.images, main.labels, cae_split(main)[0], ps, stride=c.visual_stride)
    out = E.imitate(exp.mtrnn(), cycles.frames, ps, observe_steps=ps[0], closed_loop=c.mtrnn.closed_loop)
    rows = E.imitation_rows(
        np.asarray(out.outputs, dtype=np.float64),
        cycles,
        c.cycle,
        vision=E.VisualDecider(exp.cae(), templates),
        reference=E.reference_executions(cycles, c.cycle),
    )
    mine = {
        k: v.to_dict()
        for k, v in E.condition_summaries(
            rows, heldout_positions=c.heldout_positions, replicas=c.cycle.demonstrator is None
        ).items()
    }
    assert jsonable(mine) == jsonable({k: v.to_dict() for k, v in other.imitation.conditions.items()})
    main_rows = (exp.out / "imitation.csv").read_text().splitlines()
    demo_rows = (exp.out / "imitation_demonstration.csv").read_text().splitlines()
    assert len(demo_rows) == len(main_rows) == 13 and demo_rows[0] == main_rows[0] and demo_rows[1:] != main_rows[1:]
    assert len((exp.out / "imitation_controls_demonstration.csv").read_text().splitlines()) == 1 + 4 * 12
    text = format_table(summary)
    assert f"observed to step {ps[0]}, through the demonstration only" in text
    assert f"observed to step {ps[0] + ps[1]}, through the demonstration and the passing" in text
    assert text.count("beats all") == 3


@pytest.mark.slow
def test_tiny_run_shuffled_control_trains_on_the_same_sequences_but_their_demonstrations(tiny_run):
    """The control network's training set is the real one's (cycles, holds, masks, every step after
    each demonstration) with each cycle's demonstration another training cycle's; it trains with
    the same settings and initial weights, so the two networks differ by the data alone."""
    exp, _ = tiny_run
    c = exp.config
    real, shuffled = exp.sequences()["train"], exp.shuffled_training_sequences()
    for f in ("cycles", "starts", "holds", "lengths", "mask", "phase", "trained"):
        np.testing.assert_array_equal(getattr(shuffled, f), getattr(real, f))
    demo = c.cycle.phase_steps[0]
    in_demo = np.zeros(real.x.shape[:2], dtype=bool)
    for s, row in enumerate(real.starts):
        for a in row:
            in_demo[s, a : a + demo] = True
    np.testing.assert_array_equal(shuffled.x[~in_demo], real.x[~in_demo])
    assert not np.array_equal(shuffled.x[in_demo], real.x[in_demo])
    train = sorted({int(i) for i in real.cycles.ravel()})
    demos = {i: real.cycle_frames(*np.argwhere(real.cycles == i)[0])[:demo] for i in train}
    for s, k in np.ndindex(*real.cycles.shape):  # each demonstration is some training cycle's
        got = shuffled.cycle_frames(s, k)[:demo]
        assert any(np.array_equal(got, d) for d in demos.values())
    net, control = exp.mtrnn(), exp.mtrnn_shuffled()
    assert control is not None and control.n_updates_ == net.n_updates_ == c.mtrnn.n_updates
    assert (exp.out / "mtrnn_shuffled.done").exists() and "mtrnn_shuffled" in json.loads(
        (exp.out / "timings.json").read_text()
    )
    # the control is exactly the real network's training run on the shuffled sequences
    again = train_mtrnn(
        shuffled, settings=c.mtrnn, seed=derive_seed(c.seed, "mtrnn"), n_threads=c.n_threads, progress=False
    )
    for k, v in again.state_dict().items():
        np.testing.assert_array_equal(v, control.state_dict()[k], err_msg=k)
    assert not np.array_equal(control.history_, net.history_)
    off = ViewpointExperiment(
        dataclasses.replace(c, shuffled_control=False), exp.out.parent / "off", progress=False, log=None
    )
    assert off.done("mtrnn_shuffled") and off.mtrnn_shuffled() is None


@pytest.mark.slow
def test_tiny_run_writes_its_files_and_report(tiny_run):
    exp, summary = tiny_run
    out = exp.out
    for name in ("fig4_cae_reconstructions", "fig7_fast_demo_end", "fig11_slow_trajectories", "imitation_accuracy"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000
    for f in ("summary.json", "evaluation.json", "imitation.csv", "prediction.csv", "cae.json", "timings.json"):
        assert (out / f).exists()
    rows = (out / "imitation.csv").read_text().splitlines()
    assert len(rows) == 13 and rows[0].startswith("index,dataset,condition")
    assert "distances" not in rows[0]
    # the typed results are the files' contents
    ev = json.loads((out / "evaluation.json").read_text())
    assert jsonable(Evaluation.from_dict(ev).to_dict()) == ev == jsonable(summary.to_dict())["evaluation"]
    text = format_table(summary)
    # A tiny run is not the paper's experiment: the paper's numbers are not printed beside it.
    assert summary.profile != "full" and "not the paper's experiment" in text
    assert "0.0141" not in text and "0.00164" not in text and "imitated" not in text and "action" in text
    assert "% [" in text  # accuracies with their Wilson intervals
    assert "Controls:" in text and "vision removed" in text and "untrained network" in text and "beats all" in text
    assert set(json.loads((out / "summary.json").read_text())["control_verdicts"]) == set(
        summary.evaluation.imitation.conditions
    )
    full = format_table(dataclasses.replace(summary, profile="full"))
    assert "0.0141" in full and "0.00164" in full and "imitated" in full and "not the paper's" not in full
    md = (out / "summary.md").read_text()
    assert text in md and "Finished on" in md and " cores, " in md


@pytest.mark.slow
def test_recorded_joints_are_classified_as_demonstrated(tiny_run):
    exp, _ = tiny_run
    main, _ = exp.dataset()
    d = E.classify_robot_action(main.joints(scaled=True), main.config.phase_steps, handover=main.config.handover)
    assert d.actions == [lab["action"] for lab in main.labels]
    assert d.objects == [lab["object"] for lab in main.labels]
    assert d.distances.shape == (len(main), 4)


@pytest.mark.slow
def test_a_finished_run_resumes_without_recomputing(tiny_run):
    exp, summary = tiny_run
    assert all(exp.done(s) for s in STAGES)
    again = ViewpointExperiment(exp.config, exp.out, progress=False, log=None)
    s2 = again.run()
    assert again.timings == {}  # nothing was recomputed
    assert jsonable(s2.evaluation.to_dict()) == jsonable(summary.evaluation.to_dict())
    with pytest.raises(ConfigError, match="other settings"):
        ViewpointExperiment(ViewpointConfig.quick(), exp.out, progress=False, log=None).run()
    with pytest.raises(ConfigError, match="unknown stage"):
        again.run(redo=["nonsense"])


@pytest.mark.slow
def test_frames_and_features_must_fit(tiny_run):
    exp, _ = tiny_run
    main, _ = exp.dataset()
    f, _ = exp.features()
    x = sensorimotor_frames(main, f, n_features=10)
    assert x.shape == (len(main), 24, 20) and np.abs(x).max() <= 1.0
    with pytest.raises(ShapeError, match="width 10"):
        sensorimotor_frames(main, f[..., :7], n_features=10)
    with pytest.raises(ShapeError, match=r"features must have shape \(8, 24, F\) for this dataset, got \(7, 24, 10\)"):
        sensorimotor_frames(main, f[:-1])
    with pytest.raises(ShapeError, match="24, 32, 3|120, 160, 3"):
        exp.cae().encode(np.zeros((2, 60, 80, 3), dtype=np.uint8))


@pytest.mark.slow
def test_the_evaluation_stage_loads_the_cae_without_training_it(tiny_run):
    """Redoing the evaluation (last: it rewrites the run's evaluation) loads the trained CAE for
    the visual decision and recomputes nothing before it; the decisions come out the same."""
    exp, summary = tiny_run
    ckpt = exp.out / "cae.pt"
    stamp = ckpt.stat().st_mtime_ns
    again = ViewpointExperiment(exp.config, exp.out, progress=False, log=None)
    s2 = again.run(redo=["evaluation"])
    assert set(again.timings) == {"evaluation", "figures"} and ckpt.stat().st_mtime_ns == stamp
    assert again.cae().n_updates_ == exp.config.cae.n_updates
    before, after = summary.evaluation.imitation, s2.evaluation.imitation
    assert {k: c.decisions for k, c in after.conditions.items()} == {
        k: c.decisions for k, c in before.conditions.items()
    }
    assert after.decision is not None and before.decision is not None
    assert after.decision.decoded_images == before.decision.decoded_images


@pytest.mark.slow
def test_a_stage_added_since_runs_and_redoes_the_stages_after_it(tiny_run):
    """A folder from before the shuffled-demonstration control (its config has no such key, its
    evaluation no such control) resumed with the current code: the control trains, and the
    evaluation and figures are redone with it; nothing before it is recomputed. (Last but for
    its neighbour above in spirit: it rewrites the run's evaluation.)"""
    exp, summary = tiny_run
    out = exp.out
    old = {k: v for k, v in json.loads((out / "config.json").read_text()).items() if k != "shuffled_control"}
    (out / "config.json").write_text(json.dumps(old))
    assert ViewpointConfig.from_dict(old).shuffled_control  # the setting at its default
    control = exp.mtrnn_shuffled()
    for f in ("mtrnn_shuffled.done", "mtrnn_shuffled.npz"):
        (out / f).unlink()
    ev = json.loads((out / "evaluation.json").read_text())
    del ev["controls"]["demonstration_shuffled"]
    (out / "evaluation.json").write_text(json.dumps(ev))
    again = ViewpointExperiment(exp.config, out, progress=False, log=None)
    s2 = again.run()
    assert set(again.timings) == {"mtrnn_shuffled", "evaluation", "figures"}
    assert "demonstration_shuffled" in s2.evaluation.controls
    assert jsonable(s2.evaluation.to_dict()["controls"]) == jsonable(summary.evaluation.to_dict()["controls"])
    for k, v in again.mtrnn_shuffled().state_dict().items():
        np.testing.assert_array_equal(v, control.state_dict()[k], err_msg=k)


@pytest.mark.slow
def test_a_run_takes_the_stages_before_the_mtrnn_from_a_run_of_the_same_settings(tiny_run, tmp_path):
    """Another MTRNN setting on the same seed, world and CAE: the recordings, CAE and features are
    the tiny run's (shared files, nothing recomputed, recorded in reused.json and summary.md);
    the MTRNN is its own. A run with other settings before the MTRNN is refused, and a --redo of a
    shared stage recomputes it."""
    exp, _ = tiny_run
    c = dataclasses.replace(
        exp.config, mtrnn=dataclasses.replace(exp.config.mtrnn, closed_loop=1.0, n_updates=50), shuffled_control=False
    )
    other = ViewpointExperiment(c, tmp_path / "other", progress=False, log=None, upstream=exp.out)
    summary = other.run()
    assert set(other.timings) == {"sequences", "mtrnn", "evaluation", "figures"}
    assert json.loads((other.out / "reused.json").read_text()) == dict.fromkeys(
        ("dataset", "cae", "features"), str(exp.out.resolve())
    )
    for f in ("features.npz", "cae.pt", "dataset/images.npy"):
        if (exp.out / f).exists():
            assert (other.out / f).stat().st_ino == (exp.out / f).stat().st_ino, f
    np.testing.assert_array_equal(other.features()[0], exp.features()[0])
    assert summary.reused and "Reused from another run" in (other.out / "summary.md").read_text()
    assert other.mtrnn().n_updates_ == 50
    # other settings before the MTRNN: refused, nothing written
    with pytest.raises(ConfigError, match="other settings before the MTRNN \\(seed\\)"):
        ViewpointExperiment(
            dataclasses.replace(c, seed=4), tmp_path / "seed4", progress=False, log=None, upstream=exp.out
        ).run()
    assert not (tmp_path / "seed4" / "dataset").exists()
    # --redo cae recomputes the CAE instead of taking it again
    again = ViewpointExperiment(c, other.out, progress=False, log=None, upstream=exp.out)
    again.run(redo=["features"])
    assert "features" in again.timings and "cae" not in again.timings
    assert (other.out / "features.npz").stat().st_ino != (exp.out / "features.npz").stat().st_ino
