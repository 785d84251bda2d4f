"""Measures of a drawn pen path: roundness, error against a reference, corner sharpness.

All functions take paths of shape (T, 2) in metres (tablet frame) and are invariant to the unit
except the errors, which are in square metres (``mse``) or metres (``chamfer``).

**Roundness** (paper 1, Table II) is the isoperimetric quotient 4πS/L². The paper does not say how
to treat a drawing that does not close or that crosses itself, so devdraw defines, for a path
p_0 … p_{T-1}:

- the path is *closed by its chord*: the segment p_{T-1} → p_0 is added, and L is the length of
  the closed polygon (path length + chord);
- S is the area of the set of points the closed polygon winds around at least once (non-zero
  winding rule), computed exactly by a sweep over horizontal slabs whose boundaries are all vertex
  heights and all self-intersection heights (inside a slab the covered width is linear in the
  height, so the midpoint rule is exact). A loop drawn twice therefore counts its area once, and
  a figure eight counts both lobes (the signed shoelace area would cancel them).

With these choices 0 ≤ roundness ≤ 1 for every path (isoperimetric inequality): 1 only for a
circle, π/4 for a square, π√3/9 ≈ 0.605 for an equilateral triangle, 0 for a straight line or a
path that encloses nothing; an open arc is judged together with the chord that would close it.
A path of zero length has roundness 0.

**Corner sharpness** (devdraw's measure for triangles and squares, where the paper only says
"the corners are sharply drawn" or "round"): the closed path is resampled at equal arc length,
smoothed lightly (Gaussian, σ = window / 4 of the perimeter, so that tremor is not turning), its
signed turning angle per sample is summed over windows of ``window`` × perimeter, the
``n_corners`` non-overlapping windows with the largest absolute turning are picked, and the
fraction c of the path's total absolute turning (at least 2π) that they hold is rescaled so that
uniform turning (a circle) gives 0 and turning concentrated at ``n_corners`` points (a polygon)
gives 1:
sharpness = clip((c − k·w) / (1 − k·w), 0, 1) with k = n_corners, w = window.

**Completeness** pairs with roundness (a half circle closed by its chord has roundness ≈ 0.75):
the net angle the path sweeps around the shown shape's centre, unwrapped frame to frame, as a
fraction of a full turn, clipped to [0, 1] (a whole circle 1, a half circle 0.5, a stroke back
and forth 0; the direction is not judged).

**Errors**: :func:`mse` is the time-aligned mean squared distance (m²) over the frames where both
paths are finite; :func:`chamfer` the symmetric mean distance (m) from each point of one path to
the other polyline, which ignores timing.

Missing readings (NaN rows, e.g. the pen out of the tablet's proximity) are an error unless
``missing="drop"``, which joins the remaining points in order.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from devdraw._checks import check_memory, integer, number, real_array
from devdraw.errors import ConfigError, NonFiniteError, ShapeError

__all__ = [
    "roundness",
    "enclosed_area",
    "closed_length",
    "corner_sharpness",
    "mse",
    "chamfer",
    "completeness",
    "path_length",
]


def _path(path: npt.ArrayLike, *, missing: str = "raise", name: str = "path") -> np.ndarray:
    if missing not in ("raise", "drop"):
        raise ConfigError(f"missing must be 'raise' or 'drop', got {missing!r}")
    p = real_array(path, name)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ShapeError(f"{name} must have shape (T, 2), got {p.shape}")
    if p.shape[0] == 0:
        raise ShapeError(f"{name} is empty")
    finite = np.all(np.isfinite(p), axis=1)
    if not finite.all():
        if missing == "raise":
            raise NonFiniteError(
                f"{name} holds NaN or infinity in {int((~finite).sum())} of {len(p)} rows "
                "(pass missing='drop' to join the remaining points)"
            )
        p = p[finite]
        if p.shape[0] == 0:
            raise NonFiniteError(f"{name} has no finite rows")
    return p


def path_length(path: npt.ArrayLike, *, missing: str = "raise") -> float:
    """Length (m) of the open polyline ``path`` (T, 2)."""
    p = _path(path, missing=missing)
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))


def closed_length(path: npt.ArrayLike, *, missing: str = "raise") -> float:
    """Perimeter (m) of ``path`` (T, 2) closed by its chord p_{T-1} → p_0."""
    p = _path(path, missing=missing)
    return float(np.sum(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1)))


def _edge_intersection_heights(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """y of every proper intersection between edges a_i → b_i and a_j → b_j (i < j)."""
    n = len(a)
    if n < 4:
        return np.empty(0)
    d = b - a
    i, j = np.triu_indices(n, k=2)
    # The first and last edges share p_0 in a closed polygon.
    keep = ~((i == 0) & (j == n - 1))
    i, j = i[keep], j[keep]
    di, dj = d[i], d[j]
    denom = di[:, 0] * dj[:, 1] - di[:, 1] * dj[:, 0]
    r = a[j] - a[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (r[:, 0] * dj[:, 1] - r[:, 1] * dj[:, 0]) / denom
        u = (r[:, 0] * di[:, 1] - r[:, 1] * di[:, 0]) / denom
    hit = (denom != 0) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
    return a[i[hit], 1] + t[hit] * di[hit, 1]


def enclosed_area(path: npt.ArrayLike, *, missing: str = "raise", chunk: int = 2048) -> float:
    """Area (m²) the chord-closed ``path`` (T, 2) winds around at least once (non-zero rule)."""
    p = _path(path, missing=missing)
    chunk = integer(chunk, "chunk", low=1)
    a = p
    b = np.roll(p, -1, axis=0)
    nonzero = np.any(a != b, axis=1)
    a, b = a[nonzero], b[nonzero]
    if len(a) < 3:
        return 0.0
    ys = np.unique(np.concatenate([a[:, 1], _edge_intersection_heights(a, b)]))
    if len(ys) < 2:
        return 0.0
    heights = np.diff(ys)
    mids = 0.5 * (ys[:-1] + ys[1:])
    ylo = np.minimum(a[:, 1], b[:, 1])
    yhi = np.maximum(a[:, 1], b[:, 1])
    direction = np.sign(b[:, 1] - a[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    area = 0.0
    for start in range(0, len(mids), chunk):
        y = mids[start : start + chunk, None]
        spans = (ylo[None, :] < y) & (y < yhi[None, :])
        with np.errstate(invalid="ignore"):
            x = np.where(spans, a[None, :, 0] + (y - a[None, :, 1]) * slope[None, :], np.inf)
        w = np.where(spans, direction[None, :], 0.0)
        order = np.argsort(x, axis=1, kind="stable")
        xs = np.take_along_axis(x, order, axis=1)
        winding = np.cumsum(np.take_along_axis(w, order, axis=1), axis=1)[:, :-1]
        with np.errstate(invalid="ignore"):
            gaps = np.diff(xs, axis=1)
        gaps = np.where(np.isfinite(gaps), gaps, 0.0)
        width = np.sum(np.where(winding != 0, gaps, 0.0), axis=1)
        area += float(np.sum(width * heights[start : start + chunk]))
    return area


def roundness(path: npt.ArrayLike, *, missing: str = "raise") -> float:
    """Isoperimetric quotient 4πS/L² of ``path`` (T, 2), closed by its chord; in [0, 1].

    See the module docstring for the treatment of open and self-crossing paths.
    """
    p = _path(path, missing=missing)
    length = closed_length(p)
    if length <= 0.0:
        return 0.0
    return float(min(1.0, 4.0 * np.pi * enclosed_area(p) / length**2))


def _resample_closed(p: np.ndarray, n: int) -> np.ndarray:
    closed = np.vstack([p, p[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    keep = np.concatenate([[True], seg > 0])
    closed = closed[keep]
    s = np.concatenate([[0.0], np.cumsum(seg[seg > 0])])
    targets = np.linspace(0.0, s[-1], n, endpoint=False)
    return np.column_stack([np.interp(targets, s, closed[:, 0]), np.interp(targets, s, closed[:, 1])])


def corner_sharpness(
    path: npt.ArrayLike,
    n_corners: int,
    *,
    window: float = 0.05,
    n_samples: int = 400,
    missing: str = "raise",
) -> float:
    """How much of the chord-closed path's turning happens at ``n_corners`` sharp corners; in [0, 1].

    1 for a polygon with ``n_corners`` vertices, 0 for a circle (uniform turning); a corner
    rounded over more than ``window`` × perimeter of arc counts only partly. See the module
    docstring for the definition.
    """
    p = _path(path, missing=missing)
    if not isinstance(n_corners, (int, np.integer)) or n_corners < 1:
        raise ConfigError(f"n_corners must be a positive integer, got {n_corners!r}")
    window = number(window, "window")
    if not 0.0 < window < 1.0 / n_corners:
        raise ConfigError(f"window must lie in (0, 1/n_corners), got {window}")
    n_samples = integer(n_samples, "n_samples", low=1)
    check_memory(f"resampling at {n_samples} points", n_samples * 8 * 16)
    if closed_length(p) <= 0.0:
        return 0.0
    q = _resample_closed(p, n_samples)
    # Light cyclic smoothing (σ = window / 4 of the perimeter) so that tremor does not count as
    # turning; a corner stays inside one window.
    sigma = max(window * n_samples / 4.0, 1e-9)
    half = int(np.ceil(3 * sigma))
    kernel = np.exp(-0.5 * (np.arange(-half, half + 1) / sigma) ** 2)
    kernel /= kernel.sum()
    q = np.column_stack(
        [np.convolve(np.concatenate([q[-half:, d], q[:, d], q[:half, d]]), kernel, mode="valid") for d in range(2)]
    )
    heading = np.arctan2(*(np.roll(q, -1, axis=0) - q).T[::-1])
    turn = np.angle(np.exp(1j * (np.roll(heading, -1) - heading)))
    # Fraction of all the (smoothed) turning; at least 2π, what every simple closed curve turns.
    total = max(float(np.sum(np.abs(turn))), 2.0 * np.pi)
    width = max(1, int(round(window * n_samples)))
    # Windowed signed turning, cyclic: windows[i] sums turn[i : i + width].
    padded = np.concatenate([turn, turn[: width - 1]])
    csum = np.concatenate([[0.0], np.cumsum(padded)])
    windows = np.abs(csum[width : width + n_samples] - csum[:n_samples])
    taken = np.zeros(n_samples, dtype=bool)
    captured = 0.0
    for _ in range(int(n_corners)):
        blocked = np.zeros(n_samples, dtype=bool)
        for k in np.flatnonzero(taken):
            blocked[(k + np.arange(-width + 1, width)) % n_samples] = True
        cand = np.where(blocked, -np.inf, windows)
        best = int(np.argmax(cand))
        if not np.isfinite(cand[best]):
            break
        taken[best] = True
        captured += windows[best]
    c = captured / total
    base = n_corners * width / n_samples
    return float(np.clip((c - base) / (1.0 - base), 0.0, 1.0))


def mse(drawn: npt.ArrayLike, reference: npt.ArrayLike) -> float:
    """Time-aligned mean squared distance (m²) between two paths of the same length (T, 2).

    Frames where either path is non-finite (a missing reading) are left out; if no frame is left
    the result is NaN.
    """
    a = real_array(drawn, "drawn")
    b = real_array(reference, "reference")
    if a.ndim != 2 or a.shape[1] != 2 or b.shape != a.shape:
        raise ShapeError(f"drawn {a.shape} and reference {b.shape} must both be (T, 2) with the same T")
    if a.shape[0] == 0:
        raise ShapeError("paths are empty")
    ok = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
    if not ok.any():
        return float("nan")
    return float(np.mean(np.sum((a[ok] - b[ok]) ** 2, axis=1)))


def _point_to_polyline(points: np.ndarray, line: np.ndarray, *, block: int = 1 << 18) -> np.ndarray:
    """The distance from each of ``points`` (N, 2) to the polyline ``line`` (M, 2), computed for
    blocks of points so that memory stays O(max(``block``, M)) whatever N · M is."""
    if len(line) == 1:
        return np.linalg.norm(points - line[0], axis=1)
    a, b = line[:-1], line[1:]
    d = b - a
    dd = np.sum(d * d, axis=1)
    out = np.empty(len(points))
    step = max(1, block // len(a))
    for i in range(0, len(points), step):
        p = points[i : i + step]
        rel = p[:, None, :] - a[None, :, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(dd > 0, np.sum(rel * d[None], axis=2) / dd, 0.0)
        t = np.clip(t, 0.0, 1.0)
        gap = rel - t[..., None] * d[None]  # p − (a + t·d)
        out[i : i + step] = np.sqrt(np.min(np.sum(gap * gap, axis=2), axis=1))
    return out


def chamfer(drawn: npt.ArrayLike, reference: npt.ArrayLike, *, missing: str = "raise") -> float:
    """Symmetric mean distance (m) between two polylines (lengths may differ); ignores timing."""
    a = _path(drawn, missing=missing, name="drawn")
    b = _path(reference, missing=missing, name="reference")
    if len(a) * len(b) > _MAX_PAIRS:  # the work is quadratic (the memory is not: see _point_to_polyline)
        raise ConfigError(
            f"the chamfer distance of {len(a)} and {len(b)} points needs {len(a) * len(b):.3g} point-segment "
            f"distances, more than the limit of {_MAX_PAIRS:.0e}"
        )
    return float(0.5 * (_point_to_polyline(a, b).mean() + _point_to_polyline(b, a).mean()))


_MAX_PAIRS = 10**9
"""The most point-segment distances :func:`chamfer` computes (a few minutes of one core)."""


def completeness(path: npt.ArrayLike, centre: npt.ArrayLike, *, missing: str = "raise") -> float:
    """The fraction of a full turn (0 … 1) that ``path`` (T, 2) sweeps around ``centre`` (2,):
    |Σ Δθ| / 2π, clipped to 1, with Δθ each step's change of angle (wrapped to (−π, π]).
    A path with fewer than 2 points, or one passing through ``centre``'s point itself, sweeps what
    its other steps sweep."""
    p = _path(path, missing=missing)
    c = real_array(centre, "centre").reshape(-1)
    if c.shape != (2,) or not np.all(np.isfinite(c)):
        raise ShapeError(f"centre must be a finite (2,) point, got {np.asarray(centre).shape}")
    rel = p - c
    keep = np.hypot(rel[:, 0], rel[:, 1]) > 0
    theta = np.arctan2(rel[keep, 1], rel[keep, 0])
    if theta.size < 2:
        return 0.0
    step = np.angle(np.exp(1j * np.diff(theta)))
    return float(min(1.0, abs(step.sum()) / (2 * np.pi)))
