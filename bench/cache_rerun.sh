#!/usr/bin/env bash
# Timed CLI run: graphs/shape.yaml cold (empty cache) then warm (same cache), and the ratio.
# Usage: bench/cache_rerun.sh [MESH]   (default data/bunny_closed.obj)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mesh=${1:-$root/data/bunny_closed.obj}
tmp=$(mktemp -d)
t() { local s=$(date +%s.%N); "$@" >/dev/null 2>&1; awk -v a="$s" -v b="$(date +%s.%N)" 'BEGIN{printf "%.3f", b-a}'; }
cold=$(t "$root/build/patina" run "$root/graphs/shape.yaml" --input mesh="$mesh" --cache-dir "$tmp/c" --out "$tmp/o" -q)
warm=$(t "$root/build/patina" run "$root/graphs/shape.yaml" --input mesh="$mesh" --cache-dir "$tmp/c" --out "$tmp/o" -q)
echo "cold ${cold}s warm ${warm}s warm/cold $(awk -v a="$warm" -v b="$cold" 'BEGIN{printf "%.3f", a/b}')"
rm -rf "$tmp"
