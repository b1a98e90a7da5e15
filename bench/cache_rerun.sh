#!/usr/bin/env bash
# Timed CLI run: graphs/shape.yaml cold (empty cache), then warm (same cache) into the same --out
# (outputs up to date: skipped) and into a new --out (outputs copied from the export entries),
# and the ratios to the cold run.
# Usage: bench/cache_rerun.sh [MESH]   (default data/bunny_closed.obj)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mesh=${1:-$root/data/bunny_closed.obj}
tmp=$(mktemp -d)
t() { local s=$(date +%s.%N); "$@" >/dev/null 2>&1; awk -v a="$s" -v b="$(date +%s.%N)" 'BEGIN{printf "%.3f", b-a}'; }
cold=$(t "$root/build/patina" run "$root/graphs/shape.yaml" --input mesh="$mesh" --cache-dir "$tmp/c" --out "$tmp/o" -q)
warm=$(t "$root/build/patina" run "$root/graphs/shape.yaml" --input mesh="$mesh" --cache-dir "$tmp/c" --out "$tmp/o" -q)
fresh=$(t "$root/build/patina" run "$root/graphs/shape.yaml" --input mesh="$mesh" --cache-dir "$tmp/c" --out "$tmp/o2" -q)
ratio() { awk -v a="$1" -v b="$cold" 'BEGIN{printf "%.3f", a/b}'; }
echo "cold ${cold}s warm ${warm}s warm/cold $(ratio "$warm"); warm into a new --out ${fresh}s new/cold $(ratio "$fresh")"
rm -rf "$tmp"
