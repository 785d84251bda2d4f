"""The :class:`Viewer`: a rerun recording stream in one of :data:`MODES`, or nothing, and what it
logs (images, scalars, points, lines, boxes, ellipsoids, capsules, cylinders, a pinhole camera, text,
the layout of the viewer's panels). rerun itself is imported only when a viewer is on."""

from __future__ import annotations

import os
import subprocess
import tempfile
import urllib.parse
from collections.abc import Sequence
from types import TracebackType
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from devdraw.errors import ConfigError, ShapeError
from devdraw.viz.conversions import _colors, _z_to, matrix_to_quaternion
from devdraw.viz.server import _check_free, _rerun_binary, _wait_for_port

if TYPE_CHECKING:  # rerun is imported only when a viewer is on (start-up time)
    import rerun as rr

__all__ = ["MODES", "Viewer"]


MODES: tuple[str, ...] = ("off", "save", "spawn", "serve")
"""How a :class:`Viewer` streams."""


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
