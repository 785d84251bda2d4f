"""The nearest-neighbour recaller (``--model nearest``): its distance against a loop written from
the definition, its recall and outputs on analytic cases, its file, and its refusals."""

from __future__ import annotations

import numpy as np
import pytest
from devdraw.errors import ConfigError, FormatError, NonFiniteError, ShapeError
from devdraw.viewpoint.learning.evaluation import observation_mask
from devdraw.viewpoint.learning.models import MODELS, TRAINED, load_network, new_network
from devdraw.viewpoint.learning.nearest import NearestRecall


def _memory(k: int = 5, t: int = 12, n: int = 4, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, (k, t, n)).astype(np.float32)


def test_the_distance_is_the_mean_squared_difference_over_the_observed_entries():
    mem = _memory()
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, (3, 9, 4))
    mask = (rng.uniform(size=x.shape) < 0.4).astype(np.float64)
    idx, d = NearestRecall(mem).recall(x, mask)
    for b in range(len(x)):
        for k in range(len(mem)):
            num = sum(mask[b, t, i] * (x[b, t, i] - float(mem[k, t, i])) ** 2 for t in range(9) for i in range(4))
            assert d[b, k] == pytest.approx(num / mask[b].sum(), rel=1e-9, abs=1e-12)
    assert list(idx) == [int(np.argmin(d[b])) for b in range(len(x))]


def test_it_recalls_the_cycle_whose_observed_part_was_shown_and_generates_it_whole():
    mem = _memory(k=6, t=20, n=5)
    phases = (6, 4, 6, 4)  # a cycle of 20 steps: observe the first 10 (the demonstration and the passing)
    mask = observation_mask(6, phases, 5, observe_steps=10)
    x = np.random.default_rng(2).uniform(-1, 1, mem.shape)  # the unobserved steps are anything
    x[:, :10] = mem[::-1, :10]  # cycle b shows the observed part of stored cycle 5 - b
    out = NearestRecall(mem).forward(x, mask=mask, closed_loop=0.3)
    np.testing.assert_array_equal(out.outputs, mem[::-1])  # generated whole, the unobserved steps too
    assert out.fast.shape == (6, 20, 0) and out.slow.shape == (6, 20, 0)  # no internal state


def test_everything_observed_is_the_default_and_shorter_cycles_compare_a_prefix():
    mem = _memory(k=4, t=10, n=3)
    net = NearestRecall(mem)
    x = mem[[2, 0]] + 0.01
    np.testing.assert_array_equal(net.recall(x)[1], net.recall(x, np.ones(x.shape))[1])
    idx, _ = net.recall(mem[[3, 1], :6])
    assert list(idx) == [3, 1]
    assert net.forward(mem[[3], :6]).outputs.shape == (1, 6, 3)


def test_the_loss_is_the_mean_squared_difference_after_the_first_step():
    mem = _memory(k=2, t=8, n=2)
    x = mem[[1]].astype(np.float64) + 0.5
    x[0, 0] += 10.0  # step 0 is not predicted: it does not count
    assert NearestRecall(mem).forward(x).loss == pytest.approx(0.25)


def test_the_file_round_trip_and_its_refusals(tmp_path):
    net = NearestRecall(_memory())
    path = tmp_path / "nearest.npz"
    net.save(path)
    back = load_network("nearest", path)
    assert isinstance(back, NearestRecall)
    np.testing.assert_array_equal(back.memory, net.memory)
    assert back.config == net.config and back.n_sequences == 5 and back.n_updates_ == 0
    sd = back.state_dict()
    assert sd["u0_fast"].shape == (5, 0) and sd["u0_slow"].shape == (5, 0)
    path.write_bytes(path.read_bytes()[:50])
    with pytest.raises(FormatError):
        NearestRecall.load(path)


def test_bad_input_is_refused_in_one_line():
    net = NearestRecall(_memory(t=12, n=4))
    with pytest.raises(ShapeError, match="1 <= T <= 12"):
        net.recall(np.zeros((1, 13, 4)))
    with pytest.raises(ShapeError):
        net.recall(np.zeros((1, 5, 3)))
    with pytest.raises(ShapeError, match="mask"):
        net.recall(np.zeros((2, 5, 4)), np.ones((3, 5, 4)))
    with pytest.raises(NonFiniteError):
        net.recall(np.full((1, 5, 4), np.nan))
    with pytest.raises(ShapeError):
        NearestRecall(np.zeros((0, 5, 4)))
    with pytest.raises(NonFiniteError):
        NearestRecall(np.full((1, 5, 4), np.inf))
    with pytest.raises(ConfigError, match="not trained"):
        net.fit(np.zeros((1, 5, 4)))
    assert "nearest" in MODELS and "nearest" not in TRAINED
    with pytest.raises(ConfigError, match="no untrained form"):
        new_network("nearest", 1)


def test_states_of_no_dimension_have_no_separation_spread_or_neighbours():
    from devdraw.viewpoint.learning.analysis import dispersion, heldout_neighbours, separation

    empty = np.zeros((6, 0))
    sep = separation(empty, ["a", "b"] * 3)
    assert np.isnan(sep.silhouette) and np.isnan(sep.probe_accuracy) and sep.n == 6
    assert np.isnan(dispersion(empty))
    assert np.isnan(heldout_neighbours(empty, [120.0, 150.0] * 3, np.zeros((2, 0)), [135.0, 135.0]))
    assert not np.isnan(separation(np.eye(6)[:, :2] + np.arange(6)[:, None] % 2, ["a", "b"] * 3).silhouette)
