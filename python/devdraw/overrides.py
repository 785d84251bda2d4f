"""The one way to override a configuration: a nested mapping merged into a frozen dataclass.

Every place that changes settings goes through :func:`merge`: a single run's ``--config FILE`` and
``--set key=value`` (:func:`from_assignments`, :func:`read_file`), a sweep spec's ``base``,
``grid`` and ``variants`` (``devdraw.sweep``), and paper 1's ablations
(:data:`devdraw.drawing.ablation.ABLATIONS`). So a new field of a configuration dataclass is
settable from all of them at once, under its own name (``recognition.hold_start``,
``mtrnn.optimizer.clip``). A mapping over a dataclass field merges into it key by key; a list over a tuple
field becomes a tuple; the value ``"none"`` (any case) is None, since TOML has no null (e.g.
``--set mtrnn.optimizer.clip=none``: no clipping). An unknown name is a :class:`~devdraw.ConfigError` that
lists the valid ones.
"""

from __future__ import annotations

import dataclasses
import json
import sys

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser, as the tomli package
    import tomli as tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

from devdraw.errors import ConfigError

__all__ = ["merge", "from_assignments", "read_file", "nested"]

T = TypeVar("T")


def _value(v: Any) -> Any:
    if isinstance(v, str) and v.strip().lower() == "none":
        return None
    return v


def merge(obj: T, overrides: Mapping[str, Any], where: str = "") -> T:
    """``obj`` (a frozen dataclass) with ``overrides`` applied (see the module docstring); the
    result is checked by the dataclass's own ``__post_init__``."""
    if not dataclasses.is_dataclass(obj) or isinstance(obj, type):
        raise ConfigError(f"{where or 'the configuration'} is not a settings object")
    names = {f.name for f in dataclasses.fields(obj)}
    kw: dict[str, Any] = {}
    for k, v in overrides.items():
        if k not in names:
            raise ConfigError(
                f"unknown setting {where}{k}; {where.rstrip('.') or 'the configuration'} has {', '.join(sorted(names))}"
            )
        cur = getattr(obj, k)
        if isinstance(v, Mapping) and dataclasses.is_dataclass(cur) and not isinstance(cur, type):
            kw[k] = merge(cur, v, f"{where}{k}.")
        elif isinstance(v, Mapping) and isinstance(cur, Mapping):
            kw[k] = {**cur, **{a: _value(b) for a, b in v.items()}}
        elif isinstance(v, list) and isinstance(cur, tuple):
            kw[k] = tuple(v)
        else:
            kw[k] = _value(v)
    try:
        return dataclasses.replace(obj, **kw)
    except (TypeError, ValueError, AttributeError) as e:
        raise ConfigError(f"bad override of {where or 'the configuration'}: {e}") from None


def nested(flat: Mapping[str, Any]) -> dict[str, Any]:
    """``{"a.b": 1, "a.c": 2, "d": 3}`` as ``{"a": {"b": 1, "c": 2}, "d": 3}``."""
    out: dict[str, Any] = {}
    for key, value in flat.items():
        parts = str(key).split(".")
        if not all(parts):
            raise ConfigError(f"bad setting name {key!r}")
        node = out
        for p in parts[:-1]:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise ConfigError(f"{key!r} sets inside {p!r}, which is also set to a value")
            node = nxt
        node[parts[-1]] = value
    return out


def _parse(text: str) -> Any:
    """A ``--set`` value: a TOML value (number, true/false, "string", [list], {table}), else the
    bare text as a string (``--set recognition.initial_guess=mean``)."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def from_assignments(assignments: Iterable[str]) -> dict[str, Any]:
    """``["a.b=1", "c=none"]`` (``--set``) as a nested mapping for :func:`merge`."""
    flat: dict[str, Any] = {}
    for a in assignments:
        key, sep, text = str(a).partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set expects KEY=VALUE (e.g. mtrnn.optimizer.lr=0.002), got {a!r}")
        flat[key.strip()] = _parse(text.strip())
    return nested(flat)


def read_file(path: str | Path) -> dict[str, Any]:
    """A ``--config`` file: TOML (``.toml``) or JSON (anything else), a table of settings whose
    keys may be nested tables or dotted names."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise ConfigError(f"--config {p}: cannot read it ({e.strerror or e})") from None
    try:
        data = tomllib.loads(text) if p.suffix.lower() == ".toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as e:
        raise ConfigError(
            f"--config {p}: not valid {'TOML' if p.suffix.lower() == '.toml' else 'JSON'} ({e})"
        ) from None
    if not isinstance(data, dict):
        raise ConfigError(f"--config {p}: expected a table of settings, got {type(data).__name__}")
    out: dict[str, Any] = {k: v for k, v in data.items() if "." not in k}
    _deep_update(out, nested({k: v for k, v in data.items() if "." in k}))
    return out


def _deep_update(into: dict[str, Any], new: Mapping[str, Any]) -> None:
    for k, v in new.items():
        if isinstance(v, Mapping) and isinstance(into.get(k), dict):
            _deep_update(into[k], v)
        else:
            into[k] = v
