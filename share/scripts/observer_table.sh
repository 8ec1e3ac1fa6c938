#!/bin/sh
# The measurements of docs/observer.md: the `observer` estimator against `ekf`
# on the paper scene and the ViSP tutorial, 20 seeds at 0.5 px and noise-free
# (noise-free runs are deterministic: one seed). About a minute on one core.
#   share/scripts/observer_table.sh IBVS
set -eu
IBVS=${1:-build/release/bin/ibvs}
T="/usr/bin/python3 share/scripts/paper_table.py $IBVS"
row() { # label, config, sets...
  label=$1 cfg=$2; shift 2
  printf "%s " "$label"; $T "$cfg" "$@" --jobs 1 | grep '^| `'
}
P=configs/paper
for noise in 0.5 0; do
  seeds=20; [ "$noise" = 0 ] && seeds=1
  echo "== paper scene, pixel_sigma $noise, $seeds seeds"
  row "observer planar a=500" $P/observer.json --seeds $seeds --set noise.pixel_sigma=$noise
  row "observer spherical" $P/observer.json --seeds $seeds --set noise.pixel_sigma=$noise --set estimator.projection=spherical
  row "observer a=200" $P/observer.json --seeds $seeds --set noise.pixel_sigma=$noise --set estimator.alpha=200
  row "observer a=2000" $P/observer.json --seeds $seeds --set noise.pixel_sigma=$noise --set estimator.alpha=2000
  row "observer fixed h=5" $P/observer.json --seeds $seeds --set noise.pixel_sigma=$noise --set estimator.gain_rule=fixed --set estimator.h=5
  row "ekf" $P/ekf.json --seeds $seeds --set noise.pixel_sigma=$noise
  echo "== ViSP tutorial, pixel_sigma $noise, $seeds seeds (prior 0.8 m; true initial depths 0.97-1.03 m)"
  V=configs/visp-tutorial.json
  row "observer planar" $V --seeds $seeds --set noise.pixel_sigma=$noise --set estimator.type=observer --set estimator.prior_depth=0.8
  row "observer spherical" $V --seeds $seeds --set noise.pixel_sigma=$noise --set estimator.type=observer --set estimator.prior_depth=0.8 --set estimator.projection=spherical
  row "ekf" $V --seeds $seeds --set noise.pixel_sigma=$noise --set estimator.type=ekf --set estimator.prior_depth=0.8 --set estimator.prior_depth_sigma=0.25
done
