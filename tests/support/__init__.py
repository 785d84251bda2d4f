"""What the tests share that is not a fixture: where the repository and the devdraw under test are,
and helper modules (``support.torch_reference``, ``support.viewpoint``, ``support.cdp``).

``tests/`` is on the path by ``pythonpath`` in pyproject.toml's ``[tool.pytest.ini_options]``, so a
test module imports these as ``from support import REPO_ROOT`` without touching ``sys.path``. A
module that needs an extra imports its support module after its ``pytest.importorskip``.
"""

from __future__ import annotations

import hashlib
import pickle
from pathlib import Path
from typing import Any

import devdraw
import numpy as np

#: The checkout's root (README.md, results/, examples/, docs/), whatever a test module's depth.
REPO_ROOT = Path(__file__).resolve().parents[2]
if not (REPO_ROOT / "pyproject.toml").is_file():  # pragma: no cover - a moved support package
    raise RuntimeError(f"tests/support is not two levels below the repository root: {REPO_ROOT}")

#: Where the devdraw under test was imported from, for a subprocess's PYTHONPATH: the source tree
#: (with a built extension) in a development checkout, site-packages after ``pip install`` (CI,
#: whose source tree has no extension).
PACKAGE_PARENT = Path(devdraw.__file__).resolve().parents[1]


def fingerprint(obj: Any) -> str:
    """A sha256 of everything ``obj`` holds, followed through its attributes, mappings and
    sequences: numpy arrays by their bytes, an :class:`~devdraw.MTRNN` by its parameters and
    history. A module-scoped fixture compares it before and after each test that uses it, so that
    no test can change what the module's later tests read."""
    h = hashlib.sha256()

    def walk(o: Any, depth: int = 0) -> None:
        if depth > 12:
            return
        if isinstance(o, devdraw.MTRNN):
            walk(o.state_dict(), depth + 1)
            walk(np.asarray(o.history_), depth + 1)
        elif isinstance(o, np.ndarray):
            h.update(str((o.dtype, o.shape)).encode())
            h.update(np.ascontiguousarray(o).tobytes())
        elif isinstance(o, dict):
            for k in sorted(o, key=repr):
                h.update(repr(k).encode())
                walk(o[k], depth + 1)
        elif isinstance(o, (list, tuple)):
            h.update(f"{type(o).__name__}{len(o)}".encode())
            for v in o:
                walk(v, depth + 1)
        elif hasattr(o, "__dict__") and not isinstance(o, type):
            h.update(type(o).__name__.encode())
            walk(vars(o), depth + 1)
        else:
            try:
                h.update(pickle.dumps(o))
            except Exception:  # an object with nothing to compare (a Rust handle, a lock)
                h.update(type(o).__name__.encode())

    walk(obj)
    return h.hexdigest()


__all__ = ["PACKAGE_PARENT", "REPO_ROOT", "fingerprint"]
