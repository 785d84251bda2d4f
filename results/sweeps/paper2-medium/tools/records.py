"""Writes a sweep results record (results/<key>.json) for every run of examples/paper2-medium.toml
whose run folder holds a finished summary.json: the runs of this session ran as single
`devdraw viewpoint --medium` invocations at the sweep's run paths, and the seed-0 runs' folders were
lost with the machine, so their records are rebuilt from the committed summary.json. Each record's
config is the spec's (checked against the run's config.json), so `devdraw sweep --report` accepts it.

    python results/sweeps/paper2-medium/tools/records.py examples/paper2-medium.toml SWEEP results/sweeps/paper2-medium
    devdraw sweep examples/paper2-medium.toml --out SWEEP --report

(SWEEP: the sweep folder whose runs/<variant>/default/seed<N>/ hold the run folders.)"""

import sys
import time
from pathlib import Path

from devdraw.io import read_json, write_json
from devdraw.sweep.experiments import experiment
from devdraw.sweep.runner import RESULT_FORMAT, config_record, result_path
from devdraw.sweep.spec import load_spec
from devdraw.viewpoint.learning import RUNTIME_KEYS

spec_path, out, committed = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
spec = load_spec(spec_path)
exp = experiment(spec.experiment)
for r in spec.runs():
    c = exp.config(spec, r)
    for base, how in (
        (out / "runs" / r.key, "run here"),
        (committed / "runs" / r.key, "rebuilt from the committed summary.json"),
    ):
        if (base / "summary.json").exists() and (base / "config.json").exists():
            cfg = read_json(base / "config.json")
            want = c.to_dict()
            differ = sorted(k for k in set(cfg) & set(want) - set(RUNTIME_KEYS) if cfg[k] != want[k])
            if differ:
                raise SystemExit(f"{base}: config differs from the spec's in {differ}")
            summary = read_json(base / "summary.json")
            t = read_json(base / "timings.json") if (base / "timings.json").exists() else {}
            rec = {
                "format": RESULT_FORMAT,
                "run": r.describe(),
                "config": config_record(c),
                "result": {"summary": summary, "wall_time_s": float(t.get("stages_total_s", 0.0))},
                "folder": str(base),
                "backend": f"single run ({how})",
                "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            }
            write_json(result_path(out, r), rec)
            print(f"{r.key}: {how}")
            break
    else:
        print(f"{r.key}: not finished")
