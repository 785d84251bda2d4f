"""devdraw's MTRNN inside torch: the Rust core as a torch autograd function against the same
network in torch ops, and the cost of one step of an online loop.

Measures, in one process, float64, one thread each (``torch.set_num_threads(1)``, the core's
``n_threads=1``), in CPU seconds of the process (with one thread a side that is its work, whatever
else the machine runs), interleaving the two sides sample by sample:

* seconds per training update through a torch loss (forward, ``loss.backward()``, Adam) of
  ``devdraw.torch.CoreMTRNN`` (the core's forward and vector-Jacobian product) against
  ``devdraw.torch.MTRNNModule`` (the same equations in torch ops, autograd), at
  (a) paper 1's size, ``drawing`` 4/20/8, 80 sequences x 100 steps, and
  (b) paper 2's network, ``seq2seq`` 20/180/20, 16 sequences x 440 steps (one cycle);
* the time of one ``MTRNN.step`` of paper 2's network on one sequence (an online control
  loop at 30 frames a second has 33 ms per frame), against the per-frame cost of a
  whole-sequence ``forward`` of 440 frames in the same process.

Each figure is the median of several samples after a warm-up. Run: ``python bench/mtrnn_torch.py``
(about a minute on an idle 2-core machine), ``--quick`` for a smoke run.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def _median_pair(a, b, repeats: int, per: int) -> tuple[float, float]:
    ta, tb = [], []
    for _ in range(repeats):
        for f, out in ((a, ta), (b, tb)):
            t0 = time.process_time()
            for _ in range(per):
                f()
            out.append((time.process_time() - t0) / per)
    return statistics.median(ta), statistics.median(tb)


def bench_update(cfg, s: int, t: int, repeats: int, per: int) -> dict[str, float]:
    import torch
    from devdraw.torch import CoreMTRNN, to_module

    core = CoreMTRNN(cfg, s, seed=0, n_threads=1)
    module = to_module(core._net)
    lo, hi = (0.1, 0.9) if cfg.preset == "drawing" else (-0.8, 0.8)
    x = torch.from_numpy(np.random.default_rng(0).uniform(lo, hi, (s, t, cfg.n_io)))
    opts = {m: torch.optim.Adam(m.parameters(), lr=1e-3) for m in (core, module)}

    def update(m):
        def run() -> None:
            opts[m].zero_grad()
            m.loss(x).backward()
            opts[m].step()

        return run

    for m in (core, module):
        update(m)()
    tc, tm = _median_pair(update(core), update(module), repeats, per)
    return {"core_s": tc, "module_s": tm, "ratio": tm / tc}


def bench_step(repeats: int, per: int) -> dict[str, float]:
    from devdraw import MTRNN, MTRNNConfig

    net = MTRNN(MTRNNConfig.seq2seq(20, 180, 20), 1, seed=0, n_threads=1)
    x = np.random.default_rng(1).uniform(-0.8, 0.8, (1, 440, 20))
    state = [net.initial_state()]

    def step() -> None:
        _, state[0] = net.step(x[:, 0], state[0])

    def whole() -> None:
        net.forward(x)

    step()
    whole()
    ts, tw = _median_pair(step, whole, repeats, per)
    return {"step_s": ts, "forward_per_frame_s": tw / 440, "ratio": ts / (tw / 440)}


def main(argv: list[str] | None = None) -> None:
    import torch
    from devdraw import MTRNNConfig, machine

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run: smaller sizes, fewer repeats")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    print(f"machine: {machine.one_line()}")
    q = args.quick
    cases = [
        ("(a) drawing 4/20/8", MTRNNConfig.drawing(4, 20, 8), 8 if q else 80, 20 if q else 100),
        ("(b) seq2seq 20/180/20", MTRNNConfig.seq2seq(20, 180, 20), 2 if q else 16, 40 if q else 440),
    ]
    for name, cfg, s, t in cases:
        label = f"{name}, {s} x {t}"
        r = bench_update(cfg, s, t, repeats=3 if q else 7, per=1 if q else 2)
        print(
            f"{label}: CoreMTRNN {r['core_s'] * 1e3:.2f} ms/update, MTRNNModule {r['module_s'] * 1e3:.2f} ms/update: "
            f"the core is {r['ratio']:.1f}x faster"
        )
    r = bench_step(repeats=5 if q else 9, per=20 if q else 200)
    print(
        f"step of paper 2's network (1 sequence): {r['step_s'] * 1e6:.1f} µs "
        f"({r['ratio']:.1f}x a whole-sequence forward's {r['forward_per_frame_s'] * 1e6:.1f} µs per frame; "
        f"a 30 fps loop has 33,000 µs)"
    )


if __name__ == "__main__":
    main()
