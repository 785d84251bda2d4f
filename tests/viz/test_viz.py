"""The rerun wrapper: modes, a saved recording read back, the --rerun option, rotations."""

from __future__ import annotations

import argparse
import math

import devdraw
import numpy as np
import pytest
from devdraw import viz
from devdraw.cli import main


def _log_everything(v: viz.Viewer, steps: int) -> None:
    for k in range(steps):
        v.set_time("step", k)
        v.set_time("time", seconds=0.4 * k)
        v.image("camera", np.zeros((12, 16, 3), dtype=np.uint8))
        v.scalar("joints/HeadYaw", 0.1 * k)
        v.scalars("loss", [1.0, 2.0])
        v.points2d("camera/centroid", [[8.0, 6.0]], colors=[[1.0, 0.0, 1.0]])
        v.points3d("world/points", np.zeros((2, 3)))
        v.line_strip2d("plot/line", [[0.0, 0.0], [1.0, 1.0]])
        v.line_strips3d("world/lines", [np.zeros((2, 3)), np.ones((3, 3))])
        v.boxes3d("world/box", centers=[[0, 0, 0]], half_sizes=[[0.1, 0.2, 0.3]], rotations=np.eye(3)[None])
        v.ellipsoids3d("world/ball", centers=[[0, 0, 1]], half_sizes=[[0.1, 0.1, 0.1]])
        v.capsules3d("world/arm", starts=[[0, 0, 0]], ends=[[0.1, 0, 0]], radii=[0.02])
        v.cylinders3d("world/can", starts=[[0, 0, 0]], ends=[[0, 0, 0.1]], radii=[0.03])
        v.pinhole("world/cam", position=[0, 0, 1], rotation=np.eye(3), width=16, height=12, focal_length=13.0)
        v.text("log", f"step {k}")


class _FakeStream:
    """Stands in for rerun.RecordingStream and counts what reaches it."""

    made: list[_FakeStream] = []

    def __init__(self, *args: object, **kwargs: object) -> None:
        self.logged: list[str] = []
        _FakeStream.made.append(self)

    def save(self, path: str) -> None:
        pass

    def log(self, path: str, archetype: object, *, static: bool = False) -> None:
        self.logged.append(path)

    def set_time(self, *args: object, **kwargs: object) -> None:
        pass

    def flush(self) -> None:
        pass

    def disconnect(self) -> None:
        pass


def test_off_logs_nothing_and_writes_nothing(tmp_path, monkeypatch: pytest.MonkeyPatch) -> None:
    rr = pytest.importorskip("rerun")
    monkeypatch.setattr(rr, "RecordingStream", _FakeStream)
    monkeypatch.setattr(_FakeStream, "made", [])
    monkeypatch.chdir(tmp_path)
    v = viz.Viewer("off")
    assert not v.enabled
    _log_everything(v, 2)
    v.close()
    assert _FakeStream.made == [] and list(tmp_path.iterdir()) == []
    # The same calls through a viewer that is on reach the stream: 14 logs a step (the pinhole is two).
    on = viz.Viewer("save", path=tmp_path / "x.rrd")
    _log_everything(on, 2)
    on.close()
    assert len(_FakeStream.made) == 1 and len(_FakeStream.made[0].logged) == 2 * 14


def test_save_writes_a_recording_that_reads_back(tmp_path) -> None:
    path = tmp_path / "sub" / "run.rrd"
    with viz.Viewer("save", path=path, application_id="devdraw_test") as v:
        assert v.enabled
        _log_everything(v, 3)
    assert not v.enabled and path.stat().st_size > 0
    entities = viz.read_recording_entities(path)
    for name in ("/camera", "/joints/HeadYaw", "/world/box", "/world/arm", "/log", "/camera/centroid"):
        assert entities[name] == 3, name
    assert entities["/world/cam"] == 6  # a transform and a pinhole per step


def test_bad_modes_are_clear_errors(tmp_path) -> None:
    with pytest.raises(devdraw.ConfigError, match="unknown rerun mode"):
        viz.Viewer("stream")
    with pytest.raises(devdraw.ConfigError, match="needs a path"):
        viz.Viewer("save")
    with pytest.raises(devdraw.ConfigError, match="only used"):
        viz.Viewer("spawn", path=tmp_path / "x.rrd")
    v = viz.Viewer("save", path=tmp_path / "t.rrd")
    with pytest.raises(devdraw.ConfigError, match="set_time needs exactly one of step or seconds"):
        v.set_time("step")
    v.close()


def test_rerun_argument() -> None:
    parser = argparse.ArgumentParser()
    viz.add_rerun_argument(parser)
    assert parser.parse_args([]).rerun == ("off",)
    assert parser.parse_args(["--rerun", "save", "a.rrd"]).rerun == ("save", "a.rrd")
    assert parser.parse_args(["--rerun", "spawn"]).rerun == ("spawn",)
    for bad in (["--rerun", "save"], ["--rerun", "loud"], ["--rerun", "serve", "x"]):
        with pytest.raises(SystemExit, match="^2$"):
            parser.parse_args(bad)
    assert viz.viewer_from_arg(("off",)).mode == "off"


def test_quaternions_of_rotations() -> None:
    c, s = math.cos(0.5 * math.pi / 2), math.sin(0.5 * math.pi / 2)
    rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(viz.matrix_to_quaternion(rz), [0.0, 0.0, s, c], atol=1e-12)
    rng = np.random.default_rng(0)
    q = rng.normal(size=(50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    mats = np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        1,
    )
    back = viz.matrix_to_quaternion(mats)
    np.testing.assert_allclose(np.abs(np.sum(back * q, axis=1)), 1.0, atol=1e-9)  # same rotation, up to sign


@pytest.mark.slow
def test_world_command_streams_a_cycle(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("pymunk")
    path = tmp_path / "world.rrd"
    args = [
        "world",
        "--object",
        "chick",
        "--action",
        "move-up",
        "--position",
        "150",
        "--quick",
        "--rerun",
        "save",
        str(path),
    ]
    assert main(args) == 0
    assert "chick move-up at 150 degrees: 110 steps" in capsys.readouterr().out
    entities = viz.read_recording_entities(path)
    assert (
        entities["/camera"] == 110
        and entities["/joints/RElbowRoll"] == 110
        and entities["/world/room/ellipsoids"] == 110
    )
    assert viz.read_recording_views(path) == 4  # the room, the camera, the joints, the phase
    with pytest.raises(SystemExit, match="^2$"):
        main(["world", "--object", "duck"])
    with pytest.raises(SystemExit, match="^2$"):
        main(["world", "--position", "360", "--quick"])
    assert "positional relation must lie in [0, 360)" in capsys.readouterr().err


def test_a_layout_and_whole_series_in_one_call(tmp_path):
    path = tmp_path / "layout.rrd"
    with viz.Viewer("save", path=path) as v:
        v.layout([("3d", "world", "room"), ("2d", "camera", "camera"), ("series", "joints", "joints")])
        v.scalar_columns("joints/a", np.arange(7.0), seconds=np.arange(7) * 0.1)
        v.scalar_columns("joints/b", np.ones((7, 3)))
        with pytest.raises(devdraw.ShapeError, match=r"steps must have shape \(7,\), got \(6,\)"):
            v.scalar_columns("joints/c", np.ones((7, 3)), steps=np.arange(6))
        with pytest.raises(devdraw.ConfigError, match="view kinds"):
            v.layout([("4d", "x", "y")])
    assert viz.read_recording_views(path) == 3
    entities = viz.read_recording_entities(path)
    assert entities["/joints/a"] == 7 and entities["/joints/b"] == 7
    off = tmp_path / "plain.rrd"
    with viz.Viewer("save", path=off) as v:
        v.scalar("x", 1.0)
    assert viz.read_recording_views(off) == 0
