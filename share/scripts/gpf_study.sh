#!/bin/sh
# The study behind docs/gpf.md: the gpf's update scheme and
# the floor of its process noise, on the RVC scene, the configs/robust/ scenes
# (a default prior 3-6x or 1/3x off the true depth) and the paper scene.
#
#   share/scripts/gpf_study.sh [IBVS] [SEEDS] [PART...]
#
# IBVS defaults to build/release/bin/ibvs, SEEDS to 20; PART is any of
# targets scheme floor paper (default: all). Each table is
# share/scripts/paper_table.py's: mean abs depth error % over points and seeds
# at iterations 10/25/50/100/final and the status counts. Two processes at a
# time (--jobs 2); the whole study takes a few minutes.
set -eu
IBVS=${1:-build/release/bin/ibvs}
SEEDS=${2:-20}
[ $# -ge 2 ] && shift 2 || shift $#
PARTS=${*:-targets scheme floor paper}
HERE=$(cd "$(dirname "$0")/../.." && pwd)
T="$HERE/share/scripts/paper_table.py"
cd "$HERE"
GPF="configs/rvc3/gpf.json configs/robust/*-gpf.json"
EKF="configs/rvc3/ekf.json configs/robust/*-ekf.json"

for part in $PARTS; do
  case $part in
  targets)
    # Default keys, noise-free and 0.5 px: the issue's targets.
    for px in 0 0.5; do
      echo "### default keys, pixel_sigma $px"
      $T "$IBVS" $GPF $EKF --seeds "$SEEDS" --set noise.pixel_sigma=$px
    done ;;
  scheme)
    # The paper's one-stage update against the progressive one, and the target ESS.
    for px in 0 0.5; do
      for u in '--set estimator.update="plain"' '--set estimator.target_ess=0.3' '--set estimator.target_ess=0.7'; do
        echo "### gpf $u, pixel_sigma $px"
        eval $T "$IBVS" $GPF --seeds "$SEEDS" --set noise.pixel_sigma=$px "$u"
      done
    done ;;
  floor)
    # Floor of the default process noise [m/s, deg/s], on every scene, both filters, 0.5 px
    # (noise-free, the floor only matters through the lock-up it prevents).
    for fl in '[0.0002,0.01]' '[0.0005,0.025]' '[0.001,0.05]' '[0.002,0.1]'; do
      echo "### min_process_noise $fl, pixel_sigma 0.5"
      for set in "$GPF $EKF" "configs/paper/gpf.json configs/paper/ekf.json"; do  # apart: rvc3/ and paper/ share stems
        $T "$IBVS" $set --seeds "$SEEDS" --set noise.pixel_sigma=0.5 --set "estimator.min_process_noise=$fl"
      done
    done
    # With actuation noise in the simulation the default follows it (above the floor).
    for pin in "" "--set estimator.process_noise=[0.002,0.1]"; do
      echo "### noise.velocity_sigma [0.005, 0.5], pixel_sigma 0.5 ${pin:-(default keys: follows it)}"
      for set in "$GPF $EKF" "configs/paper/gpf.json configs/paper/ekf.json"; do
        $T "$IBVS" $set --seeds "$SEEDS" --set noise.pixel_sigma=0.5 --set 'noise.velocity_sigma=[0.005,0.5]' $pin
      done
    done ;;
  paper)
    echo "### the paper table (configs/paper/*.json)"
    $T "$IBVS" --seeds "$SEEDS" ;;
  *) echo "unknown part $part (targets scheme floor paper)" >&2; exit 2 ;;
  esac
done
