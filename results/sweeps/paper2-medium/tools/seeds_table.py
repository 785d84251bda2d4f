"""Markdown tables over the seeds of one cell (summary.json files): per seed and mean ± sd."""

import json
import math
import statistics
import sys
from pathlib import Path

runs = [(p.parent.name, json.loads(p.read_text())) for p in map(Path, sys.argv[1:])]


def get(d, path):
    for k in path.split("."):
        if not isinstance(d, dict) or k not in d:
            return math.nan
        d = d[k]
    return float(d) if d is not None else math.nan


def row(label, path, fmt="{:.0f}", scale=100.0):
    vals = [get(s, path) * scale for _, s in runs]
    fin = [v for v in vals if math.isfinite(v)]
    ms = (
        "–"
        if not fin
        else (
            fmt.format(statistics.mean(fin))
            + (" ± " + fmt.format(statistics.stdev(fin)) if len(fin) > 1 else "")
            + f" (n {len(fin)})"
        )
    )
    return f"| {label} | " + " | ".join("–" if not math.isfinite(v) else fmt.format(v) for v in vals) + f" | {ms} |"


cells = {p.parent.parent.parent.name for p in map(Path, sys.argv[1:])}  # runs/<cell>/default/seedN/summary.json
if len(cells) != 1:
    raise SystemExit(f"the runs must be seeds of one cell, got {sorted(cells)}")
cell = cells.pop()
title = {
    "devdraw-settings": "devdraw's settings",
    "paper-s-MTRNN-training": "the paper's MTRNN training",
    "settings-chosen-on-validation": "the settings chosen on validation",
}.get(cell, cell)
print(f"# Medium profile, {title}: each seed and mean ± sd over seeds\n")
print(
    "Made by `python results/sweeps/paper2-medium/tools/seeds_table.py "
    f"results/sweeps/paper2-medium/runs/{cell}/default/seed*/summary.json`."
)
E = "evaluation."


def has(d, path):
    for k in path.split("."):
        if not isinstance(d, dict) or k not in d:
            return False
        d = d[k]
    return d is not None


lacking = []
for what, path in (
    ("the second observation mode", E + "other_modes.demonstration.imitation"),
    ("the shuffled-demonstration control", E + "controls.demonstration_shuffled"),
    ("the principal-component planes", E + "states.fig8_slow_demo_end_object.silhouette_pc34"),
):
    without = [n for n, s in runs if not has(s, path)]
    if without:
        lacking.append(f"{', '.join(without)} predate{'s' if len(without) == 1 else ''} {what}")
print(
    "Accuracies are those of the nearest designed trajectory, in %; n counts the seeds that have the measure"
    + (": " + "; ".join(lacking) if lacking else "")
    + ".\n"
)
print("| measure | " + " | ".join(n for n, _ in runs) + " | mean ± sd |")
print("|---|" + "---|" * (len(runs) + 1))
print(row("CAE MSE worst cycle, trained", "cae.trained.worst_cycle", "{:.4f}", 1))
print(row("CAE MSE worst cycle, untrained recording", "cae.untrained_recording.worst_cycle", "{:.4f}", 1))
print(row("CAE mean-image baseline", "cae.trained.mean_image_baseline", "{:.3f}", 1))
print(row("MTRNN MSE worst, trained sequences", E + "prediction.train.worst", "{:.5f}", 1))
print(row("MTRNN MSE worst, new joins of trained combinations", E + "prediction.test_trained.worst", "{:.5f}", 1))
print(row("MTRNN MSE worst, with untrained combinations", E + "prediction.test_untrained.worst", "{:.5f}", 1))
print(
    row(
        "hold-last worst, with untrained combinations",
        E + "prediction.test_untrained.hold_last_baseline.worst",
        "{:.5f}",
        1,
    )
)
print(row("MTRNN one-step (r = 1) worst, trained", E + "prediction.train.one_step.worst", "{:.5f}", 1))
for mode, base in (
    ("through the passing", E + "imitation."),
    ("through the demonstration", E + "other_modes.demonstration.imitation."),
):
    for cond in ("trained_combination", "untrained_combination", "heldout_relation"):
        for m in ("action", "object"):
            print(row(f"{mode}: {cond.replace('_', ' ')}, {m} (%)", base + f"{cond}.{m}_accuracy"))
        print(row(f"{mode}: {cond.replace('_', ' ')}, toy moved as shown (%)", base + f"{cond}.world_success"))
for mode, base in (
    ("through the passing", E + "controls."),
    ("through the demonstration", E + "other_modes.demonstration.controls."),
):
    for ctl in ("vision_removed", "head_removed", "untrained_network", "demonstration_shuffled"):
        for cond in ("trained_combination", "untrained_combination", "heldout_relation"):
            print(
                row(
                    f"{mode}: {ctl.replace('_', ' ')}, {cond.replace('_', ' ')}, action (%)",
                    base + f"{ctl}.{cond}.action_accuracy",
                )
            )
st = E + "states."
for key, plane in (
    ("fig7_fast_demo_end_position", "silhouette"),
    ("fig8_slow_demo_end_action", "silhouette_pc12"),
    ("fig8_slow_demo_end_object", "silhouette_pc34"),
    ("fig9_slow_robot_start_combination", "silhouette"),
    ("fig10_fast_robot_step_combination", "silhouette"),
    ("fig10_fast_robot_step_position", "silhouette"),
):
    print(row(f"{key} {plane}", st + f"{key}.{plane}", "{:.2f}", 1))
    print(row("  untrained network", E + f"states_untrained_network.{key}.{plane}", "{:.2f}", 1))
print(row("fig7 held-out nearest a neighbour (%)", st + "fig7_heldout_between_neighbours"))
print(row("fig11 spread end / robot start", st + "fig11_dispersion.end_over_robot_start", "{:.2f}", 1))
