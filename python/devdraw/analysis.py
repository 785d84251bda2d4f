"""Analyses shared by both papers: PCA of context states and occupancy grids of a 2-D space.

numpy only. Paper 1 compresses the recognized slow initial states Cs0 of the six shapes to two
dimensions (its Fig. 7) and grids the same plane to show which part of it babbling used (Fig. 8);
paper 2 uses the same PCA on its context activations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from devdraw.errors import ConfigError, NonFiniteError, ShapeError

__all__ = ["PCA", "occupancy_grid", "OccupancyGrid"]


def _as_matrix(x: object, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 2:
        raise ShapeError(f"{name} must be 2-D (samples, features), got shape {a.shape}")
    if a.shape[0] == 0 or a.shape[1] == 0:
        raise ShapeError(f"{name} is empty (shape {a.shape})")
    if not np.all(np.isfinite(a)):
        raise NonFiniteError(f"{name} holds NaN or infinity")
    return a


class PCA:
    """Principal component analysis by SVD of the centred data.

    ``PCA(n_components).fit(X)`` with X of shape (samples, features) learns ``mean_`` (features,),
    ``components_`` (n_components, features; orthonormal rows, ordered by explained variance),
    ``explained_variance_`` (n_components,; sample variance, ddof = 1) and
    ``explained_variance_ratio_`` (n_components,). Each component's sign is fixed so that its
    largest-magnitude loading is positive, which makes the result deterministic.
    """

    def __init__(self, n_components: int = 2) -> None:
        self.n_components = n_components

    def fit(self, x: object) -> PCA:
        """Learn the components of ``x`` (samples, features); returns self."""
        a = _as_matrix(x, "x")
        k = self.n_components
        if not isinstance(k, (int, np.integer)) or k < 1:
            raise ConfigError(f"n_components must be a positive integer, got {k!r}")
        if k > min(a.shape):
            raise ConfigError(
                f"n_components={k} exceeds min(samples, features) = {min(a.shape)} of x {a.shape}"
            )
        self.mean_ = a.mean(axis=0)
        centred = a - self.mean_
        _, s, vt = np.linalg.svd(centred, full_matrices=False)
        comps = vt[:k].copy()
        big = np.argmax(np.abs(comps), axis=1)
        signs = np.sign(comps[np.arange(k), big])
        signs[signs == 0] = 1.0
        comps *= signs[:, None]
        denom = max(a.shape[0] - 1, 1)
        var = s**2 / denom
        total = var.sum()
        self.components_ = comps
        self.explained_variance_ = var[:k]
        self.explained_variance_ratio_ = var[:k] / total if total > 0 else np.zeros(k)
        self.n_features_in_ = a.shape[1]
        return self

    def transform(self, x: object) -> np.ndarray:
        """Project ``x`` (samples, features) onto the components: (samples, n_components)."""
        self._check_fitted()
        a = _as_matrix(x, "x")
        if a.shape[1] != self.n_features_in_:
            raise ShapeError(f"x has {a.shape[1]} features, the PCA was fitted on {self.n_features_in_}")
        return (a - self.mean_) @ self.components_.T

    def fit_transform(self, x: object) -> np.ndarray:
        """``fit(x)`` then ``transform(x)``."""
        return self.fit(x).transform(x)

    def inverse_transform(self, z: object) -> np.ndarray:
        """Map scores (samples, n_components) back to feature space (samples, features)."""
        self._check_fitted()
        b = _as_matrix(z, "z")
        if b.shape[1] != self.components_.shape[0]:
            raise ShapeError(f"z has {b.shape[1]} columns, expected {self.components_.shape[0]}")
        return b @ self.components_ + self.mean_

    def _check_fitted(self) -> None:
        if not hasattr(self, "components_"):
            raise ConfigError("this PCA is not fitted yet; call fit(x) first")


@dataclass(frozen=True)
class OccupancyGrid:
    """Counts of 2-D points per grid cell.

    ``counts`` (bins_x, bins_y) are raw counts, ``frequency`` the same divided by the number of
    points that fell inside the grid, ``x_edges`` (bins_x + 1,) and ``y_edges`` (bins_y + 1,) the
    cell boundaries, ``n_outside`` the points that fell outside the range.
    """

    counts: np.ndarray
    frequency: np.ndarray
    x_edges: np.ndarray
    y_edges: np.ndarray
    n_outside: int

    def cell_of(self, points: object) -> np.ndarray:
        """Grid indices (N, 2) of points (N, 2); -1 where a point lies outside the grid."""
        p = _as_matrix(points, "points")
        if p.shape[1] != 2:
            raise ShapeError(f"points must be (N, 2), got {p.shape}")
        out = np.full(p.shape, -1, dtype=np.int64)
        for d, edges in enumerate((self.x_edges, self.y_edges)):
            idx = np.searchsorted(edges, p[:, d], side="right") - 1
            idx[p[:, d] == edges[-1]] = len(edges) - 2
            ok = (idx >= 0) & (idx < len(edges) - 1)
            out[ok, d] = idx[ok]
        out[(out < 0).any(axis=1)] = -1
        return out

    def frequency_at(self, points: object) -> np.ndarray:
        """Frequency of the cell holding each point (N,); 0 for points outside the grid."""
        cells = self.cell_of(points)
        f = np.zeros(len(cells))
        ok = cells[:, 0] >= 0
        f[ok] = self.frequency[cells[ok, 0], cells[ok, 1]]
        return f


def occupancy_grid(
    points: object,
    *,
    bins: int | tuple[int, int] = 20,
    extent: tuple[float, float, float, float] | None = None,
) -> OccupancyGrid:
    """How often each cell of a 2-D grid is visited by ``points`` (N, 2).

    ``extent`` = (x_min, x_max, y_min, y_max); by default the points' bounding box padded by 5 %
    on each side. Paper 1's Fig. 8 grids the PCA plane of Cs this way, red for often-used cells.
    """
    p = _as_matrix(points, "points")
    if p.shape[1] != 2:
        raise ShapeError(f"points must be (N, 2), got {p.shape}")
    bx, by = (bins, bins) if np.isscalar(bins) else tuple(bins)  # type: ignore[misc]
    if int(bx) < 1 or int(by) < 1:
        raise ConfigError(f"bins must be positive, got {bins!r}")
    if extent is None:
        lo, hi = p.min(axis=0), p.max(axis=0)
        pad = 0.05 * np.maximum(hi - lo, 1e-12)
        extent = (lo[0] - pad[0], hi[0] + pad[0], lo[1] - pad[1], hi[1] + pad[1])
    x0, x1, y0, y1 = (float(v) for v in extent)
    if not (x1 > x0 and y1 > y0):
        raise ConfigError(f"extent must have x_max > x_min and y_max > y_min, got {extent}")
    counts, xe, ye = np.histogram2d(p[:, 0], p[:, 1], bins=[int(bx), int(by)], range=[[x0, x1], [y0, y1]])
    inside = int(counts.sum())
    freq = counts / inside if inside > 0 else counts.copy()
    return OccupancyGrid(counts=counts, frequency=freq, x_edges=xe, y_edges=ye, n_outside=len(p) - inside)
