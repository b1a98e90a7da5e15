#!/usr/bin/env bash
# Configures and builds Patina (Release, Ninja, ccache) into build/. Idempotent.
#   scripts/build.sh               everything: the programs, tests, benchmarks, Python module
#   scripts/build.sh --programs    only what `patina run` and `--render` need (the demo: no
#                                  tests, benchmarks or Python module); a build folder
#                                  configured for everything stays so
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${PATINA_BUILD_DIR:-$root/build}
jobs=${PATINA_JOBS:-$(nproc)}
targets=()
if [ "${1:-}" = "--programs" ]; then
  shift
  targets=(patina patina-view patina_image_oiio)
  [ -f "$build/build.ninja" ] ||
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPATINA_BUILD_TESTS=OFF \
      -DPATINA_BUILD_BENCH=OFF -DPATINA_BUILD_PYTHON=OFF "$@" >/dev/null
elif [ ! -f "$build/build.ninja" ] || grep -q '^PATINA_BUILD_TESTS:BOOL=OFF' "$build/CMakeCache.txt"; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPATINA_BUILD_TESTS=ON \
    -DPATINA_BUILD_BENCH=ON -DPATINA_BUILD_PYTHON=ON "$@" >/dev/null
fi
ninja -C "$build" -j "$jobs" "${targets[@]}" | grep -vE '^\[[0-9]+/[0-9]+\] |^ninja: (Entering|no work)' || true
test -x "$build/patina" || { echo "build failed: $build/patina missing" >&2; exit 1; }
ninja -C "$build" -j "$jobs" "${targets[@]}" >/dev/null
echo "built: $build/patina"
