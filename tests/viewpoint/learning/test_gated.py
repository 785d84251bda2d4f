"""The LSTM and GRU baselines (devdraw.viewpoint.learning.gated) and the choice of network
(devdraw.viewpoint.learning.models): the recursion against an independent numpy implementation,
the fused training path against the step-by-step one, resume, sizing, and the config's model."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")

from devdraw import MTRNN, ConfigError  # noqa: E402
from devdraw.optim import OptimizerSettings  # noqa: E402
from devdraw.viewpoint.learning.gated import GatedConfig, GatedRNN, hidden_for_weights  # noqa: E402
from devdraw.viewpoint.learning.models import gated_config, network_config, new_network  # noqa: E402
from devdraw.viewpoint.learning.settings import MTRNNSettings  # noqa: E402


def _sigmoid(a):
    return 1.0 / (1.0 + np.exp(-a))


def _numpy_run(sd, kind, x, m, r, h0, c0):
    """docs/mtrnn.md's recursion with a textbook LSTM (gates i, f, g, o) or GRU (r, z, n) cell,
    written from the equations, in float64."""
    w_ih, w_hh = sd["rnn.weight_ih_l0"].astype(np.float64), sd["rnn.weight_hh_l0"].astype(np.float64)
    b_ih, b_hh = sd["rnn.bias_ih_l0"].astype(np.float64), sd["rnn.bias_hh_l0"].astype(np.float64)
    w_o, b_o = sd["readout.weight"].astype(np.float64), sd["readout.bias"].astype(np.float64)
    h, c = h0.astype(np.float64), c0.astype(np.float64)
    y = np.tanh(h @ w_o.T + b_o)
    ys = [y]
    for t in range(1, x.shape[1]):
        observed = x[:, t - 1] if t == 1 else r * x[:, t - 1] + (1 - r) * y
        xin = m[:, t - 1] * observed + (1 - m[:, t - 1]) * y
        gi, gh = xin @ w_ih.T + b_ih, h @ w_hh.T + b_hh
        if kind == "lstm":
            i, f, g, o = np.split(gi + gh, 4, axis=1)
            c = _sigmoid(f) * c + _sigmoid(i) * np.tanh(g)
            h = _sigmoid(o) * np.tanh(c)
        else:
            ri, zi, ni = np.split(gi, 3, axis=1)
            rh, zh, nh = np.split(gh, 3, axis=1)
            rg, zg = _sigmoid(ri + rh), _sigmoid(zi + zh)
            n = np.tanh(ni + rg * nh)
            h = (1 - zg) * n + zg * h
        y = np.tanh(h @ w_o.T + b_o)
        ys.append(y)
    return np.stack(ys, 1)


@pytest.mark.parametrize("kind", ["lstm", "gru"])
def test_the_forward_pass_is_the_recursion_of_the_mtrnn_with_a_gated_cell(kind):
    rng = np.random.default_rng(1)
    x = rng.uniform(-0.9, 0.9, (3, 12, 5)).astype(np.float32)
    m = np.ones_like(x)
    m[:, 6:] = 0.0  # observed for 6 steps, then closed loop
    m[1, 2:4, :2] = 0.0  # and a gap in two channels
    net = GatedRNN(GatedConfig(kind, 5, 7), 3, seed=4)
    h0, c0 = rng.normal(0, 0.5, (3, 7)), rng.normal(0, 0.5, (3, 7))
    out = net.forward(x, mask=m, closed_loop=0.7, u0_fast=h0, u0_slow=c0)
    want = _numpy_run(net.state_dict(), kind, x.astype(np.float64), m, 0.7, h0, c0 if kind == "lstm" else h0)
    np.testing.assert_allclose(out.outputs, want, atol=2e-5)
    assert out.fast.shape == out.slow.shape == (3, 12, 7)
    if kind == "gru":
        np.testing.assert_array_equal(out.fast, out.slow)  # its one state is both


@pytest.mark.parametrize("kind", ["lstm", "gru"])
def test_the_fused_teacher_forcing_path_gives_the_step_by_step_loss_and_gradients(kind):
    rng = np.random.default_rng(2)
    x = rng.uniform(-0.9, 0.9, (4, 15, 3)).astype(np.float32)
    m = np.ones_like(x)
    m[1, 10:] = 0.0  # padded at the end
    m[3, 13:] = 0.0
    net = GatedRNN(GatedConfig(kind, 3, 6), 4, seed=0)
    with torch.no_grad():
        net._h0.normal_(0, 0.3)
    xt, mt, rt = net._inputs(x, m, 1.0)
    grads = []
    for fused in (True, False):
        for p in [*net._weights(), *net._initial()]:
            p.grad = None
        state, h0 = net._start(4, None, None)
        y = net._fused(xt, state, h0) if fused else net._run(xt, mt, rt, state, h0)[0]
        loss = net._loss(y, xt, mt)
        loss.backward()
        grads.append((float(loss.detach()), [p.grad.clone() for p in [*net._weights(), *net._initial()]]))
    assert grads[0][0] == pytest.approx(grads[1][0], rel=1e-6)
    for a, b in zip(grads[0][1], grads[1][1], strict=True):
        torch.testing.assert_close(a, b, atol=1e-6, rtol=1e-5)


def test_the_loss_is_eq_5_6_with_the_mask():
    net = GatedRNN(GatedConfig("lstm", 2, 3), 2, seed=0)
    x = np.zeros((2, 4, 2), dtype=np.float32)
    y = torch.full((2, 4, 2), 0.5)
    m = torch.ones(2, 4, 2)
    m[1, 2:] = 0.0  # sequence 1: only t = 1 counts
    x[1, 1] = 1.5  # its error there: (0.5 − 1.5)² = 1
    got = float(net._loss(y, torch.from_numpy(x), m))
    assert got == pytest.approx((0.25 + 1.0) / 2)  # the mean over sequences of each one's mean


@pytest.mark.parametrize("kind", ["lstm", "gru"])
def test_training_resumes_from_its_file_as_if_never_stopped(kind, tmp_path):
    rng = np.random.default_rng(3)
    x = np.sin(np.linspace(0, 6, 20))[None, :, None] * np.ones((3, 1, 2)) * rng.uniform(0.5, 0.9, (3, 1, 2))
    x = x.astype(np.float32)
    opt = OptimizerSettings(lr=0.01, clip=0.5)
    whole = GatedRNN(GatedConfig(kind, 2, 8), 3, seed=5).fit(x, n_updates=40, optimizer=opt, progress=False)
    half = GatedRNN(GatedConfig(kind, 2, 8), 3, seed=5).fit(
        x, n_updates=15, optimizer=opt, progress=False, checkpoint=tmp_path / "net.npz", checkpoint_every=10
    )
    again = GatedRNN.load(tmp_path / "net.npz")
    assert again.n_updates_ == half.n_updates_ == 15
    again.fit(x, n_updates=25, optimizer=opt, progress=False)
    np.testing.assert_array_equal(again.history_, whole.history_)
    assert whole.history_[-1] < 0.5 * whole.history_[0]  # and it learns


def test_a_shared_initial_state_is_refused_in_one_line():
    x = np.random.default_rng(0).uniform(-0.5, 0.5, (3, 10, 2)).astype(np.float32)
    net = GatedRNN(GatedConfig("lstm", 2, 4), 3, seed=0)
    with pytest.raises(ConfigError, match="one initial state per sequence") as e:
        net.fit(x, n_updates=3, progress=False, shared_initial_state=True)
    assert "\n" not in str(e.value) and net.n_updates_ == 0


def test_the_baselines_are_sized_to_the_mtrnn_s_weights():
    mtrnn = MTRNNSettings().network
    assert mtrnn.n_weights == 47_820
    for kind, hidden in (("lstm", 97), ("gru", 113)):
        c = gated_config(kind, MTRNNSettings())
        assert c.n_hidden == hidden == hidden_for_weights(kind, 20, mtrnn.n_weights)
        net = GatedRNN(c, 1)
        counted = sum(p.numel() for p in net._weights())
        assert counted == c.n_weights
        assert abs(counted - mtrnn.n_weights) / mtrnn.n_weights < 0.01
        for h in (hidden - 1, hidden + 1):  # the nearest
            assert abs(GatedConfig(kind, 20, h).n_weights - mtrnn.n_weights) >= abs(counted - mtrnn.n_weights)


def test_the_ctrnn_is_the_mtrnn_with_one_timescale():
    s = MTRNNSettings()
    c = network_config("ctrnn", s).network
    assert c.tau_slow == c.tau_fast == s.network.tau_fast and c.n_weights == s.network.n_weights
    assert network_config("mtrnn", s) == s
    net = new_network("ctrnn", 2, s, seed=0)
    assert isinstance(net, MTRNN) and net.config.tau_slow == 2.0
    assert isinstance(new_network("gru", 2, s), GatedRNN)


def test_a_config_names_its_model_and_refuses_an_unknown_one_in_one_line():
    from devdraw.viewpoint.learning.config import ViewpointConfig  # decodes without pymunk

    assert ViewpointConfig().model == "mtrnn"
    old = ViewpointConfig.quick().to_dict()
    del old["model"]  # a config.json written before the option
    assert ViewpointConfig.from_dict(old).model == "mtrnn"
    with pytest.raises(ConfigError, match="model must be one of mtrnn, ctrnn, lstm, gru") as e:
        ViewpointConfig(model="transformer")
    assert "\n" not in str(e.value)
