#!/bin/bash
# collect.sh RUN DEST: copy a finished `devdraw viewpoint` run folder's small files (summaries,
# settings, timings, per-cycle CSVs) into the results tree; never datasets, checkpoints or figures.
set -euo pipefail
RUN=$1; DEST=$2
[ -f "$RUN/summary.json" ] || { echo "collect.sh: $RUN has no summary.json (not a finished run)" >&2; exit 2; }
mkdir -p "$DEST"
for f in summary.json summary.md config.json timings.json cae.json mtrnn.json mtrnn_shuffled.json reused.json \
         imitation.csv imitation_controls.csv imitation_demonstration.csv imitation_controls_demonstration.csv prediction.csv; do
  if [ -f "$RUN/$f" ]; then cp "$RUN/$f" "$DEST/"; fi
done
ls "$DEST"
