"""The CAE's background batch pipeline: the batches (and so the float32 results) of the
synchronous path, the uint8 → [−1, 1] conversion of before, errors propagated, no worker left
behind on an early stop or Ctrl-C, checkpoints holding the sampler after the last trained batch,
and the data-wait time recorded."""

from __future__ import annotations

import threading

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
pytest.importorskip("torch", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")

torch = pytest.importorskip("torch")  # the viewpoint extra

from devdraw import NonFiniteError  # noqa: E402
from devdraw.viewpoint.learning.cae import CAE, CAEConfig  # noqa: E402
from support.viewpoint import tiny_recordings  # noqa: E402

KW = dict(batch_size=10, window=5, progress=False)


def _workers() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == "devdraw-cae-batches" and t.is_alive()]


def _weights(cae: CAE) -> list[torch.Tensor]:
    return list(cae.network.state_dict().values())


def test_prefetch_gives_the_synchronous_results_bit_for_bit():
    x = tiny_recordings()
    a = CAE(CAEConfig.tiny(), seed=5, precision="float32").fit(x, n_updates=12, prefetch=True, **KW)
    b = CAE(CAEConfig.tiny(), seed=5, precision="float32").fit(x, n_updates=12, prefetch=False, **KW)
    np.testing.assert_array_equal(a.history_, b.history_)
    assert all(torch.equal(v, w) for v, w in zip(_weights(a), _weights(b), strict=True))
    assert a._rng_state == b._rng_state
    assert not _workers()


def test_the_conversion_is_the_torch_one_of_before():
    x = tiny_recordings(1, 10)[0]
    old = torch.from_numpy(np.array(x, copy=True)).float().mul_(1.0 / 127.5).sub_(1.0)
    new = torch.from_numpy(CAE._host_batch(x))
    assert new.dtype == torch.float32 and torch.equal(old, new)
    t = CAE(CAEConfig.tiny())._tensor(CAE._host_batch(x))
    assert t.shape == (10, 3, 24, 32) and t.is_contiguous(memory_format=torch.channels_last)


def test_early_stop_and_checkpoint_keep_the_trained_batches_sampler(tmp_path):
    x = tiny_recordings()
    whole = CAE(CAEConfig.tiny(), seed=4, precision="float32").fit(x, n_updates=9, prefetch=False, **KW)
    part = CAE(CAEConfig.tiny(), seed=4, precision="float32")
    part.fit(x, n_updates=9, checkpoint=tmp_path / "c.pt", checkpoint_every=2, callback=lambda k, _l: k == 5, **KW)
    assert part.n_updates_ == 5 and not _workers()  # the worker had drawn ahead; it is gone
    sync = CAE(CAEConfig.tiny(), seed=4, precision="float32").fit(x, n_updates=5, prefetch=False, **KW)
    assert part._rng_state == sync._rng_state  # after the 5th batch, not after the prefetched ones
    resumed = CAE.load(tmp_path / "c.pt", precision="float32")
    assert resumed.n_updates_ == 5
    resumed.fit(x, n_updates=4, **KW)
    np.testing.assert_array_equal(resumed.history_, whole.history_)
    assert all(torch.equal(v, w) for v, w in zip(_weights(resumed), _weights(whole), strict=True))


def test_worker_errors_propagate_and_ctrl_c_leaves_no_worker():
    x = tiny_recordings().astype(np.float32) / 127.5 - 1.0
    x[2, 3, 0, 0, 0] = np.nan  # only some batches hold it: the error comes from the worker mid-run
    cae = CAE(CAEConfig.tiny(), seed=0)
    with pytest.raises(NonFiniteError, match="images hold NaN or infinity"):
        cae.fit(x, n_updates=200, **KW)
    assert not _workers()

    def interrupt(k: int, _loss: float) -> bool:
        if k == 3:
            raise KeyboardInterrupt("Ctrl-C at update 3")
        return False

    cae = CAE(CAEConfig.tiny(), seed=0)
    with pytest.raises(KeyboardInterrupt, match="Ctrl-C at update 3"):
        cae.fit(tiny_recordings(), n_updates=50, callback=interrupt, **KW)
    assert cae.n_updates_ == 3 and not _workers()


def test_the_data_wait_is_recorded():
    x = tiny_recordings()
    cae = CAE(CAEConfig.tiny(), seed=0).fit(x, n_updates=6, **KW)
    s = cae.stats
    assert 0.0 < s["data_wait_seconds"] < s["train_seconds"]
    assert 0.0 < s["data_wait_fraction"] < 1.0
    assert s["n_updates"] == 6 and s["precision"] == cae.precision
