"""The machine a number was measured on: CPU model, usable cores, the vector and matrix units
that change kernel speed (AVX2, AVX-512, AVX-512-BF16, AMX), memory. Every reported timing
carries this line (the CPU changes between machines, and with it every rate)."""

from __future__ import annotations

import os
import platform
import subprocess
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["Machine", "cpu_flags", "describe", "one_line", "code_version"]

_UNITS = (("avx2", "AVX2"), ("avx512f", "AVX-512"), ("avx512_bf16", "AVX-512-BF16"), ("amx_tile", "AMX"))


def _cpuinfo() -> tuple[str, set[str]]:
    model, flags = platform.processor() or platform.machine(), set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and value.strip():
                model = value.strip()
            elif key.strip() == "flags":
                flags = set(value.split())
                break
    except OSError:
        pass
    return model, flags


def cpu_flags() -> set[str]:
    """The CPU flags of ``/proc/cpuinfo``'s first processor (empty where it cannot be read)."""
    return _cpuinfo()[1]


@dataclass(frozen=True)
class Machine:
    """This machine: CPU model, usable cores, vector/matrix units, memory, operating system."""

    cpu: str
    cores: int
    units: tuple[str, ...]
    memory_gib: float
    system: str

    def to_dict(self) -> dict[str, object]:
        return asdict(self)

    def one_line(self) -> str:
        """E.g. ``Intel(R) Xeon(R) Processor, 2 cores, AVX2 AVX-512 AVX-512-BF16 AMX, 23.5 GiB``."""
        return f"{self.cpu}, {self.cores} cores, {' '.join(self.units) or 'no AVX2'}, {self.memory_gib} GiB"


def describe() -> Machine:
    """This machine, read from ``/proc/cpuinfo`` and the OS."""
    from devdraw.pool import default_workers

    model, flags = _cpuinfo()
    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    except (ValueError, OSError, AttributeError):
        memory = float("nan")
    return Machine(
        model,
        default_workers(),
        tuple(name for flag, name in _UNITS if flag in flags),
        round(memory, 1),
        f"{platform.system()} {platform.release()}",
    )


def one_line() -> str:
    """:meth:`Machine.one_line` of this machine."""
    return describe().one_line()


def code_version() -> dict[str, object]:
    """The code a number was computed with: devdraw's ``version`` and, where the package runs from a
    git checkout (``PYTHONPATH=python``, an editable install), its ``commit`` and whether tracked
    files differed from it (``dirty``); both None for an installed wheel."""
    from devdraw._core import __version__

    out: dict[str, object] = {"version": __version__, "commit": None, "dirty": None}
    root = Path(__file__).resolve().parents[2]
    if not (root / ".git").exists():
        return out
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        status = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return out
    if head.returncode == 0:
        out["commit"] = head.stdout.strip()
        out["dirty"] = bool(status.stdout.strip()) if status.returncode == 0 else None
    return out
