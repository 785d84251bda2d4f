"""fit(shared_initial_state=True): one initial state for every sequence, trained as one parameter
(the core's own test checks one update against the sum of the sequences' gradients by hand)."""

from __future__ import annotations

import numpy as np
import pytest
from devdraw import MTRNN, MTRNNConfig


def _waves(s: int = 4, t: int = 30) -> np.ndarray:
    a = np.arange(t)[None, :] * 0.3 + np.arange(s)[:, None]
    return np.stack([0.5 + 0.3 * np.sin(a), 0.5 + 0.3 * np.cos(a)], axis=2)


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_the_shared_state_stays_one_row_and_starts_at_the_mean(dtype):
    x = _waves()
    net = MTRNN(MTRNNConfig.drawing(2, 12, 3), n_sequences=4, seed=0, dtype=dtype)
    rng = np.random.default_rng(1)
    f0, s0 = rng.normal(0, 0.3, (4, 12)), rng.normal(0, 0.3, (4, 3))
    net.set_initial_states(f0, s0)
    net.fit(x, n_updates=1, optimizer="sgd", lr=0.0, shared_initial_state=True, progress=False)
    u = net.state_dict()  # a zero-rate update: every row is the rows' mean
    np.testing.assert_allclose(u["u0_fast"], np.repeat(f0.mean(axis=0, keepdims=True), 4, axis=0), atol=1e-6)
    np.testing.assert_allclose(u["u0_slow"], np.repeat(s0.mean(axis=0, keepdims=True), 4, axis=0), atol=1e-6)
    net.fit(x, n_updates=30, lr=0.02, shared_initial_state=True, progress=False)
    u = net.state_dict()
    for name in ("u0_fast", "u0_slow"):
        assert np.all(u[name] == u[name][0]), name  # every sequence's row is the one state
    assert not np.allclose(u["u0_slow"][0], s0.mean(axis=0))  # and it was trained
    assert net.history_[-1] < net.history_[0]


def test_per_sequence_states_are_the_default():
    x = _waves()
    net = MTRNN(MTRNNConfig.drawing(2, 12, 3), n_sequences=4, seed=0)
    net.fit(x, n_updates=30, lr=0.02, progress=False)
    u = net.state_dict()["u0_slow"]
    assert not np.all(u == u[0])
