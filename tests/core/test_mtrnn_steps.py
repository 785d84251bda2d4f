"""Step-by-step runs (MTRNN.initial_state, MTRNN.step, the final state of forward) against the
whole-sequence pass, byte for byte, and the vector-Jacobian product (MTRNN.vjp) against finite
differences of the public forward pass."""

from __future__ import annotations

import numpy as np
import pytest
from devdraw import MTRNN, MTRNNConfig
from devdraw.errors import ConfigError, NonFiniteError, ShapeError
from devdraw.mtrnn import MTRNNState

N = 3


def _net(preset: str, n_seq: int, *, threads: int = 1, io_start: str = "zero", seed: int = 0) -> MTRNN:
    cfg = MTRNNConfig.drawing(N, 6, 3, io_start=io_start) if preset == "drawing" else MTRNNConfig.seq2seq(N, 6, 3)
    net = MTRNN(cfg, n_seq, seed=seed, n_threads=threads)
    rng = np.random.default_rng(seed + 1)
    state = {
        k: rng.uniform(-0.9, 0.9, v.shape) if np.any(v) or k.startswith(("b_", "u0")) else v
        for k, v in net.state_dict().items()
    }
    net.load_state_dict(state)
    return net


def _frames(preset: str, n_seq: int, t: int, seed: int = 5) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(0.1, 0.9, (n_seq, t, N)) if preset == "drawing" else rng.uniform(-0.8, 0.8, (n_seq, t, N))


MODES = [
    ("drawing", "zero", 1.0, None),
    ("drawing", "zero", 0.4, np.array([1.0, 0.0, 1.0])),
    ("drawing", "observed", np.array([1.0, 0.5, 0.0]), None),
    ("seq2seq", "zero", 1.0, None),  # the teacher-forced readout that training runs over blocks
    ("seq2seq", "zero", 0.3, np.array([0.0, 1.0, 1.0])),
]


@pytest.mark.parametrize(("preset", "io_start", "ratio", "mask"), MODES)
@pytest.mark.parametrize(("n_seq", "threads"), [(1, 1), (5, 2)])
def test_stepping_gives_the_forward_pass_byte_for_byte(preset, io_start, ratio, mask, n_seq, threads):
    net = _net(preset, n_seq, threads=threads, io_start=io_start)
    t_len = 40  # more than one readout block of 32 steps
    x = _frames(preset, n_seq, t_len)
    whole = net.forward(x, closed_loop=ratio, mask=mask)
    state = net.initial_state(x0=x[:, 0], mask=mask)
    ys = [state.y]
    for t in range(t_len - 1):
        y, state = net.step(x[:, t], state, closed_loop=ratio, mask=mask)
        ys.append(y)
    np.testing.assert_array_equal(np.stack(ys, axis=1), whole.outputs)
    assert whole.state is not None and state.t == whole.state.t == t_len - 1
    for name in ("u_io", "u_fast", "u_slow", "y"):
        np.testing.assert_array_equal(getattr(state, name), getattr(whole.state, name))


def test_a_control_loop_goes_on_from_a_forward_pass_and_from_given_states():
    net = _net("seq2seq", 2)
    x = _frames("seq2seq", 2, 30)
    whole = net.forward(x, closed_loop=0.5)
    head = net.forward(x[:, :12], closed_loop=0.5)
    state = head.state
    for t in range(11, 29):
        y, state = net.step(x[:, t], state, closed_loop=0.5)
        np.testing.assert_array_equal(y, whole.outputs[:, t + 1])
    # Free generation from given initial states: generate() step by step.
    u0f, u0s = np.full((3, 6), 0.2), np.linspace(-1, 1, 9).reshape(3, 3)
    gen = net.generate(u0f, u0s, 15)
    state = net.initial_state(u0f, u0s)
    ys = [state.y]
    for _ in range(14):
        y, state = net.step(None, state)
        ys.append(y)
    np.testing.assert_array_equal(np.stack(ys, axis=1), gen.outputs)


def test_a_step_costs_little_enough_for_a_30_fps_loop():
    """Not a timing test: the step of paper 2's network (20/180/20) is one small product, so a
    thousand of them must fit in a few seconds even on a loaded machine (a 30 fps loop needs 33 ms
    a step); bench/mtrnn_torch.py measures it."""
    import time

    net = MTRNN(MTRNNConfig.seq2seq(20, 180, 20), 1, n_threads=1)
    state = net.initial_state()
    x = np.zeros((1, 20))
    t0 = time.perf_counter()
    for _ in range(1000):
        _, state = net.step(x, state)
    assert (time.perf_counter() - t0) / 1000 < 0.033


def test_bad_states_and_frames_are_one_line_errors():
    net = _net("drawing", 2)
    state = net.initial_state()
    with pytest.raises(ShapeError, match="frame must have shape"):
        net.step(np.zeros((3, N)), state)
    with pytest.raises(ConfigError, match="MTRNNState"):
        net.step(np.zeros((2, N)), {"y": 0})
    bad = MTRNNState(state.u_io, state.u_fast[:, :2], state.u_slow, state.y, 0)
    with pytest.raises(ShapeError, match="does not fit"):
        net.step(np.zeros((2, N)), bad)
    nan = MTRNNState(state.u_io, state.u_fast, state.u_slow, np.full_like(state.y, np.nan), 1)
    with pytest.raises(NonFiniteError, match="non-finite input: the state holds NaN or infinite values"):
        net.step(np.zeros((2, N)), nan)
    with pytest.raises(ConfigError, match="both"):
        net.initial_state(np.zeros((2, 6)))


def _objective(net, x, own, g, **kw):
    out = net.forward(x, **kw)
    return own * out.loss + float(np.sum(out.outputs * g))


@pytest.mark.parametrize(("preset", "io_start", "ratio", "mask"), MODES)
def test_the_vjp_matches_central_differences_of_forward(preset, io_start, ratio, mask):
    net = _net(preset, 2, io_start=io_start, seed=3)
    x = _frames(preset, 2, 5, seed=9)
    g = np.random.default_rng(4).uniform(-1, 1, x.shape)
    u0f, u0s = np.full((2, 6), 0.3), np.full((2, 3), -0.2)
    kw = {"closed_loop": ratio, "mask": mask, "u0_fast": u0f, "u0_slow": u0s}
    v = net.vjp(x, g, own=0.5, **kw)
    h = 1e-6
    fd = np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        xp, xm = x.copy(), x.copy()
        xp[idx] += h
        xm[idx] -= h
        fd[idx] = (_objective(net, xp, 0.5, g, **kw) - _objective(net, xm, 0.5, g, **kw)) / (2 * h)
    np.testing.assert_allclose(v.x, fd, rtol=1e-5, atol=1e-8)
    # The given initial states are differentiated, not the network's own table.
    fd_u = np.zeros_like(u0f)
    for idx in np.ndindex(u0f.shape):
        up, um = u0f.copy(), u0f.copy()
        up[idx] += h
        um[idx] -= h
        fd_u[idx] = (
            _objective(net, x, 0.5, g, **{**kw, "u0_fast": up}) - _objective(net, x, 0.5, g, **{**kw, "u0_fast": um})
        ) / (2 * h)
    np.testing.assert_allclose(v.parameters["u0_fast"], fd_u, rtol=1e-5, atol=1e-8)


def test_the_vjp_of_the_loss_alone_is_the_training_gradient():
    net = _net("seq2seq", 3)
    x = _frames("seq2seq", 3, 8)
    loss, grads = net.loss_and_gradients(x, closed_loop=0.5)
    v = net.vjp(x, closed_loop=0.5)
    assert v.loss == loss
    for k in grads:
        np.testing.assert_array_equal(v.parameters[k], grads[k])
    with pytest.raises(ShapeError, match="upstream"):
        net.vjp(x, np.zeros((3, 8, 2)))
