"""A sweep's declarative spec (TOML) and its expansion into runs.

A spec names the experiment (``"drawing"``: paper 1, ``"viewpoint"``: paper 2), the profile its
runs start from, the seeds, a grid of overrides (every combination), named variants (each a set
of overrides: ablations, controls, settings), the metrics to collect and the resources one run
needs::

    name = "paper1-seeds"
    experiment = "drawing"       # or "viewpoint"
    profile = "default"          # drawing: default | quick; viewpoint: quick | medium | full
    seeds = 20                   # 0 … 19, or a list: [0, 4, 7]
    metrics = []                 # empty: the experiment's default metrics

    [base]                       # overrides of every run
    optimizer = "adam"

    [grid]                       # every combination of these values
    arm = ["right", "left"]

    [[variants]]                 # named override sets (none: one variant, "baseline")
    name = "baseline"

    [[variants]]
    name = "first prediction free"
    overrides = { recognition = { hold_start = 1 } }

    [choose]                     # optional: the cell with the best mean of a metric
    metric = "median RMS (mm)"   # (viewpoint: only a validation-split metric)
    goal = "min"

    [resources]                  # what one run asks the scheduler for
    cpus = 1
    gpus = 0
    retries = 2                  # re-runs of a run whose worker or node died (not of errors)

A drawing spec that sets no ``arm`` (in ``grid`` or ``base``) runs both arms, as
``devdraw drawing`` does. Overrides use the names of the experiment's configuration
(:class:`~devdraw.drawing.config.DrawingConfig`,
:class:`~devdraw.viewpoint.learning.config.ViewpointConfig`); nested tables merge key by key. A run
is (variant, one value per grid key, seed); its *cell* is the same without the seed. The overrides
apply in the order base → grid → variant, so a variant can change what the base set. :func:`expand`
builds every run's configuration before anything runs, so a bad key fails at once.
"""

from __future__ import annotations

import itertools
import math
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser, as the tomli package
    import tomli as tomllib

from devdraw.errors import ConfigError

__all__ = [
    "EXPERIMENTS",
    "Resources",
    "Choice",
    "Variant",
    "SweepSpec",
    "RunSpec",
    "load_spec",
    "parse_spec",
    "cell_key",
    "slug",
]

EXPERIMENTS: tuple[str, ...] = ("drawing", "viewpoint")
"""The experiments a sweep can run."""

MAX_RUNS = 100_000
"""The most runs one sweep may expand to."""

_TOP_KEYS = {
    "name",
    "experiment",
    "profile",
    "seeds",
    "metrics",
    "base",
    "grid",
    "variants",
    "resources",
    "run_figures",
    "choose",
}


@dataclass(frozen=True)
class Resources:
    """What one run asks the scheduler for: ``cpus`` (also its thread count), ``gpus`` (0 or
    more; a viewpoint run with ``gpus`` ≥ 1 trains its CAE on CUDA), ``retries`` re-runs of a run
    whose worker process or node died (Ray's ``max_retries``; an error raised by the run itself
    is reported, not retried: runs are deterministic)."""

    cpus: int = 1
    gpus: float = 0.0
    retries: int = 2

    def __post_init__(self) -> None:
        if isinstance(self.cpus, bool) or not isinstance(self.cpus, int) or not 1 <= self.cpus <= 1024:
            raise ConfigError(f"resources.cpus must be an integer from 1 to 1024, got {self.cpus!r}")
        if (
            isinstance(self.gpus, bool)
            or not isinstance(self.gpus, (int, float))
            or not (math.isfinite(self.gpus) and self.gpus >= 0)
        ):
            raise ConfigError(f"resources.gpus must be a number >= 0, got {self.gpus!r}")
        if isinstance(self.retries, bool) or not isinstance(self.retries, int) or not 0 <= self.retries <= 100:
            raise ConfigError(f"resources.retries must be an integer from 0 to 100, got {self.retries!r}")


@dataclass(frozen=True)
class Choice:
    """Which cell the sweep chooses: the one whose ``metric`` (mean over seeds, and over arms for
    drawing) is lowest (``goal`` ``"min"``) or highest (``"max"``). For viewpoint the metric must
    be measured on the validation split (a path with a ``validation`` part, e.g.
    ``evaluation.prediction.validation.worst``), so that settings are never chosen on the
    numbers that are reported."""

    metric: str
    goal: str = "min"

    def __post_init__(self) -> None:
        if not isinstance(self.metric, str) or not self.metric:
            raise ConfigError(f"choose.metric must be a metric name, got {self.metric!r}")
        if self.goal not in ("min", "max"):
            raise ConfigError(f"choose.goal must be 'min' or 'max', got {self.goal!r}")


@dataclass(frozen=True)
class Variant:
    """A named set of overrides."""

    name: str
    overrides: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its ``variant``, its ``grid`` values (key → value, in the spec's
    order), its ``seed`` and the ``overrides`` all of that amounts to (base, grid, variant merged).
    ``key`` names it uniquely and is a relative folder path: ``<variant>/<grid values>/seed<k>``."""

    variant: str
    grid: tuple[tuple[str, Any], ...]
    seed: int
    overrides: Mapping[str, Any]

    @property
    def cell(self) -> tuple[str, tuple[tuple[str, Any], ...]]:
        """The run's cell: (variant, grid values)."""
        return (self.variant, self.grid)

    @property
    def key(self) -> str:
        grid = "_".join(f"{slug(k)}-{slug(_text(v))}" for k, v in self.grid) or "default"
        return f"{slug(self.variant)}/{grid}/seed{self.seed}"

    def describe(self) -> dict[str, Any]:
        """Plain data: what the run's result files record about it."""
        return {
            "key": self.key,
            "variant": self.variant,
            "grid": {k: v for k, v in self.grid},
            "seed": self.seed,
            "overrides": dict(self.overrides),
        }


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, checked spec (see the module docstring)."""

    name: str
    experiment: str
    profile: str
    seeds: tuple[int, ...]
    grid: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    variants: tuple[Variant, ...] = (Variant("baseline"),)
    base: Mapping[str, Any] = field(default_factory=dict)
    metrics: tuple[str, ...] = ()
    resources: Resources = field(default_factory=Resources)
    run_figures: bool = False
    source: str = ""
    choose: Choice | None = None

    def runs(self) -> list[RunSpec]:
        """Every run: variants × grid combinations × seeds, in that nesting order."""
        keys = [k for k, _ in self.grid]
        combos = list(itertools.product(*(vals for _, vals in self.grid))) if self.grid else [()]
        out = []
        for v in self.variants:
            for combo in combos:
                grid = tuple(zip(keys, combo, strict=True))
                ov = merge(merge(self.base, _nested(dict(grid))), v.overrides)
                for s in self.seeds:
                    out.append(RunSpec(v.name, grid, s, ov))
        seen: dict[str, RunSpec] = {}
        for r in out:
            if r.key in seen:
                raise ConfigError(
                    f"two runs of the sweep would share the folder {r.key!r}: "
                    "give their variants or values distinct names"
                )
            seen[r.key] = r
        return out

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "experiment": self.experiment,
            "profile": self.profile,
            "seeds": list(self.seeds),
            "grid": {k: list(v) for k, v in self.grid},
            "variants": [{"name": v.name, "overrides": dict(v.overrides)} for v in self.variants],
            "base": dict(self.base),
            "metrics": list(self.metrics),
            "resources": {"cpus": self.resources.cpus, "gpus": self.resources.gpus, "retries": self.resources.retries},
            "run_figures": self.run_figures,
            "choose": None if self.choose is None else {"metric": self.choose.metric, "goal": self.choose.goal},
        }


def cell_key(cell: tuple[str, tuple[tuple[str, Any], ...]], *, without: Sequence[str] = ()) -> str:
    """A readable name of a cell: ``variant`` or ``variant [k=v, …]`` (grid keys in ``without`` left out)."""
    variant, grid = cell
    rest = [f"{k}={_text(v)}" for k, v in grid if k not in without]
    return variant if not rest else f"{variant} [{', '.join(rest)}]"


def slug(text: str) -> str:
    """``text`` as a file-name-safe piece: letters, digits, ``.``, ``-`` and ``+``; other runs of
    characters become one ``-``."""
    s = re.sub(r"[^A-Za-z0-9.+-]+", "-", str(text)).strip("-.")
    return s[:80] or "x"


def _text(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and v.is_integer():
        return f"{v:g}"
    if isinstance(v, Mapping):
        return "-".join(f"{k}-{_text(x)}" for k, x in v.items())
    if isinstance(v, (list, tuple)):
        return "-".join(_text(x) for x in v)
    return str(v)


def _nested(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Dotted keys (``"recognition.hold_start"``) as nested dicts."""
    out: dict[str, Any] = {}
    for k, v in flat.items():
        parts = k.split(".")
        cur = out
        for p in parts[:-1]:
            cur = cur.setdefault(p, {})
            if not isinstance(cur, dict):
                raise ConfigError(f"override {k!r} reaches inside a value that is not a table")
        cur[parts[-1]] = v
    return out


def merge(a: Mapping[str, Any], b: Mapping[str, Any]) -> dict[str, Any]:
    """``b`` over ``a``, tables merged key by key (dotted keys of ``b`` expanded)."""
    out: dict[str, Any] = {k: (merge({}, v) if isinstance(v, Mapping) else v) for k, v in a.items()}
    for k, v in _nested(b).items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge(out[k], v)
        else:
            out[k] = merge({}, v) if isinstance(v, Mapping) else v
    return out


def _seeds(value: Any) -> tuple[int, ...]:
    if isinstance(value, bool):
        raise ConfigError(f"seeds must be a count or a list of seeds, got {value!r}")
    if isinstance(value, int):
        if not 1 <= value <= MAX_RUNS:
            raise ConfigError(f"seeds must be a count from 1 to {MAX_RUNS}, got {value}")
        return tuple(range(value))
    if isinstance(value, list) and value:
        if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in value):
            raise ConfigError(f"seeds must be non-negative integers, got {value!r}")
        if len(set(value)) != len(value):
            raise ConfigError(f"seeds repeat: {value!r}")
        return tuple(value)
    raise ConfigError(f"seeds must be a count or a non-empty list of seeds, got {value!r}")


def _table(d: Mapping[str, Any], key: str) -> dict[str, Any]:
    v = d.get(key, {})
    if not isinstance(v, Mapping):
        raise ConfigError(f"{key} must be a table, got {type(v).__name__}")
    return dict(v)


def parse_spec(data: Mapping[str, Any], *, name: str = "sweep", source: str = "") -> SweepSpec:
    """A :class:`SweepSpec` from parsed TOML (or any mapping of the same shape); every mistake is
    one :class:`~devdraw.ConfigError`. The runs' configurations are checked by the experiment
    (:func:`devdraw.sweep.experiments.check`), not here."""
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise ConfigError(f"unknown spec keys {sorted(unknown)}; a spec has {', '.join(sorted(_TOP_KEYS))}")
    experiment = data.get("experiment")
    if experiment not in EXPERIMENTS:
        raise ConfigError(f"experiment must be one of {', '.join(EXPERIMENTS)}, got {experiment!r}")
    grid_t = _table(data, "grid")
    grid = []
    for k, vals in grid_t.items():
        if not isinstance(vals, list) or not vals:
            raise ConfigError(f"grid.{k} must be a non-empty list of values, got {vals!r}")
        if k == "seed":
            raise ConfigError("the seeds are the spec's 'seeds', not a grid key")
        grid.append((str(k), tuple(vals)))
    if experiment == "drawing" and "arm" not in grid_t and "arm" not in _table(data, "base"):
        grid.insert(0, ("arm", ("right", "left")))  # like `devdraw drawing`: both arms unless the spec says
    raw_variants = data.get("variants", [{"name": "baseline"}])
    if not isinstance(raw_variants, list) or not raw_variants:
        raise ConfigError("variants must be a non-empty list of tables ([[variants]] name = …)")
    variants = []
    for v in raw_variants:
        if not isinstance(v, Mapping) or not isinstance(v.get("name"), str) or not v["name"].strip():
            raise ConfigError(f"every variant needs a name: got {v!r}")
        extra = set(v) - {"name", "overrides"}
        if extra:
            raise ConfigError(
                f"variant {v['name']!r} has unknown keys {sorted(extra)} (a variant has name and overrides)"
            )
        variants.append(Variant(v["name"], _table(v, "overrides")))
    names = [v.name for v in variants]
    if len(set(names)) != len(names):
        raise ConfigError(f"variant names repeat: {names}")
    metrics = data.get("metrics", [])
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise ConfigError(f"metrics must be a list of names, got {metrics!r}")
    res = _table(data, "resources")
    extra = set(res) - {"cpus", "gpus", "retries"}
    if extra:
        raise ConfigError(f"unknown resources {sorted(extra)} (cpus, gpus, retries)")
    figures = data.get("run_figures", False)
    if not isinstance(figures, bool):
        raise ConfigError(f"run_figures must be true or false, got {figures!r}")
    ch = data.get("choose")
    choose = None
    if ch is not None:
        if not isinstance(ch, Mapping) or set(ch) - {"metric", "goal"}:
            raise ConfigError(f"choose must be a table with metric and goal, got {ch!r}")
        choose = Choice(**ch)
        if experiment == "viewpoint" and "validation" not in choose.metric.split("."):
            raise ConfigError(
                f"choose on the validation split, not on reported numbers: {choose.metric!r} is no validation metric "
                "(e.g. evaluation.prediction.validation.worst, evaluation.imitation.validation.action_accuracy)"
            )
    default_profile = "default" if experiment == "drawing" else "quick"
    spec = SweepSpec(
        name=str(data.get("name", name)),
        experiment=str(experiment),
        profile=str(data.get("profile", default_profile)),
        seeds=_seeds(data.get("seeds", 1)),
        grid=tuple(grid),
        variants=tuple(variants),
        base=_table(data, "base"),
        metrics=tuple(metrics),
        resources=Resources(**res),
        run_figures=figures,
        source=source,
        choose=choose,
    )
    n = len(spec.seeds) * len(variants) * math.prod(len(v) for _, v in grid)
    if n > MAX_RUNS:
        raise ConfigError(f"the sweep expands to {n} runs, more than {MAX_RUNS}")
    return spec


def load_spec(path: str | Path) -> SweepSpec:
    """Reads and checks the TOML spec at ``path`` (its file name, less ``.toml``, is the default name)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except IsADirectoryError:
        raise ConfigError(f"{p} is a folder, not a sweep spec") from None
    except FileNotFoundError:
        raise ConfigError(f"no sweep spec at {p}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{p} is not a text file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{p} is not valid TOML: {e}") from None
    return parse_spec(data, name=p.stem, source=text)
