"""devdraw's exceptions: one base, and subclasses that also derive from the matching builtin.

Every error devdraw raises on purpose is a :class:`DevdrawError`, so ``except devdraw.DevdrawError``
catches them all, while ``except ValueError`` keeps working for code that does not know devdraw.

The classes are defined by the Rust extension (``devdraw._core``, ``crates/devdraw_py/src/errors.rs``),
which raises them itself, and re-exported here: this module is their home (their ``__module__``),
so ``pickle`` finds them here, and the binding needs nothing from the package above it.
"""

from __future__ import annotations

from devdraw._core import (
    ConfigError,
    DevdrawError,
    DivergenceError,
    FormatError,
    MissingExtraError,
    NonFiniteError,
    ShapeError,
    StageError,
    UnreachableError,
)

__all__ = [
    "DevdrawError",
    "ShapeError",
    "NonFiniteError",
    "ConfigError",
    "UnreachableError",
    "DivergenceError",
    "FormatError",
    "MissingExtraError",
    "StageError",
]
