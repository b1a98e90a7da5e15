#!/usr/bin/env bash
# Charts and stretch of graphs/paint.yaml (P_N + merge-charts + atlas) on every mesh in data/:
# one Markdown row per mesh with the atlas' chart count, the cap max(40, 60 per 100K faces),
# L2 / L-infinity stretch (atlas-metrics), merge-charts' own log line and the run's wall time.
#   bench/paint_charts.sh [--set NODE.PARAM=VALUE ...]     (from the repository root, after scripts/build.sh)
# Extra arguments go to every `patina run` (e.g. --set charts.max_stretch=2 for the trade-off).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
patina=${PATINA:-$root/build/patina}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "| mesh | faces | charts | cap | L2 / L∞ stretch | merge-charts | merge-charts s | graph s |"
echo "|---|---:|---:|---:|---:|---|---:|---:|"
for mesh in "$root"/data/*.obj "$root"/data/*.ply; do
  name=$(basename "$mesh")
  out="$work/${name%.*}"
  t0=$(date +%s.%N)
  if ! "$patina" run "$root/graphs/paint.yaml" --no-cache --input mesh="$mesh" --out "$out" "$@" >"$out.log" 2>&1; then
    echo "| $name | | failed: $(tail -1 "$out.log") | | | | | |"
    continue
  fi
  t1=$(date +%s.%N)
  faces=$(grep -m1 -oE 'vertices, [0-9]+ faces' "$out.log" | grep -oE '[0-9]+')
  line=$(grep -m1 ' charts: ' "$out.log" | sed 's/^ *charts: //')
  node_s=$(grep -m1 -E '^\[[0-9]+/[0-9]+\] charts ' "$out.log" | awk '{print $(NF-1)}')
  python3 -c '
import json, sys
a = json.load(open(sys.argv[1]))["atlas"]
name, faces, line, node_s, t0, t1 = sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5], float(sys.argv[6]), float(sys.argv[7])
charts, l2, linf = a["charts"], a["l2_stretch"], a["linf_stretch"]
cap = max(40, 60 * faces / 100000)
print(f"| {name} | {faces} | {charts} | {cap:.0f} | {l2:.4f} / {linf:.3f} | {line} | {node_s} | {t1 - t0:.1f} |")
' "$out/atlas-metrics.json" "$name" "$faces" "$line" "$node_s" "$t0" "$t1"
done
