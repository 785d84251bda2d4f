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
