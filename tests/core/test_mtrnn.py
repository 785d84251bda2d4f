"""devdraw.MTRNN behaviour: recognition, generation, training, persistence, determinism, errors.

Gradient parity with an independent PyTorch implementation lives in test_mtrnn_parity.py; the
Rust crate has finite-difference checks of every gradient.
"""

from __future__ import annotations

import io
import json

import devdraw
import numpy as np
import pytest
from devdraw import MTRNN, MTRNNConfig
from devdraw.optim import OptimizerSettings


def _lively(net: MTRNN, scale: float, seed: int) -> MTRNN:
    """Random weights large enough that the initial state shapes the whole trajectory."""
    rng = np.random.default_rng(seed)
    sd = net.state_dict()
    for k, v in sd.items():
        if k.startswith("w_"):
            sd[k] = rng.normal(0.0, scale / np.sqrt(v.shape[1]), v.shape)
    net.load_state_dict(sd)
    return net


@pytest.fixture
def drawing_net() -> MTRNN:
    return _lively(MTRNN(MTRNNConfig.drawing(4, 12, 4, tau_slow=20.0), 5, seed=3), 2.0, 0)


def test_initial_output_is_sigmoid_zero_and_shapes(drawing_net: MTRNN) -> None:
    x = np.full((5, 30, 4), 0.5)
    out = drawing_net.forward(x)
    assert out.outputs.shape == (5, 30, 4) and out.fast.shape == (5, 30, 12) and out.slow.shape == (5, 30, 4)
    np.testing.assert_array_equal(out.outputs[:, 0], 0.5)
    assert np.all((out.fast > 0) & (out.fast < 1))


@pytest.mark.parametrize("observed", [[1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0]])
def test_generation_from_recognized_states_reproduces_the_sequence(drawing_net: MTRNN, observed) -> None:
    rng = np.random.default_rng(1)
    u0f, u0s = rng.normal(0, 2.0, (5, 12)), rng.normal(0, 2.0, (5, 4))
    target = drawing_net.generate(u0f, u0s, 40).outputs
    # closed_loop=0: the network runs free, as in generation; only observed channels carry loss
    # (paper 1 observes the pen channels, not the joints).
    mask = np.array(observed)
    rec = drawing_net.recognize(target, mask=mask, closed_loop=0.0, n_iterations=1500, lr=0.05)
    assert rec.u0_fast.shape == (5, 12) and rec.u0_slow.shape == (5, 4)
    assert rec.history_.shape == (1500,) and rec.loss < rec.history_[0] / 1000
    again = drawing_net.generate(rec.u0_fast, rec.u0_slow, 40).outputs
    zero = drawing_net.generate(np.zeros((5, 12)), np.zeros((5, 4)), 40).outputs
    seen = mask > 0
    err = np.mean((again[..., seen] - target[..., seen]) ** 2)
    baseline = np.mean((zero[..., seen] - target[..., seen]) ** 2)
    assert err < baseline / 1000, (err, baseline)
    # An untrained random network need not tie unobserved channels to observed ones, so the
    # hidden channels are only checked where every channel was observed.


def test_recognize_slow_only_keeps_fast_states(drawing_net: MTRNN) -> None:
    x = drawing_net.generate(np.ones((5, 12)), np.ones((5, 4)), 20).outputs
    f0 = np.full((5, 12), 0.25)
    rec = drawing_net.recognize(x, n_iterations=50, infer="slow", u0_fast=f0)
    np.testing.assert_array_equal(rec.u0_fast, f0)
    assert not np.allclose(rec.u0_slow, 0.0)


def test_association_feeds_observed_channels(drawing_net: MTRNN) -> None:
    x = np.random.default_rng(2).uniform(0.2, 0.8, (5, 25, 4))
    mask = np.array([1.0, 1.0, 0.0, 0.0])
    u0f, u0s = np.zeros((5, 12)), np.zeros((5, 4))
    assoc = drawing_net.generate(u0f, u0s, 25, x=x, mask=mask)
    free = drawing_net.generate(u0f, u0s, 25)
    assert not np.allclose(assoc.outputs[:, 2:], free.outputs[:, 2:])
    # Feeding channels 0–1 is what forward with the same mask does.
    np.testing.assert_array_equal(assoc.outputs, drawing_net.forward(x, mask=mask, u0_fast=u0f, u0_slow=u0s).outputs)


@pytest.mark.parametrize("optimizer", ["adam", "sgd"])
def test_fit_lowers_the_loss_and_records_history(optimizer: str) -> None:
    rng = np.random.default_rng(0)
    t = np.linspace(0, 4 * np.pi, 60)
    x = np.stack([0.5 + 0.3 * np.stack([np.sin(t + p), np.cos(t + p)], -1) for p in rng.uniform(0, 6, 4)])
    net = MTRNN(MTRNNConfig.drawing(2, 16, 4), 4, seed=0)
    lr = 0.02 if optimizer == "adam" else 20.0
    net.fit(x, n_updates=300, optimizer=optimizer, lr=lr, progress=False)
    assert net.history_.shape == (300,) and net.n_updates_ == 300
    assert net.history_[-1] < net.history_[0] / 3
    assert net.loss_and_gradients(x)[0] < net.history_[0] / 3


def test_callback_can_stop_training() -> None:
    x = np.full((2, 10, 3), 0.5)
    net = MTRNN(MTRNNConfig.drawing(3, 4, 2), 2)
    seen = []
    net.fit(x, n_updates=100, progress=False, callback=lambda step, loss: seen.append(step) or step >= 3)
    assert net.n_updates_ < 100 and seen[-1] >= 3 and len(net.history_) == net.n_updates_


def test_seeds_and_threads_are_deterministic() -> None:
    cfg = MTRNNConfig.seq2seq(3, 10, 4)
    x = np.random.default_rng(0).uniform(-0.5, 0.5, (6, 20, 3))
    runs = [MTRNN(cfg, 6, seed=5, n_threads=2).fit(x, n_updates=20, progress=False) for _ in range(2)]
    for k, v in runs[0].state_dict().items():
        np.testing.assert_array_equal(v, runs[1].state_dict()[k])
    other = MTRNN(cfg, 6, seed=6)
    assert not np.array_equal(other.state_dict()["w_fast_in"], MTRNN(cfg, 6, seed=5).state_dict()["w_fast_in"])
    one = MTRNN(cfg, 6, seed=5, n_threads=1).fit(x, n_updates=20, progress=False)
    assert one.n_threads == 1 and runs[0].n_threads == 2
    np.testing.assert_allclose(
        one.state_dict()["w_fast_fast"], runs[0].state_dict()["w_fast_fast"], rtol=1e-9, atol=1e-12
    )


def test_float32_runs_and_tracks_float64() -> None:
    cfg = MTRNNConfig.seq2seq(3, 8, 3)
    x = np.random.default_rng(0).uniform(-0.5, 0.5, (4, 15, 3))
    n64 = MTRNN(cfg, 4, seed=1)
    n32 = MTRNN(cfg, 4, seed=1, dtype="float32")
    n32.load_state_dict(n64.state_dict())
    l64, g64 = n64.loss_and_gradients(x, closed_loop=0.5)
    l32, g32 = n32.loss_and_gradients(x, closed_loop=0.5)
    assert g32["w_fast_in"].dtype == np.float32
    assert abs(l32 - l64) < 1e-5 * l64
    np.testing.assert_allclose(g32["w_fast_fast"], g64["w_fast_fast"], rtol=1e-3, atol=1e-6)


def test_save_load_is_bit_identical_and_resumes(tmp_path) -> None:
    cfg = MTRNNConfig.drawing(3, 6, 2)
    x = np.random.default_rng(0).uniform(0.1, 0.9, (3, 12, 3))
    straight = MTRNN(cfg, 3, seed=2, n_threads=1).fit(x, n_updates=40, progress=False)
    first = MTRNN(cfg, 3, seed=2, n_threads=1).fit(
        x, n_updates=25, progress=False, checkpoint=tmp_path / "ck.npz", checkpoint_every=10
    )
    resumed = MTRNN.load(tmp_path / "ck.npz")
    for k, v in first.state_dict().items():
        np.testing.assert_array_equal(v, resumed.state_dict()[k])
    assert resumed.n_updates_ == 25 and resumed.config == cfg
    resumed.fit(x, n_updates=15, progress=False)
    for k, v in straight.state_dict().items():
        np.testing.assert_array_equal(v, resumed.state_dict()[k], err_msg=k)
    np.testing.assert_array_equal(straight.history_, resumed.history_)
    assert not list(tmp_path.glob("*.tmp"))


def _trained(n_updates: int = 7) -> MTRNN:
    x = np.random.default_rng(1).uniform(0.1, 0.9, (2, 8, 3))
    return MTRNN(MTRNNConfig.drawing(3, 5, 2), 2, seed=4, n_threads=1).fit(x, n_updates=n_updates, progress=False)


def _assert_same_network(a: MTRNN, b: MTRNN) -> None:
    assert a.config == b.config and a.seed == b.seed and a.dtype == b.dtype and a.n_updates_ == b.n_updates_
    for k, v in a.state_dict().items():
        np.testing.assert_array_equal(v, b.state_dict()[k], err_msg=k)
    for u, v in zip(a._net.optimizer_state(), b._net.optimizer_state(), strict=True):
        np.testing.assert_array_equal(u, v)
    np.testing.assert_array_equal(a.history_, b.history_)


def test_save_load_through_a_file_object_matches_the_path_round_trip(tmp_path) -> None:
    net = _trained()
    buf = io.BytesIO()
    net.save(buf)
    net.save(tmp_path / "n.npz")
    assert buf.getvalue() == (tmp_path / "n.npz").read_bytes()
    buf.seek(0)
    _assert_same_network(net, MTRNN.load(buf))
    with open(tmp_path / "n.npz", "rb") as f:
        _assert_same_network(net, MTRNN.load(f))


def test_version_1_files_written_by_hand_still_load(tmp_path) -> None:
    """The on-disk layout is fixed: ``meta`` JSON (format, version, config, dtype, seed, n_threads,
    optimizer_step), ``param/<name>``, ``opt/{m_w,v_w,m_u0,v_u0}`` and ``history``."""
    net = _trained()
    step, m_w, v_w, m_u0, v_u0 = net._net.optimizer_state()
    meta = {
        "format": "devdraw.mtrnn",
        "version": 1,
        "config": net.config.to_dict(),
        "dtype": "float64",
        "seed": 4,
        "n_threads": 1,
        "optimizer_step": int(step),
    }
    arrays = {f"param/{k}": v for k, v in net.state_dict().items()}
    np.savez(
        tmp_path / "v1.npz",
        **arrays,
        **{"opt/m_w": m_w, "opt/v_w": v_w, "opt/m_u0": m_u0, "opt/v_u0": v_u0},
        history=net.history_,
        meta=np.array(json.dumps(meta)),
    )
    _assert_same_network(net, MTRNN.load(tmp_path / "v1.npz"))


def test_load_rejects_foreign_corrupt_and_truncated_files(tmp_path) -> None:
    net = _trained()
    net.save(tmp_path / "good.npz")
    good = (tmp_path / "good.npz").read_bytes()
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "truncated.npz").write_bytes(good[: len(good) // 2])
    corrupt = bytearray(good)
    corrupt[len(corrupt) // 3 : len(corrupt) // 3 + 64] = b"\xff" * 64
    (tmp_path / "corrupt.npz").write_bytes(bytes(corrupt))
    data = dict(np.load(tmp_path / "good.npz"))
    np.savez(tmp_path / "no_param.npz", **{k: v for k, v in data.items() if k != "param/u0_slow"})
    meta = json.loads(str(data["meta"]))
    np.savez(tmp_path / "v2.npz", **{**data, "meta": np.array(json.dumps({**meta, "version": 2}))})
    np.savez(tmp_path / "no_config.npz", **{**data, "meta": np.array(json.dumps({**meta, "config": None}))})
    np.savez(tmp_path / "bad_shape.npz", **{**data, "opt/m_w": np.zeros(3)})
    unreadable = "is not a readable devdraw.mtrnn file: "
    inconsistent = "is not a consistent devdraw MTRNN file: "
    messages = {
        "other": r"is not a devdraw\.mtrnn file \(no devdraw metadata\)",
        "junk": unreadable,
        "empty": unreadable,
        "truncated": unreadable,
        "corrupt": unreadable,
        "no_param": inconsistent + r"state_dict keys do not match the drawing preset: missing \['u0_slow'\]",
        "v2": r"has devdraw\.mtrnn format version 2; this devdraw reads version 1",
        "no_config": inconsistent + "an MTRNN config must be a mapping, got NoneType",
        "bad_shape": inconsistent + "shape error: optimizer moments must all be empty or come in pairs",
        "missing": "does not exist",
    }
    for name, message in messages.items():
        with pytest.raises(devdraw.FormatError, match=rf"{name}\.npz {message}"):
            MTRNN.load(tmp_path / f"{name}.npz")
    with pytest.raises(devdraw.FormatError, match="the file " + unreadable):
        MTRNN.load(io.BytesIO(good[:100]))


def test_set_initial_states_grows_the_table() -> None:
    net = MTRNN(MTRNNConfig.drawing(2, 5, 3), 2)
    net.set_initial_states(np.ones((7, 5)), np.zeros((7, 3)))
    assert net.n_sequences == 7 and net.state_dict()["u0_fast"].shape == (7, 5)
    net.fit(np.full((7, 9, 2), 0.3), n_updates=2, progress=False)


@pytest.mark.parametrize(
    "make, error, message",
    [
        (
            lambda: MTRNNConfig.drawing(4, 20, 8, tau_slow=0.5),
            devdraw.ConfigError,
            "tau_slow must be a finite number ≥ 1, got 0.5",
        ),
        (lambda: MTRNNConfig.seq2seq(4, 0, 8), devdraw.ConfigError, "n_fast must be a positive integer, got 0"),
        (lambda: MTRNNConfig("lstm", 1, 1, 1, 1.0, 1.0, 1.0), devdraw.ConfigError, "unknown preset 'lstm'"),
        (
            lambda: MTRNN(MTRNNConfig.drawing(2, 3, 2), 2, dtype="float16"),
            devdraw.ConfigError,
            "dtype must be 'float64' or 'float32', got 'float16'",
        ),
        (
            lambda: MTRNN(MTRNNConfig.drawing(2, 3, 2), 0),
            devdraw.ConfigError,
            "n_sequences must be a positive integer, got 0",
        ),
    ],
)
def test_bad_configs(make, error, message) -> None:
    with pytest.raises(error, match=message):
        make()


@pytest.fixture
def small() -> MTRNN:
    return MTRNN(MTRNNConfig.drawing(2, 3, 2), 2)


@pytest.mark.parametrize(
    "call, error, message",
    [
        (
            lambda n: n.loss_and_gradients(np.zeros((2, 5))),
            devdraw.ShapeError,
            r"sequences must be an array of shape \(S, T, n\), got 2 dimensions",
        ),
        (
            lambda n: n.loss_and_gradients(np.zeros((2, 5, 3))),
            devdraw.ShapeError,
            r"frames must have 2 dimensions, got shape \(2, 5, 3\)",
        ),
        (
            lambda n: n.loss_and_gradients(np.zeros((3, 5, 2))),
            devdraw.ShapeError,
            "the batch has 3 sequences but there are 2 initial states",
        ),
        (
            lambda n: n.loss_and_gradients(np.zeros((2, 0, 2))),
            devdraw.ShapeError,
            r"sequences must not be empty, got shape \(2, 0, 2\)",
        ),
        (
            lambda n: n.loss_and_gradients(np.zeros((2, 1, 2))),
            devdraw.ShapeError,
            r"a loss needs sequences of at least 2 steps",
        ),
        (
            lambda n: n.loss_and_gradients(np.full((2, 5, 2), np.nan)),
            devdraw.NonFiniteError,
            "sequence 0, step 0, dimension 0 is NaN and not masked out",
        ),
        (
            lambda n: n.loss_and_gradients(np.zeros((2, 5, 2)), mask=np.array([0.5, 1.0])),
            devdraw.ConfigError,
            "mask values must be 0 or 1, found 0.5",
        ),
        (
            lambda n: n.loss_and_gradients(np.zeros((2, 5, 2)), mask=np.zeros(3)),
            devdraw.ShapeError,
            r"mask must have shape \(2,\) or \(2, 5, 2\), got \(3,\)",
        ),
        (
            lambda n: n.loss_and_gradients(np.zeros((2, 5, 2)), mask=np.zeros(2)),
            devdraw.ConfigError,
            "the mask observes no target in frames 1…T−1",
        ),
        (
            lambda n: n.loss_and_gradients(np.zeros((2, 5, 2)), closed_loop=1.5),
            devdraw.ConfigError,
            r"closed-loop ratio must lie in \[0, 1\], got 1.5",
        ),
        (
            lambda n: n.fit(np.zeros((2, 5, 2)), optimizer="rmsprop", progress=False),
            devdraw.ConfigError,
            "optimizer must be one of adam, sgd, got 'rmsprop'",
        ),
        (
            lambda n: n.fit(np.zeros((2, 5, 2)), lr=-1.0, progress=False),
            devdraw.ConfigError,
            "lr must be a finite number ≥ 0, got -1.0",
        ),
        (
            lambda n: n.recognize(np.zeros((1, 5, 2)), infer="fast"),
            devdraw.ConfigError,
            'infer must be "both" or "slow", got "fast"',
        ),
        (
            lambda n: n.generate(np.zeros((1, 3)), np.zeros((1, 3)), 5),
            devdraw.ShapeError,
            r"u0_slow must have shape \(S, 2\), got \(1, 3\)",
        ),
        (
            lambda n: n.load_state_dict({"w_io_fast": np.zeros((2, 3))}),
            devdraw.ConfigError,
            r"state_dict keys do not match the drawing preset: missing \['b_fast'",
        ),
        (
            lambda n: n.fit(np.zeros((2, 5, 2)), optimizer=OptimizerSettings(), lr=0.1, progress=False),
            devdraw.ConfigError,
            r"give either OptimizerSettings or the keywords \['lr'\], not both",
        ),
        (
            lambda n: n.recognize(np.zeros((1, 5, 2)), optimizer=OptimizerSettings(), clip=1.0),
            devdraw.ConfigError,
            r"give either OptimizerSettings or the keywords \['clip'\], not both",
        ),
        (
            lambda n: n.fit(np.zeros((2, 5, 2)), optimizer=0.01, progress=False),
            devdraw.ConfigError,
            "optimizer must be a method name or an OptimizerSettings, got float",
        ),
        (
            lambda n: n.fit(np.zeros((2, 5, 2)), betas=(0.9, 1.0), progress=False),
            devdraw.ConfigError,
            r"betas must lie in \[0, 1\), got \(0.9, 1.0\)",
        ),
        (
            lambda n: setattr(n, "n_threads", 0),
            devdraw.ConfigError,
            "n_threads must be an integer from 1 to 1024, got 0",
        ),
    ],
)
def test_bad_input_raises_devdraw_errors_that_are_value_errors(small: MTRNN, call, error, message) -> None:
    with pytest.raises(error, match=message) as info:
        call(small)
    assert isinstance(info.value, devdraw.DevdrawError) and isinstance(info.value, ValueError)


def test_masked_nan_padding_is_allowed(small: MTRNN) -> None:
    x = np.random.default_rng(0).uniform(0.1, 0.9, (2, 6, 2))
    m = np.ones_like(x)
    x[1, 4:] = np.nan
    m[1, 4:] = 0.0
    loss, grads = small.loss_and_gradients(x, mask=m)
    assert np.isfinite(loss) and all(np.all(np.isfinite(g)) for g in grads.values())


def test_divergence_stops_with_an_error_and_keeps_the_last_finite_parameters() -> None:
    net = MTRNN(MTRNNConfig.seq2seq(2, 6, 2), 2, seed=0)
    sd = net.state_dict()
    # Huge input weights and inputs that flip sign each step: the drive overflows to +inf, then
    # to −inf, and the leaky state becomes inf − inf = NaN.
    sd["w_fast_in"] = np.full((6, 2), 1e308)
    net.load_state_dict(sd)
    x = np.broadcast_to(0.9 * (-1.0) ** np.arange(30)[None, :, None], (2, 30, 2)).copy()
    with pytest.raises(devdraw.DivergenceError, match="not finite"):
        net.fit(x, n_updates=5, progress=False)
    for k, v in net.state_dict().items():
        np.testing.assert_array_equal(v, sd[k])
    assert net.n_updates_ == 0


@pytest.mark.parametrize(
    "keywords, settings",
    [
        (dict(optimizer="adam", lr=0.02), OptimizerSettings("adam", lr=0.02)),
        (
            dict(optimizer="adam", lr=0.01, betas=(0.8, 0.95), eps=1e-6, clip=0.5),
            OptimizerSettings("adam", lr=0.01, betas=(0.8, 0.95), eps=1e-6, clip=0.5),
        ),
        (dict(optimizer="sgd", lr=0.05, lr_u0=0.2), OptimizerSettings("sgd", lr=0.05, lr_u0=0.2)),
        (dict(), OptimizerSettings()),
    ],
)
def test_fit_takes_settings_or_keywords_with_the_same_result(keywords: dict, settings: OptimizerSettings) -> None:
    x = np.random.default_rng(2).uniform(0.1, 0.9, (3, 10, 2))
    a = MTRNN(MTRNNConfig.drawing(2, 5, 2), 3, seed=1, n_threads=1).fit(x, n_updates=12, progress=False, **keywords)
    b = MTRNN(MTRNNConfig.drawing(2, 5, 2), 3, seed=1, n_threads=1).fit(
        x, n_updates=12, progress=False, optimizer=settings
    )
    _assert_same_network(a, b)
    assert a.n_updates_ == 12


def test_sgd_settings_take_paper_1s_two_rates() -> None:
    """One SGD update: weights move by −lr·∂L/∂w, initial states by −lr_u0·∂L/∂u0 (paper 1 eq. 4–5)."""
    x = np.random.default_rng(3).uniform(0.1, 0.9, (2, 8, 2))
    net = MTRNN(MTRNNConfig.drawing(2, 4, 2), 2, seed=5)
    before = net.state_dict()
    _, grads = net.loss_and_gradients(x)
    net.fit(x, n_updates=1, optimizer=OptimizerSettings("sgd", lr=0.3, lr_u0=2.0), progress=False)
    after = net.state_dict()
    for k in before:
        rate = 2.0 if k.startswith("u0_") else 0.3
        np.testing.assert_allclose(after[k], before[k] - rate * grads[k], rtol=0, atol=1e-15, err_msg=k)


def test_n_updates_counts_more_updates_and_two_calls_equal_one() -> None:
    x = np.random.default_rng(4).uniform(0.1, 0.9, (2, 8, 2))
    once = MTRNN(MTRNNConfig.drawing(2, 4, 2), 2, seed=6, n_threads=1).fit(x, n_updates=10, progress=False)
    twice = MTRNN(MTRNNConfig.drawing(2, 4, 2), 2, seed=6, n_threads=1)
    twice.fit(x, n_updates=4, progress=False).fit(x, n_updates=6, progress=False)
    _assert_same_network(once, twice)
    assert twice.n_updates_ == 10 and len(twice.history_) == 10


def test_recognition_takes_settings_at_their_initial_state_rate(drawing_net: MTRNN) -> None:
    x = drawing_net.forward(np.zeros((5, 15, 4)), mask=np.zeros(4)).outputs[:2]
    by_keywords = drawing_net.recognize(x, n_iterations=30, lr=0.07, optimizer="sgd")
    # The weights' rate does not matter to recognition: only the initial states move.
    settings = OptimizerSettings("sgd", lr=123.0, lr_u0=0.07)
    by_settings = drawing_net.recognize(x, n_iterations=30, optimizer=settings)
    np.testing.assert_array_equal(by_keywords.u0_slow, by_settings.u0_slow)
    np.testing.assert_array_equal(by_keywords.history_, by_settings.history_)
    assert drawing_net.n_updates_ == 0


def test_biases_can_be_switched_off() -> None:
    x = np.random.default_rng(0).uniform(0.1, 0.9, (2, 10, 2))
    net = MTRNN(MTRNNConfig.drawing(2, 4, 2, bias=False), 2).fit(x, n_updates=20, progress=False)
    sd = net.state_dict()
    assert all(np.all(sd[k] == 0.0) for k in ("b_io", "b_fast", "b_slow"))
    assert np.any(net.loss_and_gradients(x)[1]["w_fast_io"] != 0.0)
    assert all(np.all(g == 0.0) for k, g in net.loss_and_gradients(x)[1].items() if k.startswith("b_"))
