"""README's snippet that loads a committed paper-2 network runs and prints what README shows (the
decisions the committed run recorded in its imitation.csv)."""

from __future__ import annotations

import contextlib
import csv
import io
import os
import re

import pytest
from support import REPO_ROOT as ROOT

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")

SECTION = "### Paper 2's trained networks"


def _blocks() -> tuple[str, str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index(SECTION) :]
    code = re.search(r"```python\n(.*?)```", section, re.DOTALL)
    shown = re.search(r"```text\n(.*?)```", section, re.DOTALL)
    assert code and shown, "README's section lost its code or its output"
    return code.group(1), shown.group(1)


def test_the_readme_snippet_reproduces_the_committed_decisions():
    code, shown = _blocks()
    out, here = io.StringIO(), os.getcwd()
    os.chdir(ROOT)  # the snippet reads results/ from a clone's root
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, "README.md", "exec"), {"__name__": "__main__"})
    finally:
        os.chdir(here)
    assert out.getvalue() == shown
    with open(ROOT / "results/paper2/full-varied/seed0/imitation.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["object"] == "chick" and r["action"] == "move-side"]
    recorded = [r["decided_action"] for r in rows if float(r["position"]) == 150.0 and r["dataset"] == "main"]
    assert str(recorded) + "\n" == shown
