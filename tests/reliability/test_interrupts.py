"""Ctrl-C, divergence and threads: a long core call can be interrupted within a second, releases
the GIL while it runs, and the network's history always has one entry per update taken."""

from __future__ import annotations

import os
import signal
import threading
import time

import devdraw
import numpy as np
import pytest
from devdraw import MTRNN, MTRNNConfig, OptimizerSettings


@pytest.fixture(autouse=True)
def _ctrl_c_raises_keyboard_interrupt():
    """Python's own SIGINT handler for each test, whatever this process inherited: a shell that
    starts a job in the background without job control starts it with SIGINT ignored, and then
    a Ctrl-C never reaches Python at all."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def _slow_net() -> tuple[MTRNN, np.ndarray]:
    """A network whose fit of 10^6 updates would take minutes (one update: a few ms)."""
    net = MTRNN(MTRNNConfig.seq2seq(8, 60, 10), 8, seed=1, n_threads=1)
    x = np.random.default_rng(0).uniform(-0.8, 0.8, (8, 200, 8))
    return net, x


def _interrupt_after(seconds: float) -> threading.Timer:
    """SIGINT to this process after ``seconds`` (Python runs the handler on the main thread)."""
    t = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    t.start()
    return t


def test_ctrl_c_stops_fit_within_a_second_and_the_history_matches_the_updates(tmp_path) -> None:
    net, x = _slow_net()
    timer = _interrupt_after(0.5)
    t0 = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt, match="^$"):
            net.fit(x, n_updates=10**6, progress=False)
    finally:
        timer.cancel()
    stopped = time.perf_counter() - t0
    # the core checks for signals every 50 ms; 10^6 updates would take minutes
    assert stopped < 0.5 + 1.0, stopped
    assert 0 < net.n_updates_ < 10**6
    assert len(net.history_) == net.n_updates_ and np.isfinite(net.history_).all()
    # the interrupted network saves, loads and resumes like any other
    net.save(tmp_path / "net.npz")
    back = MTRNN.load(tmp_path / "net.npz")
    assert back.n_updates_ == net.n_updates_ and len(back.history_) == back.n_updates_
    back.fit(x, n_updates=3, progress=False)
    assert len(back.history_) == back.n_updates_ == net.n_updates_ + 3


def test_ctrl_c_stops_a_long_recognition_and_leaves_the_network_as_it_was() -> None:
    net, x = _slow_net()
    before = net.state_dict()
    timer = _interrupt_after(0.5)
    t0 = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt, match="^$"):
            net.recognize(x, n_iterations=10**6)
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 0.5 + 1.0
    for k, v in net.state_dict().items():
        np.testing.assert_array_equal(v, before[k])
    assert net.n_updates_ == 0


def test_a_divergence_mid_call_keeps_the_history_of_the_updates_it_took() -> None:
    # Adam moves every weight by about lr per update: at lr 1e307 the weights pass the largest
    # float after about 17 updates, inside one call into the core.
    net = MTRNN(MTRNNConfig.seq2seq(2, 6, 2), 2, seed=0)
    x = np.random.default_rng(0).uniform(-1, 1, (2, 30, 2))
    with pytest.raises(devdraw.DivergenceError, match=r"diverged: loss or gradient is not finite at update \d+ \("):
        net.fit(x, n_updates=50, lr=1e307, progress=False)  # no callback: the updates go in chunks
    assert 0 < net.n_updates_ < 50
    assert len(net.history_) == net.n_updates_


def test_long_core_calls_release_the_gil() -> None:
    net, x = _slow_net()
    ticks = 0
    done = threading.Event()
    batch, settings = net._batch(x, None, 1.0), OptimizerSettings()

    def train() -> None:  # one call into the core, no Python between its updates
        net._net.train(batch, 200, settings)
        done.set()

    worker = threading.Thread(target=train)
    worker.start()
    while not done.is_set():  # this loop runs only while the training thread has let go of the GIL
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert net.n_updates_ == 200 and ticks > 10  # the call takes ≥ 0.2 s: ≥ 100 ticks if the GIL is free


def test_one_network_used_from_two_threads_takes_turns() -> None:
    net, x = _slow_net()
    errors: list[BaseException] = []

    def work(kind: str) -> None:
        try:
            for _ in range(5):
                if kind == "fit":
                    net.fit(x, n_updates=10, progress=False)
                else:
                    net.forward(x)
                    _ = net.state_dict(), net.n_updates_, net.history_
        except BaseException as e:  # noqa: BLE001 - the test reports whatever a thread raised
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in ("fit", "fit", "read", "read")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert net.n_updates_ == 100 and len(net.history_) == 100


def test_two_networks_trained_in_two_threads_match_training_them_one_after_the_other() -> None:
    x = np.random.default_rng(0).uniform(-0.8, 0.8, (4, 50, 3))

    def make(seed: int) -> MTRNN:
        return MTRNN(MTRNNConfig.seq2seq(3, 20, 4), 4, seed=seed, n_threads=1)

    alone = [make(s).fit(x, n_updates=30, progress=False) for s in (0, 1)]
    together = [make(s) for s in (0, 1)]
    threads = [threading.Thread(target=n.fit, args=(x,), kwargs=dict(n_updates=30, progress=False)) for n in together]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together, strict=True):
        for k, v in a.state_dict().items():
            np.testing.assert_array_equal(v, b.state_dict()[k])


def test_ctrl_c_stops_cae_training_between_updates_and_it_resumes_as_if_never_stopped(tmp_path) -> None:
    pytest.importorskip("torch")
    from devdraw.optim import OptimizerSettings
    from devdraw.viewpoint.learning.cae import CAE, CAEConfig

    x = np.random.default_rng(0).integers(0, 256, (3, 20, 24, 32, 3), dtype=np.uint8)
    kw = dict(batch_size=10, window=5, optimizer=OptimizerSettings(lr=0.003), progress=False)
    cae = CAE(CAEConfig.tiny(), seed=4, n_threads=1)
    timers: list[threading.Timer] = []

    def after_three(k: int, loss: float) -> None:  # a Ctrl-C 5 ms later: during the next update
        if k == 3:
            timers.append(_interrupt_after(0.005))

    with pytest.raises(KeyboardInterrupt, match="^$"):
        cae.fit(x, n_updates=10**6, callback=after_three, **kw)
    timers[0].join()
    k = cae.n_updates_
    assert 0 < k < 10**6 and len(cae.history_) == k
    cae.save(tmp_path / "cae.pt")
    resumed = CAE.load(tmp_path / "cae.pt").fit(x, n_updates=5, **kw)
    whole = CAE(CAEConfig.tiny(), seed=4, n_threads=1).fit(x, n_updates=k + 5, **kw)
    # the same updates: the losses and the trained encoder agree to float32 rounding (torch's
    # reductions may differ in the last bit between a fresh and a loaded model)
    np.testing.assert_allclose(resumed.history_, whole.history_, rtol=1e-6, atol=0)
    frames = x[:, :2].reshape(-1, *x.shape[2:])
    np.testing.assert_allclose(resumed.encode(frames), whole.encode(frames), rtol=1e-5, atol=1e-6)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the handler is put back


def test_ctrl_c_stops_a_long_reach_fraction() -> None:
    arm, tablet = devdraw.NaoArm("right"), devdraw.PenTablet.default()
    timer = _interrupt_after(0.3)
    t0 = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt, match="^$"):
            arm.reach_fraction(tablet, samples=10_000)  # 10^8 grid points: tens of seconds
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 0.3 + 1.0


def test_a_signal_handler_that_uses_the_network_it_interrupted_gets_an_error_not_a_deadlock() -> None:
    net, x = _slow_net()
    seen: list[BaseException] = []

    def handler(signum: int, frame: object) -> None:
        try:
            _ = net.n_updates_  # the core call holds this network: refused at once
        except devdraw.ConfigError as e:
            seen.append(e)
            raise

    previous = signal.signal(signal.SIGUSR1, handler)
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGUSR1))
    timer.start()
    batch, settings = net._batch(x, None, 1.0), OptimizerSettings()
    try:  # one call into the core of about 10 s: the signal arrives while it holds the network
        with pytest.raises(devdraw.ConfigError, match="in use by a core call of this same thread"):
            net._net.train(batch, 2000, settings)
    finally:
        timer.cancel()
        signal.signal(signal.SIGUSR1, previous)
    assert len(seen) == 1 and len(net.history_) == net.n_updates_ > 0
