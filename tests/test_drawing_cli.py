from __future__ import annotations

import csv
import json

import pytest

from devdraw.cli import main


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("drawing")
    rrd = out / "run.rrd"
    code = main(["drawing", "--quick", "--arm", "right", "--seeds", "1", "--out", str(out),
                 "--rerun", "save", str(rrd), "--no-progress", "--processes", "1"])
    return code, out, rrd


def test_quick_command_writes_the_run_folder(quick_run, capsys):
    code, out, _ = quick_run
    assert code == 0
    for name in ("results.json", "table2.json", "table2.csv", "rounds.csv", "fig4_babbling_right.png",
                 "fig5_imitation_right.png", "fig7_cs0_pca_right.png", "fig8_cs_grid_right.png",
                 "errors_over_rounds.png", "table2_roundness.png"):
        assert (out / name).stat().st_size > 0, name
    results = json.loads((out / "results.json").read_text())
    assert set(results["table2"]) == {"right"}
    assert results["table2"]["right"]["clockwise"]["paper"] == 0.663
    with (out / "rounds.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 * 6  # two quick rounds × six shapes
    assert {r["shape"] for r in rows} == {"circle_R", "circle_L", "triangle_R", "triangle_L", "square_R", "square_L"}
    assert sum(int(r["selected"]) for r in rows if r["round"] == "0") == 4
    assert (out / "fig5_imitation_right.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from devdraw.drawing import DrawingAgent

    agent = DrawingAgent.load(out / "agents" / "agent_right_seed0.npz")
    assert agent.arm.side == "right" and agent.net.n_sequences == 16 + 4


def test_rerun_recording_has_the_expected_entities(quick_run):
    from devdraw.viz import read_recording_entities

    _, _, rrd = quick_run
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


def test_bad_command_lines_are_rejected(tmp_path, capsys):
    assert main(["drawing", "--quick", "--seeds", "0", "--out", str(tmp_path)]) == 2
    assert "seeds" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["drawing", "--arm", "middle"])
    assert main(["drawing", "--quick", "--rounds", "0", "--out", str(tmp_path)]) == 2
    for bad in (["--rerun", "save"], ["--rerun", "record"], ["--rerun", "spawn", "x.rrd"]):
        with pytest.raises(SystemExit):
            main(["drawing", "--quick", *bad])
