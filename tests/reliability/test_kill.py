"""Crash safety, tested by killing: each kind of long run is started in a subprocess and
SIGKILLed at random moments (20 times by default; DEVDRAW_KILLS overrides). After every kill the
file on disk is either absent, the old complete one or a new complete one; the same command then
resumes, and the run killed 20 times ends with exactly the result of an uninterrupted one. A killed
`devdraw drawing` or dataset build also takes its pool workers with it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

KILLS = int(os.environ.get("DEVDRAW_KILLS", "20"))


def _start(script: str, *args: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(script), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )


def _finish(script: str, *args: str, timeout: float = 600) -> float:
    """Runs ``script`` to its end; returns the seconds from its ``started`` line to its exit."""
    p = _start(script, *args)
    assert p.stdout is not None
    p.stdout.readline()
    t0 = time.monotonic()
    _, err = p.communicate(timeout=timeout)
    assert p.returncode == 0, err.decode()[-2000:]
    return time.monotonic() - t0


def _children(pid: int) -> list[int]:
    """The live processes whose parent is ``pid`` (from /proc)."""
    kids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and fields[0] != "Z":
                kids.append(int(d.name))
    return kids


def _gone(pids: list[int], within: float) -> bool:
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        if not any(Path(f"/proc/{p}").exists() and "Z" not in _state(p) for p in pids):
            return True
        time.sleep(0.05)
    return False


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "Z"


def _kill_repeatedly(
    script: str,
    args: tuple[str, ...],
    check: Callable[[int], None],
    *,
    spread: float,
    seed: int,
    resumable: bool,
    track_children: bool = False,
) -> int:
    """Starts ``script`` KILLS times, SIGKILLs it U(0, spread) seconds after it prints
    its first line (``started``, once its imports are done: they take long on a loaded machine;
    a run that finished before is not counted) and calls ``check(kill)`` after each. Returns the
    kills."""
    rng = np.random.default_rng(seed)
    kills = attempts = 0
    while kills < KILLS:
        attempts += 1
        assert attempts < 3 * KILLS + 10, "the runs keep finishing before they are killed"
        p = _start(script, *args)
        assert p.stdout is not None
        p.stdout.readline()  # "started", or b"" when it ended
        time.sleep(spread * rng.random())
        kids = _children(p.pid) if track_children else []
        if p.poll() is not None:
            _, err = p.communicate()
            assert p.returncode == 0, err.decode()[-2000:]
            if resumable:
                return kills  # it finished: nothing left to kill
            continue  # a run that starts over: try again
        p.send_signal(signal.SIGKILL)
        p.wait()
        p.stdout.close()
        if p.stderr:
            p.stderr.close()
        kills += 1
        if track_children:
            assert _gone(kids, within=20.0), f"workers {kids} outlived their killed parent"
        check(kills)
    return kills


# --- MTRNN training with checkpoints ---------------------------------------------------------

MTRNN_SCRIPT = """
    import sys, numpy as np
    from pathlib import Path
    from devdraw import MTRNN, MTRNNConfig
    ckpt, total = Path(sys.argv[1]), int(sys.argv[2])
    x = np.random.default_rng(0).uniform(-0.8, 0.8, (6, 120, 5))
    net = MTRNN.load(ckpt) if ckpt.exists() else MTRNN(MTRNNConfig.seq2seq(5, 40, 6), 6, seed=3, n_threads=1)
    print("started", flush=True)
    net.fit(x, n_updates=total - net.n_updates_, checkpoint=ckpt, checkpoint_every=7, progress=False)
"""


@pytest.mark.slow
def test_mtrnn_training_killed_20_times_resumes_to_the_uninterrupted_result(tmp_path: Path) -> None:
    from devdraw import MTRNN

    total = "1500"
    seconds = _finish(MTRNN_SCRIPT, str(tmp_path / "whole.npz"), total)
    whole = MTRNN.load(tmp_path / "whole.npz")
    ckpt = tmp_path / "run" / "net.npz"
    ckpt.parent.mkdir()
    seen = []

    def check(_: int) -> None:
        if ckpt.exists():  # the last complete checkpoint: loads, consistent, on a multiple of 7
            net = MTRNN.load(ckpt)
            assert net.n_updates_ % 7 == 0 or net.n_updates_ == int(total)
            assert len(net.history_) == net.n_updates_
            seen.append(net.n_updates_)

    # each life trains U(0, spread) seconds: the KILLS lives take about a quarter of the whole run
    kills = _kill_repeatedly(
        MTRNN_SCRIPT, (str(ckpt), total), check, spread=seconds / (2 * KILLS), seed=1, resumable=True
    )
    _finish(MTRNN_SCRIPT, str(ckpt), total)
    assert kills == KILLS and seen == sorted(seen) and len(set(seen)) > 1
    done = MTRNN.load(ckpt)
    assert done.n_updates_ == whole.n_updates_
    np.testing.assert_array_equal(done.history_, whole.history_)
    for k, v in whole.state_dict().items():
        np.testing.assert_array_equal(done.state_dict()[k], v)
    leftovers = [p.name for p in ckpt.parent.iterdir() if p.name != ckpt.name]
    assert leftovers == [], leftovers  # the temporaries of killed saves were cleaned on restart


# --- CAE training with checkpoints -----------------------------------------------------------

CAE_SCRIPT = """
    import sys, numpy as np
    from pathlib import Path
    from devdraw.optim import OptimizerSettings
    from devdraw.viewpoint.learning.cae import CAE, CAEConfig
    ckpt, total = Path(sys.argv[1]), int(sys.argv[2])
    rng = np.random.default_rng(0)
    x = rng.integers(0, 256, (3, 20, 24, 32, 3), dtype=np.uint8)
    cae = CAE.load(ckpt) if ckpt.exists() else CAE(CAEConfig.tiny(), seed=4, n_threads=1)
    print("started", flush=True)
    cae.fit(x, n_updates=total - cae.n_updates_, batch_size=10, window=5, optimizer=OptimizerSettings(lr=0.003),
            checkpoint=ckpt, checkpoint_every=3, progress=False)
"""


@pytest.mark.slow
def test_cae_training_killed_20_times_resumes_to_the_uninterrupted_result(tmp_path: Path) -> None:
    pytest.importorskip("torch")
    import torch
    from devdraw.viewpoint.learning.cae import CAE

    total = "400"
    seconds = _finish(CAE_SCRIPT, str(tmp_path / "whole.pt"), total)
    whole = CAE.load(tmp_path / "whole.pt")
    ckpt = tmp_path / "run" / "cae.pt"
    ckpt.parent.mkdir()

    def check(_: int) -> None:
        if ckpt.exists():
            cae = CAE.load(ckpt)
            assert cae.n_updates_ % 3 == 0 or cae.n_updates_ == int(total)
            assert len(cae.history_) == cae.n_updates_

    kills = _kill_repeatedly(
        CAE_SCRIPT, (str(ckpt), total), check, spread=seconds / (2 * KILLS), seed=2, resumable=True
    )
    _finish(CAE_SCRIPT, str(ckpt), total)
    assert kills == KILLS
    done = CAE.load(ckpt)
    np.testing.assert_array_equal(done.history_, whole.history_)
    for (k, v), w in zip(done.network.state_dict().items(), whole.network.state_dict().values(), strict=True):
        assert torch.equal(v, w), k


# --- the dataset build -----------------------------------------------------------------------

DATASET_SCRIPT = """
    import sys
    from devdraw.viewpoint.world.dataset import build_dataset
    if __name__ == "__main__":
        print("started", flush=True)
        build_dataset(
            sys.argv[1], quick=True, recordings=1, positions=[120, 240], workers=2, overwrite=True, progress=False
        )
"""


@pytest.mark.slow
def test_a_dataset_build_killed_20_times_leaves_no_partial_dataset_and_rebuilds_identically(tmp_path: Path) -> None:
    pytest.importorskip("pymunk")
    from devdraw.viewpoint.world.dataset import ViewpointDataset

    script = tmp_path / "build.py"  # spawned workers re-import __main__ from a file
    script.write_text(textwrap.dedent(DATASET_SCRIPT))
    runner = f"import runpy, sys; runpy.run_path({str(script)!r}, run_name='__main__')"
    whole_dir = tmp_path / "whole"
    seconds = _finish(runner, str(whole_dir))
    whole = ViewpointDataset.load(whole_dir)
    out = tmp_path / "run" / "data"

    def check(_: int) -> None:
        if out.exists():
            d = ViewpointDataset.load(out)  # a dataset is there only when complete
            assert len(d) == len(whole)
        hidden = [p for p in out.parent.iterdir() if p.name.startswith(".")]
        assert len(hidden) <= 2, hidden  # at most the killed build's own folders (new, old), removed by the next

    kills = _kill_repeatedly(runner, (str(out),), check, spread=seconds, seed=3, resumable=False, track_children=True)
    _finish(runner, str(out))
    assert kills == KILLS
    done = ViewpointDataset.load(out)
    assert [p.name for p in out.parent.iterdir()] == ["data"]
    np.testing.assert_array_equal(done.images, whole.images)
    np.testing.assert_array_equal(done.joint_angles, whole.joint_angles)


# --- devdraw drawing -------------------------------------------------------------------------

DRAWING_SCRIPT = """
    import sys
    from devdraw.cli import main
    print("started", flush=True)
    sys.exit(main([
        "drawing", "--quick", "--seeds", "1", "--processes", "2", "--no-progress", "--no-figures",
        "--out", sys.argv[1],
    ]))
"""


@pytest.mark.slow
def test_devdraw_drawing_killed_20_times_leaves_its_old_folder_or_a_complete_one_and_no_workers(tmp_path: Path) -> None:
    out = tmp_path / "run"
    seconds = _finish(DRAWING_SCRIPT, str(tmp_path / "whole"))
    whole = json.loads((tmp_path / "whole" / "results.json").read_text())

    def check(_: int) -> None:
        if (out / "results.json").exists():  # written last: the run it describes is complete
            got = json.loads((out / "results.json").read_text())
            assert got["table2"] == whole["table2"]
            assert all((out / name).exists() for name in got["files"])

    kills = _kill_repeatedly(
        DRAWING_SCRIPT, (str(out),), check, spread=seconds, seed=4, resumable=False, track_children=True
    )
    _finish(DRAWING_SCRIPT, str(out))
    assert kills == KILLS
    got = json.loads((out / "results.json").read_text())

    def untimed(runs: list[dict]) -> list[dict]:
        return [{k: v for k, v in r.items() if k != "timings_s"} for r in runs]

    assert got["table2"] == whole["table2"] and untimed(got["runs"]) == untimed(whole["runs"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run", "whole"]

    def tree(root: Path) -> list[str]:
        return sorted(str(p.relative_to(root)) for p in root.rglob("*"))

    assert tree(out) == tree(tmp_path / "whole")  # no temporary of a killed worker left, at any depth
