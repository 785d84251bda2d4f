#!/usr/bin/env bash
# Paper 2's baselines (section 5) beside the MTRNN at one training budget: for each seed, the
# MTRNN, the CTRNN, the LSTM and the GRU (devdraw viewpoint --model) on the full profile's world,
# recordings and CAE, taken with --reuse from the full run of that seed (bash
# examples/paper2-varied.sh makes them), so every network sees the same features and is tested on
# the same cycles. Every network — the MTRNN too, for the comparison — trains 2,000 updates (the
# medium profile's network budget) with the MTRNN's optimiser settings; profile "custom": not the
# paper's experiment, so no paper number is printed beside it. Without the shuffled-demonstration
# control (a second training of every network; it is in the full MTRNN runs); the untrained-network
# and input-removed controls come with every run. Then results/paper2/baselines/aggregate.py
# collects the small files and writes the table. Resumable (each run goes on from its checkpoint).
# One update on one thread of a 2-core Zen 5: MTRNN and CTRNN 0.52 s, LSTM 1.5 s, GRU 1.9 s
# (bench/baselines.py), so a seed takes about 3 h of one core.
#
#   bash examples/paper2-baselines.sh [FULL_RUNS_FOLDER] [OUT_FOLDER] [SEEDS...]
#       # default runs/paper2-varied runs/baselines 0 1 2 (FULL_RUNS_FOLDER/seed<N> for each seed)
set -euo pipefail
FULL=${1:-runs/paper2-varied}
OUT=${2:-runs/baselines}
if [ $# -gt 2 ]; then shift 2; SEEDS=("$@"); else SEEDS=(0 1 2); fi
for s in "${SEEDS[@]}"; do
  for m in mtrnn ctrnn lstm gru; do
    echo "== $(date -u +%FT%TZ) $m, seed $s"
    devdraw viewpoint --full --set profile=custom --set mtrnn.n_updates=2000 --model "$m" --seed "$s" \
      --reuse "$FULL/seed$s" --out "$OUT/$m/seed$s" --no-shuffled-control --no-progress --no-estimate
  done
done
python results/paper2/baselines/aggregate.py "$OUT"
