"""The action planes of paper 2's cycle: each phase's contacts happen in one vertical plane
(:class:`Plane`), with a horizontal unit vector ``e_u`` and the vertical; a point (u, v, w) of a
plane is ``origin + u e_u + v z + w n`` with ``n = e_u x z``. Here too: a toy's outline in a
plane (:func:`silhouette`), the toy's yaw at the demonstrator's and at the robot's spot, and the
planes of the demonstration and of the robot's action."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from devdraw.errors import ConfigError
from devdraw.viewpoint.world.scene import (
    ROBOT_WORKSPOT,
    TABLE_HEIGHT,
    ObjectModel,
    demonstrator_frame,
    demonstrator_workspot,
    rot_z,
)

__all__ = [
    "Plane",
    "Silhouette",
    "silhouette",
    "object_yaw_demonstration",
    "OBJECT_YAW_ROBOT",
    "demonstration_plane",
    "robot_plane",
]


@dataclass(frozen=True)
class Plane:
    """A vertical action plane: ``origin`` (3,) on the table top, horizontal unit ``e_u`` (3,)."""

    origin: np.ndarray
    e_u: np.ndarray

    @property
    def normal(self) -> np.ndarray:
        """The plane's normal n = e_u x z (3,)."""
        return np.cross(self.e_u, [0.0, 0.0, 1.0])

    def to_plane(self, points: np.ndarray) -> np.ndarray:
        """World points (..., 3) to plane coordinates (..., 3): (u, v, w)."""
        d = np.asarray(points, dtype=np.float64) - self.origin
        return np.stack([d @ self.e_u, d[..., 2], d @ self.normal], axis=-1)

    def to_world(self, uvw: np.ndarray) -> np.ndarray:
        """Plane coordinates (..., 2) or (..., 3) (u, v[, w]) to world points (..., 3)."""
        c = np.asarray(uvw, dtype=np.float64)
        w = c[..., 2:3] if c.shape[-1] == 3 else 0.0
        return self.origin + c[..., 0:1] * self.e_u + c[..., 1:2] * np.array([0.0, 0.0, 1.0]) + w * self.normal


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (K, 2) of 2-D points, counterclockwise (Andrew's monotone chain)."""
    pts = np.unique(np.round(np.asarray(points, dtype=np.float64), 9), axis=0)
    if len(pts) < 3:
        return pts

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[np.ndarray] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[np.ndarray] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


@dataclass(frozen=True)
class Silhouette:
    """A toy's outline in an action plane, in its own frame (origin = the toy's origin).

    ``hull`` (K, 2) counterclockwise (u, v) metres; ``bottom`` the lowest v (negative).
    """

    hull: np.ndarray
    bottom: float

    def top_at(self, u: float) -> float:
        """The highest v of the outline above ``u``."""
        return self._span_v(u)[1]

    def width_at(self, v: float) -> tuple[float, float]:
        """(u_min, u_max) of the outline at height ``v``."""
        h = self.hull
        hits = []
        for a, b in zip(h, np.roll(h, -1, axis=0), strict=True):
            if (a[1] - v) * (b[1] - v) <= 0 and a[1] != b[1]:
                s = (v - a[1]) / (b[1] - a[1])
                hits.append(a[0] + s * (b[0] - a[0]))
        if not hits:
            raise ConfigError(f"height {v} m is outside the toy's outline")
        return min(hits), max(hits)

    def distance(self, point: npt.ArrayLike) -> float:
        """How far a point (u, v) outside the outline lies from it, metres (0 inside)."""
        p = np.asarray(point, dtype=np.float64)
        a = self.hull
        ab = np.roll(a, -1, axis=0) - a
        if np.all(ab[:, 0] * (p[1] - a[:, 1]) - ab[:, 1] * (p[0] - a[:, 0]) >= 0):  # left of every edge
            return 0.0
        s = np.clip(np.sum((p - a) * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
        return float(np.min(np.linalg.norm(a + s[:, None] * ab - p, axis=1)))

    def beside(self, v: float, distance: float) -> tuple[float, float]:
        """(u_min, u_max): where points at height ``v`` lie ``distance`` metres from the outline,
        on either side of it (the centres of circles of that radius touching it from the sides)."""
        out = []
        for sign, edge in zip((-1.0, 1.0), self.width_at(v), strict=True):
            lo, hi = 0.0, float(distance)  # how far out from the outline's edge at v
            while self.distance((edge + sign * hi, v)) < distance:  # where the outline slants away
                lo, hi = hi, 2.0 * hi
            for _ in range(60):  # the distance grows outwards (a convex outline): bisection
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if self.distance((edge + sign * mid, v)) < distance else (lo, mid)
            out.append(edge + sign * hi)
        return out[0], out[1]

    def _span_v(self, u: float) -> tuple[float, float]:
        h = self.hull
        hits = []
        for a, b in zip(h, np.roll(h, -1, axis=0), strict=True):
            if (a[0] - u) * (b[0] - u) <= 0 and a[0] != b[0]:
                s = (u - a[0]) / (b[0] - a[0])
                hits.append(a[1] + s * (b[1] - a[1]))
        if not hits:
            raise ConfigError(f"u = {u} m is outside the toy's outline")
        return min(hits), max(hits)


def silhouette(model: ObjectModel, yaw: float, e_u: np.ndarray) -> Silhouette:
    """The outline of ``model`` turned by ``yaw`` radians about the vertical, seen in a plane
    whose horizontal axis is ``e_u`` (3,)."""
    pts = model.surface @ rot_z(yaw).T
    uv = np.stack([pts @ np.asarray(e_u, dtype=np.float64), pts[:, 2]], axis=1)
    hull = _convex_hull(uv)
    return Silhouette(hull=hull, bottom=float(hull[:, 1].min()))


def object_yaw_demonstration(theta_deg: float) -> float:
    """Yaw (radians) of the toy at the demonstrator's spot: it faces the demonstrator."""
    return float(np.deg2rad(theta_deg) + np.pi)


OBJECT_YAW_ROBOT = float(np.pi)
"""Yaw of the toy at the robot's spot: it faces the robot."""


def demonstration_plane(theta_deg: float) -> Plane:
    """The plane of the demonstration: through the demonstrator's spot, along their right."""
    _, _, right = demonstrator_frame(theta_deg)
    spot = demonstrator_workspot(theta_deg)
    return Plane(origin=np.array([spot[0], spot[1], TABLE_HEIGHT]), e_u=right)


def robot_plane() -> Plane:
    """The plane of the robot's action: through its spot, along its left (+y)."""
    return Plane(origin=np.array([ROBOT_WORKSPOT[0], ROBOT_WORKSPOT[1], TABLE_HEIGHT]), e_u=np.array([0.0, 1.0, 0.0]))
