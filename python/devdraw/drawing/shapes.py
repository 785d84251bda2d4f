"""The demonstrations of paper 1 (its Table I): circle, triangle and square, clockwise and anticlockwise.

Coordinates are the tablet frame in metres: x forward (away from the robot), y to the robot's
left, origin at the tablet's centre. Seen from above, as both the robot and the demonstrator see
the tablet, x points "up" the page and y "left", so the positive rotation x → y is
**anticlockwise**: shapes named ``_L`` (the paper's "(L)") turn that way, ``_R`` ("(R)") the other.

Every shape starts at a fixed point of its own circumscribed circle of radius ``radius`` around
``center``: the circle and the triangle at the top (the point farthest from the robot; the
triangle's apex), the square at its top-left corner (as the robot sees it; the paper's Table I
shows an arrow pointing down for Square(L), i.e. anticlockwise from the top-left corner). Each
demonstration has ``n_steps`` frames (30 fps) and ends where it started. With
``speed="human"`` the pen slows into every corner and out of the start (a minimum-jerk profile per
stroke) instead of moving at constant speed; ``noise`` adds seeded, smooth (tremor-like)
Gaussian displacement with that standard deviation in metres.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from devdraw._checks import check_memory, integer, number, real_array
from devdraw.arm import NaoArm, PenTablet
from devdraw.errors import ConfigError, NonFiniteError, ShapeError
from devdraw.seeds import derive_seed

__all__ = [
    "SHAPES",
    "ShapeSpec",
    "shape_spec",
    "canonical_name",
    "label",
    "demonstration",
    "demonstrations",
    "fit_to_arm",
    "Region",
]

#: The six demonstrations in the order devdraw reports them.
SHAPES: tuple[str, ...] = ("circle_R", "circle_L", "triangle_R", "triangle_L", "square_R", "square_L")

_KINDS = ("circle", "triangle", "square")


@dataclass(frozen=True)
class ShapeSpec:
    """A shape's geometry on its unit circumscribed circle.

    ``kind`` is "circle", "triangle" or "square"; ``direction`` "R" (clockwise) or "L"
    (anticlockwise); ``vertices`` (k, 2) the corners in drawing order starting at the start point
    (empty for the circle); ``n_corners`` k.
    """

    name: str
    kind: str
    direction: str
    vertices: np.ndarray

    @property
    def n_corners(self) -> int:
        """k, the number of corners (0 for the circle)."""
        return len(self.vertices)

    @property
    def label(self) -> str:
        """The paper's label, e.g. "Circle(R)"."""
        return f"{self.kind.capitalize()}({self.direction})"


def canonical_name(name: str) -> str:
    """``"circle_R"`` from any of ``"circle_R"``, ``"Circle(R)"``, ``"circle-r"``, ``"CIRCLE_L"``…"""
    if not isinstance(name, str):
        raise ConfigError(f"a shape name must be a string, got {name!r}")
    s = name.strip().lower().replace("(", "_").replace(")", "").replace("-", "_").replace(" ", "_")
    parts = [p for p in s.split("_") if p]
    if len(parts) == 2 and parts[0] in _KINDS and parts[1] in ("r", "l"):
        return f"{parts[0]}_{parts[1].upper()}"
    raise ConfigError(f"unknown shape {name!r}; known shapes: {', '.join(SHAPES)} (or e.g. 'Circle(R)')")


def label(name: str) -> str:
    """The paper's label of a shape, e.g. ``"Circle(R)"``."""
    return shape_spec(name).label


def shape_spec(name: str) -> ShapeSpec:
    """Geometry of a named shape (see :data:`SHAPES`)."""
    canon = canonical_name(name)
    kind, direction = canon.split("_")
    sign = 1.0 if direction == "L" else -1.0
    if kind == "circle":
        angles = np.empty(0)
    elif kind == "triangle":
        angles = sign * np.deg2rad([0.0, 120.0, 240.0])
    else:
        angles = np.deg2rad(45.0) + sign * np.deg2rad([0.0, 90.0, 180.0, 270.0])
    vertices = np.column_stack([np.cos(angles), np.sin(angles)])
    return ShapeSpec(name=canon, kind=kind, direction=direction, vertices=vertices)


DEMO_STARTS: tuple[str, ...] = ("top", "bottom", "mirrored")
"""Where the shown shapes start (see :func:`demonstration`)."""


def _opposite(name: str) -> str:
    """The same shape drawn the other way round: ``circle_R`` ↔ ``circle_L``."""
    base, direction = canonical_name(name).rsplit("_", 1)
    return f"{base}_{'L' if direction == 'R' else 'R'}"


def _min_jerk(u: np.ndarray) -> np.ndarray:
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def _unit_path(spec: ShapeSpec, n_steps: int, speed: str) -> np.ndarray:
    u = np.linspace(0.0, 1.0, n_steps)
    if spec.kind == "circle":
        s = _min_jerk(u) if speed == "human" else u
        phi = (1.0 if spec.direction == "L" else -1.0) * 2 * np.pi * s
        return np.column_stack([np.cos(phi), np.sin(phi)])
    k = spec.n_corners
    closed = np.vstack([spec.vertices, spec.vertices[:1]])
    # Every edge has the same length, so every stroke gets the same time.
    stroke = np.minimum((u * k).astype(int), k - 1)
    local = u * k - stroke
    if speed == "human":
        local = _min_jerk(local)
    a, b = closed[stroke], closed[stroke + 1]
    return a + local[:, None] * (b - a)


def _smooth_noise(n_steps: int, std: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    white = rng.standard_normal((n_steps + 24, 2))
    t = np.arange(-12, 13)
    kernel = np.exp(-0.5 * (t / 3.0) ** 2)
    kernel /= kernel.sum()
    smooth = np.column_stack([np.convolve(white[:, d], kernel, mode="valid") for d in range(2)])[:n_steps]
    sd = smooth.std(axis=0)
    sd[sd == 0] = 1.0
    return std * (smooth - smooth.mean(axis=0)) / sd


def demonstration(
    name: str,
    *,
    center: tuple[float, float] | np.ndarray,
    radius: float,
    n_steps: int = 100,
    speed: str = "uniform",
    noise: float = 0.0,
    seed: int = 0,
    start: str = "top",
) -> np.ndarray:
    """The pen trajectory (n_steps, 2), metres, of a human drawing shape ``name``.

    ``center`` (2,) and ``radius`` (m) place the shape's circumscribed circle (see
    :func:`fit_to_arm` for one sized to the arm's reachable region); ``speed`` is "uniform" or
    "human"; ``noise`` the standard deviation (m) of seeded smooth displacement noise;
    ``start="bottom"`` turns the shape by 180° about its centre (same direction of drawing, start
    point nearest the robot; an ablation of the start point); ``start="mirrored"`` is the mirror
    image (y → −y about the centre: y is the lateral axis of the tablet, x points away from the
    robot) of the opposite direction's shape from the top, so that the
    left arm's shapes are exactly the mirror of the right arm's (a square then starts top-right,
    a circle or triangle where it did).
    """
    spec = shape_spec(name)
    c = real_array(center, "center")
    radius, noise = number(radius, "radius"), number(noise, "noise")
    if c.shape != (2,):
        raise ShapeError(f"center must have shape (2,), got {c.shape}")
    if not (np.all(np.isfinite(c)) and np.isfinite(radius) and np.isfinite(noise)):
        raise NonFiniteError("center, radius and noise must be finite")
    if radius <= 0:
        raise ConfigError(f"radius must be positive, got {radius}")
    if not isinstance(n_steps, (int, np.integer)) or n_steps < 3:
        raise ConfigError(f"n_steps must be an integer ≥ 3, got {n_steps!r}")
    check_memory(f"a demonstration of {n_steps} steps", int(n_steps) * 2 * 8 * 8)  # the path and its temporaries
    integer(seed, "seed")
    if speed not in ("uniform", "human"):
        raise ConfigError(f"speed must be 'uniform' or 'human', got {speed!r}")
    if noise < 0:
        raise ConfigError(f"noise must be ≥ 0, got {noise}")
    if start not in DEMO_STARTS:
        raise ConfigError(f"start must be one of {', '.join(DEMO_STARTS)}, got {start!r}")
    if start == "mirrored":
        unit = _unit_path(shape_spec(_opposite(spec.name)), int(n_steps), speed) * np.array([1.0, -1.0])
    else:
        unit = _unit_path(spec, int(n_steps), speed)
    path = c + radius * (-unit if start == "bottom" else unit)
    if noise > 0:
        path = path + _smooth_noise(int(n_steps), noise, seed)
    return path


def demonstrations(
    names: tuple[str, ...] | list[str] = SHAPES,
    *,
    center: tuple[float, float] | np.ndarray,
    radius: float,
    n_steps: int = 100,
    speed: str = "uniform",
    noise: float = 0.0,
    seed: int = 0,
    start: str = "top",
) -> dict[str, np.ndarray]:
    """:func:`demonstration` for several shapes: {canonical name: (n_steps, 2)}; the noise of a
    shape comes from the stream ``derive_seed(seed, "demonstration", <canonical name>)``, whatever
    the other shapes."""
    return {
        name: demonstration(
            name,
            center=center,
            radius=radius,
            n_steps=n_steps,
            speed=speed,
            noise=noise,
            seed=derive_seed(seed, "demonstration", name),
            start=start,
        )
        for name in map(canonical_name, names)
    }


@dataclass(frozen=True)
class Region:
    """The largest disc inside the arm's reachable part of the tablet: ``center`` (2,) m, ``radius`` m."""

    center: np.ndarray
    radius: float

    def to_dict(self) -> dict[str, Any]:
        """Centre and radius as plain data."""
        return {"center": [float(v) for v in self.center], "radius": float(self.radius)}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Region:
        """The region :meth:`to_dict` wrote."""
        return cls(center=np.asarray(d["center"], dtype=np.float64), radius=float(d["radius"]))


def _neighbours(grid: np.ndarray, *, centre: bool) -> np.ndarray:
    """For a bool grid (X, Y): how many of each cell's 8 neighbours (and itself, with ``centre``)
    are set, cells beyond the edge counting as unset."""
    padded = np.pad(grid, 1)
    shifts = [(dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if centre or dx or dy]
    return np.sum([np.roll(np.roll(padded, dx, 0), dy, 1) for dx, dy in shifts], axis=0)[1:-1, 1:-1]


def fit_to_arm(
    arm: NaoArm, tablet: PenTablet | None = None, *, resolution: float = 0.001, n_joint: int = 400
) -> Region:
    """The largest disc of pen positions the arm reaches within its joint limits (and on ``tablet``).

    The reachable set is rasterized with cells of ``resolution`` metres from an ``n_joint`` ×
    ``n_joint`` grid of joint angles inside ``arm.limits``; the disc's centre is the reachable cell
    farthest from every unreachable cell. Shapes scaled to a fraction of its radius lie where the
    arm can draw them.
    """
    resolution = number(resolution, "resolution")
    if not (math.isfinite(resolution) and resolution > 0):
        raise ConfigError(f"resolution must be a finite number of metres > 0, got {resolution}")
    n_joint = integer(n_joint, "n_joint", low=2)
    check_memory(f"a {n_joint} × {n_joint} grid of joint angles", n_joint * n_joint * 2 * 8 * 4)
    lim = np.asarray(arm.limits, dtype=np.float64)
    g0 = np.linspace(lim[0, 0], lim[0, 1], n_joint)
    g1 = np.linspace(lim[1, 0], lim[1, 1], n_joint)
    q = np.stack(np.meshgrid(g0, g1, indexing="ij"), axis=-1).reshape(-1, 2)
    pen = np.asarray(arm.forward(q), dtype=np.float64)
    if tablet is not None:
        pen = pen[tablet.contains(pen)]
    if len(pen) == 0:
        raise ConfigError("the arm reaches no point of the tablet")
    lo = pen.min(axis=0) - 2 * resolution
    hi = pen.max(axis=0) + 2 * resolution
    cells = np.ceil((hi - lo) / resolution) + 1
    # the raster and its shifted copies (_neighbours), the cells' centres and distances
    check_memory(f"a raster of {cells[0]:.3g} × {cells[1]:.3g} cells of {resolution} m", int(np.prod(cells)) * 64)
    shape = cells.astype(int)
    grid = np.zeros(shape, dtype=bool)
    idx = np.floor((pen - lo) / resolution).astype(int)
    grid[idx[:, 0], idx[:, 1]] = True
    # Close pinholes left by the non-uniform joint sampling.
    grid |= _neighbours(grid, centre=False) >= 6
    # Only unreachable cells that touch reachable ones can be the nearest hole.
    touches = _neighbours(grid, centre=True)
    centres = lo + (np.argwhere(grid) + 0.5) * resolution
    holes = lo + (np.argwhere(~grid & (touches > 0)) + 0.5) * resolution
    best_d, best_c = -1.0, centres[0]
    for start in range(0, len(centres), 4096):
        c = centres[start : start + 4096]
        d = np.full(len(c), np.inf)
        for hs in range(0, len(holes), 4096):
            h = holes[hs : hs + 4096]
            d = np.minimum(d, np.sqrt(((c[:, None, :] - h[None, :, :]) ** 2).sum(-1)).min(axis=1))
        k = int(np.argmax(d))
        if d[k] > best_d:
            best_d, best_c = float(d[k]), c[k]
    return Region(center=np.asarray(best_c, dtype=np.float64), radius=max(best_d - resolution, resolution))
