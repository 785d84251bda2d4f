"""devdraw.codec: every config and result type round-trips through the one codec (a property test
over field values), and every committed run folder's files load with the current code and write
back what they hold."""

from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from pathlib import Path
from typing import Any, Union, get_args, get_origin, get_type_hints

import numpy as np
import pytest
from devdraw.codec import Codec, decode, from_dict, to_dict
from devdraw.drawing.babbling import BabblingConfig
from devdraw.drawing.config import DrawingConfig, RecognitionSettings, RetrainSettings
from devdraw.drawing.results import BabblingStats, Score
from devdraw.errors import ConfigError, DevdrawError
from devdraw.io import jsonable, read_json
from devdraw.mtrnn import MTRNNConfig
from devdraw.optim import OptimizerSettings
from devdraw.stats import MeanInterval, WelchTest
from support import REPO_ROOT

RESULTS = REPO_ROOT / "results"

try:  # paper 2's types need its extra (pymunk, torch) only for the world and the CAE
    from devdraw.viewpoint.learning.config import ViewpointConfig
    from devdraw.viewpoint.learning.report import Summary
    from devdraw.viewpoint.learning.results import CAEMetrics, Evaluation, MTRNNTraining
    from devdraw.viewpoint.learning.settings import CAESettings, MTRNNSettings
    from devdraw.viewpoint.world.demonstrator import DemonstratorVariation
    from devdraw.viewpoint.world.physics import CycleConfig

    VIEWPOINT = True
except ImportError:  # pragma: no cover - a core-only install
    VIEWPOINT = False


def _examples() -> list[Any]:
    """One value of every config and result type (configs at their defaults, results from a
    committed run folder)."""
    out: list[Any] = [
        OptimizerSettings(),
        OptimizerSettings(method="sgd", lr=20.0, lr_u0=300.0, clip=1.0),
        MTRNNConfig.drawing(4, 20, 8, io_start="observed"),
        MTRNNConfig.seq2seq(30, 180, 20),
        BabblingConfig(),
        RecognitionSettings(),
        RetrainSettings(),
        DrawingConfig(),
        DrawingConfig.quick().paper_condition(),
        MeanInterval(1.0, 0.5, 3, 0.2, 1.8, 0.95),
        WelchTest(0.1, 1.2, 3.4, 0.05, 4, 5),
        Score("circle", *([0.5] * 10)),
        BabblingStats(0.9, 12.0, 0.4, 3.0, [[1.0, 2.0], [3.0, 4.0]]),
    ]
    if VIEWPOINT:
        run = RESULTS / "paper2" / "full-varied" / "seed0"
        out += [
            CAESettings(),
            MTRNNSettings(),
            MTRNNSettings.paper(),
            DemonstratorVariation(),
            CycleConfig(),
            CycleConfig.of_world("fixed"),
            ViewpointConfig(),
            ViewpointConfig.from_dict(read_json(run / "config.json")),
            CAEMetrics.from_dict(read_json(run / "cae.json")),
            MTRNNTraining.from_dict(read_json(run / "mtrnn.done")),
            Evaluation.from_dict(read_json(run / "evaluation.json")),
            Summary.from_dict(read_json(run / "summary.json")),
        ]
    return out


EXAMPLES = _examples()


def _text(v: Any) -> str:
    return json.dumps(jsonable(v.to_dict()), sort_keys=False)


def _union_args(tp: Any) -> tuple[Any, ...] | None:
    if get_origin(tp) is Union or isinstance(tp, types.UnionType):
        return get_args(tp)
    return None


def _value(rng: np.random.Generator, tp: Any, current: Any, depth: int) -> Any:
    """A value of the annotation ``tp`` near ``current``: the current one, or a new one drawn."""
    args = _union_args(tp)
    if args is not None:
        inner = [a for a in args if a is not type(None)]
        if type(None) in args and rng.random() < 0.3:
            return None
        return _value(rng, inner[0], current, depth)
    origin = get_origin(tp) or tp
    if current is not None and rng.random() < 0.3:
        return current
    if isinstance(origin, type) and dataclasses.is_dataclass(origin):
        return current if current is None else _perturbed(rng, current, depth + 1)
    if origin is bool:
        return bool(rng.integers(2))
    if origin is int:
        lo = 0 if current is None else max(0, current - 3)
        return int(rng.integers(lo, lo + 7))
    if origin is float:
        if current is not None and math.isfinite(current) and current != 0:
            return float(current * rng.uniform(0.5, 2.0))
        return math.nan if rng.random() < 0.2 else float(rng.random())
    if origin is str:
        return current if current is not None else "".join(rng.choice(list("abcé_ "), size=5))
    if origin is tuple and isinstance(current, tuple):
        targs = get_args(tp)
        elems = targs[:1] * len(current) if len(targs) == 2 and targs[1] is Ellipsis else targs
        return tuple(_value(rng, a, c, depth) for a, c in zip(elems, current, strict=False))
    if origin is list and isinstance(current, list) and get_args(tp):
        return [_value(rng, get_args(tp)[0], c, depth) for c in current]
    if origin in (dict, typing.Mapping) and isinstance(current, dict) and get_args(tp):
        vt = get_args(tp)[1]
        return {k: _value(rng, vt, c, depth) for k, c in current.items()}
    return current


def _perturbed(rng: np.random.Generator, base: Any, depth: int = 0) -> Any:
    """``base`` with some of its fields (nested ones too) drawn anew; where its checks refuse the
    values drawn, ``base`` itself."""
    if depth > 3:
        return base
    hints = get_type_hints(type(base))
    changes = {
        f.name: _value(rng, hints[f.name], getattr(base, f.name), depth)
        for f in dataclasses.fields(base)
        if f.init and rng.random() < 0.5
    }
    try:
        value = dataclasses.replace(base, **changes)
        if hasattr(value, "validate"):
            value.validate()
        value.to_dict()  # a Summary judges its claims as it writes: values they refuse are refused
    except (DevdrawError, TypeError, ValueError):
        return base
    return value


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda e: type(e).__name__)
def test_every_type_goes_through_the_codec(example: Any) -> None:
    """Each type's to_dict/from_dict are the codec's (no hand-written body left)."""
    assert isinstance(example, Codec)
    assert to_dict(example) == example.to_dict()


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda e: type(e).__name__)
def test_round_trip(example: Any) -> None:
    """Values of every type with fields drawn at random (seeded), nested ones too, through JSON and
    back: the same value (where it holds no NaN, which compares unequal) and the same text."""
    rng = np.random.default_rng(29)
    changed = 0
    # a Summary judges its claims as it writes (seconds): fewer draws
    for _ in range(3 if type(example).__name__ == "Summary" else 40):
        value = _perturbed(rng, example)
        changed += value != example
        text = _text(value)
        back = type(value).from_dict(json.loads(text))
        assert type(back) is type(value)
        assert _text(back) == text
        if "nan" not in text.lower() and "null" not in text:
            assert back == value
    assert changed > 0, "no value drawn passed the type's checks"


def test_codec_reads_plain_data_by_annotation() -> None:
    """Lists as tuples, null as NaN in a float field, numpy scalars as Python numbers, defaults for
    missing keys, unknown keys refused."""
    opt = OptimizerSettings.from_dict({"betas": [0.5, 0.6], "lr": np.float32(0.5), "clip": None})
    assert opt.betas == (0.5, 0.6) and opt.lr == 0.5 and type(opt.lr) is float and opt.clip is None
    assert math.isnan(decode(float, None)) and decode(int, np.int64(3)) == 3 and type(decode(int, 3.0)) is int
    assert from_dict(RetrainSettings, {}) == RetrainSettings()
    assert json.dumps(to_dict(MeanInterval(np.float64(1.0), 0.1, np.int64(2), 0.0, 2.0, 0.95)))
    with pytest.raises(ConfigError, match=r"unknown optimizer settings: \['learning_rate'\]"):
        OptimizerSettings.from_dict({"learning_rate": 0.1})
    with pytest.raises(ConfigError, match=r"MTRNN config settings lack \['preset'"):
        MTRNNConfig.from_dict({})


# --- every committed run folder loads with the current code ---------------------------------------

_FILES = {
    "config.json": "config",
    "summary.json": "summary",
    "evaluation.json": "evaluation",
    "cae.json": "cae",
    "mtrnn.done": "mtrnn",
    "results.json": "results",
}
COMMITTED = sorted(p for p in RESULTS.rglob("*") if p.name in _FILES)


def _reader(path: Path) -> Any:
    kind = _FILES[path.name]
    if kind == "results":  # paper 1's run folder: read by its report
        return None
    if kind == "config":
        return DrawingConfig if "babbling" in read_json(path) else ViewpointConfig
    return {"summary": Summary, "evaluation": Evaluation, "cae": CAEMetrics, "mtrnn": MTRNNTraining}[kind]


@pytest.mark.skipif(not VIEWPOINT, reason="paper 2's types need devdraw[viewpoint]")
@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: str(p.relative_to(RESULTS)))
def test_committed_run_files_load(path: Path) -> None:
    """Every committed config.json, summary.json, evaluation.json, cae.json, mtrnn.done and
    results.json loads; what loads from the current layout writes back the committed bytes."""
    d = read_json(path)
    cls = _reader(path)
    if cls is None:
        assert d["format"].startswith("devdraw") and "table2" in d
        return
    value = cls.from_dict(d)
    text = json.dumps(jsonable(value.to_dict()), indent=1)
    again = cls.from_dict(json.loads(text))
    assert json.dumps(jsonable(again.to_dict()), indent=1) == text
    # the current layout writes back the committed bytes; an older one keeps every entry it holds
    # (the upgrade only adds what the file did not record); a summary's judged claims are recomputed
    if text != path.read_text():
        _assert_kept(d, jsonable(value.to_dict()), skip=("claims", "control_verdicts"))


GATHERED = {
    **dict.fromkeys(("lr", "betas", "clip"), "optimizer"),
    **dict.fromkeys(("n_fast", "n_slow", "tau_io", "tau_fast", "tau_slow", "io_start", "io_input"), "network"),
}
"""The settings older files hold flat and the config tree gathers into a group (the MTRNN's and
the CAE's ``optimizer``, the MTRNN's ``network``)."""


def _assert_kept(old: Any, new: Any, skip: tuple[str, ...], where: str = "") -> None:
    if isinstance(old, dict):
        assert isinstance(new, dict), where
        for k, v in old.items():
            if k in skip:
                continue
            if k not in new and isinstance(new.get(GATHERED.get(k, "")), dict):
                _assert_kept(v, new[GATHERED[k]][k], skip, f"{where}.{GATHERED[k]}.{k}")  # moved into its group
                continue
            assert k in new, f"{where}.{k} dropped"
            _assert_kept(v, new[k], skip, f"{where}.{k}")
    else:
        assert old == new or (isinstance(old, (int, float)) and old == pytest.approx(new)), where
