"""devdraw's exceptions: one base, and subclasses that also derive from the matching builtin.

Every error devdraw raises on purpose is a :class:`DevdrawError`, so ``except devdraw.DevdrawError``
catches them all, while ``except ValueError`` keeps working for code that does not know devdraw.
The Rust extension raises these same classes (it looks them up here by name).
"""

from __future__ import annotations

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


class DevdrawError(Exception):
    """Base class of every error devdraw raises on purpose."""


class ShapeError(DevdrawError, ValueError):
    """An array has the wrong number of dimensions, the wrong sizes, or is empty."""


class NonFiniteError(DevdrawError, ValueError):
    """An input holds NaN or infinity."""


class ConfigError(DevdrawError, ValueError):
    """A setting is out of range (e.g. a time constant below 1) or an option is unknown."""


class UnreachableError(DevdrawError, ValueError):
    """A target lies outside what the arm can reach within its joint limits."""


class DivergenceError(DevdrawError, FloatingPointError):
    """Training or recognition produced NaN or infinity and was stopped."""


class FormatError(DevdrawError, ValueError):
    """A saved file is not a devdraw file, or has a format version this devdraw cannot read."""


class StageError(DevdrawError, RuntimeError):
    """A staged object's step was called before the step it needs (the message names the call to
    make first)."""


class MissingExtraError(DevdrawError, ImportError):
    """A command or function needs an optional dependency that is not installed (the message names
    the extra to install, e.g. ``pip install 'devdraw[viewpoint]'``)."""
