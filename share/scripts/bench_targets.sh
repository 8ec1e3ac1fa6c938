#!/usr/bin/env bash
# The benchmark targets, measured as docs/performance.md reports them:
# every benchmark program of a bench build in ROUNDS interleaved rounds
# (bench_core, bench_visp_loop if built, bench_estimators, bench_mc), run from
# a fresh copy of the bin folder (the page placement of a binary file moves the
# loop by up to 8 % on the project's machine: run it twice and compare), then
# the medians. Run it on an idle machine; it takes about 2 minutes.
#   share/scripts/bench_targets.sh [BENCH_BIN_DIR] [ROUNDS]
#   BENCH_BIN_DIR defaults to build/bench/bin (cmake --preset bench), ROUNDS to 5.
set -euo pipefail
src=${1:-build/bench/bin}
rounds=${2:-5}
for b in bench_core bench_estimators bench_mc; do
  [ -x "$src/$b" ] || { echo "bench_targets.sh: $src/$b not found (cmake --preset bench && cmake --build build/bench)" >&2; exit 2; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$src" "$work/bin"
B=$work/bin
uptime
for r in $(seq "$rounds"); do
  "$B/bench_core" --benchmark_filter='Iteration4Points|PinvSolve|TutorialRun$|SE3Exp|StackInteraction' \
    --benchmark_min_time=0.5 --benchmark_format=json > "$work/core$r.json"
  if [ -x "$B/bench_visp_loop" ]; then
    "$B/bench_visp_loop" --benchmark_min_time=0.5 --benchmark_format=json > "$work/visp$r.json"
  fi
  "$B/bench_estimators" --benchmark_filter='BM_gpf/|BM_ekf$|BM_observer$' --benchmark_min_time=0.5 \
    --benchmark_format=json > "$work/est$r.json"
  "$B/bench_mc" --benchmark_filter='MonteCarlo/(true|gpf)/' --benchmark_min_time=1 \
    --benchmark_format=json > "$work/mc$r.json"
done 2> "$work/stderr.txt"
uptime
/usr/bin/python3 - "$work" <<'EOF'
import collections, glob, json, statistics, sys

times, counters = collections.defaultdict(list), collections.defaultdict(list)
for f in sorted(glob.glob(sys.argv[1] + "/*.json")):
    for b in json.load(open(f))["benchmarks"]:
        name = b["name"]
        times[name].append((b["real_time"] if "real_time" in name else b["cpu_time"], b["time_unit"]))
        for c in ("items_per_second", "ns_per_particle_point"):
            if c in b:
                counters[f"{name} {c}"].append(b[c])


def med(v):
    return statistics.median(v), min(v), max(v)


for name, v in times.items():
    m, lo, hi = med([t for t, _ in v])
    print(f"{name:45s} {m:10.4g} {v[0][1]:2s}  (min {lo:.4g}, max {hi:.4g}, n = {len(v)})")
for name, v in counters.items():
    m, lo, hi = med(v)
    print(f"{name:65s} {m:10.4g}  (min {lo:.4g}, max {hi:.4g})")
visp = [t for t, _ in times.get("BM_VispIteration4PointsTrueDepth", [])]
ibvs = [t for t, _ in times.get("BM_Iteration4PointsTrueDepth", [])]
if visp and ibvs:
    print(f"ViSP / ibvs, one iteration: {statistics.median(visp) / statistics.median(ibvs):.1f}x")
EOF
