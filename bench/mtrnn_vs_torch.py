"""Time devdraw's MTRNN against a plain PyTorch autograd MTRNN (devdraw.torch.MTRNNModule).

Measures, in one process, float32, two threads each (torch.set_num_threads(2), devdraw n_threads=2):

* seconds per training update (forward + BPTT + Adam over all full sequences) at
  (a) the ``drawing`` preset, 80 sequences x 100 steps, io 4, fast 20, slow 8, and
  (b) the ``seq2seq`` preset, 100 sequences x 1,800 steps, input 20, fast 180, slow 20;
* peak memory of one devdraw training update at (b) (and of torch's, for context), each in a fresh
  subprocess: growth of the peak resident set size over the resident size just before training;
* recognition of 6 sequences x 100 steps for 1,000 iterations (``drawing``, pen channels observed,
  joints masked): ``net.recognize(..., infer="both")`` against a torch loop running Adam on
  u0_fast / u0_slow with the weights frozen.

* the headline, paper 2's training size (b): devdraw's seconds per update against (i) its GEMM
  bound, the time the same update's matrix products take when run alone as plain GEMMs of exactly
  the engine's shapes (crates/mtrnn/src/engine.rs): per step and per thread's chunk of 50 sequences
  the forward drive W (200 x 220) . z (220 x 50) and readout W_out (20 x 180) . c_fast (180 x 50),
  the backward W_outT . d_out and W[:, x~]T (200 x 200) . e (200 x 50), and the two weight-gradient
  products over all steps, E . ZT (200 x 90,000 x 220) and D_out . C_fastT; timed with faer (the
  library the engine uses) on the same split of sequences between threads, by the Rust example
  ``crates/mtrnn/examples/gemm_bound.rs`` (needs cargo), and for comparison as torch GEMMs of the
  same shapes over the whole batch (100 columns) with the same threads, from Python; and (ii)
  an eipl-style torch eager ``BasicMTRNN`` (a loop of ``nn.Linear`` cells over time, autograd).

Both sides start from the same parameters (devdraw's initialisation, copied into torch). Each
figure is the median over several timed samples after a warm-up. Nothing is tuned to reach the
targets; they are printed beside the measurements.

Run: ``python bench/mtrnn_vs_torch.py`` (a few minutes), or ``--quick`` for a smoke run on smaller
sizes with fewer repeats (seconds).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from devdraw import MTRNN

N_THREADS = 2  # the setting the targets refer to; --threads changes it (the same on both sides)
LR = 0.01
BETAS = (0.9, 0.99)
GIB = 1024**3
MIB = 1024**2


@dataclass(frozen=True)
class Case:
    """One benchmark size: ``n_seq`` sequences of ``n_steps`` frames of ``n_io`` dimensions."""

    label: str
    preset: str
    n_seq: int
    n_steps: int
    n_io: int
    n_fast: int
    n_slow: int
    target: float  # wanted torch/devdraw ratio


CASES = {
    "a": Case("(a) drawing", "drawing", 80, 100, 4, 20, 8, target=20.0),
    "b": Case("(b) seq2seq", "seq2seq", 100, 1800, 20, 180, 20, target=4.0),
}
QUICK_B = replace(CASES["b"], n_seq=20, n_steps=200)
RECOGNITION = Case("recognition", "drawing", 6, 100, 4, 20, 8, target=float("nan"))
MEMORY_TARGET = 1 * GIB


def make_data(case: Case, seed: int = 0) -> np.ndarray:
    """Smooth random sequences (S, T, n) of sums of sinusoids inside the preset's output range."""
    rng = np.random.default_rng(seed)
    t = np.arange(case.n_steps)[None, :, None]
    freq = rng.uniform(0.01, 0.1, size=(case.n_seq, 1, case.n_io, 2))
    phase = rng.uniform(0, 2 * np.pi, size=freq.shape)
    wave = np.sin(2 * np.pi * freq * t[..., None] + phase).mean(-1)
    return 0.5 + 0.4 * wave if case.preset == "drawing" else 0.8 * wave


def devdraw_net(case: Case, n_sequences: int | None = None, seed: int = 0):
    """A float32 devdraw MTRNN for ``case`` (default time constants)."""
    from devdraw import MTRNN, MTRNNConfig

    if case.preset == "drawing":
        cfg = MTRNNConfig.drawing(case.n_io, case.n_fast, case.n_slow)
    else:
        cfg = MTRNNConfig.seq2seq(case.n_io, case.n_fast, case.n_slow)
    return MTRNN(cfg, n_sequences or case.n_seq, seed=seed, dtype="float32", n_threads=N_THREADS)


def torch_model(net: MTRNN):
    """devdraw.torch.MTRNNModule in float32 holding a copy of devdraw's parameters."""
    import torch
    from devdraw.torch import to_module

    return to_module(net, dtype=torch.float32)


def _samples(run, repeats: int, per_sample: int) -> list[float]:
    """Wall seconds per unit of work: ``run(per_sample)`` timed ``repeats`` times, divided by ``per_sample``."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run(per_sample)
        out.append((time.perf_counter() - t0) / per_sample)
    return out


def bench_updates(case: Case, repeats: int, per_sample: int) -> dict[str, float]:
    """Median seconds per training update of devdraw and of torch, and their first losses."""
    import torch

    x = make_data(case).astype(np.float32)
    net = devdraw_net(case)
    model = torch_model(net)
    opt = torch.optim.Adam(model.parameters(), lr=LR, betas=BETAS, eps=1e-8)
    xt = torch.from_numpy(x)
    torch_losses: list[float] = []

    def torch_run(k: int) -> None:
        for _ in range(k):
            opt.zero_grad()
            loss = model.loss(xt)
            loss.backward()
            opt.step()
            torch_losses.append(float(loss.detach()))

    def devdraw_run(k: int) -> None:
        net.fit(x, n_updates=k, optimizer="adam", lr=LR, betas=BETAS, progress=False)

    devdraw_run(1)  # warm-up; also the first loss, from the same parameters as torch's
    first_devdraw = float(np.asarray(net.history_)[0])
    torch_run(1)
    first_torch = torch_losses[0]
    d = _samples(devdraw_run, repeats, per_sample)
    t = _samples(torch_run, repeats, per_sample)
    return {
        "devdraw_s": statistics.median(d),
        "torch_s": statistics.median(t),
        "devdraw_range": (min(d), max(d)),
        "torch_range": (min(t), max(t)),
        "first_loss_devdraw": first_devdraw,
        "first_loss_torch": first_torch,
    }


def bench_recognition(n_iterations: int, repeats: int) -> dict[str, float]:
    """Seconds for one recognition of 6 x 100 frames (u0 only, Adam lr 0.05) by devdraw and torch."""
    import torch

    case = RECOGNITION
    x = make_data(case, seed=1).astype(np.float32)
    mask = np.array([0.0, 0.0, 1.0, 1.0], dtype=np.float32)  # joints unobserved, pen observed
    net = devdraw_net(case, n_sequences=CASES["a"].n_seq)
    model = torch_model(net)
    model.requires_grad_(False)
    xt = torch.from_numpy(x)
    mt = torch.from_numpy(mask)

    def torch_run(k: int) -> None:
        u0_fast = torch.zeros(case.n_seq, case.n_fast, requires_grad=True)
        u0_slow = torch.zeros(case.n_seq, case.n_slow, requires_grad=True)
        opt = torch.optim.Adam([u0_fast, u0_slow], lr=0.05, betas=BETAS, eps=1e-8)
        for _ in range(k):
            opt.zero_grad()
            model.loss(xt, mask=mt, u0_fast=u0_fast, u0_slow=u0_slow).backward()
            opt.step()

    def devdraw_run(k: int) -> None:
        net.recognize(x, mask=mask, n_iterations=k, lr=0.05, infer="both")

    devdraw_run(10)
    torch_run(10)
    d = _samples(lambda _: devdraw_run(n_iterations), repeats, 1)
    t = _samples(lambda _: torch_run(n_iterations), max(1, repeats // 2), 1)
    return {"devdraw_s": statistics.median(d), "torch_s": statistics.median(t)}


def _peak_rss_reset() -> bool:
    """Reset the kernel's peak-RSS counter (VmHWM) of this process; False where not supported."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _status_bytes(field: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise RuntimeError(f"{field} not in /proc/self/status")


def memory_probe(impl: str, case: Case) -> dict[str, float]:
    """Run in a fresh process: peak RSS growth of one training update of ``impl`` at ``case``."""
    x = make_data(case).astype(np.float32)
    if impl == "devdraw":
        net = devdraw_net(case)

        def update() -> None:
            net.fit(x, n_updates=1, optimizer="adam", lr=LR, betas=BETAS, progress=False)
    else:
        import torch

        torch.set_num_threads(N_THREADS)
        model = torch_model(devdraw_net(case))
        opt = torch.optim.Adam(model.parameters(), lr=LR, betas=BETAS, eps=1e-8)
        xt = torch.from_numpy(x)

        def update() -> None:
            opt.zero_grad()
            model.loss(xt).backward()
            opt.step()

    rss_before = _status_bytes("VmRSS")
    exact = _peak_rss_reset()
    update()
    if exact:
        peak = _status_bytes("VmHWM")
    else:  # ru_maxrss is the lifetime peak, in KiB on Linux: an upper bound
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {"rss_before": rss_before, "peak": peak, "growth": peak - rss_before, "exact": exact}


def run_memory_probe(impl: str, case: Case) -> dict[str, float]:
    """:func:`memory_probe` in a fresh subprocess (so earlier allocations do not mask the peak)."""
    cmd = [sys.executable, __file__, "--memory-probe", impl, "--case-json", json.dumps(asdict(case))]
    cmd += ["--threads", str(N_THREADS)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"memory probe {impl} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


GEMM_TARGET = 0.9  # wanted fraction of the GEMM bound at the headline size
EIPL_TARGET = 6.0  # wanted eipl-style torch / devdraw ratio there
ROOT = Path(__file__).resolve().parents[1]


def eipl_model(case: Case):
    """An eipl-style ``BasicMTRNN``: an ``MTRNNCell`` of ``nn.Linear`` layers (i2f, f2f, s2f, f2s,
    s2s) stepped in a Python loop, a ``tanh(h2y(h_fast))`` readout, as in eipl's ``BasicMTRNN``
    (github.com/ogata-lab/eipl, eipl/model/BasicMTRNN.py), with devdraw's seq2seq time constants."""
    import torch
    from torch import nn

    fast_tau, slow_tau = 2.0, 64.0

    class MTRNNCell(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.i2f = nn.Linear(case.n_io, case.n_fast, bias=False)
            self.f2f = nn.Linear(case.n_fast, case.n_fast, bias=False)
            self.f2s = nn.Linear(case.n_fast, case.n_slow, bias=True)
            self.s2s = nn.Linear(case.n_slow, case.n_slow, bias=False)
            self.s2f = nn.Linear(case.n_slow, case.n_fast, bias=True)

        def forward(self, x, state):
            h_f, h_s, u_f, u_s = state
            u_f = (1.0 - 1.0 / fast_tau) * u_f + 1.0 / fast_tau * (self.i2f(x) + self.f2f(h_f) + self.s2f(h_s))
            u_s = (1.0 - 1.0 / slow_tau) * u_s + 1.0 / slow_tau * (self.f2s(h_f) + self.s2s(h_s))
            return torch.tanh(u_f), torch.tanh(u_s), u_f, u_s

    class BasicMTRNN(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.mtrnn = MTRNNCell()
            self.h2y = nn.Linear(case.n_fast, case.n_io)

        def forward(self, x, state):
            state = self.mtrnn(x, state)
            return torch.tanh(self.h2y(state[0])), state

    torch.manual_seed(0)
    return BasicMTRNN()


def bench_eipl(case: Case, x: np.ndarray, repeats: int) -> float:
    """Median seconds per Adam update of :func:`eipl_model` on x (S, T, n), teacher forcing, MSE of
    the predictions of x_1 ... x_{T-1} (eipl's training loop)."""
    import torch

    model = eipl_model(case)
    opt = torch.optim.Adam(model.parameters(), lr=LR, betas=BETAS, eps=1e-8)
    xt = torch.from_numpy(x)
    s = xt.shape[0]

    def run(k: int) -> None:
        for _ in range(k):
            opt.zero_grad()
            zeros_f, zeros_s = torch.zeros(s, case.n_fast), torch.zeros(s, case.n_slow)
            state = (zeros_f, zeros_s, zeros_f, zeros_s)
            ys = []
            for t in range(xt.shape[1] - 1):
                y, state = model(xt[:, t], state)
                ys.append(y)
            loss = torch.mean((torch.stack(ys, dim=1) - xt[:, 1:]) ** 2)
            loss.backward()
            opt.step()

    run(1)
    return statistics.median(_samples(run, repeats, 1))


READOUT_BLOCK = 32  # crates/mtrnn/src/engine.rs's READOUT_BLOCK; --readout-block 1: one per step


def faer_gemm_bound(case: Case, repeats: int) -> dict[str, float] | None:
    """The GEMM bound timed with faer by crates/mtrnn/examples/gemm_bound.rs (None without cargo)."""
    sizes = [case.n_seq, case.n_steps, case.n_io, case.n_fast, case.n_slow, N_THREADS, repeats, READOUT_BLOCK]
    cmd = ["cargo", "run", "-q", "--release", "-p", "mtrnn", "--example", "gemm_bound", "--"]
    try:
        done = subprocess.run(cmd + [str(v) for v in sizes], cwd=ROOT, capture_output=True, text=True, check=False)
    except FileNotFoundError:
        return None
    if done.returncode != 0:
        print(f"  (faer GEMM bound unavailable: {done.stderr.strip().splitlines()[-1:]})")
        return None
    return json.loads(done.stdout.strip().splitlines()[-1])


def torch_gemm_bound(case: Case, repeats: int) -> float:
    """Median seconds of the same update's products as torch GEMMs over the whole batch (rows =
    sequences), the per-step ones in a Python loop with ``out=`` (so it includes torch's per-call
    overhead, a few microseconds a call)."""
    import torch

    s, t, nx, nf = case.n_seq, case.n_steps, case.n_io, case.n_fast
    nr = nf + case.n_slow
    nz = nx + nr
    g = torch.Generator().manual_seed(0)
    w, wo = torch.randn(nr, nz, generator=g) * 0.05, torch.randn(nx, nf, generator=g) * 0.05
    z, e = torch.randn(t, s, nz, generator=g), torch.randn(t, s, nr, generator=g)
    dout = torch.randn(t, s, nx, generator=g)
    wt, wot, wx = w.t().contiguous(), wo.t().contiguous(), w[:, nx:].contiguous()
    drive, y, gz, gzf = torch.empty(s, nr), torch.empty(s, nx), torch.empty(s, nr), torch.empty(s, nf)
    z_all, e_all, d_all = z.reshape(t * s, nz), e.reshape(t * s, nr), dout.reshape(t * s, nx)
    gw, gwo = torch.empty(nr, nz), torch.empty(nx, nf)

    def once() -> None:
        for k in range(t):
            if k > 0:
                torch.mm(z[k - 1], wt, out=drive)
            torch.mm(z[k, :, nx : nx + nf], wot, out=y)
        for k in range(t - 1, -1, -1):
            torch.mm(dout[k], wo, out=gzf)
            if k > 0:
                torch.mm(e[k - 1], wx, out=gz)
        torch.mm(e_all[: (t - 1) * s].t(), z_all[: (t - 1) * s], out=gw)
        torch.mm(d_all.t(), z_all[:, nx : nx + nf], out=gwo)

    once()
    return statistics.median(_samples(lambda _: once(), repeats, 1))


def headline(case: Case, repeats: int) -> None:
    """Paper 2's training size: devdraw's update against its GEMM bound and eipl-style torch."""
    print(f"headline: one Adam update at paper 2's training size {_shape(case)}, seq2seq, float32")
    x = make_data(case).astype(np.float32)
    net = devdraw_net(case)
    per_sample = 4

    def devdraw_run(k: int) -> None:
        net.fit(x, n_updates=k, optimizer="adam", lr=LR, betas=BETAS, progress=False)

    # Interleaved (bound, devdraw) pairs, so that a change of the machine's load between them
    # moves both; the fraction is the median of the pairs' ratios.
    devdraw_run(1)
    pairs: list[tuple[float, float]] = []
    faer: list[dict[str, float]] = []
    d: list[float] = []
    for _ in range(repeats):
        f = faer_gemm_bound(case, 1)
        d.append(_samples(devdraw_run, 1, per_sample)[0])
        if f is not None:
            faer.append(f)
            pairs.append((f["products_s"], d[-1]))
    tg = torch_gemm_bound(case, repeats)
    eipl = bench_eipl(case, x, max(1, repeats - 1))
    dd = statistics.median(d)
    print(f"  devdraw: {dd:.4f} s/update (median of {repeats} x {per_sample} updates, {min(d):.4f}-{max(d):.4f})")
    if faer:
        b = statistics.median(f["products_s"] for f in faer)
        best = sorted(faer, key=lambda f: f["products_s"])[len(faer) // 2]
        faer_samples = ", ".join(f"{f['products_s']:.4f}" for f in faer)
        print(
            f"  GEMM bound, faer (same shapes and thread split, readout block {READOUT_BLOCK}, "
            f"{best['gflop']:.1f} GFLOP): {b:.4f} s "
            f"(forward {best['forward_s']:.4f}, backward {best['backward_s']:.4f}, weights {best['weights_s']:.4f}; "
            f"{best['gflop'] / b:.0f} GFLOP/s; median of {len(faer)} runs, each just before a devdraw sample: "
            f"{faer_samples})"
        )
        frac = statistics.median(bound / dev for bound, dev in pairs)
        print(
            f"  fraction of the faer GEMM bound reached: {frac:.1%}  "
            f"(target >= {GEMM_TARGET:.0%}; median of the pairs' ratios)"
        )
    print(f"  GEMM bound, torch {N_THREADS} threads, whole batch, Python loop: {tg:.4f} s -> fraction {tg / dd:.1%}")
    print(
        f"  eipl-style torch eager BasicMTRNN: {eipl:.4f} s/update -> {eipl / dd:.1f}x devdraw  "
        f"(target >= {EIPL_TARGET:g}x)"
    )


DRAWING_EIPL_TARGET = 50.0  # issue 11: wanted eipl-style torch / devdraw ratio at (a)


def drawing_case(case: Case) -> None:
    """Paper 1's training size (a): devdraw's update against MTRNNModule and an eipl-style
    ``BasicMTRNN`` eager loop of the same sizes, side by side in this process."""
    r = bench_updates(case, 7, 20)
    x = make_data(case).astype(np.float32)
    eipl = bench_eipl(case, x, 7)
    dd = r["devdraw_s"]
    print(f"{case.label} {_shape(case)}, float32, {N_THREADS} thread(s) each")
    print(
        f"  devdraw: {dd * 1e3:.3f} ms/update "
        f"(samples {r['devdraw_range'][0] * 1e3:.3f}-{r['devdraw_range'][1] * 1e3:.3f})"
    )
    print(f"  MTRNNModule (devdraw.torch): {r['torch_s'] * 1e3:.3f} ms/update -> {r['torch_s'] / dd:.1f}x devdraw")
    print(
        f"  eipl-style torch eager BasicMTRNN: {eipl * 1e3:.3f} ms/update -> {eipl / dd:.1f}x devdraw  "
        f"(target >= {DRAWING_EIPL_TARGET:g}x)"
    )


def _shape(case: Case) -> str:
    return f"{case.n_seq}x{case.n_steps}, {case.n_io}/{case.n_fast}/{case.n_slow}"


def main(argv: list[str] | None = None) -> None:
    global N_THREADS, READOUT_BLOCK
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="smoke run: (b) at 20x200, fewer repeats")
    parser.add_argument("--threads", type=int, default=N_THREADS, help="threads for each side (default 2)")
    parser.add_argument("--no-memory", action="store_true", help="skip the memory subprocesses")
    parser.add_argument("--no-recognition", action="store_true", help="skip the recognition timing")
    parser.add_argument("--headline-only", action="store_true", help="only the paper-size headline")
    parser.add_argument(
        "--drawing-only",
        action="store_true",
        help=(
            "only paper 1's training size (a), against MTRNNModule and an eipl-style loop "
            "(use --threads 1: one run per core)"
        ),
    )
    parser.add_argument(
        "--readout-block",
        type=int,
        default=READOUT_BLOCK,
        help="steps per readout product in the faer GEMM bound (1: per step, the engine before blocking)",
    )
    parser.add_argument("--memory-probe", choices=["devdraw", "torch"], help=argparse.SUPPRESS)
    parser.add_argument("--case-json", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    N_THREADS = args.threads
    READOUT_BLOCK = args.readout_block

    if args.memory_probe:
        print(json.dumps(memory_probe(args.memory_probe, Case(**json.loads(args.case_json)))))
        return

    import torch

    torch.set_num_threads(N_THREADS)
    cases = [CASES["a"], QUICK_B if args.quick else CASES["b"]]
    plan = {"a": (3, 5) if args.quick else (7, 10), "b": (2, 1) if args.quick else (3, 1)}
    print(f"devdraw MTRNN vs torch {torch.__version__} autograd: float32, {N_THREADS} threads each")
    load = os.getloadavg()[0]
    print(f"machine: {os.cpu_count()} CPUs, load average {load:.2f} at start")
    if load + N_THREADS > (os.cpu_count() or 1):
        print(
            "WARNING: the CPUs are oversubscribed; torch's intra-op thread pool degrades badly when its "
            "threads are descheduled, so ratios measured now overstate devdraw's lead (try --threads 1)"
        )
    if args.drawing_only:
        drawing_case(CASES["a"])
        return
    headline(QUICK_B if args.quick else CASES["b"], repeats=2 if args.quick else 5)
    if args.headline_only:
        return
    print(f"{'case':<38}{'devdraw s/upd':>15}{'torch s/upd':>15}{'torch/devdraw':>15}{'target':>10}")
    for key, case in zip(("a", "b"), cases, strict=True):
        repeats, per_sample = plan[key]
        r = bench_updates(case, repeats, per_sample)
        ratio = r["torch_s"] / r["devdraw_s"]
        name = f"{case.label} {_shape(case)}"
        target = f">= {case.target:g}x"
        print(f"{name:<38}{r['devdraw_s']:>15.5f}{r['torch_s']:>15.5f}{ratio:>14.1f}x{target:>10}")
        rel = abs(r["first_loss_devdraw"] - r["first_loss_torch"]) / abs(r["first_loss_torch"])
        print(
            f"{'':<4}samples devdraw {r['devdraw_range'][0]:.5f}-{r['devdraw_range'][1]:.5f} s, torch "
            f"{r['torch_range'][0]:.5f}-{r['torch_range'][1]:.5f} s; first loss devdraw "
            f"{r['first_loss_devdraw']:.6g}, torch {r['first_loss_torch']:.6g} (rel diff {rel:.1e})"
        )

    if not args.no_recognition:
        n_it = 50 if args.quick else 1000
        r = bench_recognition(n_it, repeats=2 if args.quick else 3)
        name = f"recognition {RECOGNITION.n_seq}x{RECOGNITION.n_steps}, {n_it} it, s/run"
        print(f"{name:<38}{r['devdraw_s']:>15.4f}{r['torch_s']:>15.4f}{r['torch_s'] / r['devdraw_s']:>14.1f}x{'':>10}")

    if not args.no_memory:
        case = cases[1]
        for impl in ("devdraw", "torch"):
            m = run_memory_probe(impl, case)
            how = "VmHWM" if m["exact"] else "ru_maxrss (upper bound)"
            target = f"  (target < {MEMORY_TARGET / GIB:g} GiB)" if impl == "devdraw" else ""
            print(
                f"peak memory of one update at {case.label} {_shape(case)}, {impl}: "
                f"+{m['growth'] / MIB:.0f} MiB over {m['rss_before'] / MIB:.0f} MiB before [{how}]{target}"
            )


if __name__ == "__main__":
    main()
