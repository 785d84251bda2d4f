from __future__ import annotations

import numpy as np
import pytest
from devdraw import ConfigError, NonFiniteError, ShapeError, StageError
from devdraw.analysis import PCA, occupancy_grid


def test_pca_recovers_known_axes_and_variances():
    rng = np.random.default_rng(0)
    # Independent coordinates with variances 9, 1, 0.01, then a known rotation.
    z = rng.standard_normal((5000, 3)) * np.array([3.0, 1.0, 0.1])
    q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    x = z @ q.T + np.array([1.0, -2.0, 5.0])
    pca = PCA(2).fit(x)
    assert pca.components_.shape == (2, 3)
    np.testing.assert_allclose(pca.components_ @ pca.components_.T, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(np.abs(pca.components_ @ q[:, :2]), np.eye(2), atol=0.02)
    np.testing.assert_allclose(pca.explained_variance_, [9.0, 1.0], rtol=0.06)
    assert pca.explained_variance_ratio_[0] == pytest.approx(9.0 / 10.01, rel=0.02)
    np.testing.assert_allclose(pca.mean_, [1.0, -2.0, 5.0], atol=0.1)


def test_pca_scores_match_projection_and_round_trip():
    rng = np.random.default_rng(1)
    x = rng.standard_normal((40, 5))
    pca = PCA(5)
    scores = pca.fit_transform(x)
    np.testing.assert_allclose(pca.inverse_transform(scores), x, atol=1e-12)
    np.testing.assert_allclose(scores.var(axis=0, ddof=1), pca.explained_variance_, rtol=1e-10)
    # Sign convention: the largest loading of every component is positive.
    big = np.abs(pca.components_).argmax(axis=1)
    assert np.all(pca.components_[np.arange(5), big] > 0)


def test_pca_is_deterministic_under_sign_flips_of_the_data_order():
    rng = np.random.default_rng(2)
    x = rng.standard_normal((30, 4))
    a = PCA(2).fit(x).components_
    b = PCA(2).fit(x[::-1]).components_
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_pca_rejects_bad_input():
    with pytest.raises(ShapeError, match=r"x must be 2-D \(samples, features\), got shape \(5,\)"):
        PCA(2).fit(np.zeros(5))
    with pytest.raises(ShapeError, match=r"x is empty \(shape \(0, 3\)\)"):
        PCA(2).fit(np.zeros((0, 3)))
    with pytest.raises(NonFiniteError, match="x holds NaN or infinity"):
        PCA(2).fit(np.array([[0.0, np.nan], [1.0, 2.0], [3.0, 4.0]]))
    with pytest.raises(ConfigError, match=r"n_components=4 exceeds min\(samples, features\) = 3"):
        PCA(4).fit(np.zeros((10, 3)))
    with pytest.raises(StageError, match=r"PCA: call fit\(x\) first"):
        PCA(2).transform(np.zeros((3, 3)))
    with pytest.raises(StageError, match=r"PCA: call fit\(x\) first"):
        PCA(2).inverse_transform(np.zeros((3, 2)))
    pca = PCA(1).fit(np.random.default_rng(0).standard_normal((5, 3)))
    with pytest.raises(ShapeError, match="x has 4 features, the PCA was fitted on 3"):
        pca.transform(np.zeros((2, 4)))


def test_occupancy_grid_counts_and_lookup():
    pts = np.array([[0.1, 0.1], [0.15, 0.12], [0.9, 0.9], [2.0, 2.0]])
    g = occupancy_grid(pts, bins=2, extent=(0.0, 1.0, 0.0, 1.0))
    np.testing.assert_array_equal(g.counts, [[2, 0], [0, 1]])
    assert g.n_outside == 1
    np.testing.assert_allclose(g.frequency.sum(), 1.0)
    np.testing.assert_array_equal(g.cell_of(pts), [[0, 0], [0, 0], [1, 1], [-1, -1]])
    np.testing.assert_allclose(g.frequency_at(pts), [2 / 3, 2 / 3, 1 / 3, 0.0])
    default = occupancy_grid(pts, bins=(4, 3))
    assert default.counts.shape == (4, 3) and default.n_outside == 0
    with pytest.raises(ConfigError, match="extent must have x_max > x_min and y_max > y_min"):
        occupancy_grid(pts, extent=(1.0, 0.0, 0.0, 1.0))
    with pytest.raises(ShapeError, match=r"points must be \(N, 2\), got \(3, 3\)"):
        occupancy_grid(np.zeros((3, 3)))


def test_grouped_folds_keep_near_duplicates_out_of_their_own_test() -> None:
    """Forty groups of five near-copies with a random label per group, in more dimensions than
    groups: a probe with folds by row finds each test row's copies in its training fold and fits
    them; with folds by group it falls to chance, the answer a probe that cannot generalise should
    give."""
    from devdraw.analysis import linear_probe_accuracy

    rng = np.random.default_rng(3)
    centres = rng.normal(size=(40, 60))
    labels_g = np.array([0, 1] * 20)
    rng.shuffle(labels_g)
    x = np.repeat(centres, 5, axis=0) + 0.01 * rng.normal(size=(200, 60))
    labels = np.repeat(labels_g, 5)
    groups = np.repeat(np.arange(40), 5)
    by_row = linear_probe_accuracy(x, labels, folds=5, seed=0)
    by_group = linear_probe_accuracy(x, labels, folds=5, seed=0, groups=groups)
    assert by_row.accuracy > 0.95
    assert abs(by_group.accuracy - 0.5) < 0.2


def test_grouped_folds_still_find_a_label_that_generalises() -> None:
    from devdraw.analysis import linear_probe_accuracy

    rng = np.random.default_rng(4)
    labels = np.repeat(np.array([0, 1] * 10), 5)
    x = rng.normal(size=(100, 6)) + 2.0 * labels[:, None]
    groups = np.repeat(np.arange(20), 5)
    assert linear_probe_accuracy(x, labels, folds=5, groups=groups).accuracy > 0.9
    with pytest.raises(ShapeError, match="groups"):
        linear_probe_accuracy(x, labels, groups=groups[:-1])
    with pytest.raises(ConfigError, match="at least 5 groups"):
        linear_probe_accuracy(x, labels, folds=5, groups=np.repeat(np.arange(4), 25))


def test_transfer_probe_carries_a_linear_rule_to_new_samples() -> None:
    from devdraw.analysis import transfer_probe

    rng = np.random.default_rng(6)
    x = rng.normal(size=(200, 5))
    y = np.where(x[:, 0] + 0.5 * x[:, 1] > 0, "up", "side")
    pred = transfer_probe(x[:150], y[:150], x[150:])
    assert np.mean(pred == y[150:]) > 0.9 and set(pred) <= {"up", "side"}
    noise = transfer_probe(rng.normal(size=(150, 5)), y[:150], x[150:])
    assert abs(np.mean(noise == y[150:]) - 0.5) < 0.25
    with pytest.raises(ShapeError, match="features like x_train"):
        transfer_probe(x[:150], y[:150], x[150:, :3])
    with pytest.raises(ConfigError, match="two different labels"):
        transfer_probe(x[:10], ["a"] * 10, x[10:20])
