"""Fixtures every folder of the suite may use.

tests/ mirrors the package: ``core/`` (the top-level modules: the MTRNN, arm, optimiser, seeds,
statistics, io, analysis, errors, torch, formats, environments, the bindings' fuzzing), ``cli/``,
``viz/``, ``drawing/`` (paper 1), ``viewpoint/world/`` and ``viewpoint/learning/`` (paper 2),
``sweep/`` and ``reliability/`` (killing, interrupts, bad inputs, the promises of
docs/reliability.md). Helpers that are not fixtures live in the ``support`` package
(``tests/support/``, on the path by pyproject.toml's ``pythonpath``).

Test modules keep names unique across folders: pytest imports each by its base name, its folder
first on ``sys.path`` (``--import-mode=prepend``, the default), and refuses two of one name.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import pytest
from support import fingerprint

T = TypeVar("T")


@pytest.fixture
def copy_of(tmp_path: Path) -> Callable[[Path], Path]:
    """``copy_of(folder)``: a copy of ``folder`` (a run or a sweep built once by a module-scoped
    fixture) in this test's ``tmp_path``, for a test to resume, redo or rewrite without changing
    what the module's other tests read. Modification times are kept (``shutil.copy2``), so a
    stage that compares them sees the copy as the original."""

    def copy(folder: Path) -> Path:
        dest = tmp_path / f"copy-of-{folder.name}"
        shutil.copytree(folder, dest, symlinks=True)
        return dest

    return copy


@pytest.fixture
def unchanged(request: pytest.FixtureRequest) -> Callable[[Any], Any]:
    """``unchanged(value)``: ``value`` (what a module-scoped fixture built once), checked after
    the test to hold exactly what it held before (:func:`support.fingerprint`), so that no test
    changes what the module's later tests read; a test that does fails in its teardown."""

    def guard(value: T) -> T:
        before = fingerprint(value)

        def check() -> None:
            assert fingerprint(value) == before, f"{request.node.name} changed a module-scoped fixture"

        request.addfinalizer(check)
        return value

    return guard
