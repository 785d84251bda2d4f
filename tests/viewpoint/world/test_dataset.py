"""Paper 2's dataset: build, save, load lazily, scale, iterate; determinism; format errors; the CLI."""

from __future__ import annotations

import json
import os

import devdraw
import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw.cli import main
from devdraw.viewpoint import JOINT_NAMES, ViewpointDataset, build_dataset, scale_images, unscale_images
from devdraw.viewpoint.world import robot
from devdraw.viewpoint.world.dataset import FORMAT_NAME, default_workers
from support.viewpoint import SHORT_CYCLE

SMALL = dict(
    config=SHORT_CYCLE, recordings=2, positions=(150.0, 210.0), objects=("chick",), actions=("move-up",), progress=False
)


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> ViewpointDataset:
    return build_dataset(tmp_path_factory.mktemp("ds") / "small", seed=7, **SMALL)


def test_layout_shapes_dtypes_and_labels(small: ViewpointDataset) -> None:
    assert len(small) == 4
    assert isinstance(small.images, np.memmap) and small.images.dtype == np.uint8
    assert small.images.shape == (4, 48, 120, 160, 3)
    assert [lab["position"] for lab in small.labels] == [150.0, 150.0, 210.0, 210.0]
    assert [lab["recording"] for lab in small.labels] == [0, 1, 0, 1]
    inst = small[2]
    assert (inst.object, inst.action, inst.position, inst.recording) == ("chick", "move-up", 210.0, 0)
    assert inst.images.shape == (48, 120, 160, 3) and inst.images.dtype == np.uint8
    assert inst.joints.shape == (48, 10) and inst.joints.dtype == np.float32
    assert inst.joints.min() >= -1.0 and inst.joints.max() <= 1.0
    np.testing.assert_allclose(robot.unscale_joints(inst.joints), inst.joint_angles, atol=1e-5)
    assert inst.phase_names[0] == "demonstration" and inst.phase_names[-1] == "pass_back"
    assert [int((inst.phases == i).sum()) for i in range(4)] == [16, 8, 16, 8]
    assert small.config == SHORT_CYCLE
    img = inst.scaled_images()
    assert img.dtype == np.float32 and img.min() >= -1.0 and img.max() <= 1.0
    assert small.manifest["joint_names"] == list(JOINT_NAMES)
    assert small[-1].recording == 1 and small.select(position=150, recording=1) == [1]
    with pytest.raises(IndexError, match="instance 4 out of range for 4 instances"):
        small[4]


def test_scaling_matches_the_paper() -> None:
    px = np.array([0, 127, 128, 255], dtype=np.uint8)
    np.testing.assert_allclose(scale_images(px), [-1.0, 127 / 127.5 - 1, 128 / 127.5 - 1, 1.0], atol=1e-7)
    np.testing.assert_array_equal(unscale_images(scale_images(np.arange(256, dtype=np.uint8))), np.arange(256))
    with pytest.raises(devdraw.ShapeError, match="images must be uint8, got float64"):
        scale_images(np.zeros(3))


def test_iterating_frames_in_batches(small: ViewpointDataset) -> None:
    batches = list(small.iter_images(batch_size=40, instances=[0, 3]))
    assert [len(b) for b in batches] == [40, 40, 16]
    assert all(b.dtype == np.float32 and b.shape[1:] == (120, 160, 3) for b in batches)
    np.testing.assert_array_equal(unscale_images(batches[1][8]), small.images[3, 0])  # frame 48: instance 3, step 0
    first = next(small.iter_images(batch_size=5, scaled=False, instances=[3]))
    np.testing.assert_array_equal(first, small.images[3, :5])
    shuffled = np.concatenate(list(small.iter_images(batch_size=64, scaled=False, shuffle=True, seed=1)))
    assert shuffled.shape == (192, 120, 160, 3)
    sums = shuffled.reshape(192, -1).sum(1)
    assert not np.array_equal(sums, small.images.reshape(192, -1).sum(1))
    assert np.array_equal(np.sort(sums), np.sort(small.images.reshape(192, -1).sum(1)))


def test_same_seed_same_bytes_whatever_the_workers(small: ViewpointDataset, tmp_path) -> None:
    again = build_dataset(tmp_path / "again", seed=7, **{**SMALL, "workers": 2})  # in two processes
    for name in ("images", "joints", "object_positions", "object_pixels", "grasped"):
        np.testing.assert_array_equal(again._arrays[name], small._arrays[name])
    # a recording depends on its own combination only, not on what else the dataset holds
    part = build_dataset(tmp_path / "part", seed=7, **{**SMALL, "positions": (210.0,)})
    np.testing.assert_array_equal(part.images, small.images[2:])
    np.testing.assert_array_equal(part.joint_angles, small.joint_angles[2:])
    other = build_dataset(tmp_path / "other", seed=8, **{**SMALL, "recordings": 1, "positions": (150.0,)})
    assert not np.array_equal(other.joint_angles[0], small.joint_angles[0])


def test_default_workers_use_the_cores_but_no_more_than_the_recordings() -> None:
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert default_workers(1) == 1 and default_workers(0) == 1
    assert default_workers(10_000) == cores
    assert default_workers(2) == min(2, cores)


def test_format_checks_and_overwriting(small: ViewpointDataset, tmp_path) -> None:
    with pytest.raises(devdraw.FormatError, match="missing holds no manifest.json: not a devdraw dataset"):
        ViewpointDataset.load(tmp_path / "missing")
    ds = build_dataset(tmp_path / "d", seed=1, **{**SMALL, "recordings": 1, "positions": (180.0,)})
    with pytest.raises(devdraw.ConfigError, match="exists"):
        build_dataset(tmp_path / "d", seed=1, **{**SMALL, "recordings": 1, "positions": (180.0,)})
    ds2 = build_dataset(tmp_path / "d", seed=2, overwrite=True, **{**SMALL, "recordings": 1, "positions": (180.0,)})
    assert ds2.seed == 2 and sorted(p.name for p in tmp_path.iterdir()) == ["d"]  # no temporary folders left
    arrays = ["grasped.npy", "images.npy", "joints.npy", "object_pixels.npy", "object_positions.npy"]
    assert sorted(p.name for p in ds2.path.iterdir()) == sorted([*arrays, "manifest.json"])  # nor temporary files
    assert json.loads((ds2.path / "manifest.json").read_text())["format"] == FORMAT_NAME == "devdraw.viewpoint.dataset"
    manifest = json.loads((ds.path / "manifest.json").read_text())
    manifest["version"] = 99
    (ds.path / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(devdraw.FormatError, match="version 99"):
        ViewpointDataset.load(ds.path)
    del manifest["arrays"]
    manifest["version"] = 1
    (ds.path / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(devdraw.FormatError, match="malformed"):
        ViewpointDataset.load(ds.path)
    (ds.path / "manifest.json").write_text("{not json")
    with pytest.raises(devdraw.FormatError, match="manifest.json is not a readable JSON file"):
        ViewpointDataset.load(ds.path)
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    with pytest.raises(devdraw.ConfigError, match="not a devdraw dataset"):
        build_dataset(tmp_path / "other", overwrite=True, **SMALL)
    with pytest.raises(devdraw.ConfigError, match="unknown object 'duck'"):
        build_dataset(tmp_path / "x", objects=("duck",), **{k: v for k, v in SMALL.items() if k != "objects"})
    with pytest.raises(devdraw.ConfigError, match=r"positional relation must lie in \[0, 360\) degrees, got 361.0"):
        build_dataset(tmp_path / "x", positions=(361.0,), **{k: v for k, v in SMALL.items() if k != "positions"})


def test_dataset_command(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cli"
    args = [
        "dataset",
        "--out",
        str(out),
        "--quick",
        "--recordings",
        "1",
        "--positions",
        "165,195",
        "--objects",
        "Watering_Can",
        "--actions",
        "move-side",
        "--no-progress",
        "--workers",
        "1",
    ]
    assert main(args) == 0
    ds = ViewpointDataset.load(out)
    assert [(lab["object"], lab["action"], lab["position"]) for lab in ds.labels] == [
        ("watering-can", "move-side", 165.0),
        ("watering-can", "move-side", 195.0),
    ]
    assert ds.images.shape[1] == 110 and "2 instances" in capsys.readouterr().out
    # an existing folder: one line on stderr, exit code 2, nothing touched
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert main(["dataset", "--out", str(out), "--quick", "--recordings", "1", "--no-progress"]) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and "exists" in captured.err and "Traceback" not in captured.err
    assert captured.err.startswith("devdraw dataset: error:") and captured.out == ""
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before


@pytest.mark.parametrize(
    "bad",
    [
        ["--positions", "400"],
        ["--positions", "150,150"],
        ["--positions", ","],
        ["--objects", "duck"],
        ["--actions", "move-up,throw"],
        ["--workers", "0"],
        ["--recordings", "0"],
        ["--seed", "-1"],
    ],
)
def test_dataset_arguments_are_checked_as_they_are_parsed(
    tmp_path, bad: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit, match="^2$") as exc:
        main(["dataset", "--out", str(tmp_path / "never"), "--quick", *bad])
    assert exc.value.code == 2 and bad[0] in capsys.readouterr().err
    assert not (tmp_path / "never").exists()
