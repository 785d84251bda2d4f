"""devdraw.io: atomic writes, JSON of numpy values, CSV cells, versioned npz files."""

from __future__ import annotations

import io
import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest
from devdraw.errors import FormatError
from devdraw.io import (
    atomic_write,
    jsonable,
    link_or_copy,
    load_versioned_npz,
    read_json,
    save_npz,
    save_versioned_npz,
    write_bytes,
    write_csv,
    write_json,
    write_text,
)


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


# --- atomic writes --------------------------------------------------------------------------------


def test_an_exception_while_writing_keeps_the_old_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    write_text(target, "old")

    def half_then_fail(f: io.TextIOBase) -> None:
        f.write("new, but only half")
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError, match="disk on fire"):
        atomic_write(target, half_then_fail)
    assert target.read_text() == "old"
    assert _leftovers(tmp_path) == [] and sorted(os.listdir(tmp_path)) == ["a.txt"]


def test_an_interrupt_is_cleaned_up_too_and_a_new_file_is_not_created(tmp_path: Path) -> None:
    def interrupted(f: io.BufferedIOBase) -> None:
        f.write(b"x")
        raise KeyboardInterrupt("Ctrl-C while writing")

    with pytest.raises(KeyboardInterrupt, match="Ctrl-C while writing"):
        atomic_write(tmp_path / "b.bin", interrupted, binary=True)
    assert os.listdir(tmp_path) == []


def test_writes_replace_the_content_and_create_parent_folders(tmp_path: Path) -> None:
    target = tmp_path / "deep" / "er" / "c.bin"
    assert write_bytes(target, b"\x00\x01") == target
    write_bytes(target, b"\x02")
    assert target.read_bytes() == b"\x02" and _leftovers(target.parent) == []
    write_text(tmp_path / "u.txt", "é\n")
    assert (tmp_path / "u.txt").read_bytes() == "é\n".encode()


# --- JSON -----------------------------------------------------------------------------------------


def test_jsonable_turns_numpy_values_into_plain_json() -> None:
    got = jsonable(
        {
            1: np.float32(0.5),
            "i": np.int64(7),
            "b": np.bool_(True),
            "a": np.arange(3, dtype=np.int16),
            "m": np.array([[1.5, np.nan], [np.inf, -np.inf]]),
            "t": (np.float64(2.0), math.nan, "s", None),
        }
    )
    assert got == {
        "1": 0.5,
        "i": 7,
        "b": True,
        "a": [0, 1, 2],
        "m": [[1.5, None], [None, None]],
        "t": [2.0, None, "s", None],
    }
    assert type(got["i"]) is int and type(got["b"]) is bool and type(got["a"][0]) is int
    json.dumps(got, allow_nan=False)  # strictly valid JSON


def test_json_round_trip_and_bad_json(tmp_path: Path) -> None:
    obj = {"x": np.array([1.0, 2.5]), "n": np.int32(-3), "bad": np.float64("nan")}
    write_json(tmp_path / "o.json", obj)
    assert read_json(tmp_path / "o.json") == {"x": [1.0, 2.5], "n": -3, "bad": None}
    (tmp_path / "broken.json").write_text('{"x": [1, 2')
    with pytest.raises(FormatError, match=r"broken\.json is not a readable JSON file: "):
        read_json(tmp_path / "broken.json")
    (tmp_path / "latin.json").write_bytes(b'"\xff"')
    with pytest.raises(FormatError, match=r"latin\.json is not a readable JSON file: "):
        read_json(tmp_path / "latin.json")


def test_csv_cells_have_six_significant_digits_and_empty_non_finite(tmp_path: Path) -> None:
    write_csv(
        tmp_path / "r.csv", [{"a": 1.23456789, "b": "x", "c": np.nan}, {"a": np.float32(2.0), "b": 3, "c": math.inf}]
    )
    assert (tmp_path / "r.csv").read_text().splitlines() == ["a,b,c", "1.23457,x,", "2,3,"]
    write_csv(tmp_path / "empty.csv", [])
    assert (tmp_path / "empty.csv").read_text() == ""
    # rows written before a column existed: the header holds every row's keys, missing cells empty
    write_csv(tmp_path / "mixed.csv", [{"a": 1, "b": 2}, {"a": 3, "c": 4}])
    assert (tmp_path / "mixed.csv").read_text().splitlines() == ["a,b,c", "1,2,", "3,,4"]


def test_plain_npz_is_atomic(tmp_path: Path) -> None:
    save_npz(tmp_path / "p.npz", {"a": np.arange(4.0)}, compressed=True)
    with np.load(tmp_path / "p.npz") as f:
        np.testing.assert_array_equal(f["a"], np.arange(4.0))
    assert _leftovers(tmp_path) == []


# --- versioned npz --------------------------------------------------------------------------------

ARRAYS = {"w": np.arange(6.0).reshape(2, 3), "k": np.array([1, 2], dtype=np.int8)}


def _check(data: dict[str, np.ndarray], meta: dict) -> None:
    assert sorted(data) == ["k", "w"]
    for k, v in ARRAYS.items():
        assert data[k].dtype == v.dtype
        np.testing.assert_array_equal(data[k], v)
    assert meta == {"format": "devdraw.test", "version": 3, "note": "hi", "x": 0.5}


def test_versioned_npz_round_trips_through_a_path_and_a_file_object(tmp_path: Path) -> None:
    meta = {"note": "hi", "x": np.float64(0.5)}
    save_versioned_npz(tmp_path / "v.npz", ARRAYS, format="devdraw.test", version=3, meta=meta)
    _check(*load_versioned_npz(tmp_path / "v.npz", format="devdraw.test", version=3))
    buf = io.BytesIO()
    save_versioned_npz(buf, ARRAYS, format="devdraw.test", version=3, meta=meta)
    assert buf.getvalue() == (tmp_path / "v.npz").read_bytes()
    buf.seek(0)
    _check(*load_versioned_npz(buf, format="devdraw.test", version=3))
    with open(tmp_path / "v.npz", "rb") as f:
        _check(*load_versioned_npz(f, format="devdraw.test", version=3))
    with pytest.raises(ValueError, match="'meta' is reserved for the file's metadata"):
        save_versioned_npz(buf, {"meta": np.zeros(1)}, format="devdraw.test", version=3)


def _bad_files(tmp_path: Path) -> dict[str, Path]:
    save_versioned_npz(tmp_path / "good.npz", ARRAYS, format="devdraw.test", version=3)
    good = (tmp_path / "good.npz").read_bytes()
    corrupt = bytearray(good)
    corrupt[len(good) // 3 : len(good) // 3 + 40] = b"\xff" * 40
    files = {
        "empty": b"",
        "junk": b"not a zip file at all",
        "truncated": good[: len(good) // 2],
        "corrupt": bytes(corrupt),
    }
    out = {}
    for name, content in files.items():
        out[name] = tmp_path / f"{name}.npz"
        out[name].write_bytes(content)
    out["foreign"] = tmp_path / "foreign.npz"
    np.savez(out["foreign"], w=np.zeros(2))
    out["pickled"] = tmp_path / "pickled.npy"
    np.save(out["pickled"], np.array([{"a": 1}], dtype=object), allow_pickle=True)
    out["no_json"] = tmp_path / "no_json.npz"
    np.savez(out["no_json"], meta=np.array("{not json"))
    out["other_format"] = tmp_path / "other_format.npz"
    save_versioned_npz(out["other_format"], ARRAYS, format="devdraw.other", version=3)
    out["other_version"] = tmp_path / "other_version.npz"
    save_versioned_npz(out["other_version"], ARRAYS, format="devdraw.test", version=4)
    out["missing"] = tmp_path / "missing.npz"
    return out


@pytest.mark.parametrize(
    "name",
    [
        "empty",
        "junk",
        "truncated",
        "corrupt",
        "foreign",
        "pickled",
        "no_json",
        "other_format",
        "other_version",
        "missing",
    ],
)
def test_anything_but_a_readable_file_of_this_format_and_version_is_a_format_error(tmp_path: Path, name: str) -> None:
    path = _bad_files(tmp_path)[name]
    unreadable = re.escape(path.name) + r" is not a readable devdraw\.test file: "
    message = {
        "foreign": r"foreign\.npz is not a devdraw\.test file \(no devdraw metadata\)",
        "no_json": r"no_json\.npz is not a devdraw\.test file \(no devdraw metadata\)",
        "other_format": r"other_format\.npz is not a devdraw\.test file \(format 'devdraw\.other'\)",
        "other_version": r"other_version\.npz has devdraw\.test format version 4; this devdraw reads version 3",
        "missing": r"missing\.npz does not exist",
    }.get(name, unreadable)
    with pytest.raises(FormatError, match=message):
        load_versioned_npz(path, format="devdraw.test", version=3)
    if path.exists():
        with open(path, "rb") as f, pytest.raises(FormatError, match=message):
            load_versioned_npz(f, format="devdraw.test", version=3)


# --- sharing outputs ------------------------------------------------------------------------------


def test_link_or_copy_shares_files_and_folders_and_replaces_what_is_there(tmp_path: Path) -> None:
    src = tmp_path / "a"
    (src / "sub").mkdir(parents=True)
    write_text(src / "x.txt", "x")
    write_bytes(src / "sub" / "y.bin", b"\x00\x01")
    dst = tmp_path / "run" / "a"
    link_or_copy(src, dst)
    assert (dst / "x.txt").read_text() == "x" and (dst / "sub" / "y.bin").read_bytes() == b"\x00\x01"
    assert (dst / "x.txt").stat().st_ino == (src / "x.txt").stat().st_ino  # one file system here: hard links
    # replacing the source by a rename (how devdraw writes) leaves the shared name as it was
    write_text(src / "x.txt", "new")
    assert (dst / "x.txt").read_text() == "x"
    # a folder or a file already at the target is replaced; nothing temporary is left beside it
    write_text(tmp_path / "b.txt", "b")
    link_or_copy(tmp_path / "b.txt", dst / "x.txt")
    link_or_copy(src / "sub", dst)
    assert sorted(p.name for p in dst.iterdir()) == ["y.bin"]
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["a"]
    link_or_copy(tmp_path / "b.txt", tmp_path / "run" / "b.txt")
    assert (tmp_path / "run" / "b.txt").read_text() == "b" and sorted(p.name for p in (tmp_path / "run").iterdir()) == [
        "a",
        "b.txt",
    ]
    with pytest.raises(FileNotFoundError, match="does not exist"):
        link_or_copy(tmp_path / "missing", tmp_path / "run" / "m")


def test_link_or_copy_copies_where_hard_links_fail(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(src: object, dst: object) -> None:
        raise OSError("Invalid cross-device link")

    monkeypatch.setattr(os, "link", refuse)
    write_text(tmp_path / "f.txt", "f")
    link_or_copy(tmp_path / "f.txt", tmp_path / "g.txt")
    assert (tmp_path / "g.txt").read_text() == "f" and (tmp_path / "g.txt").stat().st_ino != (
        tmp_path / "f.txt"
    ).stat().st_ino
