"""Paper 2's CAE: Table 1 layer by layer, the derived paddings, eq. 3's slow penalty by hand,
training on tiny images (losses fall, seeded determinism, k updates then n − k more = n, state
round trips, optimiser settings), clear errors."""

from __future__ import annotations

import io

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
pytest.importorskip("torch", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")

torch = pytest.importorskip("torch")  # the viewpoint extra

from devdraw import ConfigError, FormatError, NonFiniteError, ShapeError  # noqa: E402
from devdraw.optim import OptimizerSettings  # noqa: E402
from devdraw.viewpoint.learning.cae import CAE, CAEConfig, CAENetwork, slow_penalty  # noqa: E402
from devdraw.viewpoint.learning.settings import CAESettings  # noqa: E402
from support.viewpoint import tiny_recordings  # noqa: E402

ADAM_003 = OptimizerSettings(lr=0.003)

TABLE1 = [
    ("conv", (120, 160, 3), (60, 80, 16)),
    ("conv", (60, 80, 16), (30, 40, 32)),
    ("conv", (30, 40, 32), (10, 10, 64)),
    ("conv", (10, 10, 64), (2, 2, 128)),
    ("linear", (512,), (250,)),
    ("linear", (250,), (10,)),
    ("linear", (10,), (250,)),
    ("linear", (250,), (512,)),
    ("deconv", (2, 2, 128), (10, 10, 64)),
    ("deconv", (10, 10, 64), (30, 40, 32)),
    ("deconv", (30, 40, 32), (60, 80, 16)),
    ("deconv", (60, 80, 16), (120, 160, 3)),
]


def test_table1_shapes_layer_by_layer():
    torch.manual_seed(0)
    net = CAENetwork(CAEConfig.paper())
    assert net.trace_shapes(torch.zeros(2, 3, 120, 160)) == TABLE1
    assert CAEConfig.paper().layer_shapes() == TABLE1
    kernels = [m.conv.kernel_size for m in net.enc] + [m.deconv.kernel_size for m in net.dec]
    strides = [m.conv.stride for m in net.enc] + [m.deconv.stride for m in net.dec]
    assert kernels == [(4, 4), (4, 4), (6, 8), (10, 10), (10, 10), (6, 8), (4, 4), (4, 4)]
    assert strides == [(2, 2), (2, 2), (3, 4), (5, 5), (5, 5), (3, 4), (2, 2), (2, 2)]
    recon, feats = net(torch.zeros(2, 3, 120, 160))
    assert recon.shape == (2, 3, 120, 160) and feats.shape == (2, 10)


def test_paddings_are_derived_from_the_shapes():
    # (top, bottom), (left, right): the smallest total padding that gives each printed shape
    assert CAEConfig.paper().paddings() == [((1, 1), (1, 1)), ((1, 1), (1, 1)), ((1, 2), (2, 2)), ((2, 3), (2, 3))]
    # The printed padding column cannot give the printed shapes: layer 1 would be 63 × 83.
    printed = torch.nn.Conv2d(3, 16, (4, 4), (2, 2), padding=(4, 4))
    assert printed(torch.zeros(1, 3, 120, 160)).shape[2:] == (63, 83)
    with pytest.raises(ConfigError, match=r"reaching 61 from 120 with kernel 4, stride 2 needs padding 4 ≥ the kernel"):
        CAEConfig(conv_shapes=((61, 80), (30, 40), (10, 10), (2, 2)))  # 120 px cannot give 61 with k4 s2


def test_slow_penalty_against_a_hand_computation():
    rng = np.random.default_rng(0)
    f = rng.normal(size=(8, 3))  # two windows of four consecutive frames
    eta = 1e-5
    terms = []
    for w in range(2):
        g = f[4 * w : 4 * w + 4]
        for t in range(2):
            d = (g[t + 2] - g[t + 1]) - (g[t + 1] - g[t])
            terms.append(eta * float(d @ d))
    want = np.mean(terms)
    got = float(slow_penalty(torch.tensor(f), window=4, eta=eta))
    assert got == pytest.approx(want, rel=1e-12)
    # constant velocity costs nothing; windows shorter than three frames have no triplet
    line = torch.arange(12.0).reshape(6, 2)
    assert float(slow_penalty(line, window=6, eta=1.0)) == pytest.approx(0.0, abs=1e-12)
    assert float(slow_penalty(torch.tensor(f), window=2, eta=1.0)) == 0.0
    with pytest.raises(ConfigError, match="a batch of 8 frames does not split into windows of 3"):
        slow_penalty(torch.tensor(f), window=3, eta=1.0)


def test_tiny_training_learns_and_is_deterministic(tmp_path):
    x = tiny_recordings()
    a = CAE(CAEConfig.tiny(), seed=1).fit(x, n_updates=60, batch_size=20, window=5, optimizer=ADAM_003, progress=False)
    assert a.history_.shape == (60,) and a.n_updates_ == 60
    assert a.mse_history_[-10:].mean() < 0.7 * a.mse_history_[:5].mean()
    np.testing.assert_allclose(a.history_, a.mse_history_ + a.penalty_history_, rtol=1e-6)
    b = CAE(CAEConfig.tiny(), seed=1).fit(x, n_updates=60, batch_size=20, window=5, optimizer=ADAM_003, progress=False)
    np.testing.assert_array_equal(a.history_, b.history_)
    np.testing.assert_array_equal(a.encode(x[0]), b.encode(x[0]))
    c = CAE(CAEConfig.tiny(), seed=2).fit(x, n_updates=5, batch_size=20, window=5, progress=False)
    assert not np.array_equal(a.history_[:5], c.history_)

    f = a.encode(x)
    assert f.shape == (3, 20, 4) and f.dtype == np.float32 and np.abs(f).max() < 1.0
    rec = a.reconstruct(x[0, :4])
    assert rec.shape == (4, 24, 32, 3) and rec.min() >= -1.0 and rec.max() <= 1.0
    mse = a.reconstruction_mse(x[0, :4])
    want = np.mean((rec - (x[0, :4].astype(np.float32) / 127.5 - 1.0)) ** 2, axis=(1, 2, 3))
    np.testing.assert_allclose(mse, want, rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(a.decode(f[0, :4]), rec, atol=1e-6)


def test_checkpoint_resume_gives_the_uninterrupted_run(tmp_path):
    x = tiny_recordings()
    kw = dict(batch_size=10, window=5, optimizer=ADAM_003, progress=False)
    whole = CAE(CAEConfig.tiny(), seed=4).fit(x, n_updates=8, **kw)
    ckpt = tmp_path / "cae.pt"
    part = CAE(CAEConfig.tiny(), seed=4)
    part.fit(x, n_updates=8, checkpoint=ckpt, checkpoint_every=2, callback=lambda k, _l: k == 4, **kw)
    assert part.n_updates_ == 4
    resumed = CAE.load(ckpt)
    assert resumed.n_updates_ == 4
    resumed.fit(x, n_updates=4, **kw)  # n_updates means that many MORE, as in MTRNN.fit
    assert resumed.n_updates_ == 8
    np.testing.assert_array_equal(resumed.history_, whole.history_)
    for (k, v), w in zip(resumed.network.state_dict().items(), whole.network.state_dict().values(), strict=True):
        assert torch.equal(v, w), k
    resumed.save(tmp_path / "b.pt")
    again = CAE.load(tmp_path / "b.pt")
    np.testing.assert_array_equal(again.encode(x[1]), resumed.encode(x[1]))
    # and k updates then n - k more in one object give the n of one call
    split = CAE(CAEConfig.tiny(), seed=4).fit(x, n_updates=3, **kw).fit(x, n_updates=5, **kw)
    np.testing.assert_array_equal(split.history_, whole.history_)


def test_state_dict_round_trip(tmp_path):
    x = tiny_recordings()
    kw = dict(batch_size=10, window=5, optimizer=ADAM_003, progress=False)
    a = CAE(CAEConfig.tiny(), seed=4).fit(x, n_updates=5, **kw)
    state = a.state_dict()
    b = CAE(CAEConfig.tiny(), seed=99)  # other weights, other sampler seed: all replaced
    assert not np.array_equal(b.encode(x[0]), a.encode(x[0]))
    b.load_state_dict(state)
    assert b.n_updates_ == 5 and b.seed == 4
    np.testing.assert_array_equal(b.encode(x[0]), a.encode(x[0]))
    np.testing.assert_array_equal(b.history_, a.history_)
    # the state is a copy: training on changes neither it nor the other CAE, and both continue alike
    a.fit(x, n_updates=3, **kw)
    b.fit(x, n_updates=3, **kw)
    np.testing.assert_array_equal(b.history_, a.history_)
    np.testing.assert_array_equal(b.encode(x[2]), a.encode(x[2]))
    c = CAE(CAEConfig.tiny(), seed=0)
    c.load_state_dict(state)
    assert c.n_updates_ == 5
    assert not np.array_equal(c.encode(x[0]), a.encode(x[0]))
    # through a file object too
    buf = io.BytesIO()
    a.save(buf)
    buf.seek(0)
    np.testing.assert_array_equal(CAE.load(buf).encode(x[1]), a.encode(x[1]))
    with pytest.raises(FormatError, match="architecture"):
        CAE(CAEConfig.paper()).load_state_dict(state)
    with pytest.raises(FormatError, match="not a devdraw CAE state"):
        c.load_state_dict({"format": "something else"})


def test_optimizer_settings():
    x = tiny_recordings()
    kw = dict(n_updates=4, batch_size=10, window=5, progress=False)
    # the default rate is CAESettings' 0.001, not the paper's 0.01 that kills this network's ReLUs
    default = CAE(CAEConfig.tiny(), seed=4).fit(x, **kw)
    assert default.state_dict()["optimizer_settings"]["lr"] == CAESettings().optimizer.lr == 0.001
    explicit = CAE(CAEConfig.tiny(), seed=4).fit(x, optimizer=CAESettings().optimizer, **kw)
    np.testing.assert_array_equal(default.history_, explicit.history_)
    sgd = CAE(CAEConfig.tiny(), seed=4).fit(x, optimizer=OptimizerSettings(method="sgd", lr=0.05), **kw)
    assert sgd.history_[0] == default.history_[0]  # same weights, same first batch
    assert not np.array_equal(sgd.history_[1:], default.history_[1:])

    # clip: one plain gradient step of rate 1 moves the weights by the clipped gradient, norm <= clip
    def step_norm(clip: float | None) -> float:
        cae = CAE(CAEConfig.tiny(), seed=4)
        before = torch.cat([p.detach().flatten().clone() for p in cae.network.parameters()])
        cae.fit(
            x,
            n_updates=1,
            batch_size=10,
            window=5,
            optimizer=OptimizerSettings(method="sgd", lr=1.0, clip=clip),
            progress=False,
        )
        after = torch.cat([p.detach().flatten() for p in cae.network.parameters()])
        return float((after - before).norm())

    assert step_norm(None) > 0.01
    assert step_norm(1e-3) == pytest.approx(1e-3, rel=1e-3)
    with pytest.raises(ConfigError, match="initial states"):
        CAE(CAEConfig.tiny()).fit(x, optimizer=OptimizerSettings(lr_u0=0.1), **kw)
    with pytest.raises(ConfigError, match="the CAE's lr must be > 0, got 0.0"):
        CAE(CAEConfig.tiny()).fit(x, optimizer=OptimizerSettings(lr=0.0), **kw)


def test_clear_errors(tmp_path):
    cae = CAE(CAEConfig.tiny())
    with pytest.raises(ShapeError, match="24, 32, 3"):
        cae.encode(np.zeros((2, 120, 160, 3), dtype=np.uint8))
    with pytest.raises(ShapeError, match=r"training images must be recordings \(N, T, H, W, C\), got shape \(5,"):
        cae.fit(np.zeros((5, 24, 32, 3), dtype=np.uint8), n_updates=1, progress=False)  # frames, not recordings
    bad = np.zeros((1, 24, 32, 3), dtype=np.float32)
    bad[0, 0, 0, 0] = np.nan
    with pytest.raises(NonFiniteError, match="images hold NaN or infinity"):
        cae.encode(bad)
    with pytest.raises(ShapeError, match=r"features must end in a dimension of 4, got shape \(3, 5\)"):
        cae.decode(np.zeros((3, 5)))
    with pytest.raises(ShapeError, match="images must be uint8 or float, got int64"):
        cae.encode(np.zeros((2, 24, 32, 3), dtype=np.int64))
    x = tiny_recordings(1, 10)
    with pytest.raises(ConfigError, match=r"batch_size \(12\) must be a positive multiple of window \(5\)"):
        cae.fit(x, n_updates=1, batch_size=12, window=5, progress=False)
    with pytest.raises(ConfigError, match=r"window \(20\) is longer than the recordings \(10 frames\)"):
        cae.fit(x, n_updates=1, batch_size=20, window=20, progress=False)
    with pytest.raises(ConfigError, match="instances must be non-empty indices into 1 recordings"):
        cae.fit(x, n_updates=1, instances=[3], progress=False)
    with pytest.raises(ConfigError, match="seed must be an integer from 0 to"):
        CAE(seed=-1)
    if not torch.cuda.is_available():
        with pytest.raises(ConfigError, match="cuda"):
            CAE(CAEConfig.tiny(), device="cuda")
    with pytest.raises(ConfigError, match="device must be 'cpu' or 'cuda', got 'tpu'"):
        CAE(CAEConfig.tiny(), device="tpu")
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(FormatError, match="junk.pt is not a readable devdraw CAE file"):
        CAE.load(tmp_path / "junk.pt")
