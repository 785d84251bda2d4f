"""A small vectorised software renderer: analytic primitives seen through a pinhole camera.

Each pixel casts one ray through its centre; every primitive (ellipsoid, oriented box, capsule,
capped cylinder) is intersected in closed form with the rays inside its projected bounding
rectangle only, and a depth buffer (the distance along the optical axis) keeps the nearest
surface, so occlusion is exact per pixel. Shading is Lambertian under one fixed light plus a
little light from the camera; the table can receive soft blob shadows. A ground plane and a
plain backdrop fill the rest. Output: RGB uint8 (height, width, 3).

Frames: world coordinates in metres; a :class:`Camera` has a position and a rotation whose
columns are its forward (optical axis), left and up directions. Image coordinates: u to the
right, v down, pixel (i, j) centred at (i + 0.5, j + 0.5), principal point at the image centre.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Literal, overload

import numpy as np
import numpy.typing as npt

from devdraw.errors import ConfigError, ShapeError

__all__ = [
    "Camera",
    "Ellipsoid",
    "Box",
    "Capsule",
    "Cylinder",
    "Disk",
    "Primitive",
    "BlobShadow",
    "Scene",
    "render",
    "LABEL_BACKGROUND",
]

LABEL_BACKGROUND = 0
"""The label of pixels that see no primitive (floor or backdrop)."""

_NEAR = 1e-3
_FAR = 1e4  # stands in for "no hit" where arithmetic needs a finite distance
_LIGHT = np.array([-0.35, 0.45, 1.0]) / np.linalg.norm([-0.35, 0.45, 1.0])


@dataclass(frozen=True)
class Camera:
    """A pinhole camera.

    ``position`` (3,) metres; ``rotation`` (3, 3), columns forward, left, up; ``width`` and
    ``height`` in pixels; ``hfov`` and ``vfov`` the full horizontal and vertical fields of view
    in radians (focal lengths fx = (width/2)/tan(hfov/2), fy = (height/2)/tan(vfov/2) pixels).
    """

    position: np.ndarray
    rotation: np.ndarray
    width: int
    height: int
    hfov: float
    vfov: float

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise ConfigError(f"image size must be positive, got {self.width}x{self.height}")
        if not (0.0 < self.hfov < np.pi and 0.0 < self.vfov < np.pi):
            raise ConfigError("fields of view must lie in (0, pi) radians")

    @property
    def focal(self) -> tuple[float, float]:
        """Focal lengths (fx, fy) in pixels."""
        return (0.5 * self.width / np.tan(0.5 * self.hfov), 0.5 * self.height / np.tan(0.5 * self.vfov))

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Project world points (N, 3) to pixels: returns (uv (N, 2), depth (N,)) in pixels and metres.

        ``depth`` is the distance along the optical axis; points with depth <= 0 lie behind the
        camera and their uv are meaningless.
        """
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if p.shape[-1] != 3:
            raise ShapeError(f"points must have shape (N, 3), got {p.shape}")
        c = (p - self.position) @ self.rotation
        fx, fy = self.focal
        depth = c[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = 0.5 * self.width - fx * c[:, 1] / depth
            v = 0.5 * self.height - fy * c[:, 2] / depth
        return np.stack([u, v], axis=1), depth


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid (a sphere when the half sizes agree): centre (3,), half sizes (3,) along the
    columns of ``rotation`` (3, 3); ``color`` RGB in [0, 1]; ``label`` an integer id."""

    center: np.ndarray
    half_sizes: np.ndarray
    rotation: np.ndarray
    color: tuple[float, float, float]
    label: int = 1


@dataclass(frozen=True)
class Box:
    """An oriented box: centre (3,), half sizes (3,) along the columns of ``rotation`` (3, 3)."""

    center: np.ndarray
    half_sizes: np.ndarray
    rotation: np.ndarray
    color: tuple[float, float, float]
    label: int = 1


@dataclass(frozen=True)
class Capsule:
    """A capsule: the points within ``radius`` metres of the segment from ``a`` (3,) to ``b`` (3,)."""

    a: np.ndarray
    b: np.ndarray
    radius: float
    color: tuple[float, float, float]
    label: int = 1


@dataclass(frozen=True)
class Cylinder:
    """A capped cylinder of ``radius`` whose axis runs from ``a`` (3,) to ``b`` (3,).

    ``receives_shadows``: whether the scene's blob shadows darken its surface (the table).
    """

    a: np.ndarray
    b: np.ndarray
    radius: float
    color: tuple[float, float, float]
    label: int = 1
    receives_shadows: bool = False


@dataclass(frozen=True)
class Disk:
    """A horizontal disc facing up (a table top): centre (3,) metres, ``radius`` metres.

    ``receives_shadows``: whether the scene's blob shadows darken it.
    """

    center: np.ndarray
    radius: float
    color: tuple[float, float, float]
    label: int = 1
    receives_shadows: bool = False


Primitive = Ellipsoid | Box | Capsule | Cylinder | Disk


@dataclass(frozen=True)
class BlobShadow:
    """A soft dark disc cast straight down on the surfaces that receive shadows: centre (x, y)
    metres, radius metres, strength in [0, 1], and the height (metres) of the receiving surface."""

    center: tuple[float, float]
    radius: float
    strength: float
    height: float = 0.0


@dataclass
class Scene:
    """What to draw: primitives, shadows on receiving surfaces, a ground plane and a backdrop."""

    primitives: list[Primitive] = field(default_factory=list)
    shadows: list[BlobShadow] = field(default_factory=list)
    floor_height: float = -0.45
    floor_color: tuple[float, float, float] = (0.42, 0.42, 0.45)
    backdrop_color: tuple[float, float, float] = (0.80, 0.82, 0.85)


@lru_cache(maxsize=8)
def _camera_rays(width: int, height: int, hfov: float, vfov: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit ray directions in the camera frame, channels first (3, H, W) float32, and their
    forward components (H, W) (depth along the optical axis per unit of ray length)."""
    fx = 0.5 * width / np.tan(0.5 * hfov)
    fy = 0.5 * height / np.tan(0.5 * vfov)
    uu, vv = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    d = np.stack([np.ones_like(uu), -(uu - 0.5 * width) / fx, -(vv - 0.5 * height) / fy])
    n = np.sqrt(np.sum(d * d, axis=0))
    unit = (d / n).astype(np.float32)
    fwd = (1.0 / n).astype(np.float32)
    unit.setflags(write=False)
    fwd.setflags(write=False)
    return unit, fwd


# --- screen bounds (plain floats: these run once per primitive and frame) -----------------------

Vec = tuple[float, float, float]


def _v(x: npt.ArrayLike) -> Vec:
    a, b, c = np.asarray(x, dtype=np.float64).tolist()
    return a, b, c


def _dot3(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


class _View:
    """The camera as plain floats: position, axes (forward, left, up), focal lengths, size."""

    def __init__(self, cam: Camera) -> None:
        self.pos = _v(cam.position)
        r = np.asarray(cam.rotation, dtype=np.float64)
        self.axes = (_v(r[:, 0]), _v(r[:, 1]), _v(r[:, 2]))
        self.fx, self.fy = cam.focal
        self.width, self.height = cam.width, cam.height

    def to_cam(self, p: Vec) -> Vec:
        d = (p[0] - self.pos[0], p[1] - self.pos[1], p[2] - self.pos[2])
        return _dot3(d, self.axes[0]), _dot3(d, self.axes[1]), _dot3(d, self.axes[2])

    def dir_to_cam(self, v: Vec) -> Vec:
        return _dot3(v, self.axes[0]), _dot3(v, self.axes[1]), _dot3(v, self.axes[2])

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
        if c[0] + radius <= _NEAR:
            return None
        if c[0] - radius <= _NEAR:
            return 0, self.width, 0, self.height
        return self.clamp(self.sphere_extent(c, radius))

    def in_view(self, c: Vec, radius: float) -> bool:
        """A cheap test: could a sphere in camera coordinates be seen at all?"""
        if c[0] + radius <= _NEAR:
            return False
        if c[0] - radius <= _NEAR:
            return True
        return self.sphere_rect(c, radius) is not None


def _ellipsoid_rect(view: _View, p: Ellipsoid) -> tuple[int, int, int, int] | None:
    """Exact pixel bounds of an ellipsoid's image.

    A plane through the optical centre, y = k x (or z = k x), touches the ellipsoid {c + A s :
    |s| <= 1} (camera coordinates) where (c_y - k c_x)^2 = n^T A A^T n with n = (-k, 1, 0): a
    quadratic in the slope k.
    """
    c = view.to_cam(_v(p.center))
    half = _v(p.half_sizes)
    rmax = max(half)
    if not view.in_view(c, rmax):
        return None
    rot = np.asarray(p.rotation, dtype=np.float64)
    cols = [view.dir_to_cam(_v(rot[:, j])) for j in range(3)]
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


def _prepare(p: Primitive, view: _View) -> tuple[Primitive, tuple[int, int, int, int]] | None:
    """The primitive clipped to what can be in front of the camera, and its pixel rectangle."""
    if isinstance(p, Ellipsoid):
        rect = _ellipsoid_rect(view, p)
    elif isinstance(p, Capsule | Cylinder):
        a, b = _v(p.a), _v(p.b)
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
            ca, cb = view.to_cam(_v(p.a)), view.to_cam(_v(p.b))
        ea, eb = view.sphere_extent(ca, r), view.sphere_extent(cb, r)
        rect = view.clamp((min(ea[0], eb[0]), max(ea[1], eb[1]), min(ea[2], eb[2]), max(ea[3], eb[3])))
    elif isinstance(p, Disk):
        rect = view.sphere_rect(view.to_cam(_v(p.center)), float(p.radius))
    else:
        half = np.asarray(p.half_sizes, dtype=np.float64)
        c = view.to_cam(_v(p.center))
        if not view.in_view(c, float(np.linalg.norm(half))):
            return None
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
        corners = np.asarray(p.center) + (signs * half) @ np.asarray(p.rotation).T
        cc = (corners - np.asarray(view.pos)) @ np.asarray(view.axes).T
        if np.all(cc[:, 0] > _NEAR):
            u = 0.5 * view.width - view.fx * cc[:, 1] / cc[:, 0]
            v = 0.5 * view.height - view.fy * cc[:, 2] / cc[:, 0]
            rect = view.clamp((float(u.min()), float(u.max()), float(v.min()), float(v.max())))
        else:
            rect = view.sphere_rect(c, float(np.linalg.norm(half)))
    return None if rect is None else (p, rect)


# --- surfaces -----------------------------------------------------------------------------------
#
# Ray directions travel as tuples of three float32 arrays (x, y, z components): numpy runs
# fastest on long contiguous loops, not on a trailing axis of length 3. Geometry constants enter
# as Python floats so that the arithmetic stays in float32.
#
# Each surface function takes a primitive, the camera position and the rays of its rectangle and
# returns (t, light): t the distance to the nearest hit along each unit ray (inf for a miss), and
# light(t) the shading intensity of the rectangle's rays hitting at (finite) distances t, from
# quantities the hit test already has.

Rays = tuple[np.ndarray, np.ndarray, np.ndarray]
Shading = Callable[[np.ndarray], np.ndarray]
"""light(t): the light intensity of a rectangle's rays that hit at distances t (the rectangle's shape)."""
Hit = tuple[np.ndarray, Shading]
"""(t, light): distances to the nearest hit along each ray of a rectangle (inf for a miss), and the shading."""
_AMBIENT, _DIFFUSE, _FACING = 0.30, 0.55, 0.20


def _where(cond: np.ndarray, a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    """``np.where(cond, a, b)`` in float32; a masked copy is several times faster for the
    region-shaped masks of a rendering."""
    out = np.full(cond.shape, b, dtype=np.float32) if np.ndim(b) == 0 else np.array(b, dtype=np.float32)
    np.copyto(out, a, where=cond)
    return out


def _dot(d: Rays, v: Vec) -> np.ndarray:
    return d[0] * v[0] + d[1] * v[1] + d[2] * v[2]


def _columns(rot: np.ndarray) -> tuple[Vec, Vec, Vec]:
    r = np.asarray(rot, dtype=np.float64)
    return _v(r[:, 0]), _v(r[:, 1]), _v(r[:, 2])


def _light(n_dot_l: np.ndarray | float, n_dot_view: np.ndarray) -> np.ndarray:
    """Ambient + Lambert under the fixed light + a little light from the camera, from the unit
    normal's products with the light direction and with the direction towards the camera."""
    return _AMBIENT + _DIFFUSE * np.maximum(n_dot_l, 0.0) + _FACING * np.maximum(n_dot_view, 0.0)


_LIGHT_V = _v(_LIGHT)


def _ellipsoid(p: Ellipsoid, o: Vec, d: Rays) -> Hit:
    rot = np.asarray(p.rotation, dtype=np.float64)
    inv_a = (1.0 / np.asarray(p.half_sizes, dtype=np.float64)).tolist()
    rel = (o[0] - float(p.center[0]), o[1] - float(p.center[1]), o[2] - float(p.center[2]))
    cols = _columns(rot)
    oc = [_dot3(rel, cols[k]) * inv_a[k] for k in range(3)]
    dl = [_dot(d, cols[k]) * inv_a[k] for k in range(3)]  # ray directions in the unit-sphere frame
    qa = dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2]
    qb = dl[0] * oc[0] + dl[1] * oc[1] + dl[2] * oc[2]
    disc = qb * qb - qa * (oc[0] ** 2 + oc[1] ** 2 + oc[2] ** 2 - 1.0)
    t = (-qb - np.sqrt(np.maximum(disc, 0.0))) / qa
    t = _where((disc >= 0.0) & (t > _NEAR), t, np.inf)
    # the normal is R g with g = s / a, s the hit on the unit sphere; n.L = g . R^T L, n.d = s . dl
    l_loc = [_dot3(_LIGHT_V, cols[k]) for k in range(3)]

    def light(ts: np.ndarray) -> np.ndarray:
        dls = dl
        sv = [oc[k] + ts * dls[k] for k in range(3)]
        g = [sv[k] * inv_a[k] for k in range(3)]
        inv = 1.0 / np.sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2])
        n_l = (g[0] * l_loc[0] + g[1] * l_loc[1] + g[2] * l_loc[2]) * inv
        n_v = -(sv[0] * dls[0] + sv[1] * dls[1] + sv[2] * dls[2]) * inv
        return _light(n_l, n_v)

    return t, light


def _box(p: Box, o: Vec, d: Rays) -> Hit:
    cols = _columns(p.rotation)
    a = _v(p.half_sizes)
    rel = (o[0] - float(p.center[0]), o[1] - float(p.center[1]), o[2] - float(p.center[2]))
    ol = [_dot3(rel, cols[k]) for k in range(3)]
    dl = [_dot(d, cols[k]) for k in range(3)]
    # slabs: the ray is inside the box between the largest entry and the smallest exit distance
    tnear = np.full(dl[0].shape, -np.inf, dtype=np.float32)
    tfar = np.full(dl[0].shape, np.inf, dtype=np.float32)
    axis = np.zeros(dl[0].shape, dtype=np.float32)  # the axis of the face entered
    for k in range(3):
        inv = 1.0 / _where(np.abs(dl[k]) < 1e-12, 1e-12, dl[k])
        t1 = (-a[k] - ol[k]) * inv
        t2 = (a[k] - ol[k]) * inv
        tn = np.minimum(t1, t2)
        if k:
            axis = _where(tn > tnear, float(k), axis)
        tnear = np.maximum(tnear, tn)
        tfar = np.minimum(tfar, np.maximum(t1, t2))
    t = _where((tnear <= tfar) & (tnear > _NEAR), tnear, np.inf)
    l_loc = [_dot3(_LIGHT_V, cols[k]) for k in range(3)]

    def light(ts: np.ndarray) -> np.ndarray:
        # the face entered on axis k faces against the ray: n = -sign(dl_k) R e_k
        out = _light(-np.sign(dl[0]) * l_loc[0], np.abs(dl[0]))
        for k in (1, 2):
            out = _where(axis == k, _light(-np.sign(dl[k]) * l_loc[k], np.abs(dl[k])), out)
        return out

    return t, light


def _capsule(p: Capsule, o: Vec, d: Rays) -> Hit:
    a, b, r = _v(p.a), _v(p.b), float(p.radius)
    ba = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    oa = (o[0] - a[0], o[1] - a[1], o[2] - a[2])
    ob = (o[0] - b[0], o[1] - b[1], o[2] - b[2])
    baba, baoa, oaoa, obob = _dot3(ba, ba), _dot3(ba, oa), _dot3(oa, oa), _dot3(ob, ob)
    bard = _dot(d, ba)
    rdoa = _dot(d, oa)
    k2 = baba - bard * bard
    k1 = baba * rdoa - baoa * bard
    h = k1 * k1 - k2 * (baba * oaoa - baoa * baoa - r * r * baba)
    degenerate = np.abs(k2) < 1e-9
    t_body = (-k1 - np.sqrt(np.maximum(h, 0.0))) / _where(degenerate, 1.0, k2)
    y = baoa + t_body * bard
    body = (h >= 0.0) & ~degenerate & (y > 0.0) & (y < baba)
    # the end caps: the sphere at a where y <= 0, else the one at b
    at_a = y <= 0.0
    b2 = _where(at_a, rdoa, _dot(d, ob))
    h2 = b2 * b2 - (_where(at_a, oaoa, obob) - r * r)
    t_cap = _where((h >= 0.0) & (h2 > 0.0), -b2 - np.sqrt(np.maximum(h2, 0.0)), np.inf)
    t = _where(body, t_body, t_cap)
    t = _where(t > _NEAR, t, np.inf)
    # the normal n = oa + t d - s ba (s the closest point on the axis) has length r everywhere
    oa_l, ba_l, inv_r = _dot3(oa, _LIGHT_V), _dot3(ba, _LIGHT_V), 1.0 / r

    def light(ts: np.ndarray) -> np.ndarray:
        bd = bard
        s = np.clip((baoa + ts * bd) * (1.0 / baba), 0.0, 1.0)
        d_l = d[0] * _LIGHT_V[0] + d[1] * _LIGHT_V[1] + d[2] * _LIGHT_V[2]
        n_l = (oa_l + ts * d_l - s * ba_l) * inv_r
        n_v = -(rdoa + ts - s * bd) * inv_r
        return _light(n_l, n_v)

    return t, light


def _cylinder(p: Cylinder, o: Vec, d: Rays) -> Hit:
    a, b, r = _v(p.a), _v(p.b), float(p.radius)
    ba = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    oc = (o[0] - a[0], o[1] - a[1], o[2] - a[2])
    baba, baoc, ococ = _dot3(ba, ba), _dot3(ba, oc), _dot3(oc, oc)
    bard = _dot(d, ba)
    rdoc = _dot(d, oc)
    k2 = baba - bard * bard
    k1 = baba * rdoc - baoc * bard
    h = k1 * k1 - k2 * (baba * ococ - baoc * baoc - r * r * baba)
    ok = h >= 0.0
    sh = np.sqrt(np.maximum(h, 0.0))
    degenerate = np.abs(k2) < 1e-9
    t_side = (-k1 - sh) / _where(degenerate, 1.0, k2)
    y = baoc + t_side * bard
    side = ok & ~degenerate & (y > 0.0) & (y < baba)
    below = y < 0.0
    t_cap = (_where(below, 0.0, baba) - baoc) / _where(np.abs(bard) < 1e-9, 1e-9, bard)
    cap = ok & (np.abs(k1 + k2 * t_cap) < sh)
    t = _where(side, t_side, _where(cap, t_cap, np.inf))
    t = _where(t > _NEAR, t, np.inf)
    oc_l, ba_l, inv_r, inv_len = _dot3(oc, _LIGHT_V), _dot3(ba, _LIGHT_V), 1.0 / r, 1.0 / math.sqrt(baba)

    def light(ts: np.ndarray) -> np.ndarray:
        bd = bard
        sd = side
        # the side: n = oc + t d - ba (y / baba), of length r; the caps: n = -/+ ba / |ba|
        f = (baoc + ts * bd) * (1.0 / baba)
        d_l = d[0] * _LIGHT_V[0] + d[1] * _LIGHT_V[1] + d[2] * _LIGHT_V[2]
        side_light = _light((oc_l + ts * d_l - f * ba_l) * inv_r, -(rdoc + ts - f * bd) * inv_r)
        sign = _where(below, -1.0, 1.0)
        cap_light = _light(sign * (ba_l * inv_len), -sign * bd * inv_len)
        return _where(sd, side_light, cap_light)

    return t, light


def _disk(p: Disk, o: Vec, d: Rays) -> Hit:
    cx, cy, cz = _v(p.center)
    if o[2] <= cz:  # seen from below: never hit, never shaded
        return np.full(d[0].shape, np.inf, dtype=np.float32), lambda ts: np.ones_like(ts)
    t = (cz - o[2]) / np.minimum(d[2], -1e-12)
    hx = (o[0] - cx) + t * d[0]
    hy = (o[1] - cy) + t * d[1]
    t = _where((t > _NEAR) & (hx * hx + hy * hy <= float(p.radius) ** 2), t, np.inf)

    def light(ts: np.ndarray) -> np.ndarray:
        return _light(_LIGHT_V[2], -d[2])  # facing straight up

    return t, light


def _surface(p: Primitive, o: Vec, d: Rays) -> Hit:
    """The hit test and shading of any primitive (see above)."""
    if isinstance(p, Ellipsoid):
        return _ellipsoid(p, o, d)
    if isinstance(p, Box):
        return _box(p, o, d)
    if isinstance(p, Capsule):
        return _capsule(p, o, d)
    if isinstance(p, Cylinder):
        return _cylinder(p, o, d)
    return _disk(p, o, d)


def _apply_shadows(
    scene: Scene,
    view: _View,
    dirs: np.ndarray,
    fwd: np.ndarray,
    depth: np.ndarray,
    receiver: np.ndarray,
    lum: np.ndarray,
) -> None:
    """Darken receiving pixels near each blob shadow (within 2.2 radii, where exp(-2 r^2) ~ 0)."""
    o = view.pos
    for s in scene.shadows:
        rect = view.sphere_rect(view.to_cam((float(s.center[0]), float(s.center[1]), float(s.height))), 2.2 * s.radius)
        if rect is None:
            continue
        u0, u1, v0, v1 = rect
        rec = receiver[v0:v1, u0:u1]
        if not rec.any():
            continue
        t = np.minimum(depth[v0:v1, u0:u1], _FAR) / fwd[v0:v1, u0:u1]
        dx = (o[0] - float(s.center[0])) + t * dirs[0, v0:v1, u0:u1]
        dy = (o[1] - float(s.center[1])) + t * dirs[1, v0:v1, u0:u1]
        dark = 1.0 - float(s.strength) * np.exp((-2.0 / float(s.radius) ** 2) * (dx * dx + dy * dy))
        np.copyto(dark, 1.0, where=~rec)
        lum[v0:v1, u0:u1] *= dark


@overload
def render(scene: Scene, camera: Camera, *, return_labels: Literal[False] = False) -> np.ndarray: ...
@overload
def render(scene: Scene, camera: Camera, *, return_labels: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...
def render(scene: Scene, camera: Camera, *, return_labels: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Render ``scene`` through ``camera``.

    Returns the image (height, width, 3) uint8 RGB; with ``return_labels`` also (height, width)
    int16, the ``label`` of the primitive each pixel sees (:data:`LABEL_BACKGROUND` for none).
    """
    unit_cam, fwd = _camera_rays(camera.width, camera.height, float(camera.hfov), float(camera.vfov))
    view = _View(camera)
    o = view.pos
    rot = np.asarray(camera.rotation, dtype=np.float32)
    dirs = np.tensordot(rot, unit_cam, axes=1)  # (3, H, W) unit world directions
    h, w = camera.height, camera.width
    # per pixel: the nearest surface's depth along the optical axis, which primitive it belongs
    # to (-1: none) and its light intensity; colours are looked up at the end
    depth = np.full((h, w), np.inf, dtype=np.float32)
    index = np.full((h, w), -1, dtype=np.int16)
    lum = np.ones((h, w), dtype=np.float32)
    drawn: list[Primitive] = []

    for prim in scene.primitives:
        prepared = _prepare(prim, view)
        if prepared is None:
            continue
        prim, (u0, u1, v0, v1) = prepared
        d = (dirs[0, v0:v1, u0:u1], dirs[1, v0:v1, u0:u1], dirs[2, v0:v1, u0:u1])
        t, light = _surface(prim, o, d)
        z = t * fwd[v0:v1, u0:u1]
        sub = depth[v0:v1, u0:u1]
        closer = z < sub
        if not closer.any():
            continue
        # every pixel of the rectangle at once: masked copies of region-shaped masks are cheap,
        # unlike gathering the pixels
        np.minimum(sub, z, out=sub)
        np.copyto(index[v0:v1, u0:u1], np.int16(len(drawn)), where=closer)
        np.copyto(lum[v0:v1, u0:u1], light(np.minimum(t, _FAR)), where=closer)  # misses are masked out
        drawn.append(prim)

    colors = np.array([p.color for p in drawn] + [(0.0, 0.0, 0.0)], dtype=np.float32)  # index -1: the last row
    if scene.shadows:
        takes = np.array([bool(getattr(p, "receives_shadows", False)) for p in drawn] + [False])
        _apply_shadows(scene, view, dirs, fwd, depth, takes[index], lum)

    # backdrop, and the floor below the horizon, fading into the backdrop with distance
    t_floor = (float(scene.floor_height) - o[2]) / np.minimum(dirs[2], -1e-6)
    fade = np.minimum(np.maximum(t_floor, 0.0) * (1.0 / 8.0), 1.0)
    np.copyto(fade, 1.0, where=t_floor <= 0.0)
    empty = index < 0
    out = np.empty((h, w, 3), dtype=np.uint8)
    for k in range(3):
        ch = colors[index, k] * lum
        floor_c, back_c = float(scene.floor_color[k]), float(scene.backdrop_color[k])
        np.copyto(ch, floor_c + (back_c - floor_c) * fade, where=empty)
        np.multiply(ch, 255.0, out=ch)
        np.add(ch, 0.5, out=ch)
        np.clip(ch, 0.0, 255.0, out=ch)
        out[:, :, k] = ch
    if return_labels:
        labels = np.array([p.label for p in drawn] + [LABEL_BACKGROUND], dtype=np.int16)[index]
        return out, labels
    return out
