"""docs/trained-networks.md's snippet that loads a committed paper-2 network runs and prints what
the page shows (the decisions the committed run recorded in its imitation.csv)."""

from __future__ import annotations

import contextlib
import csv
import io
import os
import re

import pytest
from support import REPO_ROOT as ROOT

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")

PAGE = "docs/trained-networks.md"


def _blocks() -> tuple[str, str]:
    section = (ROOT / PAGE).read_text(encoding="utf-8")
    code = re.search(r"```python\n(.*?)```", section, re.DOTALL)
    shown = re.search(r"```text\n(.*?)```", section, re.DOTALL)
    assert code and shown, f"{PAGE} lost its code or its output"
    return code.group(1), shown.group(1)


def test_the_pages_snippet_reproduces_the_committed_decisions():
    code, shown = _blocks()
    out, here = io.StringIO(), os.getcwd()
    os.chdir(ROOT)  # the snippet reads results/ from a clone's root
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, PAGE, "exec"), {"__name__": "__main__"})
    finally:
        os.chdir(here)
    assert out.getvalue() == shown
    with open(ROOT / "results/paper2/full-varied/seed0/imitation.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["object"] == "chick" and r["action"] == "move-side"]
    recorded = [r["decided_action"] for r in rows if float(r["position"]) == 150.0 and r["dataset"] == "main"]
    assert str(recorded) + "\n" == shown
