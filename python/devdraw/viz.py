"""Streaming to the rerun viewer: the one module of devdraw that imports rerun.

A :class:`Viewer` is built from a mode: ``"off"`` (does nothing, cheaply), ``"save"`` (writes an
``.rrd`` recording to a path), ``"spawn"`` (starts a viewer process and streams to it) or
``"serve"`` (serves the recording over gRPC and a web viewer, on the loopback interface unless
another ``host`` is asked for; prints the page a browser opens). Its methods
log domain-free things at entity paths (``"camera/image"``, ``"joints/HeadYaw"``, ...) at the
current time set with :meth:`Viewer.set_time`. Rotations are (3, 3) matrices (columns = the
axes of the rotated frame); colours RGB(A) uint8 or floats in [0, 1].

Commands add ``--rerun off|spawn|serve|save PATH`` with :func:`add_rerun_argument` and turn it
into a viewer with :func:`viewer_from_arg`. A saved recording reads back with
``rerun.chunk.RrdReader(path)`` (see :func:`read_recording_entities`).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
from collections.abc import Sequence
from types import TracebackType
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from devdraw.errors import ConfigError, ShapeError

if TYPE_CHECKING:  # rerun is imported only when a viewer is on (start-up time)
    import rerun as rr

__all__ = [
    "MODES",
    "Viewer",
    "add_rerun_argument",
    "viewer_from_arg",
    "read_recording_entities",
    "read_recording_views",
    "matrix_to_quaternion",
]

MODES: tuple[str, ...] = ("off", "save", "spawn", "serve")
"""How a :class:`Viewer` streams."""


def matrix_to_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) as (x, y, z, w) of rotation matrices (..., 3, 3)."""
    m = np.asarray(rotation, dtype=np.float64)
    if m.shape[-2:] != (3, 3):
        raise ShapeError(f"rotations must be (..., 3, 3), got {m.shape}")
    flat = m.reshape(-1, 3, 3)
    out = np.empty((len(flat), 4))
    for i, r in enumerate(flat):
        tr = r[0, 0] + r[1, 1] + r[2, 2]
        if tr > 0:
            s = 2.0 * np.sqrt(tr + 1.0)
            q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
        elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
            s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
            q = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
        elif r[1, 1] > r[2, 2]:
            s = 2.0 * np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
            q = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
        else:
            s = 2.0 * np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
            q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]
        out[i] = np.asarray(q) / np.linalg.norm(q)
    return out.reshape(*m.shape[:-2], 4)


def _colors(colors: npt.ArrayLike | None) -> np.ndarray | None:
    """Colours as uint8 (floats in [0, 1] are scaled to 0…255)."""
    if colors is None:
        return None
    c = np.asarray(colors)
    if c.dtype.kind == "f":
        c = np.clip(np.rint(c * 255.0), 0, 255).astype(np.uint8)
    return c


class Viewer:
    """A rerun recording stream, or nothing.

    ``mode``: one of :data:`MODES`; ``path``: the ``.rrd`` file for ``"save"``;
    ``application_id``: rerun's application name; ``recording_id``: fix it for reproducible
    recordings; ``port``: the gRPC port for ``"serve"`` (None: rerun's default, 9876), and
    ``web_port`` the web viewer's (None: 9090); ``host``: the address ``"serve"`` listens on
    (default the loopback, 127.0.0.1: nobody else on the network can read the recording; give
    ``0.0.0.0`` on purpose to share it). :attr:`web_url` is the page to open in a browser.
    """

    def __init__(
        self,
        mode: str = "off",
        *,
        path: str | os.PathLike[str] | None = None,
        application_id: str = "devdraw",
        recording_id: str | None = None,
        port: int | None = None,
        web_port: int | None = None,
        host: str = "127.0.0.1",
    ) -> None:
        if mode not in MODES:
            raise ConfigError(f"unknown rerun mode {mode!r}; expected one of {', '.join(MODES)}")
        if mode == "save" and path is None:
            raise ConfigError("rerun mode 'save' needs a path (--rerun save PATH)")
        if mode != "save" and path is not None:
            raise ConfigError(f"a path is only used with rerun mode 'save', not {mode!r}")
        self.mode = mode
        self.path = None if path is None else os.fspath(path)
        self.url: str | None = None
        self.web_url: str | None = None
        self._server: subprocess.Popen[bytes] | None = None
        self._rec: rr.RecordingStream | None = None
        if mode == "off":
            return
        import rerun as rr

        # Set only when the viewer is on; every method checks ``enabled`` before using it.
        self._rr = rr
        rec = rr.RecordingStream(application_id, recording_id=recording_id)
        if self.path is not None:
            os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
            rec.save(self.path)
        elif mode == "spawn":
            rec.spawn()
        else:
            self._serve(rec, host, 9876 if port is None else int(port), 9090 if web_port is None else int(web_port))
        self._rec = rec

    def _serve(self, rec: rr.RecordingStream, host: str, port: int, web_port: int) -> None:
        """Starts rerun's own server (gRPC proxy and web viewer) bound to ``host`` and streams
        ``rec`` to it: the SDK's in-process server has no bind address, it listens everywhere."""
        for p in (port, web_port):
            _check_free(host, p)  # else the stream would go to whatever server holds the port
        cmd = [
            _rerun_binary(),
            "--serve-web",
            "--bind",
            host,
            "--port",
            str(port),
            "--web-viewer-port",
            str(web_port),
            "--hide-welcome-screen",
        ]
        log = tempfile.TemporaryFile()  # a file, not a pipe: a chatty server never blocks on it
        self._server = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=log)
        reach = "127.0.0.1" if host in ("0.0.0.0", "::") else host
        try:
            started = all(_wait_for_port(reach, p, self._server, timeout=30.0) for p in (port, web_port))
            log.seek(0)
            err = log.read()
            if not started:
                msg = err.decode(errors="replace").strip().splitlines()[-1:] or ["it did not start listening"]
                raise ConfigError(f"the rerun server on {host}:{port} could not start: {msg[0]}")
            self.url = f"rerun+http://{reach}:{port}/proxy"
            rec.connect_grpc(self.url)
        except BaseException:
            self._stop_server()
            raise
        finally:
            log.close()
        self.web_url = f"http://{reach}:{web_port}/?url={urllib.parse.quote(self.url, safe=':/')}"
        print(
            f"rerun: open {self.web_url} in a browser (gRPC {self.url}, listening on {host} only"
            f"{'' if host in ('127.0.0.1', 'localhost', '::1') else ': visible to the network'})",
            flush=True,
        )

    def _stop_server(self) -> None:
        if self._server is not None:
            self._server.terminate()
            try:
                self._server.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._server.kill()
                self._server.wait()
            self._server = None

    @property
    def enabled(self) -> bool:
        """Whether anything is logged (False in mode "off" or after :meth:`close`)."""
        return self._rec is not None

    def _log(self, path: str, archetype: rr.AsComponents, *, static: bool = False) -> None:
        if self._rec is not None:
            self._rec.log(path, archetype, static=static)

    def set_time(self, timeline: str, step: int | None = None, *, seconds: float | None = None) -> None:
        """Set the time of what is logged next: a step on a sequence ``timeline``, or ``seconds``
        on a duration timeline (exactly one of them)."""
        if self._rec is None:
            return
        if step is not None and seconds is None:
            self._rec.set_time(timeline, sequence=int(step))
        elif seconds is not None and step is None:
            self._rec.set_time(timeline, duration=float(seconds))
        else:
            raise ConfigError("set_time needs exactly one of step or seconds")

    def image(self, path: str, rgb: np.ndarray) -> None:
        """An image (H, W, 3) or (H, W) uint8 (or float in [0, 1])."""
        if not self.enabled:
            return
        img = np.asarray(rgb)
        if img.ndim not in (2, 3):
            raise ShapeError(f"an image must be (H, W) or (H, W, C), got {img.shape}")
        if img.dtype.kind == "f":
            img = np.clip(np.rint(img * 255.0), 0, 255).astype(np.uint8)
        self._log(path, self._rr.Image(img))

    def scalar(self, path: str, value: float) -> None:
        """One number on a time series."""
        if not self.enabled:
            return
        self._log(path, self._rr.Scalars(float(value)))

    def scalars(self, path: str, values: Sequence[float] | np.ndarray) -> None:
        """Several numbers at once (one series each) at one entity path."""
        if not self.enabled:
            return
        self._log(path, self._rr.Scalars(np.asarray(values, dtype=np.float64).reshape(-1)))

    def scalar_columns(
        self,
        path: str,
        values: npt.ArrayLike,
        *,
        timeline: str = "step",
        steps: npt.ArrayLike | None = None,
        seconds: npt.ArrayLike | None = None,
    ) -> None:
        """A whole recording's time series in one call (rerun's ``send_columns``): ``values``
        (T,) or (T, k) (k series at one entity path) at steps ``steps`` (default 0 … T−1) of
        ``timeline`` and, when given, at ``seconds`` on the duration timeline ``"time"``."""
        if not self.enabled:
            return
        v = np.asarray(values, dtype=np.float64)
        if v.ndim not in (1, 2) or len(v) == 0:
            raise ShapeError(f"values must be (T,) or (T, k) with T >= 1, got {v.shape}")
        rr = self._rr
        seq = np.arange(len(v)) if steps is None else np.asarray(steps, dtype=np.int64)
        if seq.shape != (len(v),):
            raise ShapeError(f"steps must have shape ({len(v)},), got {seq.shape}")
        indexes = [rr.TimeColumn(timeline, sequence=seq)]
        if seconds is not None:
            indexes.append(rr.TimeColumn("time", duration=np.asarray(seconds, dtype=np.float64)))
        columns = rr.Scalars.columns(scalars=v)
        if v.ndim == 2:
            columns = columns.partition([v.shape[1]] * len(v))
        rr.send_columns(path, indexes=indexes, columns=columns, recording=self._rec)

    def layout(self, views: Sequence[tuple[str, str, str]]) -> None:
        """Lays the viewer out (a rerun blueprint): ``views`` as (kind, entity path, title) with
        kind ``"3d"``, ``"2d"``, ``"series"`` (time series) or ``"text"`` (a log), in a grid."""
        if not self.enabled:
            return
        import rerun.blueprint as rrb

        kinds = {
            "3d": rrb.Spatial3DView,
            "2d": rrb.Spatial2DView,
            "series": rrb.TimeSeriesView,
            "text": rrb.TextLogView,
        }
        unknown = sorted({k for k, _, _ in views} - set(kinds))
        if unknown:
            raise ConfigError(f"unknown view kinds {unknown}; expected {sorted(kinds)}")
        panels = [kinds[k](origin=origin, name=title) for k, origin, title in views]
        assert self._rec is not None
        self._rec.send_blueprint(rrb.Blueprint(rrb.Grid(*panels), collapse_panels=True))

    def points2d(
        self, path: str, xy: np.ndarray, *, colors: npt.ArrayLike | None = None, radii: npt.ArrayLike | None = None
    ) -> None:
        """Points (N, 2) in image or plot coordinates."""
        if not self.enabled:
            return
        self._log(
            path,
            self._rr.Points2D(np.asarray(xy, dtype=np.float64).reshape(-1, 2), colors=_colors(colors), radii=radii),
        )

    def points3d(
        self, path: str, xyz: np.ndarray, *, colors: npt.ArrayLike | None = None, radii: npt.ArrayLike | None = None
    ) -> None:
        """Points (N, 3)."""
        if not self.enabled:
            return
        self._log(
            path,
            self._rr.Points3D(np.asarray(xyz, dtype=np.float64).reshape(-1, 3), colors=_colors(colors), radii=radii),
        )

    def line_strip2d(
        self, path: str, xy: np.ndarray, *, color: npt.ArrayLike | None = None, radius: float | None = None
    ) -> None:
        """One polyline (N, 2)."""
        if not self.enabled:
            return
        self._log(
            path,
            self._rr.LineStrips2D(
                [np.asarray(xy, dtype=np.float64).reshape(-1, 2)], colors=_colors(color), radii=radius
            ),
        )

    def line_strips3d(
        self,
        path: str,
        strips: Sequence[np.ndarray],
        *,
        colors: npt.ArrayLike | None = None,
        radii: npt.ArrayLike | None = None,
    ) -> None:
        """Polylines, each (N_i, 3)."""
        if not self.enabled:
            return
        pts = [np.asarray(s, dtype=np.float64).reshape(-1, 3) for s in strips]
        self._log(path, self._rr.LineStrips3D(pts, colors=_colors(colors), radii=radii))

    def boxes3d(
        self,
        path: str,
        *,
        centers: np.ndarray,
        half_sizes: np.ndarray,
        rotations: np.ndarray | None = None,
        colors: npt.ArrayLike | None = None,
    ) -> None:
        """Solid boxes: centres (N, 3), half sizes (N, 3), rotations (N, 3, 3)."""
        if not self.enabled:
            return
        q = None if rotations is None else matrix_to_quaternion(np.asarray(rotations).reshape(-1, 3, 3))
        self._log(
            path,
            self._rr.Boxes3D(
                centers=np.asarray(centers, dtype=np.float64).reshape(-1, 3),
                half_sizes=np.asarray(half_sizes, dtype=np.float64).reshape(-1, 3),
                quaternions=q,
                colors=_colors(colors),
                fill_mode="solid",
            ),
        )

    def ellipsoids3d(
        self,
        path: str,
        *,
        centers: np.ndarray,
        half_sizes: np.ndarray,
        rotations: np.ndarray | None = None,
        colors: npt.ArrayLike | None = None,
    ) -> None:
        """Solid ellipsoids: centres (N, 3), half sizes (N, 3), rotations (N, 3, 3)."""
        if not self.enabled:
            return
        q = None if rotations is None else matrix_to_quaternion(np.asarray(rotations).reshape(-1, 3, 3))
        self._log(
            path,
            self._rr.Ellipsoids3D(
                centers=np.asarray(centers, dtype=np.float64).reshape(-1, 3),
                half_sizes=np.asarray(half_sizes, dtype=np.float64).reshape(-1, 3),
                quaternions=q,
                colors=_colors(colors),
                fill_mode="solid",
            ),
        )

    def capsules3d(
        self, path: str, *, starts: np.ndarray, ends: np.ndarray, radii: np.ndarray, colors: npt.ArrayLike | None = None
    ) -> None:
        """Capsules from ``starts`` (N, 3) to ``ends`` (N, 3) with ``radii`` (N,)."""
        if not self.enabled:
            return
        a = np.asarray(starts, dtype=np.float64).reshape(-1, 3)
        b = np.asarray(ends, dtype=np.float64).reshape(-1, 3)
        axis = b - a
        lengths = np.linalg.norm(axis, axis=1)
        rots = np.stack([_z_to(v) for v in axis]) if len(axis) else np.zeros((0, 3, 3))
        self._log(
            path,
            self._rr.Capsules3D(
                lengths=lengths,
                radii=np.asarray(radii, dtype=np.float64).reshape(-1),
                translations=a,
                quaternions=matrix_to_quaternion(rots),
                colors=_colors(colors),
                fill_mode="solid",
            ),
        )

    def cylinders3d(
        self, path: str, *, starts: np.ndarray, ends: np.ndarray, radii: np.ndarray, colors: npt.ArrayLike | None = None
    ) -> None:
        """Flat-capped cylinders from ``starts`` (N, 3) to ``ends`` (N, 3) with ``radii`` (N,)."""
        if not self.enabled:
            return
        a = np.asarray(starts, dtype=np.float64).reshape(-1, 3)
        b = np.asarray(ends, dtype=np.float64).reshape(-1, 3)
        axis = b - a
        rots = np.stack([_z_to(v) for v in axis]) if len(axis) else np.zeros((0, 3, 3))
        self._log(
            path,
            self._rr.Cylinders3D(
                lengths=np.linalg.norm(axis, axis=1),
                radii=np.asarray(radii, dtype=np.float64).reshape(-1),
                centers=0.5 * (a + b),
                quaternions=matrix_to_quaternion(rots),
                colors=_colors(colors),
                fill_mode="solid",
            ),
        )

    def pinhole(
        self,
        path: str,
        *,
        position: np.ndarray,
        rotation: np.ndarray,
        width: int,
        height: int,
        focal_length: float | tuple[float, float],
    ) -> None:
        """A pinhole camera at ``position`` (3,) whose ``rotation`` (3, 3) columns are its image
        right, image down and viewing directions (rerun's RDF); log its image at ``path + "/image"``."""
        if not self.enabled:
            return
        rr = self._rr
        self._log(
            path,
            rr.Transform3D(
                translation=np.asarray(position, dtype=np.float64), mat3x3=np.asarray(rotation, dtype=np.float64)
            ),
        )
        self._log(
            path,
            rr.Pinhole(
                width=int(width), height=int(height), focal_length=focal_length, camera_xyz=rr.ViewCoordinates.RDF
            ),
        )

    def text(self, path: str, message: str, *, level: str = "INFO") -> None:
        """A line of text in a log view."""
        if not self.enabled:
            return
        self._log(path, self._rr.TextLog(str(message), level=level))

    def close(self) -> None:
        """Flush and end the recording (a saved file is complete afterwards). Idempotent."""
        if self._rec is None:
            return
        self._rec.flush()
        if self.mode in ("save", "serve"):
            self._rec.disconnect()
        self._rec = None
        self._stop_server()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def _z_to(v: np.ndarray) -> np.ndarray:
    """A rotation taking +z to the direction of ``v`` (3,)."""
    n = float(np.linalg.norm(v))
    if n < 1e-12:
        return np.eye(3)
    z = np.asarray(v, dtype=np.float64) / n
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _rerun_binary() -> str:
    """The rerun executable the rerun-sdk wheel bundles (``RERUN_CLI_PATH`` overrides it), run
    directly: ``python -m rerun`` is a wrapper process that would outlive a terminate."""
    if "RERUN_CLI_PATH" in os.environ:
        return os.environ["RERUN_CLI_PATH"]
    spec = importlib.util.find_spec("rerun_cli")
    if spec is None or spec.origin is None:
        raise ConfigError("rerun-sdk's rerun_cli package is missing: pip install rerun-sdk")
    exe = os.path.join(os.path.dirname(spec.origin), "rerun" + (".exe" if sys.platform.startswith("win") else ""))
    if not os.path.exists(exe):
        raise ConfigError(f"the rerun executable is missing from the rerun-sdk install ({exe})")
    return exe


def _check_free(host: str, port: int) -> None:
    """A :class:`ConfigError` when ``host:port`` is taken (by another rerun server, say)."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # a port in TIME_WAIT is free
        try:
            s.bind((host, port))
        except OSError as e:
            raise ConfigError(
                f"port {port} on {host} is in use ({e.strerror}); is another rerun server running?"
            ) from None


def _wait_for_port(host: str, port: int, process: subprocess.Popen[bytes], *, timeout: float) -> bool:
    """Whether something accepts TCP connections on ``host:port`` before ``timeout`` seconds
    pass (False as soon as ``process`` has ended)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        try:
            with socket.create_connection((host, port), timeout=0.5):
                return True
        except OSError:
            time.sleep(0.1)
    return False


class _RerunAction(argparse.Action):
    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: str | Sequence[Any] | None,
        option_string: str | None = None,
    ) -> None:
        vals = list(values) if isinstance(values, list) else [values]
        mode = vals[0]
        if mode not in MODES:
            parser.error(f"{option_string}: unknown mode {mode!r}; expected off, spawn, serve or save PATH")
        if mode == "save" and len(vals) != 2:
            parser.error(f"{option_string} save needs a PATH")
        if mode != "save" and len(vals) != 1:
            parser.error(f"{option_string} {mode} takes no PATH")
        setattr(namespace, self.dest, tuple(vals))


def add_rerun_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--rerun off|spawn|serve|save PATH`` (default off) to a command's parser."""
    parser.add_argument(
        "--rerun",
        nargs="+",
        action=_RerunAction,
        default=("off",),
        metavar="MODE",
        help=(
            "stream to the rerun viewer: off (default), spawn, serve (a web viewer; prints its page), "
            "or save PATH (.rrd)"
        ),
    )
    parser.add_argument(
        "--rerun-host",
        default="127.0.0.1",
        metavar="HOST",
        help=(
            "the address --rerun serve listens on "
            "(default 127.0.0.1, this machine only; 0.0.0.0 shares it with the network)"
        ),
    )


def viewer_from_arg(value: Sequence[str], *, application_id: str = "devdraw", host: str = "127.0.0.1") -> Viewer:
    """The :class:`Viewer` for a parsed ``--rerun`` value, e.g. ``("save", "run.rrd")``, serving
    on ``host`` (``--rerun-host``) in mode ``serve``."""
    vals = list(value)
    if not vals:
        raise ConfigError("--rerun needs a mode")
    return Viewer(vals[0], path=vals[1] if len(vals) > 1 else None, application_id=application_id, host=host)


def read_recording_entities(path: str | os.PathLike[str]) -> dict[str, int]:
    """Entity paths in a saved ``.rrd`` recording and how many rows each holds (rerun's
    ``rerun.chunk.RrdReader``); rerun's own properties are left out."""
    from rerun.chunk import RrdReader

    counts: dict[str, int] = {}
    for chunk in RrdReader(os.fspath(path)).stream().to_chunks():
        entity = chunk.entity_path
        if entity.startswith("/__"):
            continue
        counts[entity] = counts.get(entity, 0) + chunk.num_rows
    return counts


def read_recording_views(path: str | os.PathLike[str]) -> int:
    """How many views the layout saved with an ``.rrd`` recording holds (its blueprint's
    ``/view/…`` entities; 0 without a layout)."""
    from rerun.chunk import RrdReader

    reader = RrdReader(os.fspath(path))
    views: set[str] = set()
    for store in reader.blueprints():
        for chunk in reader.stream(store=store).to_chunks():
            parts = chunk.entity_path.strip("/").split("/")
            if len(parts) == 2 and parts[0] == "view":
                views.add(parts[1])
    return len(views)
