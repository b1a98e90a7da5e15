#!/usr/bin/env bash
# Configures and builds Patina (Release, Ninja, ccache) into build/. Idempotent.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${PATINA_BUILD_DIR:-$root/build}
jobs=${PATINA_JOBS:-$(nproc)}
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
fi
ninja -C "$build" -j "$jobs" | grep -vE '^\[[0-9]+/[0-9]+\] ' || true
test -x "$build/patina" || { echo "build failed: $build/patina missing" >&2; exit 1; }
ninja -C "$build" -j "$jobs" >/dev/null
echo "built: $build/patina"
