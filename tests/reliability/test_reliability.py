"""Promises of docs/reliability.md that no other file tests: a failed load changes nothing, files
get the user's umask, a killed writer's temporaries are removed on the next start (a live one's
are kept), and one height serves every pen point."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import devdraw
import numpy as np
import pytest
from devdraw import MTRNN, MTRNNConfig
from devdraw.io import remove_stale_temporaries, temporary_dir, write_text


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


@pytest.mark.parametrize("preset", ["drawing", "seq2seq"])
def test_a_failed_load_state_dict_leaves_the_network_as_it_was(preset: str) -> None:
    make = MTRNNConfig.drawing if preset == "drawing" else MTRNNConfig.seq2seq
    net = MTRNN(make(3, 8, 2), 4, seed=0)
    x = np.random.default_rng(0).uniform(0.1, 0.9, (4, 20, 3))
    net.fit(x, n_updates=5, progress=False)
    before, updates, history = net.state_dict(), net.n_updates_, net.history_.copy()
    other = MTRNN(make(3, 8, 2), 6, seed=1).state_dict()  # another table of initial states: 6 rows
    names = list(other)
    for broken, message in (
        # the last key has a wrong shape
        ({**other, names[-1]: np.zeros((1, 1))}, rf"{names[-1]} must have shape .*, got \(1, 1\)"),
        # the first holds NaN
        ({**other, names[0]: np.full_like(other[names[0]], np.nan)}, f"{names[0]} holds NaN"),
        # row counts that disagree
        ({**other, "u0_slow": other["u0_slow"][:5]}, r"u0_slow must have shape \(6, 2\), got \(5, 2\)"),
    ):
        with pytest.raises(devdraw.DevdrawError, match=message):
            net.load_state_dict(broken)
        for k, v in net.state_dict().items():
            np.testing.assert_array_equal(v, before[k])
        assert net.n_updates_ == updates and net.n_sequences == 4
        np.testing.assert_array_equal(net.history_, history)
    net.fit(x, n_updates=1, progress=False)  # the optimiser state survived: training goes on
    assert net.n_updates_ == updates + 1


def test_a_load_the_core_refuses_part_way_is_undone(monkeypatch: pytest.MonkeyPatch) -> None:
    # the core refuses the third block written (as it would a non-zero unconnected weight): the
    # two written before it are put back
    net = MTRNN(MTRNNConfig.drawing(3, 8, 2), 4, seed=0)
    before = net.state_dict()
    real, calls = net._set, [0]

    def refuse_the_third(name: str, v: np.ndarray) -> None:
        calls[0] += 1
        if calls[0] == 3:
            raise devdraw.ConfigError(f"{name}: refused")
        real(name, v)

    monkeypatch.setattr(net, "_set", refuse_the_third)
    with pytest.raises(devdraw.ConfigError, match="refused"):
        net.load_state_dict({k: v + 0.5 for k, v in before.items()})
    monkeypatch.undo()
    for k, v in net.state_dict().items():
        np.testing.assert_array_equal(v, before[k])


def test_a_float64_value_beyond_float32s_range_is_refused_before_anything_changes() -> None:
    net = MTRNN(MTRNNConfig.seq2seq(3, 8, 2), 4, seed=0, dtype="float32")
    before = net.state_dict()
    for name in (next(iter(before)), "u0_slow"):
        big = {**{k: v.astype(np.float64) for k, v in before.items()}, name: np.full(before[name].shape, 1e39)}
        with pytest.raises(devdraw.NonFiniteError, match=r"values beyond ±3\.4e\+38 would be infinite in this float32"):
            net.load_state_dict(big)
        for k, v in net.state_dict().items():
            np.testing.assert_array_equal(v, before[k])


def test_files_and_folders_get_the_users_umask(tmp_path: Path) -> None:
    script = (  # the umask is set after the import: it is read at each write
        "import os, sys; from devdraw.io import write_text, temporary_dir; os.umask(0o027); "
        "write_text(sys.argv[1] + '/a.txt', 'x'); "
        "print(oct(os.stat(temporary_dir(sys.argv[1] + '/d')).st_mode & 0o777))"
    )
    out = subprocess.run([sys.executable, "-c", script, str(tmp_path)], capture_output=True, text=True, check=True)
    assert oct((tmp_path / "a.txt").stat().st_mode & 0o777) == "0o640"
    assert out.stdout.strip() == "0o750"


def test_a_dead_writers_temporaries_go_and_a_live_writers_stay(tmp_path: Path) -> None:
    dead, live = _dead_pid(), os.getpid()
    write_text(tmp_path / "kept.json", "{}")
    stale = [tmp_path / f".net.npz.devdraw-{dead}-abc123.tmp", tmp_path / f".data.devdraw-tmp-{dead}-k2j4h5"]
    mine = [tmp_path / f".net.npz.devdraw-{live}-xyz789.tmp", temporary_dir(tmp_path / "data")]
    others = [tmp_path / ".notes.20240512123456.v2.tmp", tmp_path / f".vim.{dead}.swp.tmp"]  # not devdraw's
    stale[0].write_bytes(b"half a file")
    stale[1].mkdir()
    (stale[1] / "images.npy").write_bytes(b"x" * 100)
    mine[0].write_bytes(b"being written")
    for p in others:
        p.write_bytes(b"someone else's")
    removed = remove_stale_temporaries(tmp_path)
    assert sorted(removed) == sorted(stale)
    assert all(p.exists() for p in mine + others) and (tmp_path / "kept.json").exists()
    assert not any(p.exists() for p in stale)


def test_a_folder_moved_aside_by_a_killed_replace_is_put_back(tmp_path: Path) -> None:
    # replace_dir moves the old folder into .NAME.devdraw-old-PID-*/NAME, then renames the new one
    # in: a kill between the two leaves no NAME, and the next start must restore the old one
    aside = tmp_path / f".data.devdraw-old-{_dead_pid()}-a1b2c3" / "data"
    aside.mkdir(parents=True)
    (aside / "manifest.json").write_text("{}")
    remove_stale_temporaries(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data"]
    assert (tmp_path / "data" / "manifest.json").read_text() == "{}"


def test_a_rewrite_keeps_the_files_own_mode(tmp_path: Path) -> None:
    write_text(tmp_path / "secret.json", "{}")
    (tmp_path / "secret.json").chmod(0o600)
    write_text(tmp_path / "secret.json", '{"a": 1}')
    assert (tmp_path / "secret.json").stat().st_mode & 0o777 == 0o600


def test_the_next_checkpointed_fit_removes_a_killed_saves_temporary(tmp_path: Path) -> None:
    ckpt = tmp_path / "net.npz"
    leftover = tmp_path / f".net.npz.devdraw-{_dead_pid()}-q1w2e3.tmp"
    leftover.write_bytes(b"half a checkpoint")
    net = MTRNN(MTRNNConfig.seq2seq(2, 6, 2), 2, seed=0)
    net.fit(np.zeros((2, 10, 2)), n_updates=2, checkpoint=ckpt, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["net.npz"]


def test_one_height_serves_every_pen_point() -> None:
    tablet = devdraw.PenTablet.default()
    pens = np.array([[0.0, 0.0], [0.01, -0.02]])  # metres, in the tablet frame (centred)
    for height in (0.0, 0.002, np.float32(0.001)):
        reading, near = tablet.read(pens, height=height)
        each, near_each = tablet.read(pens, height=np.full(2, float(height)))
        np.testing.assert_array_equal(reading, each)
        np.testing.assert_array_equal(near, near_each)
    reading, near = tablet.read(pens[0], height=0.0)
    assert reading.shape == (2,) and bool(near)
    with pytest.raises(devdraw.ShapeError, match="height"):
        tablet.read(pens, height=np.zeros(3))
