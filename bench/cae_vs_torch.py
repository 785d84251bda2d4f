"""Time devdraw's CAE training step against a plain torch module of Table 1's shapes.

In one process, with the same threads on both sides (default 2), images per second of one training
update (forward, loss, backward, Adam) of ``--batch`` images (default 200, the paper's):

* **plain torch**: an ``nn.Sequential`` of Table 1's layers (symmetric paddings and
  ``output_padding`` chosen so the shapes match; devdraw's exact asymmetric paddings are not what a
  researcher would write), trained the plain way: the whole data set as one float32 tensor in
  memory, a random batch indexed out of it, ``F.mse_loss``, ``loss.backward()``, Adam — in each
  configuration: float32 NCHW, float32 channels-last, bf16 autocast + channels-last;
* **devdraw**: ``CAE.fit`` (uint8 recordings, windows of 10 consecutive frames, the slow penalty,
  the background batch pipeline), ``precision="float32"``, ``"bfloat16"`` and ``"auto"`` (what
  this machine picks);
* **GEMM rates**: float32 ``torch.mm`` at 2048³ and at the im2col shapes of the CAE's
  convolutions (and bfloat16 at 2048³ where the CPU has it), to give the fraction of the
  machine's GEMM rate each configuration reaches. The FLOPs of one update are counted from the
  layer shapes (:func:`update_flops`).

bf16 rows run only where the CPU has AMX or AVX-512-BF16 (``--all`` runs them anyway). Each figure
is the median (and the best) over ``--repeats`` samples of ``--updates`` updates, the
configurations interleaved, after a warm-up. A devdraw sample is one ``fit`` of ``updates + 1``
updates timed from the end of its first update to the end of its last (steady state: the start
of ``fit`` and its first batch are not counted, every later wait for data is). devdraw's
``tune_allocator`` (glibc malloc keeps freed memory: no page faults per update) is applied to
the whole process from the start, so both sides have it; ``--default-malloc`` leaves malloc as it
is for both. ``--quick``: a smoke run (batch 40, fewer repeats). Not a test: it asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))

import torch  # noqa: E402
from devdraw.viewpoint.learning.cae import CAE, CAEConfig, cpu_has_fast_bf16, resolve_precision, tune_allocator  # noqa: E402
from torch import nn  # noqa: E402
from torch.nn import functional as F  # noqa: E402


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.partition(":")[2].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def cpu_flags() -> list[str]:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    have = set(line.partition(":")[2].split())
                    return [x for x in ("avx512f", "avx512_bf16", "amx_bf16", "amx_tile") if x in have]
    except OSError:
        pass
    return []


def update_flops(config: CAEConfig, batch: int) -> tuple[float, float]:
    """(forward, update) floating-point operations of ``batch`` images: a convolution (or its
    transpose) costs 2 · out_pixels · C_out · C_in · kh · kw per image (the transpose that of the
    convolution it mirrors), a linear layer 2 · in · out; the backward pass computes the gradient
    of the input and of the weights, each as much as the forward, except the first convolution's
    input gradient (not needed)."""
    c = config
    chans = [c.image_shape[2], *c.conv_channels]
    convs = []
    for i, ((oh, ow), (kh, kw)) in enumerate(zip(c.conv_shapes, c.kernels, strict=True)):
        convs.append(2.0 * oh * ow * chans[i + 1] * chans[i] * kh * kw)
    f, h, z = c.flat_size, c.hidden, c.n_features
    linears = 2.0 * (f * h + h * z + z * h + h * f)
    forward = 2 * sum(convs) + linears  # encoder and the mirrored decoder
    update = 3 * forward - convs[0]
    return forward * batch, update * batch


class PlainCAE(nn.Module):
    """Table 1 written the plain way: Conv2d / ConvTranspose2d with symmetric padding (and
    output_padding) giving Table 1's shapes, ReLU, tanh on the features and the image."""

    def __init__(self) -> None:
        super().__init__()
        self.enc = nn.Sequential(
            nn.Conv2d(3, 16, 4, 2, padding=1),
            nn.ReLU(),
            nn.Conv2d(16, 32, 4, 2, padding=1),
            nn.ReLU(),
            nn.Conv2d(32, 64, (6, 8), (3, 4), padding=(2, 2)),
            nn.ReLU(),
            nn.Conv2d(64, 128, 10, 5, padding=3),
            nn.ReLU(),
            nn.Flatten(),
            nn.Linear(512, 250),
            nn.ReLU(),
            nn.Linear(250, 10),
            nn.Tanh(),
        )
        self.dec = nn.Sequential(
            nn.Linear(10, 250),
            nn.ReLU(),
            nn.Linear(250, 512),
            nn.ReLU(),
            nn.Unflatten(1, (128, 2, 2)),
            nn.ConvTranspose2d(128, 64, 10, 5, padding=3, output_padding=1),
            nn.ReLU(),
            nn.ConvTranspose2d(64, 32, (6, 8), (3, 4), padding=(2, 2), output_padding=(1, 0)),
            nn.ReLU(),
            nn.ConvTranspose2d(32, 16, 4, 2, padding=1),
            nn.ReLU(),
            nn.ConvTranspose2d(16, 3, 4, 2, padding=1),
            nn.Tanh(),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.dec(self.enc(x))


def plain_step(data: torch.Tensor, batch: int, channels_last: bool, bf16: bool, seed: int = 0) -> Callable[[], None]:
    """One plain training update per call, on a random batch of ``data`` (N, 3, 120, 160) float32."""
    torch.manual_seed(seed)
    model = PlainCAE()
    fmt = torch.channels_last if channels_last else torch.contiguous_format
    model = model.to(memory_format=fmt)
    opt = torch.optim.Adam(model.parameters(), lr=1e-3, betas=(0.9, 0.99))
    src = data.contiguous(memory_format=fmt)
    gen = torch.Generator().manual_seed(seed)

    def step() -> None:
        idx = torch.randint(0, len(src), (batch,), generator=gen)
        x = src[idx].contiguous(memory_format=fmt)
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            y = model(x)
        loss = F.mse_loss(y.float(), x)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    return step


def gemm_rate(m: int, k: int, n: int, dtype: torch.dtype = torch.float32, min_seconds: float = 0.5) -> float:
    """FLOP/s of ``torch.mm`` (m × k) · (k × n), the best of a few timed loops after a warm-up."""
    a = torch.randn(m, k).to(dtype)
    b = torch.randn(k, n).to(dtype)
    torch.mm(a, b)
    best = 0.0
    for _ in range(3):
        reps, t0 = 0, time.perf_counter()
        while True:
            torch.mm(a, b)
            reps += 1
            dt = time.perf_counter() - t0
            if dt >= min_seconds / 3:
                break
        best = max(best, 2.0 * m * k * n * reps / dt)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: batch 40, 2 repeats of 2 updates")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--batch", type=int, default=None, help="images per update (default 200; --quick 40)")
    ap.add_argument("--updates", type=int, default=None, help="updates per timed sample (default 3)")
    ap.add_argument("--repeats", type=int, default=None, help="timed samples per configuration (default 5)")
    ap.add_argument("--all", action="store_true", help="bf16 rows even where the CPU has no native bf16")
    ap.add_argument("--json", type=Path, default=None, help="also write the figures here")
    ap.add_argument(
        "--default-malloc",
        action="store_true",
        help="leave glibc's malloc as it is (DEVDRAW_MALLOC_TUNING=0) instead of devdraw's tune_allocator "
        "for the whole process, both sides",
    )
    args = ap.parse_args()
    if args.default_malloc:
        os.environ["DEVDRAW_MALLOC_TUNING"] = "0"
    tuned = tune_allocator()  # devdraw's fit would do it anyway: the same for both sides from the start
    batch = args.batch or (40 if args.quick else 200)
    n_upd = args.updates or (2 if args.quick else 3)
    repeats = args.repeats or (2 if args.quick else 5)
    torch.set_num_threads(args.threads)
    fast_bf16 = cpu_has_fast_bf16()
    bf16_rows = fast_bf16 or args.all
    print(
        f"CPU: {cpu_model()}; {os.cpu_count()} CPUs; flags {' '.join(cpu_flags()) or '-'}; "
        f"native bf16: {fast_bf16}; torch {torch.__version__}; {args.threads} threads; "
        f"load average {os.getloadavg()[0]:.2f}; malloc tuned (both sides): {tuned}"
    )
    print(f"devdraw precision='auto' resolves to {resolve_precision('auto', torch.device('cpu'))}")

    cfg = CAEConfig.paper()
    fwd, upd = update_flops(cfg, batch)
    print(f"FLOPs of one update of {batch} images: forward {fwd / 1e9:.1f} G, update {upd / 1e9:.1f} G")

    # GEMM rates
    gemms = {"2048^3": (2048, 2048, 2048)}
    # im2col shapes of the convolutions at this batch: (B·out_pixels) × (C_in·kh·kw) · (… × C_out)
    chans = [cfg.image_shape[2], *cfg.conv_channels]
    for i, ((oh, ow), (kh, kw)) in enumerate(zip(cfg.conv_shapes, cfg.kernels, strict=True)):
        gemms[f"conv{i + 1}"] = (batch * oh * ow, chans[i] * kh * kw, chans[i + 1])
    rates = {name: gemm_rate(*shape) for name, shape in gemms.items()}
    for name, r in rates.items():
        m, k, n = gemms[name]
        print(f"  fp32 GEMM {name:7s} {m}x{k}x{n}: {r / 1e9:7.1f} GFLOP/s")
    bf16_gemm = gemm_rate(2048, 2048, 2048, torch.bfloat16) if bf16_rows else float("nan")
    if bf16_rows:
        print(f"  bf16 GEMM 2048^3: {bf16_gemm / 1e9:7.1f} GFLOP/s")
    peak = rates["2048^3"]

    # data: 8 recordings of 60 frames of smooth random images
    rng = np.random.default_rng(0)
    n_rec, n_t = 8, 60
    base = rng.integers(0, 256, (n_rec, 1, 120, 160, 3)).astype(np.float32)
    drift = rng.normal(0, 3, (n_rec, n_t, 1, 1, 3)).cumsum(axis=1)
    frames = np.clip(base + drift, 0, 255).astype(np.uint8)
    flat = (
        torch.from_numpy(frames.reshape(-1, 120, 160, 3)).permute(0, 3, 1, 2).float().div(127.5).sub(1.0).contiguous()
    )

    steps: dict[str, Callable[[], None]] = {
        "torch fp32 NCHW": plain_step(flat, batch, channels_last=False, bf16=False),
        "torch fp32 channels-last": plain_step(flat, batch, channels_last=True, bf16=False),
    }
    if bf16_rows:
        steps["torch bf16 autocast + channels-last"] = plain_step(flat, batch, channels_last=True, bf16=True)
    caes: dict[str, CAE] = {}
    precisions = ["float32", "bfloat16", "auto"] if bf16_rows else ["float32", "auto"]
    for p in precisions:
        cae = CAE(cfg, seed=0, n_threads=args.threads, precision=p)
        caes[f"devdraw {p}" + (f" (= {cae.precision})" if p == "auto" else "")] = cae

    def devdraw_step(cae: CAE) -> Callable[[], None]:
        def run() -> None:
            cae.fit(frames, n_updates=1, batch_size=batch, window=10, progress=False)

        return run

    def devdraw_seconds(cae: CAE, n: int) -> float:
        """Seconds of ``n`` updates in steady state: one fit of n + 1 updates, timed from the end
        of its first update to the end of its last (so its start, the first batch before the
        pipeline runs ahead, is not counted; every later wait for data is)."""
        stamps: list[float] = []
        cae.fit(
            frames,
            n_updates=n + 1,
            batch_size=batch,
            window=10,
            progress=False,
            callback=lambda _k, _l: stamps.append(time.perf_counter()) and None,
        )
        return stamps[-1] - stamps[0]

    for name, cae in caes.items():
        steps[name] = devdraw_step(cae)
    for step in steps.values():  # warm-up
        step()
    samples: dict[str, list[float]] = {name: [] for name in steps}
    wait0 = {name: (c.data_wait_seconds_, c.seconds_) for name, c in caes.items()}
    for _ in range(repeats):
        for name, step in steps.items():
            if name in caes:
                dt = devdraw_seconds(caes[name], n_upd)
            else:
                t0 = time.perf_counter()
                for _ in range(n_upd):
                    step()
                dt = time.perf_counter() - t0
            samples[name].append(batch * n_upd / dt)
    best_plain = max(statistics.median(v) for k, v in samples.items() if k.startswith("torch"))
    print(
        f"\nimages/s, median [best] of {repeats} x {n_upd} updates of {batch} images "
        f"(FLOP rate and fraction of fp32 2048^3 GEMM at the median)"
    )
    out: dict[str, object] = {
        "cpu": cpu_model(),
        "flags": cpu_flags(),
        "threads": args.threads,
        "batch": batch,
        "malloc_tuned": tuned,
        "update_gflop": upd / 1e9,
        "gemm_gflops": {k: v / 1e9 for k, v in rates.items()},
        "bf16_gemm_gflops": bf16_gemm / 1e9,
        "rows": {},
    }
    rows: dict[str, object] = {}
    for name, v in samples.items():
        rate = statistics.median(v)
        flops = rate / batch * upd
        extra = ""
        if name in caes:
            c = caes[name]
            w, s = c.data_wait_seconds_ - wait0[name][0], c.seconds_ - wait0[name][1]
            extra = f"  data wait {100 * w / s:.1f} % (of whole fits)"
            rows[name] = {"images_per_s": rate, "best_images_per_s": max(v), "data_wait_fraction": w / s}
        else:
            rows[name] = {"images_per_s": rate, "best_images_per_s": max(v)}
        print(
            f"  {name:38s} {rate:6.1f} [{max(v):6.1f}] img/s  {flops / 1e9:6.1f} GFLOP/s  {flops / peak:5.2f} of GEMM"
            f"  {rate / best_plain:4.2f}x best torch{extra}"
        )
    auto = next(k for k in caes if k.startswith("devdraw auto"))
    print(f"\ndevdraw auto / best plain torch: {statistics.median(samples[auto]) / best_plain:.2f}x")
    out["rows"] = rows
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
