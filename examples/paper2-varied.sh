#!/usr/bin/env bash
# Paper 2 in the varied world (a demonstrator who varies between recordings, the canonical
# hand-over, the fair observation mode), the paper's full profile on seeds 0-2, each followed by
# the start-state study and the diagnostics, and its small files collected into
# results/paper2/full-varied/seed<N>/ (the trained networks and the features included, about
# 5 MB). Resumable: kill it and start it again, and each run goes on from its last checkpoint (a
# finished step costs seconds). One seed took about 2 h on a 2-core
# AMD EPYC (Zen 5) with nothing else running (the dataset 2.5 min, the CAE about 45 min, the two
# MTRNN trainings about half an hour each, the evaluation in three modes). A checkpoint lives only
# as long as its disk. Run it from the repository root with devdraw installed:
#
#   bash examples/paper2-varied.sh [RUNS_FOLDER] [SEEDS...]      # default runs/paper2-varied 0 1 2
set -euo pipefail
BASE=${1:-runs/paper2-varied}
if [ $# -gt 1 ]; then shift; SEEDS=("$@"); else SEEDS=(0 1 2); fi
OUT=results/paper2/full-varied
mkdir -p "$BASE" "$OUT"
step() { echo "== $(date -u +%FT%TZ) $*"; }

for s in "${SEEDS[@]}"; do
  run="$BASE/seed$s"
  step "seed $s: the full profile"
  devdraw viewpoint --full --seed "$s" --out "$run" --no-progress --no-estimate
  step "seed $s: the start state and the diagnostics"
  [ -f "$run/start_state.json" ] || python results/paper2/start-state/run.py "$run" > /dev/null
  [ -f "$run/diagnostics_network.json" ] || python results/paper2/diagnostics/network.py "$run" > /dev/null
  step "seed $s: collect the small files"
  mkdir -p "$OUT/seed$s"
  for f in config.json cae.json evaluation.json summary.json summary.md timings.json prediction.csv \
           imitation.csv imitation_controls.csv imitation_demonstration.csv imitation_controls_demonstration.csv \
           imitation_pass_to_robot.csv imitation_controls_pass_to_robot.csv mtrnn.done mtrnn_shuffled.done \
           start_state.json diagnostics_network.json mtrnn.npz mtrnn_shuffled.npz features.npz; do
    [ -f "$run/$f" ] && cp "$run/$f" "$OUT/seed$s/"
  done
  mkdir -p "$OUT/seed$s/figures" && cp "$run"/figures/*.png "$OUT/seed$s/figures/" 2>/dev/null || true
done
step "claims over the seeds"
devdraw claims "varied world, full, fair mode=$OUT" --out "$OUT/claims.md" > /dev/null
step done
