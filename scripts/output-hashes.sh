#!/usr/bin/env bash
# Hashes of every declared output file of the shipped graphs, to show that a change of structure
# changes no result.
#
#   scripts/output-hashes.sh [PATINA] > before.txt     (PATINA defaults to build/patina)
#   ... change, rebuild ...
#   scripts/output-hashes.sh [PATINA] > after.txt && diff before.txt after.txt
#
# Runs graphs/shape.yaml on every mesh in data/, and paint.yaml, apply-atlas.yaml (on paint's
# own atlas) and edit.yaml on their shipped inputs, each with a fresh cache (a cached value would
# hide a change in the code), and prints one "sha256  graph/input/file" line per declared
# output. Reports are not hashed: they hold timings.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
patina=${1:-$root/build/patina}
[[ -x $patina ]] || { echo "output-hashes.sh: $patina is not an executable (build first: scripts/build.sh)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

run() {  # run OUT GRAPH [ARGS...]
  local out=$1; shift
  "$patina" run -q --cache-dir "$work/cache" --out "$work/$out" "$@" >/dev/null 2>"$work/log" ||
    { echo "output-hashes.sh: patina run $* failed:" >&2; cat "$work/log" >&2; exit 1; }
}

for mesh in "$root"/data/*.obj "$root"/data/*.ply; do
  name=$(basename "$mesh")
  run "shape/$name" "$root/graphs/shape.yaml" --input mesh="$mesh"
done
run paint "$root/graphs/paint.yaml"
run apply-atlas "$root/graphs/apply-atlas.yaml" --input edited="$work/paint/atlas.png"
run edit "$root/graphs/edit.yaml"

cd "$work"
find shape paint apply-atlas edit -type f ! -name 'report.*' ! -path '*/renders/*' | LC_ALL=C sort |
  xargs sha256sum
