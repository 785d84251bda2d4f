"""Paper 2's world without its extra: pymunk missing gives one line naming the extra, and the CLI
still starts. Each case runs in a fresh interpreter in which ``import pymunk`` fails."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from support import PACKAGE_PARENT, REPO_ROOT

HINT = "pip install 'devdraw[viewpoint]'"


def _run(code: str, *, block_pymunk: bool = True) -> subprocess.CompletedProcess[str]:
    """Run ``code`` in a new interpreter; with ``block_pymunk``, as if pymunk were not installed."""
    prelude = "sys.modules['pymunk'] = None  # import pymunk now raises ModuleNotFoundError\n" if block_pymunk else ""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(PACKAGE_PARENT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run(
        [sys.executable, "-c", "import sys\n" + prelude + code], capture_output=True, text=True, env=env, timeout=120
    )


def test_missing_pymunk_is_one_line_naming_the_extra() -> None:
    r = _run(
        """
import json
from devdraw.errors import MissingExtraError
import devdraw.viewpoint  # the package itself loads nothing
out = {}
for name, stmt in (("from viewpoint", "from devdraw.viewpoint import simulate_cycle"),
                   ("physics", "import devdraw.viewpoint.world.physics"),
                   ("dataset", "from devdraw.viewpoint.world.dataset import build_dataset")):
    try:
        exec(stmt)
        out[name] = None
    except MissingExtraError as e:
        out[name] = str(e)
from devdraw.viewpoint.world import robot, scene, tasks, render  # the pure-numpy parts need no pymunk
print(json.dumps(out))
"""
    )
    assert r.returncode == 0, r.stderr
    messages = json.loads(r.stdout)
    for name, message in messages.items():
        assert message is not None, f"{name}: no MissingExtraError"
        assert "\n" not in message and "pymunk" in message and HINT in message, message


def test_a_run_config_decodes_without_pymunk_or_torch() -> None:
    """A run folder's config.json is plain data: devdraw claims compares runs by their decoded
    configs with neither extra installed."""
    r = _run(
        f"""
sys.modules['torch'] = None
from devdraw.io import read_json
from devdraw.viewpoint.learning.config import ViewpointConfig
cfg = ViewpointConfig.from_dict(read_json({str(REPO_ROOT / "results/paper2/full-varied/seed1/config.json")!r}))
loaded = sys.modules.get("pymunk") is not None
print(cfg.cycle.demonstrator is not None, cfg.mtrnn.optimizer.lr, loaded)
"""
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["True", "0.002", "False"]


def test_cli_starts_and_the_world_commands_fail_in_one_line() -> None:
    r = _run(
        """
from devdraw.cli import build_parser, main
build_parser().parse_args(["world", "--quick"])  # the parser builds and parses without pymunk
sys.exit(main(["world", "--quick"]))
"""
    )
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert lines[0].startswith("devdraw world: error:") and HINT in lines[0]


def test_help_loads_neither_pymunk_nor_the_simulation() -> None:
    r = _run(
        """
import io, contextlib
from devdraw.cli import build_parser
with contextlib.redirect_stdout(io.StringIO()) as out:
    try:
        build_parser().parse_args(["dataset", "--help"])
    except SystemExit as e:
        assert e.code == 0
assert "--workers" in out.getvalue()
import devdraw.viewpoint
print(sorted(m for m in sys.modules if m == "pymunk" or m.startswith("devdraw.viewpoint.world.")))
""",
        block_pymunk=False,
    )
    assert r.returncode == 0, r.stderr
    loaded = r.stdout.strip()
    assert "pymunk" not in loaded and "physics" not in loaded and "dataset" not in loaded, loaded


@pytest.mark.parametrize("name", ["simulate_cycle", "OBJECTS", "ViewpointDataset"])
def test_the_package_names_resolve_lazily(name: str) -> None:
    import importlib.util

    import devdraw.viewpoint as vp
    from devdraw.errors import MissingExtraError

    assert name in vp.__all__ and name in dir(vp)
    if name != "OBJECTS" and importlib.util.find_spec("pymunk") is None:  # a core-only install
        with pytest.raises(
            MissingExtraError, match=r"needs pymunk, which is not installed: pip install 'devdraw\[viewpoint\]'"
        ):
            getattr(vp, name)
        return
    value = getattr(vp, name)
    assert getattr(sys.modules[vp._HOMES[name]], name) is value
    with pytest.raises(AttributeError, match="module 'devdraw.viewpoint' has no attribute 'not_a_name'"):
        vp.not_a_name  # noqa: B018
