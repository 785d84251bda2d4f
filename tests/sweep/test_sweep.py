"""`devdraw sweep`: the spec, its expansion, both backends, failures, resuming and the aggregated
table checked against single runs of the same configuration."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from devdraw.cli import main as cli_main
from devdraw.drawing.runs import run_drawing
from devdraw.errors import ConfigError
from devdraw.sweep import LocalBackend, load_spec, parse_spec, run_sweep
from devdraw.sweep.experiments import experiment
from devdraw.sweep.runner import _waves, result_path
from devdraw.sweep.spec import merge
from support import PACKAGE_PARENT, REPO_ROOT
from support.viewpoint import TINY_RUN_TOML

# Paper 1's quick profile cut to a fraction of a second per run: the sweep's machinery, not a result.
TINY = textwrap.dedent("""
    name = "tiny"
    experiment = "drawing"
    profile = "quick"
    seeds = 2

    [base]
    train_updates = 20
    rounds = 1
    recognition = { n_iterations = 20 }

    [grid]
    arm = ["right", "left"]

    [[variants]]
    name = "baseline"

    [[variants]]
    name = "first prediction free"
    overrides = { "recognition.hold_start" = 1 }
""")

FAILING = TINY + textwrap.dedent("""
    [[variants]]
    name = "pen off the tablet"
    overrides = { pen_offset = [5.0, 5.0] }
""")


def _spec(text: str, tmp_path: Path, name: str = "tiny"):
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    return load_spec(p)


# --- the spec -------------------------------------------------------------------------------------


def test_spec_expands_variants_grid_and_seeds_in_order(tmp_path):
    spec = _spec(TINY, tmp_path)
    runs = spec.runs()
    assert len(runs) == 2 * 2 * 2
    assert [r.key for r in runs[:3]] == [
        "baseline/arm-right/seed0",
        "baseline/arm-right/seed1",
        "baseline/arm-left/seed0",
    ]
    free = [r for r in runs if r.variant == "first prediction free"]
    assert all(r.overrides["recognition"] == {"n_iterations": 20, "hold_start": 1} for r in free)
    assert all(r.overrides["train_updates"] == 20 for r in runs)
    assert len({r.key for r in runs}) == len(runs)


def test_a_drawing_spec_without_arms_runs_both():
    spec = parse_spec({"experiment": "drawing", "seeds": [3, 5]})
    assert [(dict(r.grid)["arm"], r.seed) for r in spec.runs()] == [
        ("right", 3),
        ("right", 5),
        ("left", 3),
        ("left", 5),
    ]
    assert parse_spec({"experiment": "drawing", "base": {"arm": "left"}}).grid == ()


def test_merge_is_key_by_key_and_later_wins():
    assert merge({"a": {"b": 1, "c": 2}, "d": 1}, {"a.c": 3, "d": {"e": 1}}) == {"a": {"b": 1, "c": 3}, "d": {"e": 1}}


@pytest.mark.parametrize(
    ("data", "needle"),
    [
        ({"experiment": "paper3"}, "experiment must be one of"),
        ({"experiment": "drawing", "seed": 3}, "unknown spec keys"),
        ({"experiment": "drawing", "seeds": 0}, "seeds must be a count"),
        ({"experiment": "drawing", "seeds": [1, 1]}, "seeds repeat"),
        ({"experiment": "drawing", "seeds": [-1]}, "non-negative"),
        ({"experiment": "drawing", "grid": {"arm": []}}, "non-empty list"),
        ({"experiment": "drawing", "grid": {"seed": [1, 2]}}, "not a grid key"),
        ({"experiment": "drawing", "variants": [{"name": "a"}, {"name": "a"}]}, "variant names repeat"),
        ({"experiment": "drawing", "variants": [{"overrides": {}}]}, "needs a name"),
        ({"experiment": "drawing", "variants": [{"name": "a", "override": {}}]}, "unknown keys"),
        ({"experiment": "drawing", "resources": {"cpus": 0}}, "resources.cpus"),
        ({"experiment": "drawing", "resources": {"gpu": 1}}, "unknown resources"),
        ({"experiment": "drawing", "metrics": "roundness"}, "metrics must be a list"),
        ({"experiment": "drawing", "seeds": 100_000, "grid": {"x": [1, 2]}}, "more than"),
    ],
)
def test_bad_specs_are_one_line_errors(data, needle):
    with pytest.raises(ConfigError, match=needle):
        parse_spec(data)


def test_bad_files_are_one_line_errors(tmp_path):
    with pytest.raises(ConfigError, match="no sweep spec"):
        load_spec(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="is a folder"):
        load_spec(tmp_path)
    (tmp_path / "bad.toml").write_text("experiment = \n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_spec(tmp_path / "bad.toml")


def test_every_configuration_is_checked_before_anything_runs(tmp_path):
    bad = _spec(TINY + '\n[[variants]]\nname = "typo"\noverrides = { train_updatez = 3 }\n', tmp_path)
    with pytest.raises(ConfigError, match="unknown drawing settings"):
        run_sweep(bad, tmp_path / "out", progress=False, log=None)
    assert not (tmp_path / "out").exists()
    bad = _spec(TINY.replace("train_updates = 20", "train_updates = -1"), tmp_path)
    with pytest.raises(ConfigError, match="train_updates"):
        run_sweep(bad, tmp_path / "out", progress=False, log=None)
    with pytest.raises(ConfigError, match="unknown drawing metrics"):
        run_sweep(
            parse_spec({"experiment": "drawing", "metrics": ["roundnes"]}), tmp_path / "out", log=None, progress=False
        )


# --- running, aggregating, failing, resuming -------------------------------------------------------


@pytest.fixture(scope="module")
def _local_sweep_once(tmp_path_factory):
    """The failing spec swept once with the local backend, for the whole module; tests take it
    through ``local_sweep``."""
    tmp = tmp_path_factory.mktemp("sweep")
    spec = _spec(FAILING, tmp)
    outcome = run_sweep(spec, tmp / "out", backend=LocalBackend(2), progress=False, log=None)
    return spec, tmp / "out", outcome


@pytest.fixture
def local_sweep(_local_sweep_once, copy_of):
    """(spec, results folder, outcome) of the module's sweep, the folder a copy of its own for each
    test: a test that sweeps again (resuming, reporting, choosing, a changed results file) writes
    its summary, failures and choice there, not where the next test reads."""
    spec, out, outcome = _local_sweep_once
    return spec, copy_of(out), outcome


def test_the_aggregate_is_the_single_runs_statistics(local_sweep):
    spec, out, outcome = local_sweep
    agg = outcome.aggregate
    exp = experiment("drawing")
    for variant, _overrides in (("baseline", {}), ("first prediction free", {"recognition": {"hold_start": 1}})):
        for arm in ("right", "left"):
            run = next(r for r in spec.runs() if r.variant == variant and dict(r.grid)["arm"] == arm)
            cfg = exp.config(spec, run)
            singles, _ = run_drawing(arms=[arm], seeds=list(spec.seeds), base=cfg, processes=1, progress=False)
            expected = {r.seed: r.rounds[-1].scores["circle_R"].roundness for r in singles}
            c = agg.cell(variant, arm)
            got = dict(zip(c.seeds, c.values["clockwise roundness"], strict=True))
            assert got == expected  # the same bytes: a sweep's run is the single-run command
            s = agg.cell(variant, arm).stats["clockwise roundness"]
            vals = np.array(list(expected.values()))
            assert s.mean == pytest.approx(vals.mean(), rel=1e-12) and s.sd == pytest.approx(
                vals.std(ddof=1), rel=1e-12
            )
            assert s.low < s.mean < s.high and s.n == len(vals)
    rows = (out / "sweep.csv").read_text().splitlines()
    assert rows[0].startswith("cell,variant,") and len(rows) == 1 + 4 * len(agg.metrics)


def test_a_failing_run_is_reported_and_the_sweep_goes_on(local_sweep):
    spec, out, outcome = local_sweep
    assert outcome.n_runs == 12 and outcome.finished == 8 and len(outcome.failed) == 4
    assert all(k.startswith("pen-off-the-tablet/") for k in outcome.failed)
    assert all("no pose within the joint limits" in e for e in outcome.failed.values())
    failures = json.loads((out / "failures.json").read_text())
    assert set(failures) == set(outcome.failed) and "Traceback" in next(iter(failures.values()))["detail"]
    status = (out / "status.csv").read_text()
    assert status.count(",finished,") == 8 and status.count(",failed,") == 4
    summary = (out / "summary.md").read_text()
    assert "## Failed runs" in summary and "8 of 12 finished, 4 failed" in summary
    assert {"table2.png", "metrics.png"} <= {p.name for p in out.iterdir()}
    assert (out / "runs" / "baseline" / "arm-right" / "seed0" / "results.json").exists()  # the run's own folder


def test_a_second_start_runs_only_what_has_no_result(local_sweep, tmp_path):
    spec, out, _ = local_sweep
    stamps = {r.key: result_path(out, r).stat().st_mtime_ns for r in spec.runs() if result_path(out, r).exists()}
    again = run_sweep(spec, out, backend=LocalBackend(1), progress=False, log=None)
    assert again.skipped == 8 and again.finished == 0 and len(again.failed) == 4  # the failed ones are tried again
    assert stamps == {k: result_path(out, r).stat().st_mtime_ns for r in spec.runs() if (k := r.key) in stamps}


def test_report_runs_nothing_and_keeps_the_failures(local_sweep):
    spec, out, _ = local_sweep
    failures = (out / "failures.json").read_text()
    again = run_sweep(spec, out, backend=LocalBackend(1), progress=False, log=None, report_only=True)
    assert again.finished == 0 and again.skipped == 8 and not again.failed
    assert (out / "failures.json").read_text() == failures and again.aggregate.n_finished == 8
    assert "8 of 12 finished, 4 failed" in (out / "summary.md").read_text()


def test_a_results_folder_of_other_settings_is_refused(local_sweep, tmp_path):
    spec, out, _ = local_sweep
    other = _spec(FAILING.replace("train_updates = 20", "train_updates = 21"), tmp_path)
    with pytest.raises(ConfigError, match="other settings"):
        run_sweep(other, out, progress=False, log=None)


def test_a_results_file_from_before_a_new_setting_still_counts(local_sweep):
    """A setting added to the configuration since a run finished matches at the value its type
    gives files without it (the run is not redone); another value is refused."""
    spec, out, _ = local_sweep
    run = spec.runs()[0]
    path = result_path(out, run)
    rec = json.loads(path.read_text())
    saved = path.read_text()
    try:
        del rec["config"]["demo_noise"]  # as if written before DrawingConfig had it (default 0.0)
        path.write_text(json.dumps(rec))
        again = run_sweep(spec, out, backend=LocalBackend(1), progress=False, log=None)
        assert again.skipped == 8
        rec["config"]["demo_noise"] = 0.5
        path.write_text(json.dumps(rec))
        with pytest.raises(ConfigError, match="other settings"):
            run_sweep(spec, out, backend=LocalBackend(1), progress=False, log=None)
    finally:
        path.write_text(saved)


def test_choose_picks_the_cell_with_the_best_mean_over_arms(local_sweep, tmp_path):
    spec, out, _ = local_sweep
    chooser = _spec(FAILING + '\n[choose]\nmetric = "median RMS (mm)"\ngoal = "min"\n', tmp_path)
    again = run_sweep(chooser, out, backend=LocalBackend(1), progress=False, log=None)
    assert again.skipped == 8  # choosing runs nothing
    agg = again.aggregate
    score = {}
    for c in agg.cells:
        s = c.stats["median RMS (mm)"]
        if s.n:
            score.setdefault(c.name, []).append(s.mean)
    want = min(score, key=lambda n: np.mean(score[n]))
    assert agg.choice["cell"] == want and agg.choice["score"] == pytest.approx(np.mean(score[want]), rel=1e-12)
    assert "pen off the tablet" not in agg.choice["scores"]  # a cell without a finished run cannot be chosen
    assert json.loads((out / "choice.json").read_text())["cell"] == want
    assert f"## Chosen: {want}" in (out / "summary.md").read_text()
    expected_overrides = {
        "first prediction free": {"hold_start": 1, "n_iterations": 20},
        "baseline": {"n_iterations": 20},
    }[want]
    assert agg.choice["overrides"]["recognition"] == expected_overrides
    maxer = _spec(FAILING + '\n[choose]\nmetric = "median RMS (mm)"\ngoal = "max"\n', tmp_path, "max")
    worst = run_sweep(maxer, out, backend=LocalBackend(1), progress=False, log=None).aggregate.choice
    assert worst["cell"] == max(score, key=lambda n: np.mean(score[n]))
    # a third seed not run yet: no choice among part of the runs, and the earlier choice.json goes
    grown = _spec(
        FAILING.replace("seeds = 2", "seeds = 3") + '\n[choose]\nmetric = "median RMS (mm)"\ngoal = "min"\n',
        tmp_path,
        "grown",
    )
    copy = tmp_path / "grown-out"
    shutil.copytree(out, copy)
    partial = run_sweep(grown, copy, backend=LocalBackend(1), progress=False, log=None, report_only=True).aggregate
    assert partial.choice is None and partial.choice_pending == 6  # 3 variants x 2 arms of seed 2
    assert not (copy / "choice.json").exists()
    assert (
        "## Not chosen yet" in (copy / "summary.md").read_text()
        and "## Chosen" not in (copy / "summary.md").read_text()
    )


@pytest.mark.parametrize(
    ("data", "needle"),
    [
        (
            {
                "experiment": "viewpoint",
                "choose": {"metric": "evaluation.imitation.untrained_combination.action_accuracy"},
            },
            "validation",
        ),
        ({"experiment": "drawing", "choose": {"metric": "median RMS (mm)", "goal": "lowest"}}, "goal"),
        ({"experiment": "drawing", "choose": {"metric": "median RMS (mm)", "on": "x"}}, "choose must be a table"),
    ],
)
def test_choose_is_checked(data, needle):
    with pytest.raises(ConfigError, match=needle):
        parse_spec(data)
    ok = parse_spec({"experiment": "viewpoint", "choose": {"metric": "evaluation.prediction.validation.worst"}})
    assert ok.choose.goal == "min"


def _wait_for(
    path: Path, pattern: str, timeout: float, *, proc: subprocess.Popen | None = None, stderr: Path | None = None
) -> list[Path]:
    """The files matching ``pattern`` under ``path`` as soon as there is one; fails when ``proc``
    ends first (with the tail of its ``stderr`` file) or after ``timeout`` seconds."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        found = list(path.rglob(pattern)) if path.exists() else []
        if found:
            return found
        if proc is not None and proc.poll() is not None:
            tail = stderr.read_text()[-2000:] if stderr is not None and stderr.exists() else ""
            raise AssertionError(
                f"the sweep ended (exit {proc.returncode}) before writing {pattern} under {path}: {tail}"
            )
        time.sleep(0.05)
    raise AssertionError(f"nothing matching {pattern} under {path} after {timeout} s")


@pytest.mark.slow
def test_a_killed_sweep_resumes_and_ends_as_an_uninterrupted_one(tmp_path):
    text = TINY.replace("seeds = 2", "seeds = 6").replace("train_updates = 20", "train_updates = 300")
    spec_path = tmp_path / "kill.toml"
    spec_path.write_text(text)
    # The devdraw under test: the source tree in a checkout, site-packages after `pip install` (CI).
    env = {**os.environ, "PYTHONPATH": str(PACKAGE_PARENT)}
    cmd = [
        sys.executable,
        "-m",
        "devdraw.cli",
        "sweep",
        str(spec_path),
        "--backend",
        "local",
        "--processes",
        "1",
        "--no-progress",
    ]
    with open(tmp_path / "stderr.txt", "w") as err:
        proc = subprocess.Popen(
            [*cmd, "--out", str(tmp_path / "killed")],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=err,
            start_new_session=True,
        )
        try:
            _wait_for(tmp_path / "killed" / "results", "*.json", 300, proc=proc, stderr=tmp_path / "stderr.txt")
        finally:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    n_before = len(list((tmp_path / "killed" / "results").rglob("*.json")))
    assert 1 <= n_before < 24
    done = subprocess.run(
        [*cmd, "--out", str(tmp_path / "killed")], env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    assert f"{n_before} before" in done.stdout
    clean = subprocess.run(
        [*cmd, "--out", str(tmp_path / "clean")], env=env, capture_output=True, text=True, timeout=600
    )
    assert clean.returncode == 0, clean.stderr
    a, b = (json.loads((tmp_path / d / "sweep.json").read_text()) for d in ("killed", "clean"))
    assert a["cells"] == b["cells"] and a["n_finished"] == b["n_finished"] == 24


# --- Ray -------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_ray_gives_the_local_backends_numbers_and_reports_the_failure(local_sweep, tmp_path, monkeypatch):
    monkeypatch.setenv("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # before ray is imported: a loopback-only instance
    pytest.importorskip("ray")
    from devdraw.sweep.backends import RayBackend

    spec, local_out, local = local_sweep
    backend = RayBackend(num_cpus=2)
    try:
        assert "local Ray instance" in backend.describe()
        import ray

        assert ray.get_runtime_context().gcs_address.startswith("127.0.0.1:")
        outcome = run_sweep(spec, tmp_path / "ray", backend=backend, progress=False, log=None)
    finally:
        backend.close()
    assert outcome.finished == 8 and set(outcome.failed) == set(local.failed)
    assert outcome.failed == local.failed
    a = json.loads((local_out / "sweep.json").read_text())["cells"]
    b = json.loads((tmp_path / "ray" / "sweep.json").read_text())["cells"]
    assert a == b


# --- the command -----------------------------------------------------------------------------------


def test_the_command_reports_bad_input_in_one_line(tmp_path, capsys):
    assert cli_main(["sweep", str(tmp_path / "nope.toml")]) == 2
    err = capsys.readouterr().err
    assert "no sweep spec" in err and err.count("\n") == 1
    spec = tmp_path / "s.toml"
    spec.write_text(TINY)
    assert cli_main(["sweep", str(spec), "--backend", "local", "--address", "auto"]) == 2
    assert "--address is for --backend ray" in capsys.readouterr().err
    (tmp_path / "file").write_text("")
    assert cli_main(["sweep", str(spec), "--backend", "local", "--out", str(tmp_path / "file")]) == 2
    assert "is a file" in capsys.readouterr().err


def test_dry_run_lists_the_cells(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(TINY)
    assert cli_main(["sweep", str(spec), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "8 runs of drawing" in out and "first prediction free [arm=left]" in out and "shared" not in out
    pytest.importorskip("pymunk")
    for name in ("paper2-settings.toml", "paper2-settings-varied.toml"):
        assert cli_main(["sweep", str(REPO_ROOT / "examples" / name), "--dry-run"]) == 0
        out = capsys.readouterr().out
        assert "8 runs of viewpoint" in out and "computed 1 time(s) and shared" in out  # one seed, one CAE
    assert "mtrnn.optimizer.clip=none" in out  # "none" in a grid is no clipping


def test_examples_parse_and_their_configurations_check():
    root = REPO_ROOT / "examples"
    specs = sorted(root.glob("*.toml"))
    assert specs
    for p in specs:
        spec = load_spec(p)
        if spec.experiment == "viewpoint":
            pytest.importorskip("pymunk")
        exp = experiment(spec.experiment)
        for r in spec.runs():
            exp.config(spec, r)


# --- paper 2 ---------------------------------------------------------------------------------------

VIEWPOINT_TINY = (
    textwrap.dedent("""
    name = "vp-tiny"
    experiment = "viewpoint"
    profile = "quick"
    seeds = [3]

    [base]
""")
    + TINY_RUN_TOML
)


@pytest.mark.slow
def test_a_viewpoint_sweep_runs_the_staged_run_and_redoes_only_the_evaluation(tmp_path):
    pytest.importorskip("torch")
    spec = _spec(VIEWPOINT_TINY, tmp_path, "vp")
    cfg = experiment("viewpoint").config(spec, spec.runs()[0])
    assert cfg.cycle.phase_steps == (8, 4, 8, 4) and cfg.positions == (120.0, 150.0) and cfg.mtrnn.network.n_fast == 30
    assert cfg.mtrnn.network.tau_fast == type(cfg.mtrnn)().network.tau_fast  # a table merges key by key
    out = tmp_path / "out"
    first = run_sweep(spec, out, backend=LocalBackend(1), progress=False, log=None)
    assert first.finished == 1 and not first.failed
    run_dir = out / "runs" / spec.runs()[0].key
    rec = json.loads(result_path(out, spec.runs()[0]).read_text())
    assert rec["result"]["code"]["version"] and "cores" in rec["result"]["machine"]
    acc = first.aggregate.cell("baseline").stats["evaluation.imitation.trained_combination.action_accuracy"]
    assert acc.n == 1 and 0.0 <= acc.mean <= 1.0
    # paper 2's claims per cell: a custom profile's run cannot judge them
    claims = json.loads((out / "claims.json").read_text())
    assert list(claims) == ["baseline"] and {v["verdict"] for v in claims["baseline"]} == {"not testable here"}
    assert "## baseline: Paper 2's claims (1 run(s))" in (out / "claims.md").read_text()
    trained = (run_dir / "mtrnn.npz").stat().st_mtime_ns
    evaluated = (run_dir / "evaluation.json").stat().st_mtime_ns
    again = run_sweep(spec, out, backend=LocalBackend(1), progress=False, log=None, redo=("evaluation",))
    assert again.finished == 1 and again.skipped == 0
    assert (run_dir / "mtrnn.npz").stat().st_mtime_ns == trained  # the network was kept
    assert (run_dir / "evaluation.json").stat().st_mtime_ns > evaluated  # and evaluated again
    same = [json.dumps(o.aggregate.to_dict()["cells"], sort_keys=True) for o in (first, again)]  # NaN-safe comparison
    assert same[0] == same[1]  # the same code: the same numbers
    # --refresh runs the finished run's pipeline again: nothing is missing, so nothing is recomputed
    evaluated = (run_dir / "evaluation.json").stat().st_mtime_ns
    (run_dir / "figures" / "done").unlink()  # a missing stage: only it is computed
    fresh = run_sweep(spec, out, backend=LocalBackend(1), progress=False, log=None, refresh=True)
    assert fresh.finished == 1 and (run_dir / "evaluation.json").stat().st_mtime_ns == evaluated
    assert (run_dir / "figures" / "done").exists()
    with pytest.raises(ConfigError, match="neither --redo"):
        run_sweep(spec, out, progress=False, log=None, refresh=True, redo=("evaluation",))
    with pytest.raises(ConfigError, match="refresh"):
        run_sweep(_spec(TINY, tmp_path), tmp_path / "d2", progress=False, log=None, refresh=True)
    with pytest.raises(ConfigError, match="unknown stage"):
        run_sweep(spec, out, progress=False, log=None, redo=("evaluate",))
    with pytest.raises(ConfigError, match="no stages|always run whole"):
        run_sweep(_spec(TINY, tmp_path), tmp_path / "d", progress=False, log=None, redo=("evaluation",))
    for text, needle in (
        (VIEWPOINT_TINY + "n_threads = 4\n", "set by the sweep"),
        (VIEWPOINT_TINY.replace("recordings = 1", "recording = 1"), "unknown setting"),
        (
            VIEWPOINT_TINY.replace("n_fast = 30", "n_fats = 30"),
            "unknown setting mtrnn.network.n_fats; mtrnn.network has",
        ),
    ):
        bad = _spec(text, tmp_path, "bad")
        with pytest.raises(ConfigError, match=needle):
            experiment("viewpoint").config(bad, bad.runs()[0])


def test_runs_that_share_their_first_stages_run_in_two_waves(tmp_path):
    """Runs whose configurations share an upstream key: the first of each group computes, the
    others take its folder in the second wave; where one finished before, every pending one of
    its group takes that one's folder in the first wave, unless the folder is gone (results
    carried to another machine): then its group computes once, as if none had finished; no key,
    or a --redo: one wave."""
    from types import SimpleNamespace

    exp = dataclasses.replace(experiment("viewpoint"), upstream_key=lambda c: str(c["seed"]))
    runs = [SimpleNamespace(key=f"r{i}") for i in range(6)]
    configs = [{"seed": s} for s in (0, 0, 1, 1, 2, 2)]
    storage = tmp_path / "runs"
    elsewhere = tmp_path / "elsewhere" / "r4"
    elsewhere.mkdir(parents=True)
    done = {"r4": {"folder": str(elsewhere)}}
    waves, up = _waves(exp, runs, configs, [0, 1, 2, 3, 5], done, storage, shared=True)
    assert waves == [[0, 2, 5], [1, 3]]
    assert up == {1: (str(storage / "r0"), 0), 3: (str(storage / "r2"), 2), 5: (str(elsewhere), 4)}
    assert _waves(exp, runs, configs, [1, 3], {}, storage, shared=True) == ([[1, 3]], {})
    assert _waves(exp, runs, configs, [0, 1], {}, storage, shared=False) == ([[0, 1]], {})
    assert _waves(exp, runs, configs, [4, 5], done, storage, shared=True) == (
        [[4, 5]],
        {4: (str(elsewhere), 4), 5: (str(elsewhere), 4)},
    )
    # seed 0's run r0 finished on a machine whose folders are gone: r1 computes, nothing lends
    gone = {"r0": {"folder": str(tmp_path / "gone" / "r0")}}
    assert _waves(exp, runs, configs, [1], gone, storage, shared=True) == ([[1]], {})
    # seed 2's r4 gone, r5 and a third pending run of seed 2 would share: the first computes once
    assert _waves(
        exp,
        [*runs, SimpleNamespace(key="r6")],
        [*configs, {"seed": 2}],
        [5, 6],
        {"r4": {"folder": str(tmp_path / "gone" / "r4")}},
        storage,
        shared=True,
    ) == ([[5], [6]], {6: (str(storage / "r5"), 5)})
    assert _waves(experiment("drawing"), runs, configs, [0, 1], {}, storage, shared=True) == ([[0, 1]], {})
    assert _waves(exp, runs, configs, [], {}, storage, shared=True) == ([], {})


@pytest.mark.slow
def test_variants_of_one_seed_share_the_dataset_and_the_cae(tmp_path):
    pytest.importorskip("torch")
    text = VIEWPOINT_TINY + textwrap.dedent("""
        [[variants]]
        name = "baseline"

        [[variants]]
        name = "teacher forcing"
        overrides = { mtrnn = { closed_loop = 1.0 } }
    """)
    spec = _spec(text, tmp_path, "vp2")
    out = tmp_path / "out"
    outcome = run_sweep(spec, out, backend=LocalBackend(1), progress=False, log=None)
    assert outcome.finished == 2 and not outcome.failed
    first, second = (out / "runs" / r.key for r in spec.runs())
    assert not (first / "reused.json").exists()
    assert json.loads((second / "reused.json").read_text()) == dict.fromkeys(
        ("dataset", "cae", "features"), str(first.resolve())
    )
    assert (second / "features.npz").stat().st_ino == (first / "features.npz").stat().st_ino
    recs = [json.loads(result_path(out, r).read_text()) for r in spec.runs()]
    assert recs[0]["result"]["summary"]["cae"] == recs[1]["result"]["summary"]["cae"]  # the same CAE
    assert recs[1]["result"]["summary"]["reused"]["cae"] == str(first.resolve())
    # a --redo of a later stage keeps the sharing: a new seed's second variant takes the first's stages
    more = _spec(text.replace("seeds = [3]", "seeds = [3, 4]"), tmp_path, "vp3")
    again = run_sweep(more, out, backend=LocalBackend(1), progress=False, log=None, redo=("evaluation",))
    assert again.finished == 4 and not again.failed
    new_first, new_second = (out / "runs" / r.key for r in more.runs() if r.seed == 4)
    assert json.loads((new_second / "reused.json").read_text())["cae"] == str(new_first.resolve())
