"""devdraw's MTRNN against an independent torch autograd reference (tests/support/torch_reference.py).

The first half checks the reference itself (torch.autograd.gradcheck, hand-derived tiny cases,
its teacher-forcing and unmasked shortcuts against the general rule). The second half checks
devdraw's forward pass, loss, every gradient and a few optimizer updates against it in float64.

Errors are measured per array as max|devdraw - reference| / max|reference| (relative to the
array's largest entry, so entries that happen to be near zero do not blow the ratio up).
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest

pytest.importorskip("torch", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
import torch
from support import torch_reference as ref

RTOL = 1e-9

#: Closed-loop options the parity tests sweep (built per case by :func:`_options`).
OPTIONS = (
    "teacher",
    "closed_scalar",
    "closed_per_dim",
    "mask_per_dim",
    "mask_per_dim_closed",
    "mask_per_frame_padded",
)


# --------------------------------------------------------------------------------------------
# helpers


def _rng(*key: object) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(repr(key).encode()))


def _sizes(rng: np.random.Generator) -> tuple[int, int, int, int, int]:
    """Random small (S, T, n, n_fast, n_slow)."""
    return (
        int(rng.integers(3, 6)),
        int(rng.integers(6, 13)),
        int(rng.integers(2, 5)),
        int(rng.integers(3, 8)),
        int(rng.integers(2, 5)),
    )


def _random_params(preset: str, n: int, nf: int, ns: int, s: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Random parameters, biases and initial states non-zero, weights of moderate gain."""
    params = {}
    for name, shape in ref.param_shapes(preset, n, nf, ns, s).items():
        if name.startswith("w_"):
            params[name] = rng.normal(0.0, 1.5 / np.sqrt(shape[1]), size=shape)
        elif name.startswith("b_"):
            params[name] = rng.normal(0.0, 0.5, size=shape)
        else:
            params[name] = rng.normal(0.0, 1.0, size=shape)
    return params


def _random_x(preset: str, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
    """Frames in the output range of the preset: (0, 1) for sigmoid, (-1, 1) for tanh."""
    lo = 0.05 if preset == "drawing" else -0.9
    return rng.uniform(lo, 0.95 if preset == "drawing" else 0.9, size=shape)


def _padded_mask(s: int, t: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """Per-frame (S, T, n) mask: sequences of different lengths (the first one full), then ~20 %
    of the remaining entries dropped as partial observation."""
    lengths = rng.integers(2, t, size=s)
    lengths[0] = t
    mask = (np.arange(t)[None, :, None] < lengths[:, None, None]).astype(np.float64)
    mask = np.broadcast_to(mask, (s, t, n)).copy()
    mask *= rng.random((s, t, n)) > 0.2
    mask[:, 1, 0] = 1.0  # keep at least one observed entry at t >= 1 in every sequence
    return mask


def _options(option: str, s: int, t: int, n: int, rng: np.random.Generator) -> dict[str, object]:
    """closed_loop and mask keyword arguments for one named option."""
    per_dim_mask = np.ones(n)
    per_dim_mask[rng.permutation(n)[: max(1, n // 2)]] = 0.0
    per_dim_ratio = rng.uniform(0.0, 1.0, size=n)
    per_dim_ratio[0], per_dim_ratio[-1] = 0.0, 1.0
    return {
        "teacher": {"closed_loop": 1.0, "mask": None},
        "closed_scalar": {"closed_loop": 0.3, "mask": None},
        "closed_per_dim": {"closed_loop": per_dim_ratio, "mask": None},
        "mask_per_dim": {"closed_loop": 1.0, "mask": per_dim_mask},
        "mask_per_dim_closed": {"closed_loop": 0.3, "mask": per_dim_mask},
        "mask_per_frame_padded": {"closed_loop": per_dim_ratio, "mask": _padded_mask(s, t, n, rng)},
    }[option]


def _rel_err(got: np.ndarray, want: np.ndarray) -> float:
    got, want = np.asarray(got, dtype=np.float64), np.asarray(want, dtype=np.float64)
    assert got.shape == want.shape, f"shape {got.shape} != {want.shape}"
    scale = max(float(np.max(np.abs(want), initial=0.0)), 1e-300)
    return float(np.max(np.abs(got - want), initial=0.0)) / scale


def _taus(preset: str, rng: np.random.Generator) -> dict[str, float]:
    """Non-default time constants, so that a default silently used in place of ours shows."""
    if preset == "drawing":
        return {
            "io": float(rng.uniform(1.5, 3.0)),
            "fast": float(rng.uniform(3, 8)),
            "slow": float(rng.uniform(20, 80)),
        }
    return {"fast": float(rng.uniform(1.5, 4.0)), "slow": float(rng.uniform(20, 70))}


def _config(preset: str, n: int, nf: int, ns: int, taus: dict[str, float], io_start: str = "zero"):
    from devdraw import MTRNNConfig

    if preset == "drawing":
        return MTRNNConfig.drawing(
            n, nf, ns, tau_io=taus["io"], tau_fast=taus["fast"], tau_slow=taus["slow"], io_start=io_start
        )
    return MTRNNConfig.seq2seq(n, nf, ns, tau_fast=taus["fast"], tau_slow=taus["slow"])


def _devdraw_net(preset: str, params: dict[str, np.ndarray], taus: dict[str, float], io_start: str = "zero"):
    """A float64 devdraw MTRNN holding ``params`` (checks its state_dict's names and shapes first)."""
    from devdraw import MTRNN

    s = params["u0_fast"].shape[0]
    nf, ns = params["w_fast_fast"].shape[0], params["w_slow_slow"].shape[0]
    n = params["b_io" if preset == "drawing" else "b_out"].shape[0]
    net = MTRNN(_config(preset, n, nf, ns, taus, io_start), s, seed=0, dtype="float64")
    sd = net.state_dict()
    assert set(sd) == set(ref.PARAM_NAMES[preset])
    for name, shape in ref.param_shapes(preset, n, nf, ns, s).items():
        assert np.shape(sd[name]) == shape, name
    net.load_state_dict({k: v.copy() for k, v in params.items()})
    back = net.state_dict()
    for name in params:
        np.testing.assert_array_equal(back[name], params[name], err_msg=name)
    return net


def _case(preset: str, option: str, seed: int):
    rng = _rng(preset, option, seed)
    s, t, n, nf, ns = _sizes(rng)
    params = _random_params(preset, n, nf, ns, s, rng)
    x = _random_x(preset, (s, t, n), rng)
    taus = _taus(preset, rng)
    return params, x, taus, _options(option, s, t, n, rng)


# --------------------------------------------------------------------------------------------
# the reference itself


@pytest.mark.parametrize("preset", ref.PRESETS)
@pytest.mark.parametrize("option", ["teacher", "closed_scalar", "mask_per_frame_padded"])
def test_reference_gradcheck(preset: str, option: str) -> None:
    """Autograd BPTT of the reference agrees with central finite differences (all parameters)."""
    rng = _rng("gradcheck", preset, option)
    s, t, n, nf, ns = 3, 6, 3, 4, 2
    params = _random_params(preset, n, nf, ns, s, rng)
    x = torch.tensor(_random_x(preset, (s, t, n), rng))
    kw = _options(option, s, t, n, rng)
    taus = _taus(preset, rng)
    names = list(ref.PARAM_NAMES[preset])

    def loss(*tensors: torch.Tensor) -> torch.Tensor:
        y, _, _ = ref.mtrnn_forward(preset, dict(zip(names, tensors, strict=True)), x, taus=taus, **kw)
        return ref.mtrnn_loss(y, x, kw["mask"])

    inputs = tuple(torch.tensor(params[k], requires_grad=True) for k in names)
    assert torch.autograd.gradcheck(loss, inputs, eps=1e-6, atol=1e-7, rtol=1e-5)


def _sig(z: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-z))


def test_reference_drawing_by_hand() -> None:
    """A scalar drawing network over three frames, written out step by step (r = 0.3)."""
    rng = _rng("hand", "drawing")
    p = _random_params("drawing", 1, 1, 1, 1, rng)
    x = _random_x("drawing", (1, 3, 1), rng)
    tio, tf, ts = 2.5, 4.0, 30.0
    v = {k: float(a.ravel()[0]) for k, a in p.items()}
    x0, x1, x2 = x[0, :, 0]

    cf0, cs0 = _sig(v["u0_fast"]), _sig(v["u0_slow"])
    xt0 = x0  # x~_0 = m_0 x_0 + (1 - m_0) y_0 with m = 1; r does not enter at t = 1
    uio1 = (v["w_io_fast"] * cf0 + v["b_io"]) / tio  # u_io(0) = 0
    uf1 = (1 - 1 / tf) * v["u0_fast"] + (
        v["w_fast_io"] * xt0 + v["w_fast_fast"] * cf0 + v["w_fast_slow"] * cs0 + v["b_fast"]
    ) / tf
    us1 = (1 - 1 / ts) * v["u0_slow"] + (v["w_slow_fast"] * cf0 + v["w_slow_slow"] * cs0 + v["b_slow"]) / ts
    y1, cf1, cs1 = _sig(uio1), _sig(uf1), _sig(us1)
    xt1 = 0.3 * x1 + 0.7 * y1
    uio2 = (1 - 1 / tio) * uio1 + (v["w_io_fast"] * cf1 + v["b_io"]) / tio  # io reads c_fast(t-1)
    uf2 = (1 - 1 / tf) * uf1 + (
        v["w_fast_io"] * xt1 + v["w_fast_fast"] * cf1 + v["w_fast_slow"] * cs1 + v["b_fast"]
    ) / tf
    us2 = (1 - 1 / ts) * us1 + (v["w_slow_fast"] * cf1 + v["w_slow_slow"] * cs1 + v["b_slow"]) / ts
    y2, cf2, cs2 = _sig(uio2), _sig(uf2), _sig(us2)
    loss = ((y1 - x1) ** 2 + (y2 - x2) ** 2) / 2

    taus = {"io": tio, "fast": tf, "slow": ts}
    y, cf, cs = ref.reference_forward("drawing", p, x, taus=taus, closed_loop=0.3)
    np.testing.assert_allclose(y[0, :, 0], [0.5, y1, y2], rtol=1e-14)
    np.testing.assert_allclose(cf[0, :, 0], [cf0, cf1, cf2], rtol=1e-14)
    np.testing.assert_allclose(cs[0, :, 0], [cs0, cs1, cs2], rtol=1e-14)
    got, _ = ref.reference_loss_and_gradients("drawing", p, x, taus=taus, closed_loop=0.3)
    assert got == pytest.approx(loss, rel=1e-14)


def test_reference_drawing_two_frames_gradient_by_hand() -> None:
    """With T = 2, y_1 depends only on c_fast(0) through the io layer: analytic gradients, and the
    fast/slow weights get exactly zero gradient."""
    rng = _rng("hand2", "drawing")
    s, n, nf, ns = 2, 3, 4, 2
    p = _random_params("drawing", n, nf, ns, s, rng)
    x = _random_x("drawing", (s, 2, n), rng)
    tio = 2.0
    cf0 = _sig(p["u0_fast"])
    y1 = _sig((cf0 @ p["w_io_fast"].T + p["b_io"]) / tio)
    # L = (1/S) sum_s (1/n) sum_i (y1 - x1)^2; delta = dL/d(drive_io), drive_io = W c + b
    delta = 2 * (y1 - x[:, 1]) * y1 * (1 - y1) / tio / (s * n)
    loss, g = ref.reference_loss_and_gradients("drawing", p, x, taus={"io": tio})
    assert loss == pytest.approx(np.mean((y1 - x[:, 1]) ** 2), rel=1e-14)
    np.testing.assert_allclose(g["b_io"], delta.sum(0), rtol=1e-12)
    np.testing.assert_allclose(g["w_io_fast"], delta.T @ cf0, rtol=1e-12)
    np.testing.assert_allclose(g["u0_fast"], (delta @ p["w_io_fast"]) * cf0 * (1 - cf0), rtol=1e-12)
    for name in (
        "w_fast_io",
        "w_fast_fast",
        "w_fast_slow",
        "w_slow_fast",
        "w_slow_slow",
        "b_fast",
        "b_slow",
        "u0_slow",
    ):
        assert not np.any(g[name]), name


def test_reference_seq2seq_two_frames_by_hand() -> None:
    """seq2seq with T = 2 and a per-dimension mask: y_0 = tanh(W_out c_fast(0) + b_out) enters
    x~_0 on unobserved dimensions; the loss is scored on observed ones only."""
    rng = _rng("hand", "seq2seq")
    s, n, nf, ns = 2, 3, 4, 3
    p = _random_params("seq2seq", n, nf, ns, s, rng)
    x = _random_x("seq2seq", (s, 2, n), rng)
    m = np.array([1.0, 0.0, 1.0])
    tf, ts = 3.0, 40.0
    cf0, cs0 = np.tanh(p["u0_fast"]), np.tanh(p["u0_slow"])
    y0 = np.tanh(cf0 @ p["w_out_fast"].T + p["b_out"])
    xt0 = m * x[:, 0] + (1 - m) * y0
    drive = xt0 @ p["w_fast_in"].T + cf0 @ p["w_fast_fast"].T + cs0 @ p["w_fast_slow"].T + p["b_fast"]
    cf1 = np.tanh((1 - 1 / tf) * p["u0_fast"] + drive / tf)
    y1 = np.tanh(cf1 @ p["w_out_fast"].T + p["b_out"])
    loss = np.mean(np.sum(m * (y1 - x[:, 1]) ** 2, axis=1) / m.sum())

    taus = {"fast": tf, "slow": ts}
    y, cf, _ = ref.reference_forward("seq2seq", p, x, taus=taus, mask=m)
    np.testing.assert_allclose(y[:, 0], y0, rtol=1e-14)
    np.testing.assert_allclose(y[:, 1], y1, rtol=1e-14)
    np.testing.assert_allclose(cf[:, 1], cf1, rtol=1e-14)
    got, g = ref.reference_loss_and_gradients("seq2seq", p, x, taus=taus, mask=m)
    assert got == pytest.approx(loss, rel=1e-14)
    # b_out reaches the loss directly through y_1 (only on observed dims) and through y_0 -> x~_0.
    assert g["b_out"][1] != 0.0


@pytest.mark.parametrize("preset", ref.PRESETS)
def test_reference_shortcuts_match_general_rule(preset: str) -> None:
    """Teacher forcing (r = 1, no mask) and the unmasked loss take shortcuts in the reference;
    they must equal the general closed-loop rule with r = 1 and m = 1."""
    params, x, taus, _ = _case(preset, "teacher", 0)
    n = x.shape[2]
    l1, g1 = ref.reference_loss_and_gradients(preset, params, x, taus=taus)
    l2, g2 = ref.reference_loss_and_gradients(
        preset, params, x, taus=taus, closed_loop=np.ones(n), mask=np.ones(x.shape)
    )
    assert l1 == pytest.approx(l2, rel=1e-14)
    for k in g1:
        assert _rel_err(g1[k], g2[k]) < 1e-13, k


@pytest.mark.parametrize("preset", ref.PRESETS)
def test_reference_unobserved_sequence_contributes_zero(preset: str) -> None:
    """A sequence with no observed entry at t >= 1 adds 0 to the sum over sequences (still /S)."""
    params, x, taus, kw = _case(preset, "mask_per_frame_padded", 0)
    mask = kw["mask"].copy()
    mask[-1, 1:] = 0.0
    loss, g = ref.reference_loss_and_gradients(preset, params, x, taus=taus, mask=mask)
    s = x.shape[0]
    per_seq = []
    for i in range(s - 1):
        sub = {k: (v[i : i + 1] if k.startswith("u0") else v) for k, v in params.items()}
        per_seq.append(ref.reference_loss_and_gradients(preset, sub, x[i : i + 1], taus=taus, mask=mask[i : i + 1])[0])
    assert loss == pytest.approx(sum(per_seq) / s, rel=1e-13)
    assert not np.any(g["u0_fast"][-1]) and not np.any(g["u0_slow"][-1])


# --------------------------------------------------------------------------------------------
# devdraw against the reference


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("option", OPTIONS)
@pytest.mark.parametrize("preset", ref.PRESETS)
def test_forward_parity(preset: str, option: str, seed: int) -> None:
    """Outputs and fast/slow activations of devdraw's forward equal the reference's."""
    params, x, taus, kw = _case(preset, option, seed)
    net = _devdraw_net(preset, params, taus)
    out = net.forward(x, **kw)
    y, cf, cs = ref.reference_forward(preset, params, x, taus=taus, **kw)
    for name, got, want in (("outputs", out.outputs, y), ("fast", out.fast, cf), ("slow", out.slow, cs)):
        assert _rel_err(got, want) <= RTOL, f"{preset}/{option}: {name} rel err {_rel_err(got, want):.3e}"


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("option", OPTIONS)
@pytest.mark.parametrize("preset", ref.PRESETS)
def test_loss_and_gradient_parity(preset: str, option: str, seed: int) -> None:
    """devdraw's loss and every gradient (BPTT through y -> x~) equal the reference's."""
    params, x, taus, kw = _case(preset, option, seed)
    net = _devdraw_net(preset, params, taus)
    loss, grads = net.loss_and_gradients(x, **kw)
    want_loss, want = ref.reference_loss_and_gradients(preset, params, x, taus=taus, **kw)
    assert set(grads) == set(want)
    assert abs(loss - want_loss) <= RTOL * abs(want_loss), f"{preset}/{option}: loss {loss!r} vs {want_loss!r}"
    bad = {k: _rel_err(grads[k], want[k]) for k in want if not _rel_err(grads[k], want[k]) <= RTOL}
    assert not bad, f"{preset}/{option}: gradient rel errors {bad}"


@pytest.mark.parametrize("option", OPTIONS)
def test_observed_io_start_parity(option: str) -> None:
    """``io_start="observed"`` (u_io(0) = logit(x_0) where frame 0 is observed): outputs, loss and
    every gradient equal the reference's, and y_0 is x_0 where observed (0.5 elsewhere)."""
    params, x, taus, kw = _case("drawing", option, 5)
    net = _devdraw_net("drawing", params, taus, io_start="observed")
    out = net.forward(x, **kw)
    y, cf, cs = ref.reference_forward("drawing", params, x, taus=taus, io_start="observed", **kw)
    for name, got, want in (("outputs", out.outputs, y), ("fast", out.fast, cf), ("slow", out.slow, cs)):
        assert _rel_err(got, want) <= RTOL, f"{option}: {name} rel err {_rel_err(got, want):.3e}"
    m0 = np.broadcast_to(np.ones(x.shape[-1]) if kw["mask"] is None else kw["mask"], x.shape)[:, 0]
    np.testing.assert_allclose(out.outputs[:, 0], np.where(m0 > 0, x[:, 0], 0.5), atol=1e-12)
    loss, grads = net.loss_and_gradients(x, **kw)
    want_loss, want = ref.reference_loss_and_gradients("drawing", params, x, taus=taus, io_start="observed", **kw)
    assert abs(loss - want_loss) <= RTOL * abs(want_loss)
    bad = {k: _rel_err(grads[k], want[k]) for k in want if not _rel_err(grads[k], want[k]) <= RTOL}
    assert not bad, f"{option}: gradient rel errors {bad}"
    zero_loss, _ = _devdraw_net("drawing", params, taus).loss_and_gradients(x, **kw)
    assert zero_loss != loss  # the start matters


@pytest.mark.parametrize("preset", ref.PRESETS)
def test_masked_frames_are_ignored(preset: str) -> None:
    """Values of x where m = 0 never enter: replacing them changes neither loss nor gradients."""
    params, x, taus, kw = _case(preset, "mask_per_frame_padded", 2)
    net = _devdraw_net(preset, params, taus)
    x2 = np.where(kw["mask"] > 0, x, _random_x(preset, x.shape, _rng("junk", preset)))
    l1, g1 = net.loss_and_gradients(x, **kw)
    l2, g2 = net.loss_and_gradients(x2, **kw)
    assert l1 == pytest.approx(l2, rel=1e-13)
    for k in g1:
        assert _rel_err(g2[k], g1[k]) < 1e-12, k


@pytest.mark.parametrize("preset", ref.PRESETS)
def test_unobserved_sequence_parity(preset: str) -> None:
    """A sequence whose frames t >= 1 are all unobserved contributes 0 to the loss (docs/mtrnn.md)."""
    params, x, taus, kw = _case(preset, "mask_per_frame_padded", 3)
    mask = kw["mask"].copy()
    mask[-1, 1:] = 0.0
    net = _devdraw_net(preset, params, taus)
    loss, grads = net.loss_and_gradients(x, closed_loop=kw["closed_loop"], mask=mask)
    want_loss, want = ref.reference_loss_and_gradients(
        preset, params, x, taus=taus, closed_loop=kw["closed_loop"], mask=mask
    )
    assert abs(loss - want_loss) <= RTOL * abs(want_loss)
    bad = {k: _rel_err(grads[k], want[k]) for k in want if not _rel_err(grads[k], want[k]) <= RTOL}
    assert not bad, f"{preset}: gradient rel errors {bad}"


@pytest.mark.parametrize("preset", ref.PRESETS)
def test_same_seed_same_state_dict(preset: str) -> None:
    """Initialisation is a function of the seed: same seed, identical parameters; other seed, not."""
    from devdraw import MTRNN

    cfg = _config(preset, 3, 6, 2, ref.DEFAULT_TAUS[preset])
    a = MTRNN(cfg, 4, seed=7, dtype="float64").state_dict()
    b = MTRNN(cfg, 4, seed=7, dtype="float64").state_dict()
    c = MTRNN(cfg, 4, seed=8, dtype="float64").state_dict()
    assert set(a) == set(b) == set(ref.PARAM_NAMES[preset])
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert any(not np.array_equal(a[k], c[k]) for k in a if k.startswith("w_"))


def _torch_updates(
    preset: str,
    params: dict[str, np.ndarray],
    x: np.ndarray,
    taus: dict[str, float],
    kw: dict[str, object],
    n_updates: int,
    make_optimizer,
) -> tuple[dict[str, np.ndarray], list[float]]:
    """Run ``n_updates`` full-batch updates of the reference with a torch optimizer; returns the
    final parameters and the loss before each update."""
    p = {k: torch.tensor(v, requires_grad=True) for k, v in params.items()}
    opt = make_optimizer(p)
    xt = torch.tensor(x)
    losses = []
    for _ in range(n_updates):
        opt.zero_grad()
        y, _, _ = ref.mtrnn_forward(preset, p, xt, taus=taus, **kw)
        loss = ref.mtrnn_loss(y, xt, kw["mask"])
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    return {k: v.detach().numpy() for k, v in p.items()}, losses


def _groups(p: dict[str, torch.Tensor], lr: float, lr_u0: float | None) -> list[dict[str, object]]:
    u0 = [v for k, v in p.items() if k.startswith("u0")]
    weights = [v for k, v in p.items() if not k.startswith("u0")]
    return [{"params": weights, "lr": lr}, {"params": u0, "lr": lr if lr_u0 is None else lr_u0}]


@pytest.mark.parametrize("lr_u0", [None, 0.05])
@pytest.mark.parametrize("option", ["teacher", "mask_per_frame_padded"])
@pytest.mark.parametrize("preset", ref.PRESETS)
def test_adam_updates_match_torch_adam(preset: str, option: str, lr_u0: float | None) -> None:
    """Five Adam updates of devdraw's fit equal torch.optim.Adam(betas=(0.9, 0.99), eps=1e-8) on the
    reference; history_ holds the loss of each update (before it is applied)."""
    params, x, taus, kw = _case(preset, option, 4)
    n_updates, lr = 5, 0.01
    net = _devdraw_net(preset, params, taus)
    got = net.fit(x, n_updates=n_updates, optimizer="adam", lr=lr, lr_u0=lr_u0, betas=(0.9, 0.99), progress=False, **kw)
    assert got is net
    want, losses = _torch_updates(
        preset,
        params,
        x,
        taus,
        kw,
        n_updates,
        lambda p: torch.optim.Adam(_groups(p, lr, lr_u0), betas=(0.9, 0.99), eps=1e-8),
    )
    sd = net.state_dict()
    bad = {k: _rel_err(sd[k], want[k]) for k in want if not _rel_err(sd[k], want[k]) <= RTOL}
    assert not bad, f"{preset}/{option}/lr_u0={lr_u0}: parameter rel errors after Adam {bad}"
    np.testing.assert_allclose(np.asarray(net.history_), losses, rtol=RTOL)


@pytest.mark.parametrize("preset", ref.PRESETS)
def test_sgd_updates_match_plain_gradient_descent(preset: str) -> None:
    """optimizer="sgd" is paper 1's plain gradient descent: p <- p - lr * dL/dp (lr_u0 for u0)."""
    params, x, taus, kw = _case(preset, "closed_scalar", 5)
    net = _devdraw_net(preset, params, taus)
    net.fit(x, n_updates=4, optimizer="sgd", lr=0.1, lr_u0=0.3, progress=False, **kw)
    want, losses = _torch_updates(preset, params, x, taus, kw, 4, lambda p: torch.optim.SGD(_groups(p, 0.1, 0.3)))
    sd = net.state_dict()
    bad = {k: _rel_err(sd[k], want[k]) for k in want if not _rel_err(sd[k], want[k]) <= RTOL}
    assert not bad, f"{preset}: parameter rel errors after SGD {bad}"
    np.testing.assert_allclose(np.asarray(net.history_), losses, rtol=RTOL)


@pytest.mark.parametrize("infer", ["both", "slow"])
@pytest.mark.parametrize("preset", ref.PRESETS)
def test_recognition_matches_torch_adam_on_u0(preset: str, infer: str) -> None:
    """Recognition is Adam on the initial states only, weights frozen, masked observations: it
    equals torch.optim.Adam on u0 of the reference (``infer="slow"`` leaves u0_fast as given)."""
    params, x, taus, kw = _case(preset, "mask_per_dim_closed", 6)
    rng = _rng("recognition", preset, infer)
    s = x.shape[0]
    f0 = rng.normal(0, 0.5, size=(s, params["u0_fast"].shape[1]))
    s0 = rng.normal(0, 0.5, size=(s, params["u0_slow"].shape[1]))
    net = _devdraw_net(preset, params, taus)
    got = net.recognize(x, n_iterations=8, lr=0.05, infer=infer, u0_fast=f0, u0_slow=s0, **kw)

    p = {k: torch.tensor(v) for k, v in params.items()}
    p["u0_fast"] = torch.tensor(f0, requires_grad=infer == "both")
    p["u0_slow"] = torch.tensor(s0, requires_grad=True)
    opt = torch.optim.Adam([v for v in p.values() if v.requires_grad], lr=0.05, betas=(0.9, 0.99), eps=1e-8)
    xt, losses = torch.tensor(x), []
    for _ in range(8):
        opt.zero_grad()
        y, _, _ = ref.mtrnn_forward(preset, p, xt, taus=taus, **kw)
        loss = ref.mtrnn_loss(y, xt, kw["mask"])
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    assert _rel_err(got.u0_fast, p["u0_fast"].detach().numpy()) <= RTOL
    assert _rel_err(got.u0_slow, p["u0_slow"].detach().numpy()) <= RTOL
    np.testing.assert_allclose(np.asarray(got.history_), losses, rtol=RTOL)
    for name in params:  # the weights stay frozen
        np.testing.assert_array_equal(net.state_dict()[name], params[name], err_msg=name)


# --- float32, the default of both experiments --------------------------------------------------

#: float32's tolerances against the float64 reference, relative to each array's largest entry.
#: Measured on a Zen 5 (AVX-512) over every case below: outputs and states 3.4e-7, gradients
#: 9.2e-7; the bounds leave 20-30x for other CPUs' kernels. After 20 Adam updates or 50 recognition
#: iterations the float32 run drifts further from float64's, so those are held to 1e-3.
F32_OUTPUTS, F32_GRADIENTS, F32_TRAINED = 1e-5, 2e-5, 1e-3


def _float32(net):
    from devdraw import MTRNN

    f32 = MTRNN(net.config, net.n_sequences, seed=0, dtype="float32")
    f32.load_state_dict(net.state_dict())
    return f32


@pytest.mark.parametrize("option", OPTIONS)
@pytest.mark.parametrize("preset", ref.PRESETS)
def test_float32_parity_with_the_reference(preset: str, option: str) -> None:
    """The float32 core against the float64 reference: outputs, loss and every gradient, both
    presets, every closed-loop and mask option (the tolerances above)."""
    params, x, taus, kw = _case(preset, option, 7)
    net = _float32(_devdraw_net(preset, params, taus))
    out = net.forward(x, **kw)
    y, cf, cs = ref.reference_forward(preset, params, x, taus=taus, **kw)
    for name, got, want in (("outputs", out.outputs, y), ("fast", out.fast, cf), ("slow", out.slow, cs)):
        assert _rel_err(got, want) <= F32_OUTPUTS, f"{preset}/{option}: {name} {_rel_err(got, want):.2e}"
    loss, grads = net.loss_and_gradients(x, **kw)
    want_loss, want = ref.reference_loss_and_gradients(preset, params, x, taus=taus, **kw)
    assert abs(loss - want_loss) <= F32_OUTPUTS * abs(want_loss)
    bad = {k: _rel_err(grads[k], want[k]) for k in want if not _rel_err(grads[k], want[k]) <= F32_GRADIENTS}
    assert not bad, f"{preset}/{option}: float32 gradient rel errors {bad}"


@pytest.mark.parametrize("preset", ref.PRESETS)
def test_float32_adam_and_recognition_follow_float64(preset: str) -> None:
    """Twenty Adam updates and a recognition of 50 iterations in float32 stay with float64's
    (parameters and recognised states within 1e-3 of their scale; the losses within 1 %)."""
    params, x, taus, kw = _case(preset, "mask_per_dim_closed", 3)
    f64 = _devdraw_net(preset, params, taus)
    f32 = _float32(f64)
    for net in (f64, f32):
        net.fit(x, n_updates=20, optimizer="adam", lr=0.01, progress=False, **kw)
    a, b = f64.state_dict(), f32.state_dict()
    bad = {k: _rel_err(b[k], a[k]) for k in a if not _rel_err(b[k], a[k]) <= F32_TRAINED}
    assert not bad, f"{preset}: parameters after Adam {bad}"
    assert abs(f32.history_[-1] - f64.history_[-1]) <= 0.01 * f64.history_[-1]
    mask = np.zeros(x.shape[2])
    mask[-1] = 1.0  # recognise from the last channel alone, like paper 1's pen
    r64 = f64.recognize(x[:2], mask=mask, n_iterations=50, progress=False)
    r32 = f32.recognize(x[:2], mask=mask, n_iterations=50, progress=False)
    assert _rel_err(r32.u0_slow, r64.u0_slow) <= F32_TRAINED and _rel_err(r32.u0_fast, r64.u0_fast) <= F32_TRAINED
    assert abs(r32.loss - r64.loss) <= 0.01 * r64.loss
