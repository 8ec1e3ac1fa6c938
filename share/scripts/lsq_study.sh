#!/bin/sh
# The measurements of docs/lsq.md: estimator lsq (both variants) on the RVC
# scene (configs/rvc3/true.json) and the paper scene (configs/paper/true.json),
# estimator replaced, noise-free and at 0.5 px, 20 seeds, through
# share/scripts/paper_table.py (mean abs depth error % at iterations 10, 25,
# 50, 100 and final; status counts).
#   share/scripts/lsq_study.sh build/release/bin/ibvs [SEEDS]
set -eu
IBVS=${1:?usage: lsq_study.sh IBVS [SEEDS]}
SEEDS=${2:-20}
HERE=$(cd "$(dirname "$0")/../.." && pwd)
table() {  # label config estimator-json noise
  printf '%s, noise %s px\n' "$1" "$4"
  /usr/bin/python3 "$HERE/share/scripts/paper_table.py" "$IBVS" "$2" --seeds "$SEEDS" --jobs 1 \
    --set "estimator=$3" --set "noise.pixel_sigma=$4" | tail -n 1
}
for noise in 0 0.5; do
  table "rvc3 mvtb (prior 6)" "$HERE/configs/rvc3/true.json" '{"type": "lsq", "variant": "mvtb", "prior_depth": 6}' $noise
  table "rvc3 robust (prior 1)" "$HERE/configs/rvc3/true.json" '{"type": "lsq"}' $noise
  table "paper mvtb (prior 1.3)" "$HERE/configs/paper/true.json" '{"type": "lsq", "variant": "mvtb", "prior_depth": 1.3}' $noise
  table "paper robust (prior 1.3)" "$HERE/configs/paper/true.json" '{"type": "lsq", "prior_depth": 1.3}' $noise
done
