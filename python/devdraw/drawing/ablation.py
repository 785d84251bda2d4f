"""Embodiment ablations of paper 1 (``devdraw drawing --ablation``): the default run beside
variants that change one thing about the body, babbling or the shown shapes, compared by the
outcomes Table II and Fig. 5 are about.

:data:`ABLATIONS` names the variants (overrides of a :class:`DrawingConfig`, see
:func:`apply_overrides`); :func:`outcomes` measures a set of runs; :func:`write_ablation` runs
every variant and writes ablation.json and ablation.csv. Each finished variant is kept in
``variants/`` beside them, keyed by everything that decides its runs, so a stopped ablation goes
on from the variants it had not finished when started again.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from devdraw._core import __version__
from devdraw.drawing.config import ARMS, DrawingConfig
from devdraw.drawing.report import asymmetry_tests, by_arm, error_budget, median_rms_mm, table2, table2_dict
from devdraw.drawing.results import RunResult
from devdraw.drawing.runs import run_drawing, seed_list
from devdraw.drawing.shapes import SHAPES
from devdraw.io import jsonable, read_json, write_csv, write_json, write_text
from devdraw.overrides import merge

__all__ = ["ABLATIONS", "apply_overrides", "outcomes", "ablation_markdown", "variant_key", "write_ablation"]

ABLATIONS: dict[str, dict[str, Any]] = {
    "baseline": {},
    "first prediction free (hold_start 1)": {"recognition": {"hold_start": 1}},
    "io layer starts at zero (paper's eq. 1)": {"network": {"io_start": "zero"}},
    "teacher-forced training (closed loop 1)": {"train_closed_loop": 1.0, "retrain": {"closed_loop": 1.0}},
    "pen-only recognition, start from rest": {"recognition": {"start": "rest"}},
    "shapes start at the bottom": {"demo_start": "bottom"},
    "left arm's shapes mirrored": {"demo_start": "mirrored"},
    "no outward roughness": {"motor": {"outward_roughness_sd": 0.0, "outward_lift_sd": 0.0}},
    "noiseless motor": {
        "motor": {"noise_sd": 0.0, "outward_roughness_sd": 0.0, "lift_sd": 0.0, "outward_lift_sd": 0.0}
    },
    "joints scaled by their limits": {"joint_scaling": "limits"},
    "babbling over the full joint limits": {"babbling": {"box": "limits"}},
    "pen-uniform babbling": {"babbling": {"distribution": "pen"}},
    "twice the fast units (n_fast 40)": {"network": {"n_fast": 40}},
    "four times the training (16,000 updates)": {"train_updates": 16000},
    "twice the babbling (160 sequences)": {"babbling": {"n_sequences": 160}},
    "twice the recognition (1,000 iterations)": {"recognition": {"n_iterations": 1000}},
    "twice the retraining (2,000 updates)": {"retrain": {"n_updates": 2000}},
    "recognition starts from the mean learned state": {"recognition": {"initial_guess": "mean"}},
    "the first defaults, all together": {
        "network": {"io_start": "zero"},
        "train_closed_loop": 1.0,
        "dtype": "float64",
        "joint_scaling": "limits",
        "retrain": {"closed_loop": 1.0},
        "recognition": {"hold_start": 1, "optimizer": {"lr": 0.05}, "initial_guess": "mean"},
    },
}
"""Embodiment ablations and the self-model's budget (network size, training, babbling,
recognition, retraining): name -> overrides of the default configuration. The overrides are
absolute values, so the budget variants' "twice" and "four times" are relative to the default
configuration (not to ``DrawingConfig.quick()``)."""


def apply_overrides(base: DrawingConfig, overrides: Mapping[str, Any]) -> DrawingConfig:
    """``base`` with ``overrides`` applied by the one override path (:func:`devdraw.overrides.merge`:
    nested settings, the optimisers inside them, and the motor/tablet dicts merge key by key)."""
    return merge(base, overrides)


def _finite(reduce: Callable[[np.ndarray], Any], vals: Sequence[float]) -> float:
    """``reduce`` (a NaN-ignoring numpy reduction) of the finite values; NaN if there is none."""
    a = np.asarray(vals, dtype=np.float64)
    return float(reduce(a)) if np.isfinite(a).any() else float("nan")


def _mean(vals: Sequence[float]) -> float:
    """Mean of the finite values; NaN if there is none."""
    return _finite(np.nanmean, vals)


def outcomes(results: Sequence[RunResult]) -> dict[str, dict[str, float]]:
    """Per arm, means over its runs: circle roundness (round 0 and final) and start alignment;
    for triangles and squares the final corner sharpness and the change of the error to the
    shown shape from round 0 to the final round (mm²); babbling's anticlockwise turning and
    proximity."""
    out: dict[str, dict[str, float]] = {}
    for arm, runs in by_arm(results):
        first, final = [r.rounds[0].scores for r in runs], [r.rounds[-1].scores for r in runs]
        row: dict[str, float] = {}
        for s in ("circle_R", "circle_L"):
            row[f"{s} roundness r0"] = _mean([sc[s].roundness for sc in first])
            row[f"{s} roundness final"] = _mean([sc[s].roundness for sc in final])
            row[f"{s} start alignment r0"] = _mean([sc[s].start_alignment for sc in first])
        for s in ("triangle_R", "triangle_L", "square_R", "square_L"):
            row[f"{s} sharpness final"] = _mean([sc[s].corner_sharpness for sc in final])
            row[f"{s} error change mm2"] = _mean(
                [b[s].error_demonstration_mm2 - a[s].error_demonstration_mm2 for a, b in zip(first, final, strict=True)]
            )
        row["median RMS error final mm"] = median_rms_mm(runs)
        row["circles median RMS error final mm"] = median_rms_mm(runs, shapes=("circle_R", "circle_L"))
        jumps = [sc[s].start_jump_deg for sc in final for s in SHAPES]
        row["start jump max deg"] = _finite(np.nanmax, jumps)
        row["start jump median deg"] = _finite(np.nanmedian, jumps)
        row["start jump max deg r0"] = _finite(np.nanmax, [sc[s].start_jump_deg for sc in first for s in SHAPES])
        budget = error_budget(runs)
        row["fit RMS final mm"] = budget["rms_fit_mm"]
        row["consistency RMS final mm"] = budget["rms_consistency_mm"]
        row["motor RMS final mm"] = budget["rms_motor_mm"]
        row["babbling anticlockwise turning"] = _mean([r.babbling_stats.anticlockwise_turning_fraction for r in runs])
        row["babbling proximity"] = _mean([r.babbling_stats.proximity_fraction for r in runs])
        out[arm] = row
    return out


def variant_key(config: DrawingConfig, arms: Sequence[str], seeds: Sequence[int]) -> dict[str, Any]:
    """What decides a variant's runs: the configuration after its overrides, the arms, the seeds
    and devdraw's version. :func:`write_ablation` reuses a kept variant only if its key is equal."""
    return jsonable({"config": config.to_dict(), "arms": list(arms), "seeds": list(seeds), "devdraw": __version__})


def _nan_for_none(o: Any) -> Any:
    """JSON's ``null`` (written for NaN, see :func:`~devdraw.io.jsonable`) back to NaN."""
    if o is None:
        return float("nan")
    if isinstance(o, Mapping):
        return {k: _nan_for_none(v) for k, v in o.items()}
    if isinstance(o, list):
        return [_nan_for_none(v) for v in o]
    return o


def _key_file(key: Mapping[str, Any]) -> str:
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16] + ".json"


def write_ablation(
    variants: Mapping[str, Mapping[str, Any]],
    *,
    arms: Sequence[str] = ARMS,
    seeds: int | Sequence[int] = 5,
    base: DrawingConfig | None = None,
    out: str | os.PathLike[str],
    processes: int = 2,
    progress: bool = True,
) -> str:
    """Runs every ablation variant (overrides of ``base``) for the arms and seeds, writes
    ablation.json, ablation.md and ablation.csv into ``out`` and returns the table as text.

    Each finished variant is written at once to ``out/variants/`` under a name derived from
    :func:`variant_key`; a variant whose key is already there is read instead of run again, so
    a stopped ablation resumes where it stopped and a changed variant (or base, arms, seeds) is
    run afresh. After changing devdraw's code without a new version, delete ``variants/``. Each
    entry records ``wall_time_s``, the seconds its runs took when they ran (a kept variant keeps
    the time it was measured in)."""
    base = base or DrawingConfig()
    seeds_ = seed_list(seeds)
    out = Path(out)
    table: dict[str, Any] = {}
    for i, (name, overrides) in enumerate(variants.items()):
        config = apply_overrides(base, overrides)
        key = variant_key(config, arms, seeds_)
        kept = out / "variants" / _key_file(key)
        if kept.exists() and (record := read_json(kept)).get("key") == key:
            table[name] = {**_nan_for_none(record["entry"]), "overrides": overrides}
            if progress:
                print(f"ablation {i + 1}/{len(variants)} {name}: kept from {kept}", flush=True)
            continue
        if progress:
            print(f"ablation {i + 1}/{len(variants)} {name}", flush=True)
        t0 = time.perf_counter()
        results, _ = run_drawing(
            arms=arms, seeds=seeds_, base=config, out=None, processes=processes, progress=progress, figures=False
        )
        wall = time.perf_counter() - t0
        t2 = table2(results)
        table[name] = {
            "overrides": overrides,
            "outcomes": outcomes(results),
            "table2": table2_dict(t2),
            "asymmetry_tests": {arm: w.to_dict() for arm, w in asymmetry_tests(t2).items()},
            "wall_time_s": wall,
        }
        write_json(kept, {"name": name, "key": key, "entry": table[name]})
    write_json(out / "ablation.json", table)
    write_text(out / "ablation.md", ablation_markdown(table))
    rows, lines = [], []
    for name, entry in table.items():
        for arm, row in entry["outcomes"].items():
            rows.append({"variant": name, "arm": arm, **{c: f"{v:.4f}" for c, v in row.items()}})
            lines.append(
                f"{name:34s} {arm:5s} circle R {row['circle_R roundness final']:.3f} "
                f"(r0 {row['circle_R roundness r0']:.3f})"
                f"  circle L {row['circle_L roundness final']:.3f} (r0 {row['circle_L roundness r0']:.3f})"
            )
    write_csv(out / "ablation.csv", rows)  # a variant kept from before a measure existed leaves its cell empty
    return "\n".join(lines)


def ablation_markdown(table: Mapping[str, Any]) -> str:
    """The ablation table (what :func:`write_ablation` measured) as markdown: per variant and
    arm, Table II's two cells (mean ± sd, n), Welch's p of the arm's asymmetry, the median RMS
    error to the shown path (all shapes and circles), its budget (recognition's fit, the
    self-model's consistency, the motor; NaN in tables written before it existed), and the start
    jump (median and max in the final round, max in round 0; NaN where a table predates it)."""
    nan = float("nan")
    lines = [
        "| variant | arm | clockwise | anticlockwise | Welch p (CW vs CCW) | median RMS (mm) | circles (mm) | "
        "fit / consistency / motor (mm) | start jump median / max (°) | start jump max, round 0 (°) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, entry in table.items():
        for arm, row in entry["outcomes"].items():
            cw, acw = entry["table2"][arm]["clockwise"], entry["table2"][arm]["anticlockwise"]
            p = entry.get("asymmetry_tests", {}).get(arm, {}).get("p", float("nan"))
            lines.append(
                f"| {name} | {arm} | {cw['mean']:.3f} ± {cw['sd']:.3f} (n {cw['n']}) | "
                f"{acw['mean']:.3f} ± {acw['sd']:.3f} (n {acw['n']}) | "
                f"{p:.3g} | {row['median RMS error final mm']:.2f} | {row['circles median RMS error final mm']:.2f} | "
                f"{row.get('fit RMS final mm', nan):.2f} / {row.get('consistency RMS final mm', nan):.2f} / "
                f"{row.get('motor RMS final mm', nan):.2f} | "
                f"{row['start jump median deg']:.1f} / {row['start jump max deg']:.1f} | "
                f"{row.get('start jump max deg r0', nan):.1f} |"
            )
    return "\n".join(lines) + "\n"
