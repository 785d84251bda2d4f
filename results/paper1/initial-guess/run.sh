#!/usr/bin/env bash
# The runs behind results/paper1/{adam,sgd}/ and initial-guess/ (issue 11, 2026-12-22), from the
# repository root of a clean clone: the default (recognition starts from the nearest learned state)
# with Adam and with gradient descent, 10 seeds per arm, and the mean-guess ablation row.
set -euo pipefail
OUT=${1:-runs/p1-initial-guess}
devdraw drawing --seeds 10 --out "$OUT/adam" --no-progress
devdraw drawing --seeds 10 --optimizer sgd --out "$OUT/sgd" --no-progress
python -c "
from devdraw.drawing.ablation import ABLATIONS, write_ablation
names = ['recognition starts from the mean learned state']
print(write_ablation({k: ABLATIONS[k] for k in names}, seeds=10, out='$OUT/mean-guess', progress=False))"
# the paired comparison (final round, drawing by drawing) against the runs made before the change:
python results/paper1/initial-guess/compare.py "$OUT/adam/rounds.csv" results/paper1/adam-mean-guess/rounds.csv
python results/paper1/initial-guess/compare.py "$OUT/sgd/rounds.csv" results/paper1/sgd-mean-guess/rounds.csv
