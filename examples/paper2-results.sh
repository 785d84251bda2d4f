#!/usr/bin/env bash
# Every paper-2 run of the fixed world behind results/viewpoint-full-chosen/ and results/sweeps/paper2-*/
# (the varied world's runs: examples/paper2-varied.sh), in the order they
# matter, each resumable: kill this script at any point and start it again, and each step goes on
# from its last checkpoint (a finished step costs seconds). On the 2-core machine of the results
# (Intel Xeon with AMX) the whole list should take about 9 hours (an estimate from the stage times
# measured so far, not a measured whole); steps 1 and 4 are the paper's full profile. On a 2-core
# AMD EPYC (Zen 3, AVX2) one medium seed with devdraw's settings took about an hour (dataset,
# CAE 22 min, two MTRNN trainings of about 15 min each, the evaluation in both observation modes),
# and the paper's settings on the same dataset and CAE about half that. A checkpoint lives only
# as long as its disk: where the machine is replaced between sessions, each step must finish within
# one. Run it from a clean clone at a fixed commit (not a working tree being edited):
#
#   git clone <repo> /tmp/p2 && cd /tmp/p2 && pip install '.[viewpoint]' && bash examples/paper2-results.sh /tmp/p2runs
#
# Step by step (the folders under $BASE):
#   1. full/run            the full profile with devdraw's MTRNN settings (chosen on validation data),
#                            all controls (1 h 56 min on a 2-core AMD EPYC Zen 5; about 3 h 10 min
#                            on the AMX Xeon; results/viewpoint-full/ is the same with --closed-loop 0.5)
#   2. sweeps/paper2-medium  the medium profile, 3 seeds x {the paper's MTRNN training, devdraw's}
#                            (about 3 h; --refresh adds the controls runs made before them lack)
#   3. sweeps/paper2-settings  the MTRNN settings chosen on the validation recordings of seed 100
#                            (about 2 h; choice.json)
#   4. full/run-paper      the full profile with the paper's MTRNN training, the dataset and CAE of
#                            step 1 (--reuse; about 2 h)
set -euo pipefail
BASE=${1:-runs/paper2}
mkdir -p "$BASE/full" "$BASE/sweeps"
step() { echo "== $(date -u +%FT%TZ) $*"; }

step 1 full profile
devdraw viewpoint --full --world fixed --observe pass_to_robot --out "$BASE/full/run" --no-progress
step 2 medium sweep
devdraw sweep examples/paper2-medium.toml --backend local --out "$BASE/sweeps/paper2-medium" --refresh --no-progress
step 3 settings chosen on validation data
devdraw sweep examples/paper2-settings.toml --backend local --out "$BASE/sweeps/paper2-settings" --no-progress
step 4 full profile, the paper\'s MTRNN training
devdraw viewpoint --full --world fixed --observe pass_to_robot --mtrnn-paper --reuse "$BASE/full/run" --out "$BASE/full/run-paper" --no-progress
step done
