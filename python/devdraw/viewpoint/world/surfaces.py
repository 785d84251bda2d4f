"""The renderer's surfaces: each primitive's closed-form hit test with a rectangle of rays, and its
shading (Lambertian under one fixed light plus a little light from the camera).

Ray directions travel as tuples of three float32 arrays (x, y, z components): numpy runs
fastest on long contiguous loops, not on a trailing axis of length 3. Geometry constants enter
as Python floats so that the arithmetic stays in float32.

Each surface function takes a primitive, the camera position and the rays of its rectangle and
returns (t, light): t the distance to the nearest hit along each unit ray (inf for a miss), and
light(t) the shading intensity of the rectangle's rays hitting at (finite) distances t, from
quantities the hit test already has.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from devdraw.viewpoint.world.bounds import NEAR, Vec, dot3, vec
from devdraw.viewpoint.world.primitives import Box, Capsule, Cylinder, Disk, Ellipsoid, Primitive

__all__ = ["Rays", "Shading", "Hit", "surface"]

_LIGHT = np.array([-0.35, 0.45, 1.0]) / np.linalg.norm([-0.35, 0.45, 1.0])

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
    return vec(r[:, 0]), vec(r[:, 1]), vec(r[:, 2])


def _light(n_dot_l: np.ndarray | float, n_dot_view: np.ndarray) -> np.ndarray:
    """Ambient + Lambert under the fixed light + a little light from the camera, from the unit
    normal's products with the light direction and with the direction towards the camera."""
    return _AMBIENT + _DIFFUSE * np.maximum(n_dot_l, 0.0) + _FACING * np.maximum(n_dot_view, 0.0)


_LIGHT_V = vec(_LIGHT)


def _ellipsoid(p: Ellipsoid, o: Vec, d: Rays) -> Hit:
    rot = np.asarray(p.rotation, dtype=np.float64)
    inv_a = (1.0 / np.asarray(p.half_sizes, dtype=np.float64)).tolist()
    rel = (o[0] - float(p.center[0]), o[1] - float(p.center[1]), o[2] - float(p.center[2]))
    cols = _columns(rot)
    oc = [dot3(rel, cols[k]) * inv_a[k] for k in range(3)]
    dl = [_dot(d, cols[k]) * inv_a[k] for k in range(3)]  # ray directions in the unit-sphere frame
    qa = dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2]
    qb = dl[0] * oc[0] + dl[1] * oc[1] + dl[2] * oc[2]
    disc = qb * qb - qa * (oc[0] ** 2 + oc[1] ** 2 + oc[2] ** 2 - 1.0)
    t = (-qb - np.sqrt(np.maximum(disc, 0.0))) / qa
    t = _where((disc >= 0.0) & (t > NEAR), t, np.inf)
    # the normal is R g with g = s / a, s the hit on the unit sphere; n.L = g . R^T L, n.d = s . dl
    l_loc = [dot3(_LIGHT_V, cols[k]) for k in range(3)]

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
    a = vec(p.half_sizes)
    rel = (o[0] - float(p.center[0]), o[1] - float(p.center[1]), o[2] - float(p.center[2]))
    ol = [dot3(rel, cols[k]) for k in range(3)]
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
    t = _where((tnear <= tfar) & (tnear > NEAR), tnear, np.inf)
    l_loc = [dot3(_LIGHT_V, cols[k]) for k in range(3)]

    def light(ts: np.ndarray) -> np.ndarray:
        # the face entered on axis k faces against the ray: n = -sign(dl_k) R e_k
        out = _light(-np.sign(dl[0]) * l_loc[0], np.abs(dl[0]))
        for k in (1, 2):
            out = _where(axis == k, _light(-np.sign(dl[k]) * l_loc[k], np.abs(dl[k])), out)
        return out

    return t, light


def _capsule(p: Capsule, o: Vec, d: Rays) -> Hit:
    a, b, r = vec(p.a), vec(p.b), float(p.radius)
    ba = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    oa = (o[0] - a[0], o[1] - a[1], o[2] - a[2])
    ob = (o[0] - b[0], o[1] - b[1], o[2] - b[2])
    baba, baoa, oaoa, obob = dot3(ba, ba), dot3(ba, oa), dot3(oa, oa), dot3(ob, ob)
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
    t = _where(t > NEAR, t, np.inf)
    # the normal n = oa + t d - s ba (s the closest point on the axis) has length r everywhere
    oa_l, ba_l, inv_r = dot3(oa, _LIGHT_V), dot3(ba, _LIGHT_V), 1.0 / r

    def light(ts: np.ndarray) -> np.ndarray:
        bd = bard
        s = np.clip((baoa + ts * bd) * (1.0 / baba), 0.0, 1.0)
        d_l = d[0] * _LIGHT_V[0] + d[1] * _LIGHT_V[1] + d[2] * _LIGHT_V[2]
        n_l = (oa_l + ts * d_l - s * ba_l) * inv_r
        n_v = -(rdoa + ts - s * bd) * inv_r
        return _light(n_l, n_v)

    return t, light


def _cylinder(p: Cylinder, o: Vec, d: Rays) -> Hit:
    a, b, r = vec(p.a), vec(p.b), float(p.radius)
    ba = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    oc = (o[0] - a[0], o[1] - a[1], o[2] - a[2])
    baba, baoc, ococ = dot3(ba, ba), dot3(ba, oc), dot3(oc, oc)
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
    t = _where(t > NEAR, t, np.inf)
    oc_l, ba_l, inv_r, inv_len = dot3(oc, _LIGHT_V), dot3(ba, _LIGHT_V), 1.0 / r, 1.0 / math.sqrt(baba)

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
    cx, cy, cz = vec(p.center)
    if o[2] <= cz:  # seen from below: never hit, never shaded
        return np.full(d[0].shape, np.inf, dtype=np.float32), lambda ts: np.ones_like(ts)
    t = (cz - o[2]) / np.minimum(d[2], -1e-12)
    hx = (o[0] - cx) + t * d[0]
    hy = (o[1] - cy) + t * d[1]
    t = _where((t > NEAR) & (hx * hx + hy * hy <= float(p.radius) ** 2), t, np.inf)

    def light(ts: np.ndarray) -> np.ndarray:
        return _light(_LIGHT_V[2], -d[2])  # facing straight up

    return t, light


def surface(p: Primitive, o: Vec, d: Rays) -> Hit:
    """The hit test and shading of any primitive (see the module's docstring)."""
    if isinstance(p, Ellipsoid):
        return _ellipsoid(p, o, d)
    if isinstance(p, Box):
        return _box(p, o, d)
    if isinstance(p, Capsule):
        return _capsule(p, o, d)
    if isinstance(p, Cylinder):
        return _cylinder(p, o, d)
    return _disk(p, o, d)
