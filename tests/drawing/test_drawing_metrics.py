from __future__ import annotations

import numpy as np
import pytest
from devdraw import ConfigError, NonFiniteError, ShapeError
from devdraw.drawing import metrics
from devdraw.drawing.selection import select_medial


def polygon(n: int, radius: float = 1.0, phase: float = 0.0) -> np.ndarray:
    t = phase + 2 * np.pi * np.arange(n) / n
    return radius * np.column_stack([np.cos(t), np.sin(t)])


def densify(vertices: np.ndarray, per_edge: int = 25) -> np.ndarray:
    k = len(vertices)
    return np.vstack([np.linspace(vertices[i], vertices[(i + 1) % k], per_edge, endpoint=False) for i in range(k)])


def rounded_square(r: float, side: float = 1.0) -> np.ndarray:
    pts = []
    for cx, cy, a in [(side - r, side - r, 0.0), (r, side - r, np.pi / 2), (r, r, np.pi), (side - r, r, 1.5 * np.pi)]:
        t = np.linspace(a, a + np.pi / 2, 60)
        pts.append(np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)]))
    return np.vstack(pts)


def test_roundness_of_regular_polygons_follows_the_closed_form():
    # An n-gon has 4πS/L² = π / (n tan(π/n)).
    for n in (3, 4, 6, 12, 50):
        expected = np.pi / (n * np.tan(np.pi / n))
        assert metrics.roundness(polygon(n)) == pytest.approx(expected, rel=1e-10)
    assert metrics.roundness(polygon(2000)) == pytest.approx(1.0, abs=1e-5)


def test_square_roundness_is_pi_over_four_whatever_the_sampling_or_size():
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert metrics.roundness(sq) == pytest.approx(np.pi / 4, rel=1e-12)
    assert metrics.roundness(densify(sq * 0.03)) == pytest.approx(np.pi / 4, rel=1e-10)
    # Explicitly closed (last point = first) and clockwise give the same.
    assert metrics.roundness(np.vstack([sq, sq[:1]])[::-1]) == pytest.approx(np.pi / 4, rel=1e-12)


def test_straight_line_and_point_have_zero_roundness():
    line = np.column_stack([np.linspace(0, 1, 30), np.linspace(0, 2, 30)])
    assert metrics.roundness(line) == pytest.approx(0.0, abs=1e-12)
    assert metrics.roundness(np.ones((5, 2))) == 0.0


def test_open_arc_is_closed_by_its_chord():
    t = np.linspace(0, np.pi, 2001)
    half = np.column_stack([np.cos(t), np.sin(t)])
    # Half disc: S = π/2, L = π + 2.
    assert metrics.roundness(half) == pytest.approx(4 * np.pi * (np.pi / 2) / (np.pi + 2) ** 2, rel=1e-5)


def test_self_crossing_curves_use_the_nonzero_winding_area():
    t = np.linspace(0, 2 * np.pi, 1000, endpoint=False)
    eight = np.column_stack([np.sin(t), np.sin(t) * np.cos(t)])
    # Each lobe of x = sin t, y = sin t cos t has area 2/3; the signed area would be 0.
    assert metrics.enclosed_area(eight) == pytest.approx(4 / 3, rel=1e-4)
    circle = polygon(500)
    twice = np.vstack([circle, circle])
    assert metrics.enclosed_area(twice) == pytest.approx(metrics.enclosed_area(circle), rel=1e-12)
    assert metrics.roundness(twice) == pytest.approx(metrics.roundness(circle) / 4, rel=1e-9)
    # Every value stays in [0, 1] on random scribbles.
    rng = np.random.default_rng(0)
    for _ in range(20):
        r = metrics.roundness(rng.standard_normal((60, 2)))
        assert 0.0 <= r <= 1.0


def test_enclosed_area_matches_shoelace_for_simple_polygons():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0, 2 * np.pi, 40))
    r = rng.uniform(0.5, 1.5, 40)
    star = np.column_stack([r * np.cos(t), r * np.sin(t)])
    x, y = star.T
    shoelace = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    assert metrics.enclosed_area(star) == pytest.approx(shoelace, rel=1e-12)


def test_corner_sharpness_separates_polygons_from_circles():
    square = densify(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
    triangle = densify(polygon(3))
    assert metrics.corner_sharpness(square, 4) > 0.95
    assert metrics.corner_sharpness(triangle, 3) > 0.95
    assert metrics.corner_sharpness(polygon(400), 4) == pytest.approx(0.0, abs=1e-6)
    # Rounder corners are less sharp, monotonically.
    values = [metrics.corner_sharpness(rounded_square(r), 4) for r in (0.02, 0.1, 0.2, 0.3, 0.5)]
    assert all(a > b for a, b in zip(values, values[1:], strict=False))
    assert values[-1] == pytest.approx(0.0, abs=1e-3)


def test_errors():
    a = polygon(50)
    assert metrics.mse(a, a) == 0.0
    assert metrics.mse(a, a + [0.3, 0.4]) == pytest.approx(0.25)
    b = a.copy()
    b[:10] = np.nan
    assert metrics.mse(b, a + [0.0, 0.1]) == pytest.approx(0.01)
    assert np.isnan(metrics.mse(np.full((3, 2), np.nan), np.zeros((3, 2))))
    # A circle of radius 1.1 against one of radius 1: 0.1 apart everywhere (up to chords).
    assert metrics.chamfer(polygon(400, 1.1), polygon(37)) == pytest.approx(0.1, abs=2e-3)
    # Chamfer ignores timing; mse does not.
    assert metrics.chamfer(a, a[::-1]) == pytest.approx(0.0, abs=1e-12)
    assert metrics.mse(a, a[::-1]) > 0.5


def test_bad_paths_give_clear_errors():
    for fn in (metrics.roundness, metrics.enclosed_area, metrics.path_length):
        with pytest.raises(ShapeError, match="empty"):
            fn(np.zeros((0, 2)))
        with pytest.raises(ShapeError, match=r"path must have shape \(T, 2\), got \(5, 3\)"):
            fn(np.zeros((5, 3)))
        with pytest.raises(NonFiniteError, match="missing='drop'"):
            fn(np.array([[0.0, 0.0], [np.nan, 1.0], [1.0, 1.0]]))
    with pytest.raises(NonFiniteError, match="no finite"):
        metrics.roundness(np.full((4, 2), np.nan), missing="drop")
    with pytest.raises(ConfigError, match="missing must be 'raise' or 'drop', got 'ignore'"):
        metrics.roundness(polygon(4), missing="ignore")
    with pytest.raises(ConfigError, match="n_corners must be a positive integer, got 0"):
        metrics.corner_sharpness(polygon(4), 0)
    with pytest.raises(ShapeError, match=r"drawn \(3, 2\) and reference \(4, 2\) must both be \(T, 2\)"):
        metrics.mse(np.zeros((3, 2)), np.zeros((4, 2)))
    # Dropping missing readings joins the rest.
    sq = densify(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
    holed = sq.copy()
    holed[30:35] = np.nan
    assert metrics.roundness(holed, missing="drop") == pytest.approx(np.pi / 4, rel=1e-10)


def test_medial_selection_drops_the_extremes():
    errors = np.array([0.5, 0.1, 0.9, 0.3, 0.7, 0.2])
    # Ranks: 0.1 (1), 0.2 (5), 0.3 (3), 0.5 (0), 0.7 (4), 0.9 (2): drop 1 and 2.
    np.testing.assert_array_equal(select_medial(errors), [0, 3, 4, 5])
    np.testing.assert_array_equal(select_medial(errors, low=0.25, high=0.75), [0, 3, 4, 5])
    np.testing.assert_array_equal(select_medial(errors, low=0.0, high=1.0), np.arange(6))
    # Ranks whose unit interval [r, r + 1) meets [low·n, high·n] = [2.4, 3.6]: 2 and 3.
    np.testing.assert_array_equal(select_medial(errors, low=0.4, high=0.6), [0, 3])
    np.testing.assert_array_equal(select_medial(errors, low=0.5, high=0.5 + 1e-9), [0])


def test_medial_selection_handles_nan_ties_and_tiny_sets():
    errors = np.array([np.nan, 0.4, 0.2, np.inf, 0.3, 0.1, 0.5, 0.6])
    # Finite: 0.1 (5), 0.2 (2), 0.3 (4), 0.4 (1), 0.5 (6), 0.6 (7) -> keep the middle four.
    np.testing.assert_array_equal(select_medial(errors), [1, 2, 4, 6])
    np.testing.assert_array_equal(select_medial([0.2, 0.2, 0.2]), [0, 1, 2])
    np.testing.assert_array_equal(select_medial([0.7]), [0])
    np.testing.assert_array_equal(select_medial([0.7, 0.1], low=0.45, high=0.55), [0, 1])
    np.testing.assert_array_equal(select_medial([0.7, 0.1, 0.4, 0.5], low=0.0, high=0.25), [1])
    assert select_medial([np.nan, np.nan]).size == 0
    with pytest.raises(ShapeError, match=r"errors must be 1-D \(n,\), got shape \(2, 2\)"):
        select_medial(np.zeros((2, 2)))
    with pytest.raises(ConfigError, match="need 0 ≤ low < high ≤ 1, got low=0.6, high=0.5"):
        select_medial([0.1, 0.2], low=0.6, high=0.5)


def _arc(turns: float, n: int = 400, centre=(0.02, -0.01), r: float = 0.03) -> np.ndarray:
    t = np.linspace(0.0, 2 * np.pi * turns, n)
    return np.stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)], axis=1)


def test_completeness_is_the_fraction_of_a_turn_swept_around_the_centre():
    from devdraw.drawing.metrics import completeness, roundness

    c = (0.02, -0.01)
    assert completeness(_arc(1.0), c) == pytest.approx(1.0)
    assert completeness(_arc(-1.0), c) == pytest.approx(1.0)  # the direction is not judged
    half = _arc(0.5)
    assert completeness(half, c) == pytest.approx(0.5)
    assert roundness(half) > 0.7  # why completeness is needed beside roundness
    assert completeness(_arc(1.5), c) == 1.0  # clipped
    there_and_back = np.concatenate([_arc(0.4), _arc(0.4)[::-1]])
    assert completeness(there_and_back, c) == pytest.approx(0.0, abs=1e-12)
    assert completeness(_arc(1.0, centre=(0.2, 0.2)), c) < 0.05  # a circle that is not around the centre
    assert completeness(np.array([[0.0, 0.0]]), c) == 0.0
    with_gap = _arc(1.0).copy()
    with_gap[100:120] = np.nan
    assert completeness(with_gap, c, missing="drop") == pytest.approx(1.0)
    with pytest.raises(ShapeError, match=r"centre must be a finite \(2,\) point, got \(3,\)"):
        completeness(_arc(1.0), (0.0, 0.0, 0.0))


def test_a_drawing_the_tablet_never_saw_scores_zero_roundness_and_completeness():
    from devdraw.drawing.imitation import Attempt

    t = 20
    demo = _arc(1.0, n=t)
    nan = np.full((t, 2), np.nan)
    a = Attempt(
        name="circle_R",
        demonstration=demo,
        u0_fast=np.zeros(3),
        u0_slow=np.zeros(2),
        recognition_loss=0.0,
        commands=np.zeros((t, 2)),
        predicted_pen=demo,
        joints=np.zeros((t, 2)),
        pen=demo,
        reading=nan,
        in_proximity=np.zeros(t, dtype=bool),
        start_joints=np.zeros(2),
    ).score()
    assert a.roundness == 0.0 and a.completeness == 0.0 and a.proximity == 0.0
    assert np.isnan(a.chamfer) and np.isnan(a.error_demonstration)
    seen = Attempt(
        name="circle_R",
        demonstration=demo,
        u0_fast=np.zeros(3),
        u0_slow=np.zeros(2),
        recognition_loss=0.0,
        commands=np.zeros((t, 2)),
        predicted_pen=demo,
        joints=np.zeros((t, 2)),
        pen=demo,
        reading=demo,
        in_proximity=np.ones(t, dtype=bool),
        start_joints=np.zeros(2),
    ).score()
    assert seen.completeness == pytest.approx(1.0) and seen.roundness > 0.95 and seen.error_demonstration == 0.0


def test_the_error_budget_splits_the_drawing_error_into_fit_consistency_and_motor():
    from devdraw.drawing.imitation import Attempt

    t = 40
    demo = _arc(1.0, n=t)
    predicted = demo + np.array([0.001, 0.0])  # recognition's fit: 1 mm off
    commanded = predicted + np.array([0.0, 0.002])  # the joints put the pen 2 mm from the prediction
    pen = commanded + np.array([-0.003, 0.0])  # the motor moves it 3 mm further
    reading = pen.copy()
    reading[:5] = np.nan  # lifted frames do not enter the budget's motor part, which uses the true pen
    a = Attempt(
        name="circle_R",
        demonstration=demo,
        u0_fast=np.zeros(3),
        u0_slow=np.zeros(2),
        recognition_loss=0.0,
        commands=np.zeros((t, 2)),
        predicted_pen=predicted,
        joints=np.zeros((t, 2)),
        pen=pen,
        reading=reading,
        in_proximity=np.ones(t, dtype=bool),
        start_joints=np.zeros(2),
        commanded_pen=commanded,
    ).score()
    assert a.rms_fit == pytest.approx(0.001, rel=1e-9)
    assert a.rms_consistency == pytest.approx(0.002, rel=1e-9)
    assert a.rms_motor == pytest.approx(0.003, rel=1e-9)
    # the drawing's error: the offsets add as vectors, (1 − 3, 2) mm → √8 mm
    assert np.sqrt(a.error_demonstration) == pytest.approx(np.sqrt(8) * 1e-3, rel=1e-9)
    # without the commanded pen only the fit is known
    b = Attempt(
        name="circle_R",
        demonstration=demo,
        u0_fast=np.zeros(3),
        u0_slow=np.zeros(2),
        recognition_loss=0.0,
        commands=np.zeros((t, 2)),
        predicted_pen=predicted,
        joints=np.zeros((t, 2)),
        pen=pen,
        reading=reading,
        in_proximity=np.ones(t, dtype=bool),
        start_joints=np.zeros(2),
    ).score()
    assert b.rms_fit == pytest.approx(0.001, rel=1e-9) and np.isnan(b.rms_consistency) and np.isnan(b.rms_motor)
