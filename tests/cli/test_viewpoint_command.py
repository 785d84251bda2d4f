"""``devdraw viewpoint``'s main path end to end through the command line, on a tiny world given by
``--config``: a run, ``--estimate``, ``--redo evaluation`` (only the evaluation recomputed) and
``--reuse`` (a second run that takes the first's dataset, CAE and features)."""

from __future__ import annotations

import json
import textwrap

import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
pytest.importorskip("torch", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")

from devdraw.cli import main as cli_main  # noqa: E402

TINY = textwrap.dedent("""
    profile = "custom"
    cycle = { phase_steps = [8, 4, 8, 4], demonstrator = "none" }
    recordings = 1
    positions = [120.0, 150.0]
    heldout_recordings = 1
    heldout_positions = [165.0]
    cae = { n_updates = 6, batch_size = 8, window = 4, checkpoint_every = 3 }
    mtrnn = { network = { n_fast = 30, n_slow = 6, tau_slow = 16.0 }, n_updates = 60, checkpoint_every = 30 }
    n_sequences = 8
    n_test_sequences = 3
    hold = [2, 6]
    feature_stride = 3
    shuffled_control = false
""")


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
