#!/bin/bash
# refresh.sh: after a run was collected into runs/ (tools/collect.sh), write the sweep-level files,
# chosen-settings-seeds.md and results/paper2-claims.{md,json} again. Run from the repository root
# with devdraw installed (.venv).
set -euo pipefail
M=results/sweeps/paper2-medium
P=$M/runs/paper-s-MTRNN-training/default; D=$M/runs/devdraw-settings/default
C=$M/runs/settings-chosen-on-validation/default
TMP=$(mktemp -d)
.venv/bin/python $M/tools/records.py examples/paper2-medium.toml "$TMP/sweep" $M
.venv/bin/devdraw sweep examples/paper2-medium.toml --out "$TMP/sweep" --report > "$TMP/report.txt"
# The report names its own invocation's machine and wall time: where nothing else changed, the
# committed summary.md and sweep.json stay as they are.
same_but_invocation() { cmp -s <(grep -v -e '^Machine:' -e '"machine":' -e '"wall_time_s":' "$1") \
                               <(grep -v -e '^Machine:' -e '"machine":' -e '"wall_time_s":' "$2"); }
for f in claims.json claims.md metrics.png status.csv summary.md sweep.csv sweep.json; do
  if [ -f "$M/$f" ] && [[ $f == summary.md || $f == sweep.json ]] && same_but_invocation "$TMP/sweep/$f" "$M/$f"; then continue; fi
  cp "$TMP/sweep/$f" $M/
done
.venv/bin/python $M/tools/seeds_table.py $C/seed*/summary.json > $M/chosen-settings-seeds.md
seed_list() { ls -d "$@" | tr '\n' ',' | sed 's/,$//'; }
.venv/bin/devdraw claims "full, devdraw settings, seed 0=results/viewpoint-full" \
  "full, settings chosen on validation, seed 0=results/viewpoint-full-chosen" \
  "full, paper's MTRNN training, seed 0, three controls=results/viewpoint-full-paper" \
  "medium, paper's MTRNN training=$(seed_list $P/seed*)" \
  "medium, paper's MTRNN training, the seeds with both modes=$P/seed1,$P/seed2" \
  "medium, devdraw settings=$(seed_list $D/seed*)" \
  "medium, devdraw settings, the seeds with all four controls and both modes=$D/seed1,$D/seed2" \
  "medium, settings chosen on validation=$(seed_list $C/seed*)" --out "$TMP/claims.md" > /dev/null
cp "$TMP/claims.md" results/paper2-claims.md; cp "$TMP/claims.json" results/paper2-claims.json
rm -rf "$TMP"
git status --short
