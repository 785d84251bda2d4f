# python results/paper1/ablation-nearest/run.py [OUT]   (from the repository root; default OUT runs/p1-ablation-nearest)
"""Every variant of devdraw.drawing.ablation.ABLATIONS with today's defaults (recognition from the
nearest learned state), 10 seeds per arm, both arms: one folder per variant, so a run that is
stopped keeps the variants it finished and goes on from the next one when started again; then
ablation.md and ablation.json over every finished variant, in ABLATIONS' order, into OUT (each
variant's folder holds its own ablation.csv). It predates write_ablation's own resume (since 1b8591a
`devdraw drawing --seeds 10 --ablation` resumes too) and stays as the script that made these
results, the per-variant times in times.json included."""

import sys
import time
from pathlib import Path

from devdraw.drawing.ablation import ABLATIONS, ablation_markdown, write_ablation
from devdraw.io import read_json, write_json, write_text

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/p1-ablation-nearest")
if __name__ == "__main__":
    times = read_json(out / "times.json") if (out / "times.json").exists() else {}
    for i, (name, overrides) in enumerate(ABLATIONS.items()):
        folder = out / f"{i:02d}"
        if (folder / "ablation.json").exists():
            continue
        t0 = time.perf_counter()
        write_ablation({name: overrides}, seeds=10, out=folder, progress=False)
        times[name] = time.perf_counter() - t0
        write_json(out / "times.json", times)
        print(f"{name}: {times[name]:.0f} s", flush=True)
    table = {}
    for i in range(len(ABLATIONS)):
        if (out / f"{i:02d}" / "ablation.json").exists():
            table.update(read_json(out / f"{i:02d}" / "ablation.json"))
    write_json(out / "ablation.json", table)
    write_text(out / "ablation.md", ablation_markdown(table))
    print(f"{len(table)} of {len(ABLATIONS)} variants in {out / 'ablation.md'}")
