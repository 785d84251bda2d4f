"""The one codec of devdraw's config and result types: a frozen dataclass ↔ a JSON-ready dict.

:func:`to_dict` writes each field under its name, in field order: nested dataclasses as dicts,
tuples as lists, numpy scalars and arrays as Python numbers and lists; a field whose metadata is
:data:`OMIT_NONE` (or :data:`OMIT_EMPTY`) is left out while it is ``None`` (or empty), so that files
written before the field existed keep their layout. :func:`from_dict` reads that dict back with each
field's annotation: a missing key takes the field's default, an unknown one raises
:class:`~devdraw.ConfigError`, lists become tuples, ``null`` in a ``float`` field is NaN (JSON has no
NaN, :func:`devdraw.io.jsonable` writes ``null`` for it), nested dicts become the annotated
dataclasses, ``X | None`` takes ``None`` or an ``X``; the class's ``__init__`` (and its
``__post_init__`` checks) then builds the value.

A type whose files differ from that layout (an older file's keys, a value written under another
key) says so in one place, two hooks the codec calls:

- ``_upgrade(cls, d) -> dict``, a classmethod: the dict read from a file turned into the codec's
  layout (keys renamed, an older file's defaults filled in, a flattened group gathered);
- ``_layout(self, d) -> dict``: the codec's dict turned into the layout files hold.

:class:`Codec` is the mixin that gives a dataclass ``to_dict()`` and ``from_dict()`` through these.

Why not a library: cattrs (26.2) and draccus (0.11) both install with the pinned dependencies, but
cattrs converts each primitive by calling its type (``int(2.7)`` is 2, ``str(None)`` is ``"None"``),
which would pass the ``__post_init__`` checks values they reject today, and wraps each error in an
ExceptionGroup; draccus is a command-line framework with its own override syntax beside
:mod:`devdraw.overrides`. What devdraw needs is this module.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, ClassVar, TypeVar, Union, get_args, get_origin, get_type_hints

import numpy as np

from devdraw.errors import ConfigError

__all__ = ["Codec", "OMIT_EMPTY", "OMIT_NONE", "decode", "encode", "from_dict", "to_dict"]

OMIT_NONE: Mapping[str, str] = types.MappingProxyType({"codec": "omit-none"})
"""A field's metadata: the field is not written while it is ``None``."""
OMIT_EMPTY: Mapping[str, str] = types.MappingProxyType({"codec": "omit-empty"})
"""A field's metadata: the field is not written while it is empty (``None``, ``{}``, ``()``)."""

T = TypeVar("T")
_NONE = type(None)
_HINTS: dict[type, dict[str, Any]] = {}


def encode(v: Any) -> Any:
    """``v`` as plain data: a dataclass (or any object with ``to_dict``) as its dict, tuples and
    lists as lists, mappings as dicts, numpy scalars as Python numbers, arrays as lists."""
    if hasattr(v, "to_dict") and not isinstance(v, type):
        return v.to_dict()
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return to_dict(v)
    if isinstance(v, Mapping):
        return {k: encode(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [encode(x) for x in v]
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


def _omitted(f: dataclasses.Field[Any], v: Any) -> bool:
    rule = f.metadata.get("codec")
    if rule == "omit-none":
        return v is None
    if rule == "omit-empty":
        return v is None or (hasattr(v, "__len__") and len(v) == 0)
    return False


def to_dict(obj: Any) -> dict[str, Any]:
    """The dataclass ``obj`` as a JSON-ready dict (the module's layout, then its ``_layout``)."""
    d = {f.name: encode(getattr(obj, f.name)) for f in dataclasses.fields(obj) if not _omitted(f, getattr(obj, f.name))}
    layout = getattr(obj, "_layout", None)
    return layout(d) if layout is not None else d


def _hints(cls: type) -> dict[str, Any]:
    if cls not in _HINTS:
        _HINTS[cls] = get_type_hints(cls)
    return _HINTS[cls]


def _is_union(tp: Any) -> bool:
    return get_origin(tp) is Union or isinstance(tp, types.UnionType)


def decode(tp: Any, v: Any, what: str = "value") -> Any:
    """``v`` (plain data) as a value of the annotation ``tp``; what it cannot convert it passes on
    unchanged, for the class's own checks to refuse."""
    if tp is Any or isinstance(tp, TypeVar):
        return v
    if _is_union(tp):
        args = get_args(tp)
        if v is None and _NONE in args:
            return None
        rest = [a for a in args if a is not _NONE]
        return decode(rest[0], v, what) if len(rest) == 1 else v
    origin = get_origin(tp) or tp
    if origin is typing.Literal:
        return v
    if isinstance(origin, type) and dataclasses.is_dataclass(origin):
        if isinstance(v, origin):
            return v
        read = getattr(origin, "from_dict", None)
        return read(v) if read is not None else from_dict(origin, v)
    if origin is float:
        if v is None:
            return math.nan
        return float(v) if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) else v
    if origin is int:
        if isinstance(v, np.integer) or (isinstance(v, (float, np.floating)) and float(v).is_integer()):
            return int(v)
        return v
    args = get_args(tp)
    if origin is tuple and isinstance(v, (list, tuple)):
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(decode(args[0], x, what) for x in v)
        if args and len(args) == len(v):
            return tuple(decode(a, x, what) for a, x in zip(args, v, strict=True))
        return tuple(v)
    if origin is list and isinstance(v, (list, tuple)):
        return [decode(args[0], x, what) for x in v] if args else list(v)
    if origin in (dict, Mapping) or (isinstance(origin, type) and issubclass(origin, Mapping)):
        if isinstance(v, Mapping):
            return {k: decode(args[1], x, what) for k, x in v.items()} if args else dict(v)
    return v


def from_dict(cls: type[T], d: Mapping[str, Any]) -> T:
    """The dataclass ``cls`` that :func:`to_dict` (or an older devdraw) wrote as ``d``: ``cls``'s
    ``_upgrade`` first, then each field read with its annotation; a missing key takes the field's
    default, a missing key without one or an unknown key raises :class:`~devdraw.ConfigError`."""
    name = getattr(cls, "_codec_name", cls.__name__)
    if not isinstance(d, Mapping):
        raise ConfigError(f"{name} settings must be a mapping, got {type(d).__name__}")
    d = dict(d)
    upgrade = getattr(cls, "_upgrade", None)
    if upgrade is not None:
        d = upgrade(d)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}  # type: ignore[arg-type]
    unknown = set(d) - set(fields)
    if unknown:
        raise ConfigError(f"unknown {name} settings: {sorted(map(str, unknown))}")
    missing = [
        n
        for n, f in fields.items()
        if n not in d and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    if missing:
        raise ConfigError(f"{name} settings lack {missing}")
    hints = _hints(cls)
    return cls(**{k: decode(hints[k], v, f"{name}.{k}") for k, v in d.items()})


class Codec:
    """A dataclass's ``to_dict()`` and ``from_dict()`` through the codec (:func:`to_dict`,
    :func:`from_dict`, and the class's ``_upgrade`` and ``_layout`` hooks where it has them)."""

    _codec_name: ClassVar[str]

    def to_dict(self) -> dict[str, Any]:
        """The value as plain data (JSON-ready; what the run folder's file holds)."""
        return to_dict(self)

    @classmethod
    def from_dict(cls: type[T], d: Mapping[str, Any]) -> T:
        """The value :meth:`to_dict` (or an older devdraw) wrote; missing keys take the defaults,
        unknown ones raise :class:`~devdraw.ConfigError`."""
        return from_dict(cls, d)
