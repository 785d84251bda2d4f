"""devdraw.torch: the MTRNN as an nn.Module in torch ops and the Rust core inside a torch graph,
against each other, against the core, and against torch's own finite differences."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torch", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
import torch
from devdraw import MTRNN, MTRNNConfig
from devdraw.errors import ConfigError
from devdraw.torch import CoreMTRNN, MTRNNModule, mtrnn_loss, to_module, to_mtrnn

CONFIGS = {
    "drawing": MTRNNConfig.drawing(3, 6, 3),
    "drawing-observed": MTRNNConfig.drawing(3, 6, 3, io_start="observed"),
    "drawing-no-bias": MTRNNConfig.drawing(3, 6, 3, bias=False),
    "drawing-one-frame": MTRNNConfig.drawing(3, 6, 3, io_start="observed", io_input=True),
    "seq2seq": MTRNNConfig.seq2seq(3, 6, 3),
}


def _frames(cfg: MTRNNConfig, s: int, t: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo, hi = (0.1, 0.9) if cfg.preset == "drawing" else (-0.8, 0.8)
    return rng.uniform(lo, hi, (s, t, cfg.n_io))


def _trained_looking(cfg: MTRNNConfig, s: int) -> MTRNN:
    """A network with non-zero biases and initial states (not its zero start)."""
    net = MTRNN(cfg, s, seed=1)
    rng = np.random.default_rng(2)
    sd = net.state_dict()
    for k, v in sd.items():
        if k.startswith("u0") or (k.startswith("b_") and cfg.bias):
            sd[k] = rng.uniform(-0.5, 0.5, v.shape)
    net.load_state_dict(sd)
    return net


@pytest.mark.parametrize("name", CONFIGS)
def test_modules_start_from_the_cores_weights_and_convert_both_ways(name):
    cfg = CONFIGS[name]
    core = MTRNN(cfg, 4, seed=7)
    for module in (MTRNNModule(cfg, 4, seed=7, dtype=torch.float64), CoreMTRNN(cfg, 4, seed=7)):
        back = to_mtrnn(module).state_dict()
        for k, v in core.state_dict().items():
            np.testing.assert_array_equal(back[k], v)
    net = _trained_looking(cfg, 4)
    m = to_module(net)
    assert all(p.dtype == torch.float64 for p in m.params().values())
    assert {n for n, _ in m.named_parameters()} == set(net.state_dict()) - (
        set() if cfg.bias else {k for k in net.state_dict() if k.startswith("b_")}
    )
    for k, v in to_mtrnn(m).state_dict().items():
        np.testing.assert_array_equal(v, net.state_dict()[k])


@pytest.mark.parametrize("name", CONFIGS)
@pytest.mark.parametrize(("ratio", "mask"), [(1.0, None), (0.4, np.array([1.0, 0.0, 1.0]))])
def test_the_module_computes_the_cores_forward_pass(name, ratio, mask):
    cfg = CONFIGS[name]
    net = _trained_looking(cfg, 3)
    x = _frames(cfg, 3, 20)
    want = net.forward(x, closed_loop=ratio, mask=mask)
    with torch.no_grad():
        y, fast, slow = to_module(net)(torch.from_numpy(x), closed_loop=ratio, mask=mask)
        loss = mtrnn_loss(y, torch.from_numpy(x), mask)
    np.testing.assert_allclose(y.numpy(), want.outputs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.numpy(), want.fast, rtol=0, atol=1e-12)
    np.testing.assert_allclose(slow.numpy(), want.slow, rtol=0, atol=1e-12)
    assert abs(float(loss) - want.loss) < 1e-12


def _composite(model, cfg, x, z, enc, ratio, mask, u0f, u0s):
    """An encoder (a linear map of z) in front of the MTRNN, and a loss on its outputs: what
    training the MTRNN jointly with an encoder (paper 2's §5) looks like."""
    xin = x + z @ enc
    if cfg.preset == "seq2seq":
        xin = torch.tanh(xin)
    out = model(xin, closed_loop=ratio, mask=mask, u0_fast=u0f, u0_slow=u0s)
    y = out[0] if isinstance(out, tuple) else out
    return mtrnn_loss(y, xin, mask) + (y[:, :, 0] ** 2).mean()


@pytest.mark.parametrize("name", CONFIGS)
@pytest.mark.parametrize(("ratio", "mask"), [(1.0, None), (0.3, np.array([0.0, 1.0, 1.0]))])
def test_the_core_inside_a_graph_gives_the_modules_gradients(name, ratio, mask):
    cfg = CONFIGS[name]
    net = _trained_looking(cfg, 3)
    x = torch.from_numpy(_frames(cfg, 3, 12)) * 0.5 + 0.25 * (cfg.preset == "drawing")
    z = torch.from_numpy(np.random.default_rng(3).normal(0, 0.1, (3, 12, 2)))
    grads = []
    for model in (to_module(net), CoreMTRNN.from_mtrnn(net)):
        enc = torch.full((2, 3), 0.1, dtype=torch.float64, requires_grad=True)
        u0f = torch.full((3, 6), 0.2, dtype=torch.float64, requires_grad=True)
        u0s = torch.full((3, 3), -0.1, dtype=torch.float64, requires_grad=True)
        loss = _composite(model, cfg, x, z, enc, ratio, mask, u0f, u0s)
        loss.backward()
        params = {k: p.grad for k, p in model.named_parameters() if not k.startswith("u0")}
        grads.append((loss.item(), enc.grad, u0f.grad, u0s.grad, params))
    (l1, e1, f1, s1, p1), (l2, e2, f2, s2, p2) = grads
    assert abs(l1 - l2) < 1e-12
    for a, b in [(e1, e2), (f1, f2), (s1, s2)] + [(p1[k], p2[k]) for k in p1]:
        torch.testing.assert_close(a, b, rtol=1e-9, atol=1e-12)


def test_torch_gradcheck_of_the_core_function():
    """torch's own finite differences of the core's forward, in the frames and initial states."""
    cfg = MTRNNConfig.seq2seq(2, 4, 2)
    core = CoreMTRNN.from_mtrnn(_trained_looking(cfg, 2))
    x = torch.from_numpy(_frames(cfg, 2, 6)).requires_grad_(True)
    u0f = torch.full((2, 4), 0.1, dtype=torch.float64, requires_grad=True)
    u0s = torch.full((2, 2), -0.3, dtype=torch.float64, requires_grad=True)

    def f(x, u0f, u0s):
        return core(x, closed_loop=0.5, u0_fast=u0f, u0_slow=u0s)

    assert torch.autograd.gradcheck(f, (x, u0f, u0s), eps=1e-6, atol=1e-7)


def test_training_in_torch_through_the_core_lowers_the_loss_and_comes_back():
    cfg = MTRNNConfig.seq2seq(3, 12, 3)
    core = CoreMTRNN(cfg, 4, seed=0)
    x = torch.from_numpy(np.sin(np.linspace(0, 6, 40))[None, :, None] * np.array([0.5, 0.3, -0.4]) * np.ones((4, 1, 1)))
    opt = torch.optim.Adam(core.parameters(), lr=0.02)
    losses = []
    for _ in range(60):
        opt.zero_grad()
        loss = core.loss(x)
        loss.backward()
        opt.step()
        losses.append(loss.item())
    assert losses[-1] < 0.5 * losses[0]
    net = to_mtrnn(core)
    assert abs(net.forward(x.numpy()).loss - core.loss(x).item()) < 1e-12


def test_bad_initial_states_are_one_line_errors():
    m = MTRNNModule(CONFIGS["seq2seq"], 2)
    with pytest.raises(ConfigError, match="both"):
        m(torch.zeros(2, 4, 3), u0_fast=torch.zeros(2, 6))
    with pytest.raises(ConfigError, match="MTRNNConfig"):
        MTRNNModule("seq2seq", 2)  # type: ignore[arg-type]
