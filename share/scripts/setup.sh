#!/usr/bin/env bash
# One-command set-up for a fresh Debian 12 machine (run as root or with sudo).
#   share/scripts/setup.sh demo   install what is missing, build Release, run the main experiment
#   share/scripts/setup.sh test   install what is missing, build Release and ASan+UBSan, run every test
# Only Debian's package registry is needed; nothing is downloaded at build time.
set -euo pipefail
mode=${1:-demo}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$here"
jobs=$(nproc 2>/dev/null || echo 2)

packages=(build-essential cmake pkg-config libeigen3-dev libcli11-dev libfmt-dev nlohmann-json3-dev
          catch2 libpcg-cpp-dev nettle-dev libbenchmark-dev python3 python3-jsonschema python3-matplotlib
          gnuplot-nox clang libclang-rt-14-dev libomp-dev tmux openmpi-bin libopenmpi-dev pybind11-dev python3-dev python3-numpy)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "== installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

build() {  # preset
  cmake --preset "$1" >/dev/null
  cmake --build --preset "$1" -j "$jobs"
}

case "$mode" in
  demo)
    build release
    echo "== running the main experiment"
    exec "$here/share/scripts/demo.sh" "$here/build/release/bin/ibvs"
    ;;
  test)
    preset_release=release preset_asan=asan
    if [ "${CI:-}" = "true" ]; then preset_release=ci-release preset_asan=ci-asan; fi
    # Each stage says when it starts (seconds since the set-up began).
    echo "== Release build and tests (GCC; at ${SECONDS} s)"
    build "$preset_release"
    ctest --preset "$preset_release" -j "$jobs"
    echo "== ASan + UBSan build and tests (clang; at ${SECONDS} s)"
    build "$preset_asan"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --preset "$preset_asan" -j "$jobs"
    if [ -x "$here/share/scripts/fuzz.sh" ]; then
      # On the sanitized library the ASan stage just built: nothing more to compile.
      echo "== config fuzzer, bounded (at ${SECONDS} s)"
      FUZZ_PRESET="$preset_asan" FUZZ_RUNS=${FUZZ_RUNS:-3000} "$here/share/scripts/fuzz.sh" "${FUZZ_SECONDS:-120}"
    fi
    echo "== all tests passed (in ${SECONDS} s)"
    ;;
  *)
    echo "usage: $0 demo|test" >&2
    exit 2
    ;;
esac
