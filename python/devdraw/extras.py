"""Optional parts of the install: paper 2's world and CAE need ``pip install 'devdraw[viewpoint]'``,
sweeps on Ray ``pip install 'devdraw[ray]'``.

Paper 1 (``devdraw drawing``) runs on numpy and the Rust core alone; pymunk (the world's contact
physics) and torch (the CAE) come with the ``viewpoint`` extra. :func:`require` turns a missing one
into a one-line :class:`MissingExtraError` naming the extra to install.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from devdraw.errors import MissingExtraError

__all__ = ["EXTRAS", "require"]

EXTRAS: dict[str, str] = {"torch": "viewpoint", "pymunk": "viewpoint", "rerun": "core", "ray": "ray"}
"""The extra that brings each optional module."""


def require(module: str, *, purpose: str) -> ModuleType:
    """Imports ``module``; if it is not installed, raises :class:`MissingExtraError` saying that
    ``purpose`` needs it and which extra brings it."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as e:
        if e.name != module.split(".")[0]:
            raise
        extra = EXTRAS.get(module.split(".")[0], "viewpoint")
        hint = "pip install devdraw" if extra == "core" else f"pip install 'devdraw[{extra}]'"
        raise MissingExtraError(f"{purpose} needs {module}, which is not installed: {hint}") from None
