"""Where each primitive can appear in a rendered image: the camera as plain floats (:class:`View`)
and each primitive's pixel rectangle (:func:`prepare`), so that the renderer intersects a
primitive only with the rays inside its projected bounding rectangle. These run once per
primitive and frame, with plain Python floats."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from devdraw.viewpoint.world.primitives import Camera, Capsule, Cylinder, Disk, Ellipsoid, Primitive

__all__ = ["NEAR", "Vec", "vec", "dot3", "View", "prepare"]

NEAR = 1e-3
"""The nearest distance (metres, along a ray or the optical axis) at which a surface is seen."""

Vec = tuple[float, float, float]
"""A point or direction (x, y, z) as plain floats."""


def vec(x: npt.ArrayLike) -> Vec:
    """``x`` (3,) as a :data:`Vec`."""
    a, b, c = np.asarray(x, dtype=np.float64).tolist()
    return a, b, c


def dot3(a: Vec, b: Vec) -> float:
    """The dot product of two :data:`Vec`."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


class View:
    """The camera as plain floats: position, axes (forward, left, up), focal lengths, size."""

    def __init__(self, cam: Camera) -> None:
        self.pos = vec(cam.position)
        r = np.asarray(cam.rotation, dtype=np.float64)
        self.axes = (vec(r[:, 0]), vec(r[:, 1]), vec(r[:, 2]))
        self.fx, self.fy = cam.focal
        self.width, self.height = cam.width, cam.height

    def to_cam(self, p: Vec) -> Vec:
        d = (p[0] - self.pos[0], p[1] - self.pos[1], p[2] - self.pos[2])
        return dot3(d, self.axes[0]), dot3(d, self.axes[1]), dot3(d, self.axes[2])

    def dir_to_cam(self, v: Vec) -> Vec:
        return dot3(v, self.axes[0]), dot3(v, self.axes[1]), dot3(v, self.axes[2])

    def clamp(self, e: tuple[float, float, float, float]) -> tuple[int, int, int, int] | None:
        u0, u1 = max(int(math.floor(e[0])), 0), min(int(math.ceil(e[1])) + 1, self.width)
        v0, v1 = max(int(math.floor(e[2])), 0), min(int(math.ceil(e[3])) + 1, self.height)
        return (u0, u1, v0, v1) if (u1 > u0 and v1 > v0) else None

    def sphere_extent(self, c: Vec, radius: float) -> tuple[float, float, float, float]:
        """Pixel bounds (u_lo, u_hi, v_lo, v_hi), unclipped, of a sphere in camera coordinates
        lying in front of the camera: the planes through the optical centre that hold the other
        image axis and touch the sphere."""
        x = c[0]
        out = []
        for lat, f, n in ((c[1], self.fx, self.width), (c[2], self.fy, self.height)):
            alpha = math.atan2(lat, x)
            beta = math.asin(min(radius / math.hypot(x, lat), 1.0))
            out += [0.5 * n - f * math.tan(alpha + beta), 0.5 * n - f * math.tan(alpha - beta)]
        return out[0], out[1], out[2], out[3]

    def sphere_rect(self, c: Vec, radius: float) -> tuple[int, int, int, int] | None:
        """Pixel rectangle (u0, u1, v0, v1) holding a sphere in camera coordinates, or None if
        it is out of view (the whole image if it reaches the camera)."""
        if c[0] + radius <= NEAR:
            return None
        if c[0] - radius <= NEAR:
            return 0, self.width, 0, self.height
        return self.clamp(self.sphere_extent(c, radius))

    def in_view(self, c: Vec, radius: float) -> bool:
        """A cheap test: could a sphere in camera coordinates be seen at all?"""
        if c[0] + radius <= NEAR:
            return False
        if c[0] - radius <= NEAR:
            return True
        return self.sphere_rect(c, radius) is not None


def _ellipsoid_rect(view: View, p: Ellipsoid) -> tuple[int, int, int, int] | None:
    """Exact pixel bounds of an ellipsoid's image.

    A plane through the optical centre, y = k x (or z = k x), touches the ellipsoid {c + A s :
    |s| <= 1} (camera coordinates) where (c_y - k c_x)^2 = n^T A A^T n with n = (-k, 1, 0): a
    quadratic in the slope k.
    """
    c = view.to_cam(vec(p.center))
    half = vec(p.half_sizes)
    rmax = max(half)
    if not view.in_view(c, rmax):
        return None
    rot = np.asarray(p.rotation, dtype=np.float64)
    cols = [view.dir_to_cam(vec(rot[:, j])) for j in range(3)]
    # A = C^T R diag(half): column j is half_j times the camera-frame axis j
    a_cols = [(cols[j][0] * half[j], cols[j][1] * half[j], cols[j][2] * half[j]) for j in range(3)]

    def s(i: int, k: int) -> float:
        return a_cols[0][i] * a_cols[0][k] + a_cols[1][i] * a_cols[1][k] + a_cols[2][i] * a_cols[2][k]

    cx = c[0]
    qa = cx * cx - s(0, 0)
    if cx <= 0.0 or qa <= 1e-12:
        return view.sphere_rect(c, rmax)
    out = []
    for i, f, n in ((1, view.fx, view.width), (2, view.fy, view.height)):
        qb = cx * c[i] - s(0, i)
        qc = c[i] * c[i] - s(i, i)
        root = math.sqrt(max(qb * qb - qa * qc, 0.0))
        out += [0.5 * n - f * (qb + root) / qa, 0.5 * n - f * (qb - root) / qa]
    return view.clamp((out[0], out[1], out[2], out[3]))


def prepare(p: Primitive, view: View) -> tuple[Primitive, tuple[int, int, int, int]] | None:
    """The primitive clipped to what can be in front of the camera, and its pixel rectangle."""
    if isinstance(p, Ellipsoid):
        rect = _ellipsoid_rect(view, p)
    elif isinstance(p, Capsule | Cylinder):
        a, b = vec(p.a), vec(p.b)
        ca, cb = view.to_cam(a), view.to_cam(b)
        r = float(p.radius)
        # a capsule is the hull of its end spheres, and so is its image (a cylinder lies inside
        # that capsule); a capsule reaching behind the camera is cut off there
        margin = r + 0.005
        if ca[0] < margin and cb[0] < margin:
            return None
        if ca[0] < margin or cb[0] < margin:
            if isinstance(p, Cylinder):
                return p, (0, view.width, 0, view.height)
            s = (margin - ca[0]) / (cb[0] - ca[0])
            cut = np.array([a[k] + s * (b[k] - a[k]) for k in range(3)])
            p = Capsule(cut, p.b, r, p.color, p.label) if ca[0] < margin else Capsule(p.a, cut, r, p.color, p.label)
            ca, cb = view.to_cam(vec(p.a)), view.to_cam(vec(p.b))
        ea, eb = view.sphere_extent(ca, r), view.sphere_extent(cb, r)
        rect = view.clamp((min(ea[0], eb[0]), max(ea[1], eb[1]), min(ea[2], eb[2]), max(ea[3], eb[3])))
    elif isinstance(p, Disk):
        rect = view.sphere_rect(view.to_cam(vec(p.center)), float(p.radius))
    else:
        half = np.asarray(p.half_sizes, dtype=np.float64)
        c = view.to_cam(vec(p.center))
        if not view.in_view(c, float(np.linalg.norm(half))):
            return None
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
        corners = np.asarray(p.center) + (signs * half) @ np.asarray(p.rotation).T
        cc = (corners - np.asarray(view.pos)) @ np.asarray(view.axes).T
        if np.all(cc[:, 0] > NEAR):
            u = 0.5 * view.width - view.fx * cc[:, 1] / cc[:, 0]
            v = 0.5 * view.height - view.fy * cc[:, 2] / cc[:, 0]
            rect = view.clamp((float(u.min()), float(u.max()), float(v.min()), float(v.max())))
        else:
            rect = view.sphere_rect(c, float(np.linalg.norm(half)))
    return None if rect is None else (p, rect)
