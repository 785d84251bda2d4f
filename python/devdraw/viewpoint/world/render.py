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

One module per idea: :mod:`~devdraw.viewpoint.world.primitives` (the camera, the primitives, the
scene), :mod:`~devdraw.viewpoint.world.bounds` (each primitive's pixel rectangle),
:mod:`~devdraw.viewpoint.world.surfaces` (the hit tests and the shading) and this module (the
rays, the depth buffer, the shadows, the floor and the backdrop: :func:`render`). Every name of
:data:`__all__` is importable from here.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Literal, overload

import numpy as np

from devdraw.viewpoint.world.bounds import View, prepare
from devdraw.viewpoint.world.primitives import (
    LABEL_BACKGROUND,
    BlobShadow,
    Box,
    Camera,
    Capsule,
    Cylinder,
    Disk,
    Ellipsoid,
    Primitive,
    Scene,
)
from devdraw.viewpoint.world.surfaces import surface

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

_FAR = 1e4  # stands in for "no hit" where arithmetic needs a finite distance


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


def _apply_shadows(
    scene: Scene,
    view: View,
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
    view = View(camera)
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
        prepared = prepare(prim, view)
        if prepared is None:
            continue
        prim, (u0, u1, v0, v1) = prepared
        d = (dirs[0, v0:v1, u0:u1], dirs[1, v0:v1, u0:u1], dirs[2, v0:v1, u0:u1])
        t, light = surface(prim, o, d)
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
