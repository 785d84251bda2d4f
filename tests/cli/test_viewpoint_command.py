"""``devdraw viewpoint``'s main path end to end through the command line, on a tiny world given by
``--config``: a run, ``--estimate``, ``--redo evaluation`` (only the evaluation recomputed) and
``--reuse`` (a second run that takes the first's dataset, CAE and features)."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
pytest.importorskip("torch", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")

from devdraw.cli import main as cli_main  # noqa: E402
from support.viewpoint import TINY_RUN_TOML  # noqa: E402

TINY = TINY_RUN_TOML + "shuffled_control = false\n"


@pytest.mark.slow
def test_a_run_its_estimate_a_redo_and_a_reuse_through_the_command_line(tmp_path, capsys):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY)
    first = tmp_path / "first"
    args = ["viewpoint", "--quick", "--config", str(spec), "--out", str(first), "--no-progress", "--workers", "1"]
    assert cli_main([*args, "--estimate"]) == 0
    out = capsys.readouterr()
    assert "wall time of this invocation" in out.out and f"results in {first}/" in out.out
    assert "estimated time of the remaining stages on this machine" in out.out + out.err
    summary = json.loads((first / "summary.json").read_text())
    assert summary["profile"] == "custom" and summary["claims"]  # judged where the file is written
    assert json.loads((first / "config.json").read_text())["mtrnn"]["network"]["n_fast"] == 30
    trained = (first / "mtrnn.npz").stat().st_mtime_ns
    evaluated = (first / "evaluation.json").stat().st_mtime_ns
    assert cli_main([*args, "--redo", "evaluation"]) == 0
    capsys.readouterr()
    assert (first / "mtrnn.npz").stat().st_mtime_ns == trained  # the network was kept
    assert (first / "evaluation.json").stat().st_mtime_ns > evaluated  # the evaluation was redone
    second = tmp_path / "second"
    assert (
        cli_main(
            [
                "viewpoint",
                "--quick",
                "--config",
                str(spec),
                "--set",
                "mtrnn.optimizer.clip=none",
                "--out",
                str(second),
                "--reuse",
                str(first),
                "--no-progress",
                "--workers",
                "1",
            ]
        )
        == 0
    )
    capsys.readouterr()
    reused = json.loads((second / "reused.json").read_text())
    assert {"dataset", "cae", "features"} <= set(reused) and all(v == str(first.resolve()) for v in reused.values())
    assert json.loads((second / "config.json").read_text())["mtrnn"]["optimizer"]["clip"] is None


@pytest.mark.slow
def test_a_baseline_network_goes_through_the_same_stages_and_evaluation(tmp_path, capsys):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY)
    run = tmp_path / "lstm"
    args = ["viewpoint", "--quick", "--config", str(spec), "--out", str(run), "--model", "lstm", "--no-progress"]
    assert cli_main([*args, "--workers", "1"]) == 0
    capsys.readouterr()
    assert json.loads((run / "config.json").read_text())["model"] == "lstm"
    summary = json.loads((run / "summary.json").read_text())
    assert summary["model"] == "lstm" and summary["claims"]
    assert "LSTM" in (run / "summary.md").read_text().splitlines()[0]
    from devdraw.viewpoint.learning.gated import GatedRNN

    net = GatedRNN.load(run / "mtrnn.npz")  # the network's file is the gated network's format
    assert net.config.kind == "lstm" and net.n_updates_ == 100
    assert (run / "imitation_controls.csv").read_text().count("untrained_network") > 0


@pytest.mark.slow
def test_the_nearest_neighbour_recaller_goes_through_the_same_evaluation_without_training(tmp_path, capsys):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY_RUN_TOML)  # with the shuffled-demonstration control: a second recaller
    run = tmp_path / "nearest"
    args = ["viewpoint", "--quick", "--config", str(spec), "--out", str(run), "--model", "nearest", "--no-progress"]
    assert cli_main([*args, "--workers", "1"]) == 0
    capsys.readouterr()
    summary = json.loads((run / "summary.json").read_text())
    assert summary["model"] == "nearest" and "nearest neighbour" in (run / "summary.md").read_text().splitlines()[0]
    from devdraw.viewpoint.learning.nearest import NearestRecall

    held = NearestRecall.load(run / "mtrnn.npz").n_sequences
    assert held == NearestRecall.load(run / "mtrnn_shuffled.npz").n_sequences >= 2
    assert json.loads((run / "mtrnn.done").read_text())["n_updates"] == 0
    controls = (run / "imitation_controls.csv").read_text()
    assert "untrained_network" not in controls and "demonstration_shuffled" in controls and "vision_removed" in controls
    verdicts = {c["key"]: c["verdict"] for c in summary["claims"]}
    assert verdicts["prediction_untrained_combinations"] == "not testable here"  # it does not predict
    assert verdicts["fig8_slow_action"] == "not testable here"  # it has no states
    states = json.loads((run / "evaluation.json").read_text())["states"]
    assert isinstance(states["fig5_features_robot_start_object"]["silhouette"], float)  # the CAE's features: measured
    assert states["fig9_slow_robot_start_object"]["silhouette"] is None  # no states: not measured (NaN)
    figures = {p.name for p in (run / "figures").glob("*.png")}
    assert "imitation_accuracy.png" in figures and not any(f.startswith(("fig7", "fig11")) for f in figures)
