"""Running a sweep: :func:`run_sweep` expands the spec, skips the runs that have a finished result,
runs the rest on a backend and aggregates every finished run into one table.

The sweep folder (``--out``)::

    sweep/
      spec.toml  spec.json     the spec as given, and as parsed
      results/<run key>.json   one per finished run: the run, its configuration, its small result
      runs/<run key>/          each run's own folder (or under --storage): what the single-run
                               command writes (drawing: results.json, rounds.csv, the agent;
                               viewpoint: the whole staged run folder)
      status.csv               every run of the spec: finished / failed (with the error) / not run
      failures.json            the failed runs' errors and tracebacks
      sweep.json  sweep.csv    per cell (and arm, for drawing) and metric: mean, sd, 95 % interval, n
      summary.md               the same as tables, Table II with Welch's tests for drawing
      claims.md  claims.json   viewpoint: paper 2's claims judged per cell on its runs
      table2.png  metrics.png  Table II's cells with their intervals (drawing); every metric per cell

A run is finished when its ``results/<key>.json`` exists (written atomically when the run
returned): a sweep killed at any point and started again runs only the others, and a run that
failed is run again. A results file made with another configuration than the spec's now is
refused (one line), so two specs never mix in one folder. Runs are deterministic given their
configuration, so the backend and the number of processes change when a run finishes, never
what it computes.
"""

from __future__ import annotations

import os
import time
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from devdraw import machine
from devdraw.errors import ConfigError
from devdraw.io import jsonable, read_json, remove_stale_temporaries, write_csv, write_json, write_text
from devdraw.sweep.aggregate import Aggregate, aggregate, write_aggregate
from devdraw.sweep.backends import Failure, LocalBackend, RayBackend
from devdraw.sweep.experiments import Experiment, experiment
from devdraw.sweep.spec import RunSpec, SweepSpec, cell_key

__all__ = ["SweepOutcome", "run_sweep", "execute_run", "config_record", "result_path"]

RESULT_FORMAT = "devdraw-sweep-run"
"""The ``format`` entry of a run's results file."""


def config_record(config: Any) -> dict[str, Any]:
    """What identifies a run's configuration in its results file: the configuration less the
    settings that may change between invocations without changing its numbers (threads, device,
    dataset workers)."""
    free = getattr(config, "runtime_free", None)
    d = free() if callable(free) else config.to_dict()
    d = dict(d)
    d.pop("n_threads", None)
    return jsonable(d)


def _same_config(stored: Any, config: Any) -> bool:
    """Whether a results file's configuration is ``config``'s: read back through the
    configuration's own type first, so that a setting added since (at the value its type gives
    files without it) still matches."""
    if not isinstance(stored, dict):
        return False
    if stored == config_record(config):
        return True
    try:
        return config_record(type(config).from_dict(stored)) == config_record(config)
    except Exception:  # a record the type cannot read is not this configuration
        return False


def execute_run(
    experiment_name: str,
    config: Any,
    folder: str,
    figures: bool,
    redo: tuple[str, ...] = (),
    upstream: str | None = None,
) -> dict[str, Any]:
    """One run (in a worker): the experiment's run into ``folder`` (``redo``: its stages to
    recompute; ``upstream``: the folder of a run to take the stages before the model from);
    returns its small result, with the code that computed it (:func:`devdraw.machine.code_version`)."""
    Path(folder).mkdir(parents=True, exist_ok=True)
    result = experiment(experiment_name).execute(config, folder, figures, tuple(redo), upstream)
    return {**result, "code": machine.code_version(), "machine": machine.one_line()}


def result_path(out: Path, run: RunSpec) -> Path:
    """Where the finished run's results file goes."""
    return out / "results" / f"{run.key}.json"


@dataclass
class SweepOutcome:
    """What :func:`run_sweep` did: ``n_runs`` in the spec, ``skipped`` (finished before),
    ``finished`` now, ``failed`` now (key → error), the ``aggregate`` over every finished run,
    ``wall_time_s``."""

    n_runs: int
    skipped: int
    finished: int
    failed: dict[str, str] = field(default_factory=dict)
    aggregate: Aggregate | None = None
    wall_time_s: float = 0.0
    backend: str = ""


def _check_folder(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out} is a file, not a folder for the sweep")


def _waves(
    exp: Experiment,
    runs: Sequence[RunSpec],
    configs: Sequence[Any],
    todo: Sequence[int],
    records: Mapping[str, Mapping[str, Any]],
    storage_dir: Path,
    *,
    shared: bool,
) -> tuple[list[list[int]], dict[int, tuple[str, int]]]:
    """The runs to do (indices ``todo``) in waves, and the run each may take its stages before
    the model from (index → (that run's folder, its index)). Runs whose configurations share an
    :attr:`~.experiments.Experiment.upstream_key` (viewpoint: the same seed, world and CAE) share
    those stages: where one of them finished before, every pending one takes them from it in the
    first wave; otherwise the first pending one computes them in the first wave and the others
    take them in the second. A finished run whose folder is gone (a sweep continued from its
    committed results on another machine) lends nothing, so its group computes those stages
    once again, not once per run. Without an upstream key, or not ``shared`` (a --redo of a
    shared stage), one wave."""
    if exp.upstream_key is None or not shared or not todo:
        return ([list(todo)] if todo else []), {}
    pending = set(todo)
    groups: dict[str, list[int]] = {}
    for i, c in enumerate(configs):
        groups.setdefault(exp.upstream_key(c), []).append(i)
    first: list[int] = []
    second: list[int] = []
    upstream: dict[int, tuple[str, int]] = {}
    for members in groups.values():
        waiting = [i for i in members if i in pending]
        if not waiting:
            continue
        folders = {
            i: Path(records[runs[i].key].get("folder", storage_dir / runs[i].key))
            for i in members
            if runs[i].key in records
        }
        finished = [i for i, folder in folders.items() if folder.is_dir()]
        if finished:
            src = finished[0]
            for i in waiting:
                upstream[i] = (str(folders[src]), src)
            first += waiting
        else:
            first.append(waiting[0])
            for i in waiting[1:]:
                upstream[i] = (str(storage_dir / runs[waiting[0]].key), waiting[0])
            second += waiting[1:]
    order = {i: k for k, i in enumerate(todo)}
    return [sorted(w, key=order.__getitem__) for w in (first, second) if w], upstream


def _write_claims(
    spec: SweepSpec, runs: Sequence[RunSpec], records: Mapping[str, Mapping[str, Any]], out: Path
) -> None:
    """``claims.md`` and ``claims.json``: the paper's claims judged per cell on its finished runs,
    for experiments that have claims (:attr:`~.experiments.Experiment.claims`)."""
    judge = experiment(spec.experiment).claims
    if judge is None:
        return
    cells: dict[str, list[Mapping[str, Any]]] = {}
    for r in runs:
        if r.key in records:
            cells.setdefault(cell_key(r.cell), []).append(records[r.key]["result"])
    text, found = [f"# {spec.name}: the paper's claims per cell", ""], {}
    for name, results in cells.items():
        md, verdicts = judge(results)
        text += [md.replace("### ", f"## {name}: ", 1), ""]
        found[name] = verdicts
    if not cells:
        text.append("No run has finished.")
    write_text(out / "claims.md", "\n".join(text) + "\n")
    write_json(out / "claims.json", found)


def run_sweep(
    spec: SweepSpec,
    out: str | os.PathLike[str],
    *,
    backend: LocalBackend | RayBackend | None = None,
    storage: str | os.PathLike[str] | None = None,
    progress: bool = True,
    log: Callable[[str], object] | None = print,
    redo: tuple[str, ...] = (),
    report_only: bool = False,
    refresh: bool = False,
) -> SweepOutcome:
    """Runs every run of ``spec`` that has no finished result in ``out`` on ``backend`` (default
    a :class:`LocalBackend`), run folders under ``storage`` (default ``out/runs``; on a cluster a
    path every node shares), then aggregates all finished runs (see the module docstring).
    ``redo`` (viewpoint only): stages every run recomputes from, finished runs included (e.g.
    ``("evaluation",)`` to evaluate every run again with the current code, keeping its training).
    ``report_only``: run nothing, only write the table of the runs finished so far (while another
    invocation runs the rest, or to look at part of a long sweep). ``refresh`` (viewpoint only):
    run the finished runs' staged pipelines again too, which computes only the stages they lack
    (a stage added since, such as the shuffled-demonstration control, and those after it) and
    rewrites their results; nothing they finished is redone."""
    say: Callable[[str], object] = log or (lambda _s: None)
    exp: Experiment = experiment(spec.experiment)
    if (redo or refresh) and not exp.stages:
        raise ConfigError(f"{exp.name} runs have no stages to redo or refresh: a {exp.name} run is always run whole")
    if refresh and (redo or report_only):
        raise ConfigError("--refresh computes only the missing stages: it goes with neither --redo nor --report")
    bad = [s for s in redo if s not in exp.stages]
    if bad:
        raise ConfigError(f"unknown stage(s) {bad}; stages are {', '.join(exp.stages)}")
    out = Path(out)
    _check_folder(out)
    runs = spec.runs()
    configs = [exp.config(spec, r) for r in runs]  # every configuration is checked before anything runs
    named = [*spec.metrics, *([spec.choose.metric] if spec.choose is not None else [])]
    if named and exp.check_metrics is not None:
        exp.check_metrics(named)
    storage_dir = Path(storage) if storage is not None else out / "runs"
    out.mkdir(parents=True, exist_ok=True)
    (out / "results").mkdir(exist_ok=True)
    for folder in [out, *(p for p in (out / "results").rglob("*") if p.is_dir())]:
        remove_stale_temporaries(folder)  # what a killed sweep left half-written
    if spec.source:
        write_text(out / "spec.toml", spec.source)
    write_json(out / "spec.json", spec.to_dict())

    records: dict[str, dict[str, Any]] = {}
    todo: list[int] = []
    for i, (r, c) in enumerate(zip(runs, configs, strict=True)):
        path = result_path(out, r)
        if path.exists():
            try:
                rec = read_json(path)
            except (OSError, ValueError):
                rec = None
            if isinstance(rec, dict) and rec.get("format") == RESULT_FORMAT:
                if not _same_config(rec.get("config"), c):
                    raise ConfigError(
                        f"{path} holds run {r.key} with other settings than this spec's; use another --out"
                    )
                if not redo and not refresh:
                    records[r.key] = rec
                    continue
        todo.append(i)

    finished_before = len(records)
    if report_only:
        if redo:
            raise ConfigError("--report runs nothing, so it cannot --redo")
        todo = []
    backend = backend or LocalBackend()
    t0 = time.perf_counter()
    failed: dict[str, str] = {}
    failures_path = out / "failures.json"
    failures: dict[str, Any] = read_json(failures_path) if failures_path.exists() else {}
    keep = {r.key for r in runs if r.key not in records} if report_only else {runs[i].key for i in todo}
    failures = {k: v for k, v in failures.items() if k in keep} if isinstance(failures, dict) else {}
    say(
        f"sweep {spec.name}: {len(runs)} runs ({spec.experiment}, profile {spec.profile}); "
        f"{len(records)} finished before, {len(todo)} to run on {backend.describe()}"
    )
    # a --redo of a shared stage recomputes it in every run; a later one keeps them shared
    waves, upstream = _waves(
        exp, runs, configs, todo, records, storage_dir, shared=not set(redo) & set(exp.upstream_stages)
    )
    bar = tqdm(total=len(todo), desc=f"sweep {spec.name}", unit="run", disable=not progress or not todo)
    try:
        for wave in waves:
            calls = []
            for i in wave:
                src = upstream.get(i)  # (its folder, its run): a run of the same upstream, unless it failed
                lend = None if src is None or runs[src[1]].key in failed else src[0]
                calls.append(
                    (spec.experiment, configs[i], str(storage_dir / runs[i].key), spec.run_figures, tuple(redo), lend)
                )
            for j, value in backend.run(
                execute_run,
                calls,
                cpus=spec.resources.cpus,
                gpus=spec.resources.gpus,
                retries=spec.resources.retries,
                names=[runs[i].key for i in wave],
            ):
                r, c = runs[wave[j]], configs[wave[j]]
                if isinstance(value, Failure):
                    failed[r.key] = value.error
                    failures[r.key] = value.to_dict()
                    write_json(failures_path, failures)
                    bar.set_postfix_str(f"{r.key} FAILED")
                else:
                    rec = {
                        "format": RESULT_FORMAT,
                        "run": r.describe(),
                        "config": config_record(c),
                        "result": jsonable(value),
                        "folder": str(storage_dir / r.key),
                        "backend": backend.name,
                        "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
                    }
                    write_json(result_path(out, r), rec)
                    records[r.key] = rec
                    if failures.pop(r.key, None) is not None:
                        write_json(failures_path, failures)
                    bar.set_postfix_str(f"{r.key} done")
                bar.update(1)
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    if not report_only:
        write_json(failures_path, failures)
    status = []
    for r in runs:
        state = "finished" if r.key in records else ("failed" if r.key in failures else "not run")
        status.append(
            {
                "key": r.key,
                "variant": r.variant,
                **{k: v for k, v in r.grid},
                "seed": r.seed,
                "status": state,
                "error": failures.get(r.key, {}).get("error", ""),
            }
        )
    write_csv(out / "status.csv", status)
    agg = aggregate(spec, runs, records, failures={k: v.get("error", "") for k, v in failures.items()})
    by_backend = Counter(str(rec.get("backend", "?")) for rec in records.values())
    ran = ", ".join(f"{n} on {b}" for b, n in sorted(by_backend.items()))
    this = "none, a report (--report)" if report_only else backend.describe()
    write_aggregate(
        agg,
        out,
        extra={
            "backend": f"{this} (this invocation); runs finished: {ran or 'none'}",
            "machine": machine.one_line(),
            "wall_time_s": wall,
        },
    )
    _write_claims(spec, runs, records, out)
    for k, e in failed.items():
        say(f"run {k} failed: {e}")
    return SweepOutcome(len(runs), finished_before, len(todo) - len(failed), failed, agg, wall, backend.name)
