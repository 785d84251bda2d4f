"""Datasets in formats other tools read (devdraw.formats, devdraw.viewpoint.world.export): each
written, then read back the way its own tools read it, against the devdraw folder it came from."""

from __future__ import annotations

import json

import numpy as np
import pytest
from devdraw import formats
from devdraw.errors import ConfigError

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw.cli import main
from devdraw.viewpoint import ViewpointDataset, build_dataset
from devdraw.viewpoint.world.export import export_dataset, split_by_recording
from support.viewpoint import SHORT_CYCLE

SMALL = dict(config=SHORT_CYCLE, recordings=3, positions=(150.0, 210.0), objects=("chick",), actions=("move-up",))


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> ViewpointDataset:
    return build_dataset(tmp_path_factory.mktemp("ds") / "small", seed=3, progress=False, **SMALL)


def _eipl_normalization(data, bounds, minmax):
    """eipl.utils.normalization, as its tutorials use it: (data - min) / (max - min) to (vmin, vmax)."""
    lo, hi = bounds
    return (data - lo) / (hi - lo) * (minmax[1] - minmax[0]) + minmax[0]


def test_the_split_holds_out_the_last_recordings_of_every_combination(small):
    split = split_by_recording(small.labels, 1)
    test = [(lab["position"], lab["recording"]) for lab, s in zip(small.labels, split, strict=True) if s]
    assert sorted(test) == [(150.0, 2), (210.0, 2)]
    assert split_by_recording(small.labels, 0).sum() == 0
    with pytest.raises(ConfigError, match="leaves no training"):
        split_by_recording(small.labels, 3)


def test_eipl_layout_reads_back_as_eipl_tutorials_read_it(small, tmp_path):
    root = export_dataset(small, tmp_path / "eipl", "eipl", test_recordings=1)
    split = split_by_recording(small.labels, 1)
    images = np.load(root / "train" / "images.npy")
    joints = np.load(root / "train" / "joints.npy")
    bounds = np.load(root / "joint_bounds.npy")
    assert images.dtype == np.uint8 and images.shape == (4, 48, 120, 160, 3)
    np.testing.assert_array_equal(images, small.images[split == 0])
    np.testing.assert_array_equal(np.load(root / "test" / "joints.npy"), small.joint_angles[split == 1])
    np.testing.assert_array_equal(joints, small.joint_angles[split == 0])
    assert bounds.shape == (2, 10)
    all_joints = np.asarray(small.joint_angles).reshape(-1, 10)
    np.testing.assert_array_equal(bounds, np.stack([all_joints.min(0), all_joints.max(0)]).astype(np.float32))
    # eipl's tutorials: images (N, T, C, H, W) in [vmin, vmax], joints scaled by the bounds
    x_img = _eipl_normalization(images.transpose(0, 1, 4, 2, 3).astype(np.float32), (0.0, 255.0), (0.1, 0.9))
    x_joint = _eipl_normalization(joints, bounds, (0.1, 0.9))
    assert x_img.min() >= 0.1 - 1e-6 and x_img.max() <= 0.9 + 1e-6
    moving = bounds[1] > bounds[0]
    assert np.nanmin(x_joint[..., moving]) >= 0.1 - 1e-6 and np.nanmax(x_joint[..., moving]) <= 0.9 + 1e-6
    index = json.loads((root / "labels.json").read_text())
    assert [lab["recording"] for lab in index["splits"]["test"]] == [2, 2]
    assert index["meta"]["joint_names"][0] == small.manifest["joint_names"][0]
    with pytest.raises(ConfigError, match="exists"):
        export_dataset(small, root, "eipl")


def test_hdf5_reads_back_whole(small, tmp_path):
    h5py = pytest.importorskip("h5py", reason="needs the formats extra: pip install 'devdraw[formats]'")
    path = export_dataset(small, tmp_path / "small.h5", "hdf5", test_recordings=2)
    with h5py.File(path, "r") as f:
        for name, a in small.arrays.items():
            np.testing.assert_array_equal(f[name][()], a)
        np.testing.assert_array_equal(f["split"][()], split_by_recording(small.labels, 2))
        assert [s.decode() for s in f["labels/object"][()]] == [lab["object"] for lab in small.labels]
        np.testing.assert_array_equal(f["labels/position"][()], [lab["position"] for lab in small.labels])
        assert list(f.attrs["joint_names"]) == small.manifest["joint_names"]
        assert json.loads(f.attrs["config"]) == small.manifest["config"]
        assert f["images"].chunks == (1, 1, 120, 160, 3)


def test_dataset_command_writes_other_formats(tmp_path, capsys):
    out = tmp_path / "e"
    common = ["--quick", "--recordings", "2", "--positions", "180", "--objects", "chick", "--actions", "move-up"]
    assert main(["dataset", "--out", str(out), "--format", "eipl", *common, "--no-progress", "--workers", "1"]) == 0
    assert np.load(out / "train" / "joints.npy").shape == (1, 110, 10)
    assert np.load(out / "test" / "images.npy").shape == (1, 110, 120, 160, 3)
    assert "eipl: 1 train + 1 test recordings" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e"]  # the devdraw source folder is gone
    assert main(["dataset", "--out", str(out), "--format", "eipl", *common, "--test-recordings", "2"]) == 2
    assert "exists" in capsys.readouterr().err  # and nothing was simulated
    assert main(["dataset", "--out", str(tmp_path / "f"), "--format", "eipl", *common, "--test-recordings", "2"]) == 2
    assert "leaves none" in capsys.readouterr().err


def test_joint_bounds_and_shapes_are_checked(tmp_path):
    np.testing.assert_array_equal(formats.joint_bounds(np.array([[[1.0, np.nan], [3.0, 2.0]]])), [[1, 2], [3, 2]])
    with pytest.raises(Exception, match="recordings first"):
        formats.write_eipl(tmp_path / "x", {"joints": np.zeros((2, 3, 1))}, np.zeros(3), labels=[{}] * 3, meta={})


def test_paper_1s_babbling_as_a_dataset(tmp_path):
    from devdraw.drawing.config import DrawingConfig
    from devdraw.drawing.experiment import DrawingExperiment

    exp = DrawingExperiment(DrawingConfig.quick(seed=2))
    exp.build_body()
    bab = exp.babble()
    root = bab.export(tmp_path / "babbling", "eipl", test_sequences=2)
    joints, _, prox = bab.sequences()
    np.testing.assert_array_equal(np.load(root / "train" / "joints.npy"), joints[:-2].astype(np.float32))
    np.testing.assert_array_equal(np.load(root / "test" / "proximity.npy"), prox[-2:].astype(np.int8))
    assert np.load(root / "joint_bounds.npy").shape == (2, 2)
    h5py = pytest.importorskip("h5py")
    path = bab.export(tmp_path / "babbling.h5", "hdf5")
    with h5py.File(path, "r") as f:
        np.testing.assert_array_equal(f["reading"][()], bab.sequences()[1].astype(np.float32))
        assert f["split"][()].sum() == 0
    with pytest.raises(ConfigError, match="format"):
        bab.export(tmp_path / "x", "csv")
