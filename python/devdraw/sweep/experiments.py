"""What a sweep's run is, per experiment: its configuration (a profile with the run's overrides),
the run itself (exactly what the single-run command does, into the run's own folder) and the
scalar metrics read back from its small result.

- ``drawing`` (paper 1): a run is one arm and one seed of ``devdraw drawing`` —
  :func:`devdraw.drawing.runs.run_drawing` with ``arms=[arm]``, ``seeds=[seed]`` into the run
  folder (results.json, rounds.csv, the trained agent, figures if the spec asks). Profiles
  ``default`` (:class:`~devdraw.drawing.config.DrawingConfig`) and ``quick``. Overrides are
  DrawingConfig's fields (nested settings merge key by key); ``optimizer = "sgd"`` or
  ``"adam"`` switches every optimiser of the run as ``devdraw drawing --optimizer`` does.
- ``viewpoint`` (paper 2): a run is ``devdraw viewpoint`` for one seed —
  :class:`~devdraw.viewpoint.learning.experiment.ViewpointExperiment` into the run folder
  (resumable stage by stage). Profiles ``quick``, ``medium`` and ``full``. Overrides are
  ViewpointConfig's fields (``cae``, ``mtrnn`` and ``cycle`` merge key by key);
  ``mtrnn_paper = true`` is ``--mtrnn-paper`` (applied before the other ``mtrnn`` overrides);
  ``world = "fixed"`` or ``"varied"`` is ``--world`` (applied before the ``cycle`` overrides).

A run's thread count is the spec's ``resources.cpus``; a viewpoint run with ``resources.gpus`` ≥ 1
trains its CAE on CUDA. Metrics are read from the small result a run returns (for drawing its
entry of results.json, for viewpoint its summary.json), never from the run folder, so the
driver of a sweep on a cluster needs no access to the workers' disks.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from devdraw.errors import ConfigError
from devdraw.overrides import merge
from devdraw.sweep.spec import RunSpec, SweepSpec
from devdraw.sweep.tables import table2_figure, table2_markdown
from devdraw.viewpoint.learning import STAGES, UPSTREAM_STAGES  # constants only: neither the world nor torch

__all__ = ["Experiment", "EXPERIMENT_TYPES", "experiment"]


@dataclass(frozen=True)
class Experiment:
    """One experiment's sweep interface: ``config(spec, run)`` builds and checks a run's
    configuration, ``execute(config, folder, figures, redo)`` runs it (in a worker; ``redo``: the
    stages to recompute, viewpoint only) and returns its small, JSON-ready result,
    ``metrics(result)`` reads every scalar metric of such a result, ``default_metrics`` the ones a
    spec that names none collects, ``split`` the grid key whose values a cell's table shows side by
    side (drawing: the arm; Table II is per arm); ``claims(results)``, where the experiment has
    them, judges the paper's claims on the results of one cell's runs and returns the verdicts as
    (Markdown, JSON-ready list); ``upstream_key(config)``, where runs can share their first stages
    (``upstream_stages``), names what those stages depend on: runs with the same key share them
    (``execute``'s ``upstream`` folder); ``stages`` the stages a run can be asked to redo (none: a
    run is always run whole); ``check_metrics(names)`` refuses metric names the experiment cannot
    give before anything runs; ``paired`` two metrics each cell compares by Welch's test;
    ``headline(agg)`` the summary's first table (Markdown lines) and ``headline_figure`` its file
    name and ``draw(agg, plt)``; ``choice_note`` a line the summary adds under a choice."""

    name: str
    config: Callable[[SweepSpec, RunSpec], Any]
    execute: Callable[[Any, str, bool, tuple[str, ...], str | None], dict[str, Any]]
    metrics: Callable[[Mapping[str, Any]], dict[str, float]]
    default_metrics: tuple[str, ...]
    split: str | None = None
    claims: Callable[[Sequence[Mapping[str, Any]]], tuple[str, list[dict[str, Any]]]] | None = None
    upstream_key: Callable[[Any], str] | None = None
    upstream_stages: tuple[str, ...] = ()
    stages: tuple[str, ...] = ()
    check_metrics: Callable[[Sequence[str]], None] | None = None
    paired: tuple[str, str] | None = None
    headline: Callable[[Any], list[str]] | None = None
    headline_figure: tuple[str, Callable[[Any, Any], Any]] | None = None
    choice_note: str = ""


# --- paper 1 ----------------------------------------------------------------------------------------

DRAWING_PROFILES: tuple[str, ...] = ("default", "quick")

DRAWING_METRICS: tuple[str, ...] = (
    "clockwise roundness",
    "anticlockwise roundness",
    "clockwise roundness, round 0",
    "anticlockwise roundness, round 0",
    "median RMS (mm)",
    "circles median RMS (mm)",
    "largest start jump (deg)",
)
"""Paper 1's default sweep metrics per run: Table II's two cells (circle_R is drawn clockwise,
circle_L anticlockwise) in the final round and in round 0, the median over the six shapes of the
final round's time-aligned RMS error to the shown path, the same over the two circles, and the
largest start jump of the final round."""


def _drawing_check_metrics(names: Sequence[str]) -> None:
    bad = [m for m in names if m not in DRAWING_METRICS and "." not in m]
    if bad:
        raise ConfigError(
            f"unknown drawing metrics {bad}; the built-in ones are {', '.join(DRAWING_METRICS)}, "
            "or '<shape>.<measure>' (final round), 'round 0 <shape>.<measure>'"
        )


def _drawing_config(spec: SweepSpec, run: RunSpec) -> Any:
    from devdraw.drawing.ablation import apply_overrides
    from devdraw.drawing.config import DrawingConfig

    if spec.profile not in DRAWING_PROFILES:
        raise ConfigError(f"drawing profile must be one of {', '.join(DRAWING_PROFILES)}, got {spec.profile!r}")
    base = DrawingConfig.quick() if spec.profile == "quick" else DrawingConfig()
    ov = dict(run.overrides)
    method = ov.pop("optimizer", None)
    if isinstance(method, str):
        base = base.with_optimizer(method)
    elif method is not None:
        ov["optimizer"] = method
    fields = {f.name for f in dataclasses.fields(DrawingConfig)}
    unknown = set(ov) - fields
    if unknown:
        raise ConfigError(f"unknown drawing settings {sorted(unknown)}; DrawingConfig has {', '.join(sorted(fields))}")
    try:
        cfg = apply_overrides(base, ov)
        cfg = replace(cfg, seed=run.seed, n_threads=spec.resources.cpus)
    except (TypeError, ValueError, AttributeError) as e:
        raise ConfigError(f"bad drawing override in run {run.key}: {e}") from None
    cfg.validate()
    return cfg


def _drawing_execute(
    config: Any, folder: str, figures: bool, redo: tuple[str, ...] = (), upstream: str | None = None
) -> dict[str, Any]:
    from devdraw.drawing.runs import run_drawing

    if redo:
        raise ConfigError("a drawing run has no stages to redo; it is always run whole")
    t0 = time.perf_counter()
    _, summary = run_drawing(
        arms=[config.arm], seeds=[config.seed], base=config, out=folder, processes=1, progress=False, figures=figures
    )
    return {"run": summary["runs"][0], "wall_time_s": time.perf_counter() - t0}


def _drawing_metrics(result: Mapping[str, Any]) -> dict[str, float]:
    from devdraw.drawing.report import TABLE2_SHAPES
    from devdraw.drawing.results import Score

    rounds = result["run"]["rounds"]
    final = {n: Score(**d) for n, d in rounds[-1]["shapes"].items()}
    first = {n: Score(**d) for n, d in rounds[0]["shapes"].items()}

    def median_rms(shapes: Sequence[str]) -> float:
        vals = [v for v in (final[n].rms_demonstration_mm for n in shapes) if math.isfinite(v)]
        return float(np.median(vals)) if vals else math.nan

    jumps = [sc.start_jump_deg for sc in final.values() if math.isfinite(sc.start_jump_deg)]
    circles = [shape for _, shape in TABLE2_SHAPES]
    out: dict[str, float] = {}
    for direction, shape in TABLE2_SHAPES:
        out[f"{direction} roundness"] = float(final[shape].roundness)
    for direction, shape in TABLE2_SHAPES:
        out[f"{direction} roundness, round 0"] = float(first[shape].roundness)
    out["median RMS (mm)"] = median_rms(list(final))
    out["circles median RMS (mm)"] = median_rms(circles)
    out["largest start jump (deg)"] = max(jumps) if jumps else math.nan
    for prefix, scores in (("", final), ("round 0 ", first)):
        for shape, sc in scores.items():
            for m, v in sc.to_dict().items():
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    out[f"{prefix}{shape}.{m}"] = float(v)
    return out


# --- paper 2 ----------------------------------------------------------------------------------------

VIEWPOINT_PROFILES: tuple[str, ...] = ("quick", "medium", "full")

VIEWPOINT_METRICS: tuple[str, ...] = (
    "cae.trained.worst_cycle",
    "cae.untrained_recording.worst_cycle",
    "evaluation.prediction.train.worst",
    "evaluation.prediction.test_untrained.worst",
    "evaluation.prediction.test_untrained.hold_last_baseline.worst",
    "evaluation.imitation.trained_combination.action_accuracy",
    "evaluation.imitation.trained_combination.object_accuracy",
    "evaluation.imitation.untrained_combination.action_accuracy",
    "evaluation.imitation.untrained_combination.object_accuracy",
    "evaluation.imitation.heldout_relation.action_accuracy",
    "evaluation.imitation.heldout_relation.object_accuracy",
)
"""Paper 2's default sweep metrics: dotted paths into a run's summary.json — the CAE's and the
MTRNN's worst-case errors (trained and untrained, with hold-last beside the latter) and the
imitation's action and object accuracy per condition."""


def _viewpoint_config(spec: SweepSpec, run: RunSpec) -> Any:
    from devdraw.viewpoint.learning.config import ViewpointConfig
    from devdraw.viewpoint.learning.settings import MTRNNSettings

    make = getattr(ViewpointConfig, spec.profile, None) if spec.profile in VIEWPOINT_PROFILES else None
    if make is None:
        known = [p for p in VIEWPOINT_PROFILES if hasattr(ViewpointConfig, p)]
        raise ConfigError(f"viewpoint profile must be one of {', '.join(known)}, got {spec.profile!r}")
    cfg = make()
    ov = dict(run.overrides)
    paper = ov.pop("mtrnn_paper", False)
    if not isinstance(paper, bool):
        raise ConfigError(f"mtrnn_paper must be true or false, got {paper!r}")
    if paper:
        cfg = replace(cfg, mtrnn=MTRNNSettings.paper(cfg.mtrnn))
    world = ov.pop("world", None)
    if world is not None:
        from devdraw.viewpoint.world.demonstrator import WORLD_NAMES  # constants only: no pymunk

        if world not in WORLD_NAMES:
            raise ConfigError(f"world must be one of {', '.join(WORLD_NAMES)}, got {world!r}")
        from devdraw.viewpoint.world.cycle_config import CycleConfig

        cfg = replace(cfg, cycle=CycleConfig.of_world(world, phase_steps=cfg.cycle.phase_steps))
    for k in ("seed", "n_threads", "device", "workers"):
        if k in ov:
            raise ConfigError(f"{k} is set by the sweep (seeds, resources), not by an override")
    cfg = merge(cfg, ov, "")
    res = spec.resources
    over: dict[str, Any] = {
        "seed": run.seed,
        "n_threads": res.cpus,
        "workers": res.cpus,
        "device": "cuda" if res.gpus >= 1 else "cpu",
    }
    try:
        return replace(cfg, **over)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"bad viewpoint override in run {run.key}: {e}") from None


def _viewpoint_execute(
    config: Any, folder: str, figures: bool, redo: tuple[str, ...] = (), upstream: str | None = None
) -> dict[str, Any]:
    from devdraw.viewpoint.learning.experiment import ViewpointExperiment

    t0 = time.perf_counter()
    exp = ViewpointExperiment(config, Path(folder), progress=False, log=None, upstream=upstream)
    summary = exp.run(redo=list(redo))
    return {"summary": summary.to_dict(), "wall_time_s": time.perf_counter() - t0}


def _flatten(tree: Any, prefix: str, out: dict[str, float]) -> None:
    if isinstance(tree, Mapping):
        for k, v in tree.items():
            _flatten(v, f"{prefix}.{k}" if prefix else str(k), out)
    elif isinstance(tree, (int, float)) and not isinstance(tree, bool):
        out[prefix] = float(tree)


def _viewpoint_metrics(result: Mapping[str, Any]) -> dict[str, float]:
    out: dict[str, float] = {}
    summary = dict(result["summary"])
    summary.pop("paper", None)
    _flatten(summary, "", out)
    return out


def _viewpoint_upstream_key(config: Any) -> str:
    """What a viewpoint run's dataset, CAE and features depend on
    (:meth:`~devdraw.viewpoint.learning.config.ViewpointConfig.upstream`)."""
    import json

    from devdraw.io import jsonable

    return json.dumps(jsonable(config.upstream()), sort_keys=True)


def _viewpoint_claims(results: Sequence[Mapping[str, Any]]) -> tuple[str, list[dict[str, Any]]]:
    """Paper 2's claims (:func:`devdraw.viewpoint.learning.claims.judge`) on one cell's runs."""
    from devdraw.viewpoint.learning.claims import claims_markdown, judge
    from devdraw.viewpoint.learning.report import Summary

    verdicts = judge([Summary.from_dict(r["summary"]) for r in results])
    return claims_markdown(verdicts), [v.to_dict() for v in verdicts]


EXPERIMENT_TYPES: dict[str, Experiment] = {
    "drawing": Experiment(
        "drawing",
        _drawing_config,
        _drawing_execute,
        _drawing_metrics,
        DRAWING_METRICS,
        split="arm",
        check_metrics=_drawing_check_metrics,
        paired=("clockwise roundness", "anticlockwise roundness"),
        headline=table2_markdown,
        headline_figure=("table2.png", table2_figure),
        choice_note="Choose on validation seeds and report other seeds: a choice is not a result.",
    ),
    "viewpoint": Experiment(
        "viewpoint",
        _viewpoint_config,
        _viewpoint_execute,
        _viewpoint_metrics,
        VIEWPOINT_METRICS,
        claims=_viewpoint_claims,
        upstream_key=_viewpoint_upstream_key,
        upstream_stages=UPSTREAM_STAGES,
        stages=STAGES,
    ),
}
"""The experiments a sweep can run, by the spec's ``experiment``."""


def experiment(name: str) -> Experiment:
    """The :class:`Experiment` named ``name``."""
    try:
        return EXPERIMENT_TYPES[name]
    except KeyError:
        raise ConfigError(f"unknown experiment {name!r}; choose from {', '.join(EXPERIMENT_TYPES)}") from None
