"""Many runs of paper 1: every arm and seed of a configuration (:func:`run_drawing`), run in a
pool of processes (:func:`run_many`), the trained agents saved and the run folder written.

The runs go through :func:`devdraw.pool.run_calls` (workers from
:func:`devdraw.pool.process_pool`, spawned and killed with the parent; the pool ``devdraw sweep``'s
local backend uses too); each run is independent and deterministic given its
configuration, so the pool changes how long a run takes, never what it computes.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from devdraw import machine
from devdraw.drawing.config import ARMS, DrawingConfig
from devdraw.drawing.experiment import DrawingExperiment
from devdraw.drawing.report import (
    clear_run_folder,
    figure_runs,
    table2,
    table2_dict,
    write_arm_figures,
    write_run_folder,
)
from devdraw.drawing.results import RunResult
from devdraw.errors import ConfigError
from devdraw.io import remove_stale_temporaries
from devdraw.pool import default_workers, run_calls

__all__ = ["run_drawing", "run_many", "agent_file_name", "check_run_folder", "seed_list"]


def agent_file_name(config: DrawingConfig) -> str:
    """The file name of a run's saved agent: ``agent_<arm>_seed<k>.npz``."""
    return f"agent_{config.arm}_seed{config.seed}.npz"


def _run_one(config: DrawingConfig, agent_dir: str | None = None, figure_dir: str | None = None) -> RunResult:
    """One run (in a worker); with ``agent_dir`` its final agent is saved there, with
    ``figure_dir`` its figures (:func:`~devdraw.drawing.report.write_arm_figures`) drawn there."""
    exp = DrawingExperiment(config)
    result = exp.run()
    if agent_dir is not None:
        exp.agent_.save(Path(agent_dir) / agent_file_name(config))
    if figure_dir is not None:
        write_arm_figures(result, figure_dir)
    return result


def run_many(
    configs: Sequence[DrawingConfig],
    *,
    processes: int = 2,
    progress: bool = True,
    on_result: Callable[[RunResult], object] | None = None,
    agent_dir: str | os.PathLike[str] | None = None,
    figure_dir: str | os.PathLike[str] | None = None,
) -> list[RunResult]:
    """Runs every config (in a pool of ``processes``; 1 = in this process) and returns the results
    in the order of ``configs``. ``on_result`` is called as each run finishes; with ``agent_dir``
    each run's trained agent is saved there as :func:`agent_file_name` (final model); with
    ``figure_dir`` the runs the run folder's figures show (:func:`~devdraw.drawing.report.figure_runs`)
    also draw their arm's figures there (:func:`~devdraw.drawing.report.write_arm_figures`), each in
    its worker while the other runs go on."""
    adir = None if agent_dir is None else os.fspath(agent_dir)
    fdir = None if figure_dir is None else os.fspath(figure_dir)
    if adir is not None:
        Path(adir).mkdir(parents=True, exist_ok=True)
    results: list[RunResult | None] = [None] * len(configs)
    bar = tqdm(total=len(configs), desc="drawing runs", unit="run", disable=not progress)

    def finished(i: int, result: RunResult, note: str) -> None:
        results[i] = result
        if on_result is not None:
            on_result(result)
        bar.set_postfix_str(note)
        bar.update(1)

    try:
        # The sweep's local backend is the pool (`devdraw sweep --backend local` runs the same way);
        # unguarded: the first run that raises stops the command with its error.
        # The runs that also draw figures start first, one per worker, so that the extra work
        # does not leave one worker finishing alone at the end.
        drawing = set(figure_runs([c.arm for c in configs])) if fdir is not None else set()
        order = sorted(range(len(configs)), key=lambda i: i not in drawing)
        calls = [(configs[i], adir, fdir if i in drawing else None) for i in order]
        for j, result in run_calls(_run_one, calls, processes or default_workers()):
            i = order[j]
            finished(i, result, f"{configs[i].arm} arm, seed {configs[i].seed} done")
    finally:
        bar.close()
    return [r for r in results if r is not None]


def check_run_folder(out: str | os.PathLike[str]) -> Path:
    """Where a drawing run may go: any folder (or a new one); a :class:`~devdraw.ConfigError`
    when ``out`` is a file."""
    target = Path(out)
    if target.exists() and not target.is_dir():
        raise ConfigError(f"{target} is a file, not a folder for the run")
    return target


def seed_list(seeds: int | Sequence[int]) -> list[int]:
    """``seeds`` as :func:`run_drawing` takes it (a count N: seeds 0 … N−1, or the seeds) as a list."""
    return list(range(int(seeds))) if isinstance(seeds, (int, np.integer)) else [int(s) for s in seeds]


def run_drawing(
    *,
    arms: Sequence[str] = ARMS,
    seeds: int | Sequence[int] = 5,
    base: DrawingConfig | None = None,
    out: str | os.PathLike[str] | None = None,
    processes: int = 2,
    progress: bool = True,
    on_result: Callable[[RunResult], object] | None = None,
    figures: bool = True,
) -> tuple[list[RunResult], dict[str, Any]]:
    """Runs ``base`` for every arm and seed; writes the run folder if ``out`` is given (with the
    trained agents in ``out/agents/``, loadable with :meth:`DrawingAgent.load`).

    Returns (results, summary: results.json's content, or Table II and the run's settings without
    ``out``). ``seeds`` is a count (0 … N−1) or a list.
    """
    base = base or DrawingConfig()
    for a in arms:
        if a not in ARMS:
            raise ConfigError(f"unknown arm {a!r}; choose from {ARMS} or 'both'")
    seeds_ = seed_list(seeds)
    if not seeds_:
        raise ConfigError("need at least one seed")
    configs = [replace(base, arm=a, seed=s) for a in arms for s in seeds_]
    for c in configs:
        c.validate()
    target = None if out is None else check_run_folder(out)
    if target is not None:
        # An earlier run's outputs go first (its results.json before anything else), and this
        # run's results.json is written last: a folder that has one holds a finished run, and
        # never a mixture of two. Other files there (a rerun recording, notes) stay.
        target.mkdir(parents=True, exist_ok=True)
        for folder in (target, target / "agents"):
            remove_stale_temporaries(folder)
        clear_run_folder(target)
    t0 = time.perf_counter()
    agent_dir = None if target is None else target / "agents"
    figure_dir = target if figures else None
    results = run_many(
        configs, processes=processes, progress=progress, on_result=on_result, agent_dir=agent_dir, figure_dir=figure_dir
    )
    extra = {
        "wall_time_s": time.perf_counter() - t0,
        "processes": processes,
        "seeds": seeds_,
        "arms": list(arms),
        "machine": machine.one_line(),
    }
    if target is not None:
        return results, write_run_folder(results, target, extra=extra, figures=figures, arm_figures_written=figures)
    return results, {
        "table2": table2_dict(table2(results)),
        "table2_round0": table2_dict(table2(results, round_index=0)),
        **extra,
    }
