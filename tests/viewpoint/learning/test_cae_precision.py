"""The CAE's precision picked at run time: what "auto" resolves to, where the float32 parts stay
float32 under bf16 autocast, what a checkpoint records, and bf16 training quality against float32
after the same updates (skipped where the CPU has no native bf16)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
pytest.importorskip("torch", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")

torch = pytest.importorskip("torch")  # the viewpoint extra

from devdraw import ConfigError  # noqa: E402
from devdraw.machine import cpu_flags  # noqa: E402
from devdraw.viewpoint.learning.cae import CAE, CAEConfig, cpu_has_fast_bf16, resolve_precision  # noqa: E402
from devdraw.viewpoint.learning.settings import CAESettings  # noqa: E402
from support.viewpoint import tiny_recordings  # noqa: E402

CPU = torch.device("cpu")
needs_bf16 = pytest.mark.skipif(not cpu_has_fast_bf16(), reason="the CPU has neither AMX nor AVX-512-BF16")


def test_auto_resolves_by_the_cpu():
    want = "bfloat16" if cpu_has_fast_bf16() else "float32"
    assert resolve_precision("auto", CPU) == want
    assert CAE(CAEConfig.tiny(), precision="auto").precision == want
    assert CAE(CAEConfig.tiny()).precision == "float32"  # the default (bf16 is opt-in, see CAESettings)
    assert resolve_precision("float32", CPU) == "float32"
    assert resolve_precision("bfloat16", CPU) == "bfloat16"  # explicit: honoured (slow where emulated)
    with pytest.raises(ConfigError, match="precision"):
        resolve_precision("float16", CPU)
    with pytest.raises(ConfigError, match="precision"):
        CAESettings(precision="half")
    assert CAESettings().precision == "float32"
    assert CAESettings.from_dict(CAESettings(precision="float32").to_dict()).precision == "float32"


def test_detection_agrees_with_proc_cpuinfo():
    flags = cpu_flags()
    if not flags:
        pytest.skip("no /proc/cpuinfo flags here")
    assert cpu_has_fast_bf16() == bool(flags & {"amx_bf16", "amx_tile", "avx512_bf16"})


def test_bf16_runs_the_convolutions_only():
    x = tiny_recordings()
    cae = CAE(CAEConfig.tiny(), seed=0, precision="bfloat16")
    seen: list[torch.dtype] = []
    hooks = [m.conv.register_forward_hook(lambda _m, _i, out: seen.append(out.dtype)) for m in cae.network.enc]
    hooks += [m.deconv.register_forward_hook(lambda _m, _i, out: seen.append(out.dtype)) for m in cae.network.dec]
    lin: list[torch.dtype] = []
    hooks += [m.register_forward_hook(lambda _m, _i, out: lin.append(out.dtype)) for m in cae.network.fc]
    cae.fit(x, n_updates=2, batch_size=10, window=5, progress=False)
    for h in hooks:
        h.remove()
    assert seen and set(seen) == {torch.bfloat16}
    assert lin and set(lin) == {torch.float32}
    assert all(p.dtype == torch.float32 for p in cae.network.parameters())  # master weights
    state = cae.state_dict()["optimizer"]["state"]
    assert all(v.dtype == torch.float32 for s in state.values() for k, v in s.items() if k != "step")
    assert cae.history_.dtype == np.float64
    f = cae.encode(x[0])
    assert f.dtype == np.float32
    rec, feats = cae.network(torch.zeros(2, 3, 24, 32).contiguous(memory_format=torch.channels_last))
    assert rec.dtype == torch.float32 and feats.dtype == torch.float32


def test_the_precision_used_is_recorded(tmp_path):
    x = tiny_recordings()
    kw = dict(batch_size=10, window=5, progress=False)
    a = CAE(CAEConfig.tiny(), seed=0, precision="float32").fit(x, n_updates=2, **kw)
    assert a.stats["precision"] == a.stats["train_precision"] == "float32"
    a.save(tmp_path / "a.pt")
    b = CAE.load(tmp_path / "a.pt", precision="bfloat16")
    assert b.precision == "bfloat16" and b.train_precision_ == "float32"
    b.fit(x, n_updates=1, **kw)
    assert b.stats["train_precision"] == "float32+bfloat16"
    assert CAE.load(tmp_path / "a.pt").precision == "float32"
    # the file of an older devdraw (no precision, no wait time) still loads
    old = a.state_dict()
    del old["train_precision"], old["data_wait_seconds"]
    c = CAE(CAEConfig.tiny())
    c.load_state_dict(old)
    assert c.train_precision_ == "" and c.data_wait_seconds_ == 0.0


# bf16 against float32: the relative difference of the final reconstruction MSE (all frames, each
# CAE in its own precision) after 200 updates (Adam 0.001, batches of 20 in windows of 5) from the
# same initial weights and batches. Measured on an Intel Xeon with AMX (2 threads), seeds 0-7:
# |bf16 - fp32| / fp32 = 0.02 %, 1.15 %, 0.09 %, 0.19 %, 0.02 %, 0.09 %, 0.03 %, 0.15 % (max 1.2 %).
# A broken path with the weights stored in bf16 (rounded after each step) ended 7-22 % above float32
# on the seeds that learn (0-6); so the tolerance is 4 %. (A loss and slow penalty computed in bf16
# was *not* caught: within 1 % of float32 here, since torch accumulates bf16 reductions in float32.)
BF16_REL_TOL = 0.04


@needs_bf16
@pytest.mark.parametrize("seed", [0, 3])
def test_bf16_training_matches_float32_quality(seed):
    x = tiny_recordings(4, 30, seed=3)
    kw = dict(n_updates=200, batch_size=20, window=5, progress=False)
    f32 = CAE(CAEConfig.tiny(), seed=seed, precision="float32").fit(x, **kw)
    b16 = CAE(CAEConfig.tiny(), seed=seed, precision="bfloat16").fit(x, **kw)
    m32 = float(f32.reconstruction_mse(x).mean())
    m16 = float(b16.reconstruction_mse(x).mean())
    start = float(CAE(CAEConfig.tiny(), seed=seed, precision="float32").reconstruction_mse(x).mean())
    assert m32 < 0.5 * start  # it learned something, so the comparison means something
    assert abs(m16 - m32) <= BF16_REL_TOL * m32, (m16, m32)
