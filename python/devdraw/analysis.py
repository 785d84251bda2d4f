"""Analyses shared by both papers: PCA of context states and occupancy grids of a 2-D space.

numpy only. Paper 1 compresses the recognized slow initial states Cs0 of the six shapes to two
dimensions (its Fig. 7) and grids the same plane to show which part of it babbling used (Fig. 8);
paper 2 uses the same PCA on its context activations.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from devdraw._checks import need_stage
from devdraw.errors import ConfigError, NonFiniteError, ShapeError

__all__ = ["PCA", "occupancy_grid", "OccupancyGrid"]


def _as_matrix(x: npt.ArrayLike, name: str) -> np.ndarray:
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
    largest-magnitude loading is positive, which makes the result deterministic. ``transform``
    and ``inverse_transform`` before ``fit`` raise :class:`~devdraw.StageError`.
    """

    def __init__(self, n_components: int = 2) -> None:
        self.n_components = n_components

    def fit(self, x: npt.ArrayLike) -> PCA:
        """Learn the components of ``x`` (samples, features); returns self."""
        a = _as_matrix(x, "x")
        k = self.n_components
        if not isinstance(k, (int, np.integer)) or k < 1:
            raise ConfigError(f"n_components must be a positive integer, got {k!r}")
        if k > min(a.shape):
            raise ConfigError(f"n_components={k} exceeds min(samples, features) = {min(a.shape)} of x {a.shape}")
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

    def transform(self, x: npt.ArrayLike) -> np.ndarray:
        """Project ``x`` (samples, features) onto the components: (samples, n_components)."""
        self._check_fitted()
        a = _as_matrix(x, "x")
        if a.shape[1] != self.n_features_in_:
            raise ShapeError(f"x has {a.shape[1]} features, the PCA was fitted on {self.n_features_in_}")
        return (a - self.mean_) @ self.components_.T

    def fit_transform(self, x: npt.ArrayLike) -> np.ndarray:
        """``fit(x)`` then ``transform(x)``."""
        return self.fit(x).transform(x)

    def inverse_transform(self, z: npt.ArrayLike) -> np.ndarray:
        """Map scores (samples, n_components) back to feature space (samples, features)."""
        self._check_fitted()
        b = _as_matrix(z, "z")
        if b.shape[1] != self.components_.shape[0]:
            raise ShapeError(f"z has {b.shape[1]} columns, expected {self.components_.shape[0]}")
        return b @ self.components_ + self.mean_

    def _check_fitted(self) -> None:
        need_stage(hasattr(self, "components_"), "PCA", "fit(x)")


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

    def cell_of(self, points: npt.ArrayLike) -> np.ndarray:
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

    def frequency_at(self, points: npt.ArrayLike) -> np.ndarray:
        """Frequency of the cell holding each point (N,); 0 for points outside the grid."""
        cells = self.cell_of(points)
        f = np.zeros(len(cells))
        ok = cells[:, 0] >= 0
        f[ok] = self.frequency[cells[ok, 0], cells[ok, 1]]
        return f


def occupancy_grid(
    points: npt.ArrayLike,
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
    bx, by = (bins, bins) if isinstance(bins, (int, np.integer)) else bins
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


# --- cluster separation and linear probes (paper 2's internal states) ---------------------------

__all__ += ["silhouette_samples", "silhouette_score", "ProbeResult", "linear_probe_accuracy"]


def _labels_for(x: np.ndarray, labels: Iterable[Hashable]) -> tuple[np.ndarray, np.ndarray]:
    """Integer codes (N,) and the distinct labels of ``labels`` (N,), any hashable values."""
    lab = list(labels)
    if len(lab) != len(x):
        raise ShapeError(f"{len(lab)} labels for {len(x)} samples")
    keys = sorted(set(lab), key=repr)
    index = {k: i for i, k in enumerate(keys)}
    return np.array([index[v] for v in lab], dtype=np.int64), np.array(keys, dtype=object)


def silhouette_samples(x: npt.ArrayLike, labels: Iterable[Hashable]) -> np.ndarray:
    """Silhouette of each sample (N,) (Rousseeuw 1987), Euclidean distances in ``x`` (N, d).

    s_i = (b_i − a_i) / max(a_i, b_i), with a_i the mean distance to the other members of its
    cluster and b_i the smallest mean distance to another cluster; 0 for a sample alone in its
    cluster. Needs 2 ≤ clusters ≤ N − 1.
    """
    a = _as_matrix(x, "x")
    codes, keys = _labels_for(a, labels)
    k, n = len(keys), len(a)
    if not 2 <= k <= n - 1:
        raise ConfigError(f"silhouette needs 2 to N-1 = {n - 1} clusters, got {k}")
    sq = np.sum(a * a, axis=1)
    d = np.sqrt(np.maximum(sq[:, None] + sq[None, :] - 2.0 * a @ a.T, 0.0))
    np.fill_diagonal(d, 0.0)
    onehot = np.zeros((n, k))
    onehot[np.arange(n), codes] = 1.0
    sums = d @ onehot  # (N, K): total distance to each cluster
    counts = onehot.sum(axis=0)
    own = counts[codes]
    a_i = sums[np.arange(n), codes] / np.maximum(own - 1.0, 1.0)
    other = sums / counts[None, :]
    other[np.arange(n), codes] = np.inf
    b_i = other.min(axis=1)
    s = (b_i - a_i) / np.maximum(np.maximum(a_i, b_i), 1e-300)
    s[own == 1] = 0.0
    return s


def silhouette_score(x: npt.ArrayLike, labels: Iterable[Hashable]) -> float:
    """Mean silhouette of the samples in ``x`` (N, d) grouped by ``labels`` (N,), in [−1, 1]:
    near 1 compact, well separated clusters; near 0 overlapping ones."""
    return float(np.mean(silhouette_samples(x, labels)))


@dataclass(frozen=True)
class ProbeResult:
    """A cross-validated probe: ``accuracy`` over all held-out samples, ``fold_accuracies``
    (folds,), ``chance`` the accuracy of always answering the most frequent label,
    ``classifier`` ``"logistic"`` or ``"centroid"``."""

    accuracy: float
    fold_accuracies: np.ndarray
    chance: float
    classifier: str


def _stratified_folds(codes: np.ndarray, folds: int, rng: np.random.Generator) -> np.ndarray:
    fold = np.empty(len(codes), dtype=np.int64)
    offset = 0
    for c in np.unique(codes):
        idx = rng.permutation(np.flatnonzero(codes == c))
        fold[idx] = (np.arange(len(idx)) + offset) % folds
        offset += len(idx)
    return fold


def _grouped_folds(codes: np.ndarray, group: np.ndarray, folds: int, rng: np.random.Generator) -> np.ndarray:
    """Folds (N,) that keep every group whole: the groups, stratified by their first row's label,
    dealt round-robin into ``folds`` folds."""
    first = {int(gr): int(codes[np.flatnonzero(group == gr)[0]]) for gr in np.unique(group)}
    if len(first) < folds:
        raise ConfigError(f"grouped folds need at least {folds} groups, got {len(first)}")
    assign: dict[int, int] = {}
    offset = 0
    for c in sorted(set(first.values())):
        members = rng.permutation([gr for gr, lab in first.items() if lab == c])
        for i, gr in enumerate(members):
            assign[int(gr)] = (i + offset) % folds
        offset += len(members)
    return np.array([assign[int(gr)] for gr in group], dtype=np.int64)


def _fit_logistic(x: np.ndarray, y: np.ndarray, k: int, l2: float, iterations: int) -> tuple[np.ndarray, np.ndarray]:
    """Multinomial logistic regression by gradient descent on standardized x: (W (d, K), b (K,))."""
    n, d = x.shape
    w = np.zeros((d, k))
    b = np.zeros(k)
    onehot = np.zeros((n, k))
    onehot[np.arange(n), y] = 1.0
    # The loss is convex with curvature at most ‖x‖²/4 + l2 (per sample); step below 1/L.
    lip = 0.25 * float(np.mean(np.sum(x * x, axis=1))) + 0.25 + l2
    step = 1.0 / lip
    for _ in range(int(iterations)):
        z = x @ w + b
        z -= z.max(axis=1, keepdims=True)
        p = np.exp(z)
        p /= p.sum(axis=1, keepdims=True)
        g = (p - onehot) / n
        w -= step * (x.T @ g + l2 * w)
        b -= step * g.sum(axis=0)
    return w, b


def linear_probe_accuracy(
    x: npt.ArrayLike,
    labels: Iterable[Hashable],
    *,
    folds: int = 5,
    seed: int = 0,
    classifier: str = "logistic",
    l2: float = 1e-2,
    iterations: int = 500,
    groups: Iterable[Hashable] | None = None,
) -> ProbeResult:
    """How well a linear read-out recovers ``labels`` (N,) from ``x`` (N, d), cross-validated.

    Stratified ``folds``-fold split drawn with ``seed``; with ``groups`` (N,) every group lies in
    one fold (stratified by each group's first label), so near-duplicates of one group (the
    recordings of one combination) never sit on both sides of a split. Features standardized on
    each training fold. ``classifier``: ``"logistic"`` (multinomial, L2 penalty ``l2`` on the
    weights, ``iterations`` of gradient descent from zero) or ``"centroid"`` (nearest class mean).
    """
    a = _as_matrix(x, "x")
    codes, keys = _labels_for(a, labels)
    k = len(keys)
    if k < 2:
        raise ConfigError("a probe needs at least two different labels")
    if classifier not in ("logistic", "centroid"):
        raise ConfigError(f"classifier must be 'logistic' or 'centroid', got {classifier!r}")
    folds = int(folds)
    if not 2 <= folds <= len(a):
        raise ConfigError(f"folds must lie in [2, N = {len(a)}], got {folds}")
    if groups is None:
        fold = _stratified_folds(codes, folds, np.random.default_rng(seed))
    else:
        g = [repr(v) for v in groups]
        if len(g) != len(a):
            raise ShapeError(f"groups must be one per row of x ({len(a)}), got {len(g)}")
        fold = _grouped_folds(codes, np.unique(np.array(g), return_inverse=True)[1], folds, np.random.default_rng(seed))
    correct = np.zeros(len(a), dtype=bool)
    per_fold = np.zeros(folds)
    for f in range(folds):
        test, train = fold == f, fold != f
        mu = a[train].mean(axis=0)
        sd = a[train].std(axis=0)
        sd[sd < 1e-12] = 1.0
        xtr, xte = (a[train] - mu) / sd, (a[test] - mu) / sd
        ytr = codes[train]
        if classifier == "logistic":
            w, b = _fit_logistic(xtr, ytr, k, float(l2), iterations)
            pred = np.argmax(xte @ w + b, axis=1)
        else:
            present = np.unique(ytr)
            cent = np.stack([xtr[ytr == c].mean(axis=0) for c in present])
            dist = np.sum((xte[:, None, :] - cent[None]) ** 2, axis=-1)
            pred = present[np.argmin(dist, axis=1)]
        correct[test] = pred == codes[test]
        per_fold[f] = float(np.mean(correct[test])) if test.any() else float("nan")
    chance = float(np.bincount(codes).max() / len(codes))
    return ProbeResult(float(correct.mean()), per_fold, chance, classifier)


__all__ += ["transfer_probe"]


def transfer_probe(
    x_train: npt.ArrayLike,
    labels_train: Iterable[Hashable],
    x_test: npt.ArrayLike,
    *,
    l2: float = 1e-2,
    iterations: int = 500,
) -> np.ndarray:
    """A linear read-out fitted on one set and applied to another: the labels (M,) a multinomial
    logistic probe (L2 penalty ``l2``, ``iterations`` of gradient descent from zero, features
    standardized on ``x_train``) fitted on ``x_train`` (N, d) and ``labels_train`` (N,) predicts
    for ``x_test`` (M, d). For questions a cross-validated probe cannot ask: does what separates
    the trained combinations carry over to untrained ones?"""
    a = _as_matrix(x_train, "x_train")
    b = _as_matrix(x_test, "x_test")
    if b.shape[1] != a.shape[1]:
        raise ShapeError(f"x_test must have {a.shape[1]} features like x_train, got {b.shape[1]}")
    codes, keys = _labels_for(a, labels_train)
    if len(keys) < 2:
        raise ConfigError("a probe needs at least two different labels")
    mu, sd = a.mean(axis=0), a.std(axis=0)
    sd[sd < 1e-12] = 1.0
    w, bias = _fit_logistic((a - mu) / sd, codes, len(keys), float(l2), int(iterations))
    return keys[np.argmax(((b - mu) / sd) @ w + bias, axis=1)]
