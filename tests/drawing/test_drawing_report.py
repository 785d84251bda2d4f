"""Table II, the run folder's files and the ablations' bookkeeping, from typed results."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace

import numpy as np
import pytest
from devdraw.drawing.ablation import ABLATIONS, apply_overrides, outcomes
from devdraw.drawing.babbling import BabblingConfig
from devdraw.drawing.config import DrawingConfig, RecognitionSettings, RetrainSettings
from devdraw.drawing.experiment import DrawingExperiment
from devdraw.drawing.report import Table2Cell, figure_runs, format_table2, table2, write_run_folder
from devdraw.drawing.results import RunResult
from devdraw.drawing.shapes import SHAPES
from devdraw.io import jsonable


@pytest.fixture(scope="module")
def shared_runs() -> list[RunResult]:
    """Two tiny runs of the right arm (seeds 0 and 1) and one of the left."""
    base = DrawingConfig.quick(
        babbling=BabblingConfig(n_sequences=8, n_steps=60),
        train_updates=60,
        recognition=RecognitionSettings(n_iterations=20),
        retrain=RetrainSettings(n_updates=10),
        demo_steps=60,
    )
    return [DrawingExperiment(replace(base, arm=a, seed=s)).run() for a, s in (("right", 0), ("right", 1), ("left", 0))]


@pytest.fixture
def runs(shared_runs: list[RunResult], unchanged) -> list[RunResult]:
    """The module's ``shared_runs``, which no test may change (checked after each test)."""
    return unchanged(shared_runs)


def test_table2_cells_are_mean_and_sample_sd():
    c = Table2Cell.of([0.2, 0.4, 0.9], 0.5)
    assert c.mean == pytest.approx(0.5) and c.n == 3
    assert c.sd == pytest.approx(math.sqrt(((0.3**2) + (0.1**2) + (0.4**2)) / 2))
    # The 95 % interval of the mean: t_{0.975, 2} = 4.302653 times sd / √3.
    half = 4.302652730 * c.sd / math.sqrt(3)
    assert (c.low, c.high) == pytest.approx((0.5 - half, 0.5 + half), abs=1e-8)
    # A value that was not scored (NaN) is left out of mean and sd, and n counts the scored ones.
    c = Table2Cell.of([0.2, float("nan"), 0.4], 0.5)
    assert c.mean == pytest.approx(0.3) and c.sd == pytest.approx(math.sqrt(0.02)) and c.n == 2
    one = Table2Cell.of([0.7], 0.5)
    assert one.sd == 0.0 and one.n == 1 and math.isnan(one.low)


def test_table2_reads_the_circles_of_the_asked_round(runs):
    t = table2(runs)
    assert list(t) == ["right", "left"]
    right = [r for r in runs if r.arm == "right"]
    assert t["right"]["clockwise"].values == [r.rounds[-1].scores["circle_R"].roundness for r in right]
    assert t["right"]["anticlockwise"].values == [r.rounds[-1].scores["circle_L"].roundness for r in right]
    assert table2(runs, round_index=0)["left"]["clockwise"].values == [runs[2].rounds[0].scores["circle_R"].roundness]
    text = format_table2(t)
    assert f"{t['right']['clockwise'].mean:.3f} ± {t['right']['clockwise'].sd:.3f}" in text


def test_run_folder_holds_the_results(runs, tmp_path):
    summary = write_run_folder(runs, tmp_path, extra={"seeds": [0, 1]}, figures=False)
    on_disk = json.loads((tmp_path / "results.json").read_text())
    assert on_disk == jsonable(summary)
    assert on_disk["table2"]["right"]["clockwise"]["values"] == table2(runs)["right"]["clockwise"].values
    assert json.loads((tmp_path / "table2.json").read_text())["final_round"] == on_disk["table2"]
    with (tmp_path / "rounds.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == sum(len(r.rounds) for r in runs) * len(SHAPES)
    for row in rows:
        run = next(r for r in runs if r.arm == row["arm"] and r.seed == int(row["seed"]))
        rec = run.rounds[int(row["round"])]
        s = rec.scores[row["shape"]]
        assert int(row["selected"]) == (row["shape"] in rec.selected)
        for key in ("roundness", "error_prediction_mm2", "corner_sharpness"):
            v = getattr(s, key)
            assert (row[key] == "") if not math.isfinite(v) else float(row[key]) == pytest.approx(v, rel=1e-5)
    with (tmp_path / "table2.csv").open(newline="") as f:
        t2 = list(csv.DictReader(f))
    assert len(t2) == 2 * 2 * 2  # final and round 0 × two arms × two directions
    assert "| right | circle_R |" in (tmp_path / "summary.md").read_text()


def test_ablation_overrides_merge_into_nested_settings():
    base = DrawingConfig(motor={"lag": 0.1})
    free = apply_overrides(base, ABLATIONS["first prediction free (hold_start 1)"])
    assert free.recognition == replace(base.recognition, hold_start=1)
    tf = apply_overrides(base, ABLATIONS["teacher-forced training (closed loop 1)"])
    assert tf.train_closed_loop == 1.0 and tf.retrain == replace(base.retrain, closed_loop=1.0)
    quiet = apply_overrides(base, ABLATIONS["noiseless motor"])
    assert quiet.motor["lag"] == 0.1 and quiet.motor["noise_sd"] == 0.0
    assert apply_overrides(base, {"optimizer": {"lr": 0.02}}).optimizer.lr == 0.02
    assert apply_overrides(base, ABLATIONS["baseline"]) == base
    for overrides in ABLATIONS.values():
        apply_overrides(DrawingConfig(), overrides).validate()


def test_outcomes_average_the_runs_of_each_arm(runs):
    out = outcomes(runs)
    right = [r for r in runs if r.arm == "right"]
    assert out["right"]["circle_R roundness final"] == pytest.approx(
        np.mean([r.rounds[-1].scores["circle_R"].roundness for r in right])
    )
    change = [
        r.rounds[-1].scores["square_L"].error_demonstration_mm2 - r.rounds[0].scores["square_L"].error_demonstration_mm2
        for r in right
    ]
    assert out["right"]["square_L error change mm2"] == pytest.approx(np.mean(change))
    assert out["left"]["babbling proximity"] == runs[2].babbling_stats.proximity_fraction


def test_a_stopped_ablation_resumes_from_the_variants_it_finished(tmp_path, monkeypatch):
    import devdraw.drawing.ablation as ablation

    base = DrawingConfig.quick(
        babbling=BabblingConfig(n_sequences=8, n_steps=60),
        train_updates=40,
        recognition=RecognitionSettings(n_iterations=10),
        retrain=RetrainSettings(n_updates=5),
        demo_steps=40,
        rounds=1,
    )
    calls: list[DrawingConfig] = []
    real = ablation.run_drawing

    def counted(**kw):
        calls.append(kw["base"])
        return real(**kw)

    monkeypatch.setattr(ablation, "run_drawing", counted)
    variants = {"baseline": {}, "noiseless motor": ABLATIONS["noiseless motor"]}
    kw = dict(arms=("right",), seeds=1, base=base, out=tmp_path, processes=1, progress=False)
    text = ablation.write_ablation(variants, **kw)
    assert len(calls) == 2 and len(list((tmp_path / "variants").glob("*.json"))) == 2
    first = json.loads((tmp_path / "ablation.json").read_text())
    assert all(first[n]["wall_time_s"] > 0 for n in variants)  # measured when the variant ran
    first_md, first_csv = (tmp_path / "ablation.md").read_text(), (tmp_path / "ablation.csv").read_text()
    # Started again, it reads both variants instead of running them, and writes the same tables.
    assert ablation.write_ablation(variants, **kw) == text and len(calls) == 2
    assert json.loads((tmp_path / "ablation.json").read_text()) == first
    assert (tmp_path / "ablation.md").read_text() == first_md and (tmp_path / "ablation.csv").read_text() == first_csv
    # A changed variant, or the same variants on other seeds, are run afresh; the others are kept.
    changed = {"baseline": {}, "noiseless motor": {"motor": {"noise_sd": 0.0}}}
    ablation.write_ablation(changed, **kw)
    assert len(calls) == 3 and calls[-1].motor == {"noise_sd": 0.0}
    ablation.write_ablation({"baseline": {}}, **{**kw, "seeds": [1]})
    assert len(calls) == 4 and calls[-1] == base
    # A renamed variant with the same settings is kept under its new name.
    renamed = ablation.write_ablation({"the default": {}}, **kw)
    assert len(calls) == 4 and renamed.startswith("the default")


def test_a_new_run_in_the_folder_removes_the_ablations_tables_but_keeps_its_finished_variants(tmp_path):
    from devdraw.drawing.report import clear_run_folder

    (tmp_path / "ablation" / "variants").mkdir(parents=True)
    (tmp_path / "results.json").write_text(json.dumps({"files": ["table2.json"]}))
    for name in (
        "table2.json",
        "notes.txt",
        "ablation/ablation.json",
        "ablation/ablation.md",
        "ablation/ablation.csv",
        "ablation/variants/0123456789abcdef.json",
    ):
        (tmp_path / name).write_text("{}")
    clear_run_folder(tmp_path)
    left = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert left == ["ablation/variants/0123456789abcdef.json", "notes.txt"]


def test_the_figures_show_the_first_run_of_each_arm_in_arm_order():
    assert figure_runs(["left", "right", "right", "left"]) == [1, 0]  # right before left, whatever the run order
    assert figure_runs(["left", "left"]) == [0]
    assert figure_runs([]) == []
