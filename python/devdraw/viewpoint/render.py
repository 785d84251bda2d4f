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
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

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


def _sphere_extent(cam: Camera, c: np.ndarray, radius: float) -> tuple[float, float, float, float]:
    """Pixel bounds (u_lo, u_hi, v_lo, v_hi), not clipped to the image, of the projection of a
    sphere given in camera coordinates ``c`` (forward, left, up) that lies in front of the camera."""
    x, y, z = float(c[0]), float(c[1]), float(c[2])
    fx, fy = cam.focal
    out = []
    for lat, f, n in ((y, fx, cam.width), (z, fy, cam.height)):
        # the planes through the optical centre that hold the other image axis and touch the sphere
        alpha = math.atan2(lat, x)
        beta = math.asin(min(radius / math.hypot(x, lat), 1.0))
        out += [0.5 * n - f * math.tan(alpha + beta), 0.5 * n - f * math.tan(alpha - beta)]
    return out[0], out[1], out[2], out[3]


def _clamp_rect(cam: Camera, e: tuple[float, float, float, float]) -> tuple[int, int, int, int] | None:
    u0, u1 = max(int(math.floor(e[0])), 0), min(int(math.ceil(e[1])) + 1, cam.width)
    v0, v1 = max(int(math.floor(e[2])), 0), min(int(math.ceil(e[3])) + 1, cam.height)
    return (u0, u1, v0, v1) if (u1 > u0 and v1 > v0) else None


def _sphere_rect(cam: Camera, c: np.ndarray, radius: float) -> tuple[int, int, int, int] | None:
    """Pixel rectangle (u0, u1, v0, v1) holding the projection of a sphere given in camera
    coordinates ``c``, or None if it is out of view (the whole image if it reaches the camera)."""
    if c[0] + radius <= _NEAR:
        return None
    if c[0] - radius <= _NEAR:
        return 0, cam.width, 0, cam.height
    return _clamp_rect(cam, _sphere_extent(cam, c, radius))


def _ellipsoid_extent(cam: Camera, c: np.ndarray, a_mat: np.ndarray) -> tuple[float, float, float, float] | None:
    """Exact pixel bounds of the image of the ellipsoid {c + A s : |s| <= 1} (camera coordinates),
    or None unless it lies wholly in front of the camera.

    A plane through the optical centre, y = k x (or z = k x), touches the ellipsoid where
    (c_y - k c_x)^2 = n^T A A^T n with n = (-k, 1, 0): a quadratic in the slope k.
    """
    sm = a_mat @ a_mat.T
    cx = float(c[0])
    qa = cx * cx - float(sm[0, 0])
    if cx <= 0.0 or qa <= 1e-12:
        return None
    fx, fy = cam.focal
    out = []
    for i, f, n in ((1, fx, cam.width), (2, fy, cam.height)):
        ci = float(c[i])
        qb = cx * ci - float(sm[0, i])
        qc = ci * ci - float(sm[i, i])
        root = math.sqrt(max(qb * qb - qa * qc, 0.0))
        k_lo, k_hi = (qb - root) / qa, (qb + root) / qa
        out += [0.5 * n - f * k_hi, 0.5 * n - f * k_lo]
    return out[0], out[1], out[2], out[3]


def _prepare(p: Primitive, cam: Camera) -> tuple[Primitive, tuple[int, int, int, int]] | None:
    """The primitive clipped to what can be in front of the camera, and its pixel rectangle."""
    to_cam = cam.rotation
    if isinstance(p, Capsule | Cylinder):
        a, b = np.asarray(p.a, dtype=np.float64), np.asarray(p.b, dtype=np.float64)
        ca, cb = (a - cam.position) @ to_cam, (b - cam.position) @ to_cam
        r = float(p.radius)
        # a capsule is the hull of its end spheres, and so is its image (a cylinder lies inside
        # that capsule); a capsule reaching behind the camera is cut off there
        margin = r + 0.005
        if ca[0] < margin and cb[0] < margin:
            return None
        if ca[0] < margin or cb[0] < margin:
            if isinstance(p, Cylinder):
                return p, (0, cam.width, 0, cam.height)
            s = (margin - ca[0]) / (cb[0] - ca[0])
            cut = a + s * (b - a)
            p = Capsule(cut, b, r, p.color, p.label) if ca[0] < margin else Capsule(a, cut, r, p.color, p.label)
            ca, cb = (p.a - cam.position) @ to_cam, (p.b - cam.position) @ to_cam
        ea, eb = _sphere_extent(cam, ca, r), _sphere_extent(cam, cb, r)
        rect = _clamp_rect(cam, (min(ea[0], eb[0]), max(ea[1], eb[1]), min(ea[2], eb[2]), max(ea[3], eb[3])))
    elif isinstance(p, Disk):
        rect = _sphere_rect(cam, (np.asarray(p.center) - cam.position) @ to_cam, float(p.radius))
    elif isinstance(p, Ellipsoid):
        c = (np.asarray(p.center) - cam.position) @ to_cam
        e = _ellipsoid_extent(cam, c, to_cam.T @ np.asarray(p.rotation) * np.asarray(p.half_sizes))
        rect = _clamp_rect(cam, e) if e is not None else _sphere_rect(cam, c, float(np.max(p.half_sizes)))
    else:
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
        corners = np.asarray(p.center) + (signs * np.asarray(p.half_sizes)) @ np.asarray(p.rotation).T
        cc = (corners - cam.position) @ to_cam
        if np.all(cc[:, 0] > _NEAR):
            fx, fy = cam.focal
            u = 0.5 * cam.width - fx * cc[:, 1] / cc[:, 0]
            v = 0.5 * cam.height - fy * cc[:, 2] / cc[:, 0]
            rect = _clamp_rect(cam, (float(u.min()), float(u.max()), float(v.min()), float(v.max())))
        else:
            rect = _sphere_rect(cam, (np.asarray(p.center) - cam.position) @ to_cam, float(np.linalg.norm(p.half_sizes)))
    return None if rect is None else (p, rect)


# Ray directions travel as tuples of three float32 arrays (x, y, z components): numpy runs
# fastest on long contiguous loops, not on a trailing axis of length 3. Geometry constants enter
# as Python floats so that the arithmetic stays in float32.
Rays = tuple[np.ndarray, np.ndarray, np.ndarray]
Vec = tuple[float, float, float]


def _v(x: np.ndarray) -> Vec:
    a, b, c = np.asarray(x, dtype=np.float64).tolist()
    return a, b, c


def _dot(d: Rays, v: Vec) -> np.ndarray:
    return d[0] * v[0] + d[1] * v[1] + d[2] * v[2]


def _from_local(n: Rays, rot: np.ndarray) -> Rays:
    r = np.asarray(rot, dtype=np.float64).tolist()
    return (
        n[0] * r[0][0] + n[1] * r[0][1] + n[2] * r[0][2],
        n[0] * r[1][0] + n[1] * r[1][1] + n[2] * r[1][2],
        n[0] * r[2][0] + n[1] * r[2][1] + n[2] * r[2][2],
    )


def _columns(rot: np.ndarray) -> tuple[Vec, Vec, Vec]:
    r = np.asarray(rot, dtype=np.float64)
    return _v(r[:, 0]), _v(r[:, 1]), _v(r[:, 2])


# Each primitive has a ray-distance function (the nearest hit along each unit ray, inf for a
# miss) and a normal function (the outward normal at given surface points, not normalised;
# None when it is straight up everywhere).


def _t_ellipsoid(p: Ellipsoid, o: np.ndarray, d: Rays) -> np.ndarray:
    rot = np.asarray(p.rotation, dtype=np.float64)
    inv_a = 1.0 / np.asarray(p.half_sizes, dtype=np.float64)
    oc = (rot.T @ (o - p.center)) * inv_a
    m = rot * inv_a  # columns scaled: world direction -> scaled local coordinates
    c0, c1, c2 = _columns(m)
    dl = (_dot(d, c0), _dot(d, c1), _dot(d, c2))
    qa = dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2]
    qb = _dot(dl, _v(oc))
    disc = qb * qb - qa * (float(oc @ oc) - 1.0)
    t = (-qb - np.sqrt(np.maximum(disc, 0.0))) / qa
    return np.where((disc >= 0.0) & (t > _NEAR), t, np.inf)


def _n_ellipsoid(p: Ellipsoid, x: Rays) -> Rays:
    rot = np.asarray(p.rotation, dtype=np.float64)
    inv_a2 = (1.0 / np.asarray(p.half_sizes, dtype=np.float64) ** 2).tolist()
    cx, cy, cz = _v(p.center)
    rel = (x[0] - cx, x[1] - cy, x[2] - cz)
    cols = _columns(rot)
    local = (_dot(rel, cols[0]) * inv_a2[0], _dot(rel, cols[1]) * inv_a2[1], _dot(rel, cols[2]) * inv_a2[2])
    return _from_local(local, rot)


def _t_box(p: Box, o: np.ndarray, d: Rays) -> np.ndarray:
    rot = np.asarray(p.rotation, dtype=np.float64)
    a = np.asarray(p.half_sizes, dtype=np.float64).tolist()
    ol = (rot.T @ (o - p.center)).tolist()
    cols = _columns(rot)
    tnear: np.ndarray | float = -np.inf
    tfar: np.ndarray | float = np.inf
    for k in range(3):
        dk = _dot(d, cols[k])
        inv = 1.0 / np.where(np.abs(dk) < 1e-12, 1e-12, dk)
        t1 = (-a[k] - ol[k]) * inv
        t2 = (a[k] - ol[k]) * inv
        tnear = np.maximum(tnear, np.minimum(t1, t2))
        tfar = np.minimum(tfar, np.maximum(t1, t2))
    return np.where((tnear <= tfar) & (tnear > _NEAR), tnear, np.inf)


def _n_box(p: Box, x: Rays) -> Rays:
    rot = np.asarray(p.rotation, dtype=np.float64)
    a = np.asarray(p.half_sizes, dtype=np.float64).tolist()
    cx, cy, cz = _v(p.center)
    rel = (x[0] - cx, x[1] - cy, x[2] - cz)
    cols = _columns(rot)
    local = [_dot(rel, cols[k]) * (1.0 / a[k]) for k in range(3)]
    axis = np.argmax(np.abs(np.stack(local)), axis=0)
    n = tuple(np.where(axis == k, np.sign(local[k]), 0.0).astype(np.float32) for k in range(3))
    return _from_local(n, rot)


def _t_capsule(p: Capsule, o: np.ndarray, d: Rays) -> np.ndarray:
    a, b, r = np.asarray(p.a, dtype=np.float64), np.asarray(p.b, dtype=np.float64), float(p.radius)
    ba = b - a
    oa = o - a
    ob = o - b
    baba = float(ba @ ba)
    baoa = float(ba @ oa)
    oaoa = float(oa @ oa)
    obob = float(ob @ ob)
    bard = _dot(d, _v(ba))
    rdoa = _dot(d, _v(oa))
    k2 = baba - bard * bard
    k1 = baba * rdoa - baoa * bard
    h = k1 * k1 - k2 * (baba * oaoa - baoa * baoa - r * r * baba)
    degenerate = np.abs(k2) < 1e-9
    t_body = (-k1 - np.sqrt(np.maximum(h, 0.0))) / np.where(degenerate, 1.0, k2)
    y = baoa + t_body * bard
    body = (h >= 0.0) & ~degenerate & (y > 0.0) & (y < baba)
    # the end caps: the sphere at a where y <= 0, else the one at b
    at_a = y <= 0.0
    b2 = np.where(at_a, rdoa, _dot(d, _v(ob)))
    h2 = b2 * b2 - (np.where(at_a, oaoa, obob) - r * r)
    t_cap = np.where((h >= 0.0) & (h2 > 0.0), -b2 - np.sqrt(np.maximum(h2, 0.0)), np.inf)
    t = np.where(body, t_body, t_cap)
    return np.where(t > _NEAR, t, np.inf)


def _n_capsule(p: Capsule, x: Rays) -> Rays:
    a, b = np.asarray(p.a, dtype=np.float64), np.asarray(p.b, dtype=np.float64)
    ba = b - a
    baba = float(ba @ ba)
    ax, ay, az = _v(a)
    rel = (x[0] - ax, x[1] - ay, x[2] - az)
    bx, by, bz = _v(ba)
    s = np.clip(_dot(rel, (bx, by, bz)) * (1.0 / baba), 0.0, 1.0) if baba > 0.0 else 0.0
    return rel[0] - s * bx, rel[1] - s * by, rel[2] - s * bz


def _t_cylinder(p: Cylinder, o: np.ndarray, d: Rays) -> np.ndarray:
    a, b, r = np.asarray(p.a, dtype=np.float64), np.asarray(p.b, dtype=np.float64), float(p.radius)
    ba = b - a
    oc = o - a
    baba = float(ba @ ba)
    baoc = float(ba @ oc)
    bard = _dot(d, _v(ba))
    k2 = baba - bard * bard
    k1 = baba * _dot(d, _v(oc)) - baoc * bard
    h = k1 * k1 - k2 * (baba * float(oc @ oc) - baoc * baoc - r * r * baba)
    ok = h >= 0.0
    sh = np.sqrt(np.maximum(h, 0.0))
    degenerate = np.abs(k2) < 1e-9
    t_side = (-k1 - sh) / np.where(degenerate, 1.0, k2)
    y = baoc + t_side * bard
    side = ok & ~degenerate & (y > 0.0) & (y < baba)
    t_cap = (np.where(y < 0.0, 0.0, baba) - baoc) / np.where(np.abs(bard) < 1e-9, 1e-9, bard)
    cap = ok & (np.abs(k1 + k2 * t_cap) < sh)
    t = np.where(side, t_side, np.where(cap, t_cap, np.inf))
    return np.where(t > _NEAR, t, np.inf)


def _n_cylinder(p: Cylinder, x: Rays) -> Rays:
    a, b = np.asarray(p.a, dtype=np.float64), np.asarray(p.b, dtype=np.float64)
    ba = b - a
    baba = float(ba @ ba)
    ax, ay, az = _v(a)
    bav = _v(ba)
    rel = (x[0] - ax, x[1] - ay, x[2] - az)
    s = _dot(rel, bav) * (1.0 / baba)
    radial = (rel[0] - s * bav[0], rel[1] - s * bav[1], rel[2] - s * bav[2])
    rad = np.sqrt(radial[0] ** 2 + radial[1] ** 2 + radial[2] ** 2) * (1.0 / p.radius)
    axial = np.maximum(-s, s - 1.0) * (math.sqrt(baba) / p.radius)  # > 0 beyond a cap
    on_cap = axial > rad - 1.0
    cap_dir = np.where(s < 0.5, -1.0, 1.0)
    return tuple(np.where(on_cap, cap_dir * bav[k], radial[k]) for k in range(3))


def _t_disk(p: Disk, o: np.ndarray, d: Rays) -> np.ndarray:
    cx, cy, cz = _v(p.center)
    ox, oy, oz = _v(o)
    if oz <= cz:
        return np.full(d[0].shape, np.inf, dtype=np.float32)
    t = (cz - oz) / np.minimum(d[2], -1e-12)
    hx = (ox - cx) + t * d[0]
    hy = (oy - cy) + t * d[1]
    return np.where((t > _NEAR) & (hx * hx + hy * hy <= float(p.radius) ** 2), t, np.inf)


def _n_disk(p: Disk, x: Rays) -> None:
    return None


_SURFACES = {
    Ellipsoid: (_t_ellipsoid, _n_ellipsoid),
    Box: (_t_box, _n_box),
    Capsule: (_t_capsule, _n_capsule),
    Cylinder: (_t_cylinder, _n_cylinder),
    Disk: (_t_disk, _n_disk),
}
_LIGHT_V = _v(_LIGHT)


def _shade(n: Rays | None, d: Rays) -> np.ndarray:
    """Light intensity: ambient + Lambert under the fixed light + a little from the camera."""
    if n is None:  # facing straight up
        return (0.30 + 0.55 * max(_LIGHT_V[2], 0.0)) + 0.20 * np.maximum(-d[2], 0.0)
    inv = 1.0 / np.maximum(np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1e-12)
    diffuse = np.maximum(_dot(n, _LIGHT_V) * inv, 0.0)
    facing = np.maximum(-_dot(n, d) * inv, 0.0)
    return 0.30 + 0.55 * diffuse + 0.20 * facing


def _apply_shadows(
    scene: Scene,
    camera: Camera,
    o: np.ndarray,
    dirs: np.ndarray,
    fwd: np.ndarray,
    depth: np.ndarray,
    receiver: np.ndarray,
    img: np.ndarray,
) -> None:
    """Darken receiving pixels near each blob shadow (within 2.2 radii, where exp(-2 r^2) ~ 0)."""
    ox, oy, _ = _v(o)
    for s in scene.shadows:
        centre = np.array([s.center[0], s.center[1], s.height])
        rect = _sphere_rect(camera, (centre - o) @ camera.rotation, 2.2 * s.radius)
        if rect is None:
            continue
        u0, u1, v0, v1 = rect
        iy, ix = np.nonzero(receiver[v0:v1, u0:u1])
        if len(iy) == 0:
            continue
        iy += v0
        ix += u0
        t = depth[iy, ix] / fwd[iy, ix]
        dx = (ox - float(s.center[0])) + t * dirs[0, iy, ix]
        dy = (oy - float(s.center[1])) + t * dirs[1, iy, ix]
        dark = 1.0 - float(s.strength) * np.exp((-2.0 / float(s.radius) ** 2) * (dx * dx + dy * dy))
        img[:, iy, ix] *= dark


def render(scene: Scene, camera: Camera, *, return_labels: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Render ``scene`` through ``camera``.

    Returns the image (height, width, 3) uint8 RGB; with ``return_labels`` also (height, width)
    int16, the ``label`` of the primitive each pixel sees (:data:`LABEL_BACKGROUND` for none).
    """
    unit_cam, fwd = _camera_rays(camera.width, camera.height, float(camera.hfov), float(camera.vfov))
    rot = np.asarray(camera.rotation, dtype=np.float64)
    o = np.asarray(camera.position, dtype=np.float64)
    dirs = np.tensordot(rot.astype(np.float32), unit_cam, axes=1)  # (3, H, W) unit world directions
    h, w = camera.height, camera.width
    depth = np.full((h, w), np.inf, dtype=np.float32)
    labels = np.zeros((h, w), dtype=np.int16)
    receiver = np.zeros((h, w), dtype=bool)  # pixels whose surface takes blob shadows

    # backdrop, and the floor below the horizon, fading into the backdrop with distance
    t_floor = (float(scene.floor_height) - float(o[2])) / np.minimum(dirs[2], -1e-6)
    fade = np.where(t_floor > 0.0, np.minimum(t_floor * (1.0 / 8.0), 1.0), 1.0)
    floor_c, back_c = [float(c) for c in scene.floor_color], [float(c) for c in scene.backdrop_color]
    img = np.stack([floor_c[k] + (back_c[k] - floor_c[k]) * fade for k in range(3)])  # (3, H, W)
    ox, oy, oz = _v(o)

    for prim in scene.primitives:
        prepared = _prepare(prim, camera)
        if prepared is None:
            continue
        prim, (u0, u1, v0, v1) = prepared
        t_fn, n_fn = _SURFACES[type(prim)]
        d = (dirs[0, v0:v1, u0:u1], dirs[1, v0:v1, u0:u1], dirs[2, v0:v1, u0:u1])
        t = t_fn(prim, o, d)
        z = t * fwd[v0:v1, u0:u1]
        sub = depth[v0:v1, u0:u1]
        closer = z < sub
        count = int(np.count_nonzero(closer))
        if count == 0:
            continue
        takes = bool(getattr(prim, "receives_shadows", False))
        color = [float(c) for c in prim.color]
        if count * 3 > closer.size:  # mostly covered: work on the whole rectangle
            np.copyto(sub, z, where=closer)
            np.copyto(labels[v0:v1, u0:u1], np.int16(prim.label), where=closer)
            np.copyto(receiver[v0:v1, u0:u1], takes, where=closer)
            if isinstance(prim, Disk):
                light = _shade(None, d)
            else:
                tt = np.where(closer, t, 0.0)
                light = _shade(n_fn(prim, (ox + tt * d[0], oy + tt * d[1], oz + tt * d[2])), d)
            for k in range(3):
                np.copyto(img[k, v0:v1, u0:u1], light * color[k], where=closer)
        else:  # a few pixels: gather them
            iy, ix = np.nonzero(closer)
            ts = t[iy, ix]
            sub[iy, ix] = z[iy, ix]
            iy += v0
            ix += u0
            labels[iy, ix] = prim.label
            receiver[iy, ix] = takes
            ds = (dirs[0, iy, ix], dirs[1, iy, ix], dirs[2, iy, ix])
            light = _shade(n_fn(prim, (ox + ts * ds[0], oy + ts * ds[1], oz + ts * ds[2])), ds)
            for k in range(3):
                img[k, iy, ix] = light * color[k]

    _apply_shadows(scene, camera, o, dirs, fwd, depth, receiver, img)

    out = np.empty((h, w, 3), dtype=np.uint8)
    np.multiply(img, 255.0, out=img)
    np.add(img, 0.5, out=img)
    np.clip(img, 0.0, 255.0, out=img)
    out[:] = np.moveaxis(img, 0, -1)
    if return_labels:
        return out, labels
    return out
