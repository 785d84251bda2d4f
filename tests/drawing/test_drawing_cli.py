from __future__ import annotations

import contextlib
import csv
import io
import json

import pytest
from devdraw.cli import main
from devdraw.drawing import DrawingAgent


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """``devdraw drawing --quick`` for the right arm, one seed, streamed to a saved recording."""
    out = tmp_path_factory.mktemp("drawing")
    rrd = out / "run.rrd"
    with contextlib.redirect_stdout(io.StringIO()) as printed:
        code = main(
            [
                "drawing",
                "--quick",
                "--arm",
                "right",
                "--seeds",
                "1",
                "--out",
                str(out),
                "--rerun",
                "save",
                str(rrd),
                "--no-progress",
                "--processes",
                "1",
            ]
        )
    return code, out, rrd, printed.getvalue()


@pytest.mark.slow
def test_quick_command_writes_the_run_folder(quick_run):
    code, out, _, printed = quick_run
    assert code == 0
    for name in (
        "results.json",
        "table2.json",
        "table2.csv",
        "rounds.csv",
        "fig4_babbling_right.png",
        "fig5_imitation_right.png",
        "fig7_cs0_pca_right.png",
        "fig8_cs_grid_right.png",
        "errors_over_rounds.png",
        "table2_roundness.png",
    ):
        assert (out / name).stat().st_size > 0, name
    results = json.loads((out / "results.json").read_text())
    assert set(results["table2"]) == {"right"}
    assert results["seeds"] == [0] and results["arms"] == ["right"]  # the settings it ran, as run_drawing records them
    run = results["runs"][0]
    assert results["table2"]["right"]["clockwise"]["values"] == [run["rounds"][-1]["shapes"]["circle_R"]["roundness"]]
    cw = results["table2"]["right"]["clockwise"]
    assert f"{cw['mean']:.3f} ± {cw['sd']:.3f} (n 1, paper {cw['paper']:.3f})" in printed
    assert "– (needs 2 seeds)" in printed  # no Welch test of one seed
    with (out / "rounds.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 * 6  # two quick rounds × six shapes
    assert {r["shape"] for r in rows} == {"circle_R", "circle_L", "triangle_R", "triangle_L", "square_R", "square_L"}
    assert sum(int(r["selected"]) for r in rows if r["round"] == "0") == 4
    assert (out / "fig5_imitation_right.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    agent = DrawingAgent.load(out / "agents" / "agent_right_seed0.npz")
    assert agent.arm.side == "right" and agent.net.n_sequences == 16 + 4


@pytest.mark.slow
def test_rerun_recording_has_the_expected_entities(quick_run):
    from devdraw.viz import read_recording_entities

    _, _, rrd, _ = quick_run
    entities = read_recording_entities(rrd)
    root = "/drawing/right/seed0"
    assert entities[f"{root}/babbling/pen"] > 100  # live babbling, frame by frame
    assert any(e.startswith(f"{root}/babbling/sequences/") for e in entities)
    for shape in ("circle_R", "square_L"):
        for part in ("demonstration", "predicted"):
            assert entities[f"{root}/round1/{shape}/{part}"] == 1
        assert any(e.startswith(f"{root}/round0/{shape}/executed") for e in entities)
        assert entities[f"{root}/round0/{shape}/joints"] == 100
        assert entities[f"{root}/errors/{shape}/step5"] == 2
        assert entities[f"{root}/contexts/{shape}"] == 2
    assert entities["/drawing/table2"] == 1
    from devdraw.viz import read_recording_views

    assert read_recording_views(rrd) == 3  # the right arm's tablet and errors, Table II


def test_bad_command_lines_are_rejected_when_parsed(tmp_path, capsys):
    for bad in (
        ["--seeds", "0"],
        ["--rounds", "0"],
        ["--processes", "-1"],
        ["--seeds", "two"],
        ["--arm", "middle"],
        ["--rerun", "save"],
        ["--rerun", "record"],
        ["--rerun", "spawn", "x.rrd"],
        ["--self-model", "huge"],
    ):
        with pytest.raises(SystemExit, match="^2$") as e:
            main(["drawing", "--quick", "--out", str(tmp_path), *bad])
        assert e.value.code == 2, bad
        assert bad[0] in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # nothing ran


def test_quick_does_not_combine_with_another_self_model(tmp_path, capsys):
    assert main(["drawing", "--quick", "--self-model", "large", "--out", str(tmp_path)]) == 2
    assert "--self-model" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
