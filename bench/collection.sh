#!/usr/bin/env bash
# Wall time of the data/ collection (workflow/data.yaml: six Table-1 meshes through the shape
# graph) under Snakemake with 1 and 2 concurrent jobs from an empty cache, and the overhead per
# job of the workflow against calling `patina run` directly (both with every node a cache hit,
# so that only the overhead is left). Figures: bench/RESULTS.md, "Collections".
#   bench/collection.sh [SCRATCH-FOLDER]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
patina=${PATINA_BUILD_DIR:-$root/build}/patina
scratch=${1:-$(mktemp -d /tmp/patina-collection-bench.XXXXXX)}
mkdir -p "$scratch"
manifest=$root/workflow/data.yaml
now() { date +%s.%N; }
calc() { /usr/bin/python3 -c "print(f'{$1:.$2f}')"; }
smk() {  # FOLDER SNAKEMAKE-OPTIONS...
  local d=$1
  shift
  mkdir -p "$d"
  (cd "$d" && snakemake -s "$root/workflow/Snakefile" --config manifest="$manifest" patina="$patina" \
    out="$d/out" cache="$d/cache" "$@" >"$d/snakemake.log" 2>&1)
}
n=$("$patina" workflow "$manifest" --json | /usr/bin/python3 -c 'import json,sys; print(len(json.load(sys.stdin)["jobs"]))')
for cores in 1 2; do
  rm -rf "$scratch/cores$cores"
  t0=$(now)
  smk "$scratch/cores$cores" --cores "$cores"
  t1=$(now)
  echo "cold, $cores concurrent job(s): $(calc "$t1 - $t0" 1) s wall for $n jobs (load average before: $(cut -d' ' -f1-3 /proc/loadavg))"
done
# overhead: the same runs once more, every node a hit and every output up to date (the 2-job
# run's cache and folders): `patina run` called directly, then the whole workflow forced
d=$scratch/cores2
t0=$(now)
"$patina" workflow "$manifest" --json --out "$d/out" --cache-dir "$d/cache" | /usr/bin/python3 -c '
import json, subprocess, sys
for j in json.load(sys.stdin)["jobs"]:
    subprocess.run([sys.argv[1]] + j["args"] + ["--threads", "1", "--out", j["dir"], "-q"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
' "$patina"
t1=$(now)
smk "$d" --cores 1 --forceall
t2=$(now)
echo "warm (all hits): patina run directly $(calc "$t1 - $t0" 2) s, snakemake --cores 1 --forceall $(calc "$t2 - $t1" 2) s:" \
  "$(calc "($t2 - $t1 - ($t1 - $t0)) / $n" 2) s overhead per job ($n jobs; the forced run includes the table job)"
echo "scratch: $scratch"
