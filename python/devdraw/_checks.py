"""Checks of user input shared by devdraw's Python boundary: arrays of real numbers, integers in a
range, sizes that would not fit in memory, and a staged object's step called before the one it needs.

Each raises a :class:`~devdraw.DevdrawError` with a one-line message saying what was expected,
before anything large is allocated or handed to the Rust core.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import numpy.typing as npt

from devdraw.errors import ConfigError, DevdrawError, ShapeError, StageError

__all__ = ["real_array", "integer", "number", "memory_bytes", "check_memory", "need_stage"]

_REAL_KINDS = "iuf"  # signed and unsigned integers, floats of any width


def real_array(
    x: npt.ArrayLike,
    name: str,
    *,
    dtype: npt.DTypeLike | None = np.float64,
    allow_bool: bool = True,
    error: type[DevdrawError] = ShapeError,
) -> np.ndarray:
    """``x`` as an array of ``dtype`` (None: its own; no copy where it already is one), accepting integers, floats
    (float16 … longdouble), bools (with ``allow_bool``) and object arrays of numbers; ``error``
    (a :class:`ShapeError` by default) for strings, complex numbers, dates, other objects and
    ragged nested lists."""
    try:
        a = np.asarray(x)
    except (ValueError, TypeError):  # ragged nested sequences
        raise error(f"{name} must be a rectangular array of numbers") from None
    kinds = _REAL_KINDS + ("b" if allow_bool else "")
    if a.dtype.kind == "O":
        target = np.dtype(np.float64 if dtype is None else dtype)
        check_memory(f"{name} ({a.size} values)", a.size * target.itemsize)
        try:
            return a.astype(target)
        except (TypeError, ValueError):
            raise error(f"{name} must hold real numbers, got objects that are not") from None
    if a.dtype.kind not in kinds:
        raise error(f"{name} must hold real numbers, got dtype {a.dtype}")
    if dtype is None or a.dtype == dtype:
        return a
    check_memory(f"{name} ({a.size} values)", a.size * np.dtype(dtype).itemsize)  # the converted copy
    return a.astype(dtype)


def integer(x: Any, name: str, *, low: int = 0, high: int | None = None) -> int:
    """``x`` as an int, checked to be an integer (not a bool, not a float) in [low, high];
    a :class:`ConfigError` otherwise."""
    ok = not isinstance(x, (bool, np.bool_)) and isinstance(x, (int, np.integer))
    if not ok or x < low or (high is not None and x > high):
        bound = f"≥ {low}" if high is None else f"from {low} to {high}"
        raise ConfigError(f"{name} must be an integer {bound}, got {x!r}")
    return int(x)


def number(x: Any, name: str) -> float:
    """``x`` as a float; a :class:`ConfigError` when it is not a real number (a string, None…)."""
    if isinstance(x, (str, bytes)):
        raise ConfigError(f"{name} must be a number, got {x!r}")
    try:
        return float(x)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number, got {x!r}") from None


def memory_bytes() -> int:
    """This machine's physical memory (0 where the OS does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 0


def check_memory(what: str, n_bytes: int) -> None:
    """A :class:`ConfigError` when ``what`` needs more bytes than the machine has, before anything is allocated."""
    total = memory_bytes()
    if total and n_bytes > total:
        raise ConfigError(
            f"{what} needs about {n_bytes / 2**30:.3g} GiB, more than this machine's {total / 2**30:.3g} GiB of memory"
        )


def need_stage(done: bool, owner: str, call: str, *, alternative: str | None = None) -> None:
    """A :class:`StageError` unless ``done``: a step of the staged object ``owner`` (its class's
    name) needs ``call`` made first (or ``alternative``, e.g. ``run()``, which makes it too)."""
    if not done:
        raise StageError(f"{owner}: call {call} first" + (f" (or {alternative})" if alternative else ""))
