"""How long a run's remaining stages will take on this machine, measured at its start.

:func:`estimate_remaining` times a few steps of each unfinished expensive stage — one simulated
cycle, two CAE updates and an encoding batch on synthetic images, one MTRNN update at the
training size (for the real network and, where the run has it, the shuffled-demonstration control) —
and scales them by the work left (resumed checkpoints count as done). The cheap stages (sequences,
evaluation, figures) are not estimated. The figures are estimates: the measured step times vary by
±30 % on a shared machine, and the first steps of a stage can be slower or faster than its average.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.models import TRAINED, load_network, new_network
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import ACTIONS

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.cae import CAE

__all__ = ["StageEstimate", "estimate_remaining", "format_estimate"]


@dataclass(frozen=True)
class StageEstimate:
    """``seconds`` the stage ``stage`` is expected to take, from ``basis`` (what was timed)."""

    stage: str
    seconds: float
    basis: str


def _timed(fn: Callable[[], object], repeats: int) -> float:
    """Median seconds of ``repeats`` calls of ``fn`` after one warm-up call."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _dataset(c: ViewpointConfig) -> StageEstimate:
    from devdraw.viewpoint.world.physics import simulate_cycle  # pymunk: the viewpoint extra

    t0 = time.perf_counter()
    simulate_cycle(OBJECTS[0], ACTIONS[0], c.positions[0], seed=c.seed, config=c.cycle)
    per_cycle = time.perf_counter() - t0
    n_main, n_held = c.n_cycles
    workers = max(1, min(int(c.workers), n_main))
    return StageEstimate(
        "dataset",
        per_cycle * (n_main + n_held) / workers,
        f"one cycle {per_cycle:.2f} s × {n_main + n_held} cycles / {workers} worker(s)",
    )


def _cae_done(out: Path) -> int:
    from devdraw.viewpoint.learning.cae import CAE

    ckpt = out / "cae.pt"
    return CAE.load(ckpt).n_updates_ if ckpt.exists() else 0


def _cae(c: ViewpointConfig, out: Path, *, train: bool, encode: bool) -> list[StageEstimate]:
    from devdraw.viewpoint.learning.cae import CAE  # torch: the viewpoint extra

    s = c.cae
    cae: CAE = CAE(seed=0, device=c.device, n_threads=c.n_threads, precision=s.precision)
    h, w, ch = cae.config.image_shape
    rng = np.random.default_rng(0)
    frames = max(2 * int(s.window), 20)
    images = rng.integers(0, 256, (2, frames, h, w, ch), dtype=np.uint8)
    found: list[StageEstimate] = []
    if train:
        per_update = _timed(
            lambda: cae.fit(
                images,
                n_updates=1,
                batch_size=s.batch_size,
                window=s.window,
                optimizer=s.optimizer,
                eta=s.eta,
                progress=False,
            ),
            repeats=2,
        )
        todo = max(0, int(s.n_updates) - _cae_done(out))
        found.append(
            StageEstimate(
                "cae", per_update * todo, f"{per_update:.3f} s per update of {s.batch_size} images × {todo} updates"
            )
        )
    if encode:
        batch = images.reshape(-1, h, w, ch)
        per_image = _timed(lambda: cae.encode(batch), repeats=1) / len(batch)
        n_main, n_held = c.n_cycles
        n_frames = (n_main + n_held) * sum(c.cycle.phase_steps)
        # Encoding every frame, then the reconstruction error of every feature_stride-th frame.
        work = n_frames * (1.0 + 2.0 / int(c.feature_stride))
        found.append(
            StageEstimate(
                "features", per_image * work, f"{per_image * 1e3:.2f} ms per image encoded, {n_frames} frames"
            )
        )
    return found


def _mtrnn(c: ViewpointConfig, out: Path, stages: list[str]) -> list[StageEstimate]:
    """The trainings ``stages`` of the config's ``model`` (``mtrnn``, ``mtrnn_shuffled``: the same
    sizes and updates, each resuming from its own checkpoint), from one timed update."""
    s = c.mtrnn
    cycle = sum(c.cycle.phase_steps)
    n_steps = c.tasks_per_sequence * cycle + (c.tasks_per_sequence - 1) * int(round(np.mean(c.hold)))
    x = np.random.default_rng(0).uniform(-0.5, 0.5, (c.n_sequences, n_steps, s.network.n_in))
    net = new_network(c.model, c.n_sequences, s, seed=0, n_threads=c.n_threads, device=c.device)
    per_update = _timed(
        lambda: net.fit(x, n_updates=1, optimizer=s.optimizer, closed_loop=s.closed_loop, progress=False), repeats=2
    )
    found = []
    for stage in stages:
        ckpt = out / f"{stage}.npz"
        todo = max(0, int(s.n_updates) - (load_network(c.model, ckpt).n_updates_ if ckpt.exists() else 0))
        found.append(
            StageEstimate(
                stage,
                per_update * todo,
                f"{per_update:.3f} s per update of {c.n_sequences} × {n_steps} steps × {todo} updates",
            )
        )
    return found


def estimate_remaining(config: ViewpointConfig, out: Path, done: dict[str, bool]) -> list[StageEstimate]:
    """Estimates of the unfinished expensive stages (``done[stage]`` says which are finished) of
    the run of ``config`` in the folder ``out``, measured now on this machine (a few seconds; at
    the paper's sizes about ten)."""
    found: list[StageEstimate] = []
    if not done["dataset"]:
        found.append(_dataset(config))
    if not (done["cae"] and done["features"]):
        found += _cae(config, out, train=not done["cae"], encode=not done["features"])
    trainings = [s for s in ("mtrnn", "mtrnn_shuffled") if not done[s]]
    if trainings and config.model in TRAINED:  # the nearest-neighbour recaller is not trained: no cost to speak of
        found += _mtrnn(config, out, trainings)
    return found


def format_estimate(estimates: list[StageEstimate]) -> str:
    """The estimates as lines of text, with their total."""
    if not estimates:
        return "estimate: the expensive stages are done"
    total = sum(e.seconds for e in estimates)
    lines = [
        f"estimated time of the remaining stages on this machine: {_hms(total)} "
        "(sequences, evaluation and figures not included)"
    ]
    lines += [f"  {e.stage:9s} {_hms(e.seconds):>9s}  ({e.basis})" for e in estimates]
    return "\n".join(lines)


def _hms(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"
