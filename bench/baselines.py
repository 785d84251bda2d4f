"""The cost of one training update of each network ``devdraw viewpoint --model`` trains, as a
ratio against the MTRNN's in the same process.

One full-batch update (forward, backward, Adam with the run's clip) of paper 2's networks on
random frames of 20 channels: the MTRNN (Rust, 180 + 20 units), the CTRNN (the same network with
one timescale), the LSTM (torch, 97 units) and the GRU (113 units), the last two sized to the
MTRNN's weights. float32, one thread each (the core's ``n_threads=1``,
``torch.set_num_threads(1)``), in CPU seconds of the process (with one thread a side that is its
work, whatever else the machine runs), the networks interleaved sample by sample; each figure the
median of the samples after a warm-up.

Run: ``python bench/baselines.py`` (paper 2's batch, 100 sequences × 1,842 steps: a few minutes),
``--quick`` for 8 sequences × 460 steps (seconds).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="8 sequences x 460 steps, 3 samples")
    args = p.parse_args()
    from devdraw.machine import one_line
    from devdraw.viewpoint.learning.models import MODEL_LABELS, TRAINED, new_network
    from devdraw.viewpoint.learning.settings import MTRNNSettings

    s, t, samples = (8, 460, 3) if args.quick else (100, 1842, 5)
    settings = MTRNNSettings()
    x = np.random.default_rng(0).uniform(-0.8, 0.8, (s, t, settings.network.n_in)).astype(np.float32)
    nets = {m: new_network(m, s, settings, seed=0, n_threads=1) for m in TRAINED}
    times: dict[str, list[float]] = {m: [] for m in TRAINED}
    for k in range(samples + 1):
        for m, net in nets.items():
            t0 = time.process_time()
            net.fit(x, n_updates=1, optimizer=settings.optimizer, progress=False)
            if k:  # the first round warms up
                times[m].append(time.process_time() - t0)
    ref = statistics.median(times["mtrnn"])
    print(f"one training update, {s} sequences x {t} steps, float32, one thread; {one_line()}")
    for m in TRAINED:
        med = statistics.median(times[m])
        print(f"  {MODEL_LABELS[m]:6s} {med:8.3f} s  ({med / ref:5.2f} x the MTRNN's)")


if __name__ == "__main__":
    main()
