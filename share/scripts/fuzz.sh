#!/usr/bin/env bash
# Builds the libFuzzer config target with clang and runs it for SECONDS
# (default 60; CI runs a short bounded session). FUZZ_PRESET picks the build:
# "fuzz" (default: an optimized, unsanitized library) or "asan" / "ci-asan"
# (the test build's ASan + UBSan library, already built by the tests: CI
# uses it). New crashes are written to build/PRESET/crashes/: copy each into
# tests/fuzz/regressions/ with its fix.
set -euo pipefail
seconds=${1:-60}
preset=${FUZZ_PRESET:-fuzz}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$here"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)" --target fuzz_config
dir=build/$preset
mkdir -p "$dir/crashes" "$dir/corpus"
cp -n tests/fuzz/corpus/* "$dir/corpus/" 2>/dev/null || true
# FUZZ_RUNS (CI: a fixed count) with seed 1 makes a session deterministic; by hand, time only.
"$dir/bin/fuzz_config" -seed="${FUZZ_SEED:-1}" -runs="${FUZZ_RUNS:--1}" -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
  -artifact_prefix="$dir/crashes/" -print_final_stats=1 "$dir/corpus" 2>&1 | tail -n 15
