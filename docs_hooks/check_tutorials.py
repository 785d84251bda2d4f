"""Runs the Python blocks of tutorial pages and checks what they print.

Each page is one session: its ```python blocks run in order in one namespace, in a temporary
working directory. A ```text block right after a Python block is what that block prints; the
check fails where the printed text differs (a decimal number by more than 5 %, an integer at
all) or a block raises. Usage, from the repository root:

    python docs_hooks/check_tutorials.py docs/tutorials/*.md
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import sys
import tempfile
import time
import traceback

_BLOCK = re.compile(r"^```(?P<lang>[a-z]*)\n(?P<body>.*?)^```\n", re.DOTALL | re.MULTILINE)


_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
RTOL = 0.05
"""How far a printed number may differ from the page's: the MTRNN's kernels are chosen by the CPU
at run time (AVX2, AVX-512, AMX), so losses after many updates agree to a few digits, not to
the last one printed. Integers and everything else must match exactly."""


def same_text(got: str, expected: str) -> bool:
    """``got`` is ``expected`` with every number within :data:`RTOL` (relative) of the page's."""
    if _NUMBER.sub("#", got) != _NUMBER.sub("#", expected):
        return False
    for a, b in zip(_NUMBER.findall(got), _NUMBER.findall(expected), strict=True):
        if a.lstrip("+-").isdigit() and b.lstrip("+-").isdigit():
            if int(a) != int(b):  # counts and shapes: exactly
                return False
            continue
        x, y = float(a), float(b)
        if abs(x - y) > RTOL * max(abs(x), abs(y)) and abs(x - y) > 1e-12:
            return False
    return True


def check(path: str) -> bool:
    with open(path, encoding="utf-8") as f:
        blocks = [(m.group("lang"), m.group("body")) for m in _BLOCK.finditer(f.read())]
    namespace: dict[str, object] = {"__name__": "__main__"}
    ok, start, here = True, time.perf_counter(), os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            for i, (lang, body) in enumerate(blocks):
                if lang != "python":
                    continue
                out = io.StringIO()
                try:
                    with contextlib.redirect_stdout(out):
                        exec(compile(body, f"{path}[block {i}]", "exec"), namespace)
                except Exception:
                    print(f"{path}: block {i} raised:\n{traceback.format_exc()}")
                    return False
                nxt = blocks[i + 1] if i + 1 < len(blocks) else None
                expected = nxt[1] if nxt is not None and nxt[0] == "text" else ""
                if not same_text(out.getvalue(), expected):
                    print(f"{path}: block {i} printed\n{out.getvalue()}but the page shows\n{expected}")
                    ok = False
        finally:
            os.chdir(here)
    print(f"{path}: {'ok' if ok else 'FAILED'} ({time.perf_counter() - start:.1f} s)")
    return ok


if __name__ == "__main__":
    results = [check(p) for p in sys.argv[1:]]
    sys.exit(0 if results and all(results) else 1)
