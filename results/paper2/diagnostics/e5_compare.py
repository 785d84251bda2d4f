"""E5: which of the two world changes moves the imitation of unseen combinations? Reads the three
runs of ``examples/paper2-e5.toml``'s sweep (seed 0, medium profile, fair mode) and writes, per
run and condition, the action accuracy with its cluster-bootstrap interval and the shuffled
control's, and for each one-change run its paired difference to ``both``.

    python results/paper2/diagnostics/e5_compare.py SWEEP_FOLDER OUT_JSON

Independent units: in the varied world every recording is a demonstration of its own (E0); in
the fixed world the recordings of a combination replay one demonstration, so the unit there is the
combination (object, action, relation). The paired difference to ``both`` is therefore taken per
combination (its recordings' mean correctness in one run minus the other's) and bootstrapped over
combinations, whichever worlds the two runs are in: the effective n of a comparison is its count of
combinations.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from devdraw.io import write_json
from devdraw.machine import one_line
from devdraw.stats import cluster_bootstrap_interval
from devdraw.sweep.spec import slug
from e6c_pool import key as combination  # beside this file: a row's (object, action, relation),
from e6c_pool import paired, read  # the paired bootstrap over units, imitation.csv's rows read back

VARIANTS = ("both", "variation alone", "hand-over alone")
CONDITIONS = ("trained_combination", "validation", "untrained_combination", "heldout_relation")


def accuracy(cycles: list[dict[str, str]], replicas: bool) -> dict[str, float | int] | None:
    """Pooled action accuracy and its 95 % cluster-bootstrap interval; clusters are combinations
    when the recordings replay one demonstration (``replicas``), recordings otherwise. None
    without cycles (a run without the shuffled control)."""
    if not cycles:
        return None
    groups: dict[object, list[bool]] = {}
    for i, r in enumerate(cycles):
        groups.setdefault(combination(r) if replicas else i, []).append(r["action_correct"] == "True")
    hits = [sum(g) for g in groups.values()]
    sizes = [len(g) for g in groups.values()]
    lo, hi = cluster_bootstrap_interval(hits, sizes)
    return {"accuracy": sum(hits) / sum(sizes), "low": lo, "high": hi, "cycles": sum(sizes), "units": len(groups)}


def paired_by_combination(a: list[dict[str, str]], b: list[dict[str, str]]) -> dict[str, float | int]:
    """Mean over combinations of (a's mean correctness − b's), its bootstrap interval over
    combinations; both sides must hold the same combinations."""

    def per(cycles: list[dict[str, str]]) -> dict[tuple[str, str, float], float]:
        g: dict[tuple[str, str, float], list[bool]] = {}
        for r in cycles:
            g.setdefault(combination(r), []).append(r["action_correct"] == "True")
        return {k: float(np.mean(v)) for k, v in g.items()}

    pa, pb = per(a), per(b)
    if set(pa) != set(pb):
        raise SystemExit("the two runs' combinations differ")
    d = np.array([pa[k] - pb[k] for k in sorted(pa)])
    mean, lo, hi = paired({0: d})  # the combinations are the units resampled
    return {"diff": mean, "low": lo, "high": hi, "combinations": int(d.size)}


def main() -> None:
    sweep, out = Path(sys.argv[1]), Path(sys.argv[2])
    runs: dict[str, dict] = {}
    for v in VARIANTS:
        folder = sweep / "runs" / slug(v) / "default" / "seed0"
        cfg = json.loads((folder / "config.json").read_text())
        replicas = cfg["cycle"].get("demonstrator") is None
        main_rows = read(folder / "imitation.csv")
        shuffled = [r for r in read(folder / "imitation_controls.csv") if r["control"] == "demonstration_shuffled"]
        runs[v] = {
            "world": "fixed" if replicas else "varied",
            "handover": cfg["cycle"].get("handover", "continuous"),
            "replicas": replicas,
            "rows": {c: [r for r in main_rows if r["condition"] == c] for c in CONDITIONS},
            "shuffled": {c: [r for r in shuffled if r["condition"] == c] for c in CONDITIONS},
        }
    table: dict[str, dict] = {}
    for v, run in runs.items():
        table[v] = {"world": run["world"], "handover": run["handover"], "conditions": {}}
        for c in CONDITIONS:
            entry = {
                "network": accuracy(run["rows"][c], run["replicas"]),
                "demonstration_shuffled": accuracy(run["shuffled"][c], run["replicas"]),
            }
            if run["shuffled"][c]:
                entry["network_minus_shuffled"] = paired_by_combination(run["rows"][c], run["shuffled"][c])
            if v != "both":
                entry["minus_both"] = paired_by_combination(run["rows"][c], runs["both"]["rows"][c])
            table[v]["conditions"][c] = entry
    write_json(out, {"action_accuracy_fair": table, "machine": one_line()})
    for v in VARIANTS:
        e = table[v]["conditions"]["untrained_combination"]
        n = e["network"]
        line = f"{v:16s} untrained {n['accuracy']:.2f} [{n['low']:.2f}, {n['high']:.2f}]"
        line += f" of {n['units']} units"
        if e["demonstration_shuffled"] is not None:
            line += f"; shuffled {e['demonstration_shuffled']['accuracy']:.2f}"
        if "minus_both" in e:
            m = e["minus_both"]
            line += f"; minus both {100 * m['diff']:+.0f} [{100 * m['low']:+.0f}, {100 * m['high']:+.0f}]"
        print(line)


if __name__ == "__main__":
    main()
