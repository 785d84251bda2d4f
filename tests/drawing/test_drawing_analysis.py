"""Paper 1's measurements on constructed inputs: babbling's turning and the association check's data."""

from __future__ import annotations

import math

import numpy as np
import pytest
from devdraw.arm import NaoArm, PenTablet
from devdraw.drawing.analysis import association_data, babbling_stats, turning
from devdraw.drawing.babbling import Babbling, BabblingConfig, babble
from devdraw.drawing.normalize import Normalizer


def arc(turns: float, n: int = 200, r: float = 0.02) -> np.ndarray:
    """A path (n, 2) m turning ``turns`` full circles (positive: anticlockwise)."""
    phi = np.linspace(0.0, 2 * np.pi * turns, n)
    return r * np.column_stack([np.cos(phi), np.sin(phi)])


def test_turning_of_circles_counts_their_direction_and_angle():
    frac, total = turning(arc(1.0)[None])
    assert frac == 1.0
    # n frames give n - 2 heading changes of 2π/(n - 1) each.
    assert total == pytest.approx(2 * np.pi * 198 / 199, rel=1e-9)
    frac, total = turning(np.stack([arc(-1.0), arc(0.5)]))
    assert frac == pytest.approx(1 / 3, rel=1e-6)
    assert total == pytest.approx(1.5 * 2 * np.pi * 198 / 199, rel=1e-6)


def test_turning_ignores_gaps_rests_and_straight_lines():
    p = arc(1.0)
    gapped = p.copy()
    gapped[100] = np.nan  # the heading change across the gap is not counted
    frac, total = turning(gapped[None])
    assert frac == 1.0 and total == pytest.approx(2 * np.pi * 195 / 199, rel=1e-9)
    resting = np.repeat(p[::10], 10, axis=0)  # moves every 10th frame only
    assert turning(resting[None])[0] == 1.0
    line = np.column_stack([np.linspace(0, 0.05, 50), np.zeros(50)])
    frac, total = turning(line[None])
    assert math.isnan(frac) and total == 0.0


@pytest.fixture(scope="module")
def shared_fresh() -> tuple[NaoArm, PenTablet, Babbling]:
    arm, tablet = NaoArm("right"), PenTablet.default()
    return arm, tablet, babble(arm, BabblingConfig(n_sequences=10, n_steps=60), tablet=tablet, seed=4)


@pytest.fixture
def fresh(shared_fresh: tuple[NaoArm, PenTablet, Babbling], unchanged) -> tuple[NaoArm, PenTablet, Babbling]:
    """The module's ``shared_fresh``, which no test may change (checked after each test)."""
    return unchanged(shared_fresh)


def test_association_data_observes_the_pen_and_only_the_start_pose(fresh):
    arm, tablet, b = fresh
    norm = Normalizer.for_arm(
        arm.limits, (tablet.x_range[0], tablet.y_range[0]), (tablet.x_range[1], tablet.y_range[1])
    )
    x, mask, joints = association_data(b, norm)
    _, reading, prox = b.sequences()
    keep = prox.mean(axis=1) >= 0.5
    assert len(x) == keep.sum() >= 1
    np.testing.assert_array_equal(mask[:, 0, :2], 1.0)
    np.testing.assert_array_equal(mask[:, 1:, :2], 0.0)
    np.testing.assert_array_equal(mask[..., 2] > 0, prox[keep])
    np.testing.assert_allclose(norm.channels(slice(0, 2)).inverse(x[..., :2]), joints, atol=1e-12)
    seen = mask[..., 2] > 0
    np.testing.assert_allclose(norm.channels(slice(2, 4)).inverse(x[..., 2:])[seen], reading[keep][seen], atol=1e-12)


def test_babbling_stats_agree_with_the_chain(fresh):
    arm, tablet, b = fresh
    s = babbling_stats(b, arm, tablet)
    assert s.proximity_fraction == pytest.approx(np.mean(b.in_proximity))
    assert s.n_targets == len(b.targets)
    assert 0.0 <= s.anticlockwise_turning_fraction <= 1.0 and s.total_turning_rad > 0
    lo, hi = np.deg2rad(np.asarray(s.joint_box_deg)).T
    assert np.all(b.commands >= lo - 1e-9) and np.all(b.commands <= hi + 1e-9)


def test_the_direction_separation_has_an_exact_permutation_null():
    from devdraw.drawing.analysis import direction_separation, separation_null

    rng = np.random.default_rng(0)
    group = np.array([True, False, True, False, True, False])
    far = rng.normal(0, 0.01, (6, 8)) + np.where(group[:, None], 1.0, 0.0)
    null, p = separation_null(far, group)
    assert len(null) == 10 and p == 0.1  # the true split is the most separated of the ten
    assert direction_separation(far, group) == null.max() and direction_separation(far, ~group) == null.max()
    # relabelling the rows permutes the splits, not their values
    order = rng.permutation(6)
    null2, p2 = separation_null(far[order], group[order])
    np.testing.assert_allclose(np.sort(null2), np.sort(null))
    assert p2 == 0.1
    # without structure the p-value is one of 0.1 … 1.0, uniform over many draws
    ps = [separation_null(rng.normal(size=(6, 8)), group)[1] for _ in range(400)]
    assert set(np.round(ps, 6)) <= {round(k / 10, 6) for k in range(1, 11)}
    assert 0.05 < np.mean(np.isclose(ps, 0.1)) < 0.16


def test_most_separated_counts_runs_against_chance():
    from devdraw.drawing.report import _most_separated

    assert _most_separated([0.1] * 10) == "10 of 10 (p = 1e-10)"
    assert _most_separated([0.5, 1.0]) == "0 of 2 (p = 1)"
    assert _most_separated([]) == "–"
