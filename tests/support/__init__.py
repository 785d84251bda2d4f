"""What the tests share that is not a fixture: where the repository and the devdraw under test are,
and helper modules (``support.torch_reference``, ``support.viewpoint``, ``support.cdp``).

``tests/`` is on the path by ``pythonpath`` in pyproject.toml's ``[tool.pytest.ini_options]``, so a
test module imports these as ``from support import REPO_ROOT`` without touching ``sys.path``. A
module that needs an extra imports its support module after its ``pytest.importorskip``.
"""

from __future__ import annotations

from pathlib import Path

import devdraw

#: The checkout's root (README.md, results/, examples/, docs/), whatever a test module's depth.
REPO_ROOT = Path(__file__).resolve().parents[2]
if not (REPO_ROOT / "pyproject.toml").is_file():  # pragma: no cover - a moved support package
    raise RuntimeError(f"tests/support is not two levels below the repository root: {REPO_ROOT}")

#: Where the devdraw under test was imported from, for a subprocess's PYTHONPATH: the source tree
#: (with a built extension) in a development checkout, site-packages after ``pip install`` (CI,
#: whose source tree has no extension).
PACKAGE_PARENT = Path(devdraw.__file__).resolve().parents[1]

__all__ = ["PACKAGE_PARENT", "REPO_ROOT"]
