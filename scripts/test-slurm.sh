#!/usr/bin/env bash
# Integration test of collections on a real Slurm cluster (docs/collections.md): starts a
# single-node cluster on this machine (munged, slurmctld and slurmd on localhost, without
# systemd; no accounting daemon: Snakemake's Slurm executor asks scontrol for job states),
# runs a collection of three meshes x two graphs x two sweep points through it with
# workflow/slurm (2 concurrent jobs, one shared cache), runs the same collection locally
# (snakemake --cores 2), checks that both tables are equal except the timing columns and that
# every cache entry verifies, then stops the cluster. Needs root. It fails, never skips, where
# Slurm cannot start. Every file it makes is under one temporary folder (PATINA_KEEP_SLURM=1
# keeps it); nothing in /etc is changed.
#   sudo scripts/test-slurm.sh
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
fail() {
  echo "test-slurm: FAILED: $*" >&2
  exit 1
}
[ "$(id -u)" -eq 0 ] || fail "needs root (it starts munged, slurmctld and slurmd): sudo $0"

"$root/scripts/install-deps.sh" packages.txt packages-collections.txt packages-slurm.txt
patina=${PATINA_BUILD_DIR:-$root/build}/patina
[ -x "$patina" ] || "$root/scripts/build.sh" --programs
[ -x "$patina" ] || fail "no $patina"
for p in munged slurmctld slurmd sbatch scontrol sinfo snakemake; do
  command -v "$p" >/dev/null || fail "$p is not installed (scripts/packages-slurm.txt, scripts/packages-collections.txt)"
done

state=$(mktemp -d /tmp/patina-slurm.XXXXXX)
chmod 700 "$state"
pids=()
cleanup() {
  local code=$?
  set +e
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ]; then
    scancel --quiet --user="$(id -un)" 2>/dev/null
    for _ in $(seq 1 20); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  # the daemons this script started, newest first
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[i]}" 2>/dev/null
    for _ in $(seq 1 40); do
      kill -0 "${pids[i]}" 2>/dev/null || break
      sleep 0.25
    done
    kill -9 "${pids[i]}" 2>/dev/null
    wait "${pids[i]}" 2>/dev/null
  done
  if [ "$code" -ne 0 ]; then
    for log in "$state"/munged.log "$state"/slurmctld.log "$state"/slurmd.log; do
      [ -f "$log" ] && { echo "--- last lines of $log" >&2; tail -n 25 "$log" >&2; }
    done
  fi
  if [ -n "${PATINA_KEEP_SLURM:-}" ] || [ "$code" -ne 0 ]; then
    echo "test-slurm: state kept in $state" >&2
  else
    rm -rf "$state"
  fi
  exit "$code"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- munge: its own key and socket in $state ----------------------------------------------
mkdir -m 700 "$state/munge"
dd if=/dev/urandom of="$state/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$state/munge/munge.key"
munged --foreground --force --key-file="$state/munge/munge.key" --socket="$state/munge/munge.socket" \
  --pid-file="$state/munge/munged.pid" --seed-file="$state/munge/munged.seed" --log-file="$state/munged.log" \
  >>"$state/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 40); do
  [ -S "$state/munge/munge.socket" ] && break
  kill -0 "${pids[-1]}" 2>/dev/null || fail "munged exited at start"
  sleep 0.25
done
[ -S "$state/munge/munge.socket" ] || fail "munged did not open its socket in 10 s"

# --- slurm.conf for this host: its real name, CPUs and memory (slurmd -C) --------------------
host=$(uname -n)
node_line=$(slurmd -C 2>/dev/null | grep '^NodeName=' | head -n 1)
[ -n "$node_line" ] || fail "slurmd -C does not describe this machine"
ctld_port=${PATINA_SLURMCTLD_PORT:-16817}
slurmd_port=${PATINA_SLURMD_PORT:-16818}
mkdir -p "$state/ctld" "$state/spool"
export SLURM_CONF="$state/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=patina-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$state/munge/munge.socket
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
# finished jobs stay known to scontrol (no accounting database to ask)
MinJobAge=3600
$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -c -f "$SLURM_CONF" >>"$state/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >>"$state/slurmd.out" 2>&1 &
pids+=($!)
ready=""
for _ in $(seq 1 120); do
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || fail "a Slurm daemon exited at start (logs below)"; done
  if [ "$(sinfo -h -N -n "$host" -o %T 2>/dev/null | head -n 1)" = "idle" ]; then
    ready=1
    break
  fi
  sleep 0.5
done
[ -n "$ready" ] || fail "the node did not become idle in 60 s: $(sinfo -N 2>&1 | tail -n 2)"
echo "test-slurm: cluster up: $node_line"

# --- the collection, through Slurm and locally ---------------------------------------------
export USER=${USER:-$(id -un)}  # Snakemake's Slurm executor reads it
data=$root/data
cat >"$state/collection.yaml" <<EOF
description: three small meshes, two graphs, two sweep points each
scans:
  - $data/bunny_small.obj
  - $data/fandisk.obj
  - {path: $data/spot_triangulated.obj, name: spot}
graphs:
  shape:
    graph: $root/graphs/shape.yaml
    set: {metrics.samples: 2000, metrics.certified: false}
    sweep: {surface.levels: [2, 3]}
  paint:
    graph: $root/graphs/paint.yaml
    set: {atlas.width: 128, atlas.height: 128}
    sweep: {atlas.padding: [2, 4]}
EOF
run_workflow() {  # NAME SNAKEMAKE-OPTIONS...
  local name=$1
  shift
  mkdir -p "$state/$name"
  (cd "$state/$name" && timeout 1200 snakemake -s "$root/workflow/Snakefile" \
    --config manifest="$state/collection.yaml" patina="$patina" out="$state/$name/out" cache="$state/$name/cache" \
    "$@") >"$state/$name/snakemake.log" 2>&1 || {
    tail -n 40 "$state/$name/snakemake.log" >&2
    fail "snakemake ($name) failed; log: $state/$name/snakemake.log"
  }
}

# the most jobs running at once on the cluster, sampled while the workflow runs
(
  max=0
  while :; do
    n=$(squeue -h -t RUNNING -o %i 2>/dev/null | wc -l)
    ((n > max)) && max=$n && echo "$max" >"$state/max-running"
    sleep 0.2
  done
) &
sampler=$!
start=$(date +%s)
run_workflow slurm --profile "$root/workflow/slurm"
slurm_s=$(($(date +%s) - start))
kill "$sampler" 2>/dev/null
wait "$sampler" 2>/dev/null || true
submitted=$(grep -c 'has been submitted with SLURM jobid' "$state/slurm/snakemake.log" || true)
[ "$submitted" -eq 12 ] || fail "expected 12 Slurm jobs, Snakemake submitted $submitted"
max_running=$(cat "$state/max-running" 2>/dev/null || echo 0)
((max_running >= 1 && max_running <= 2)) || fail "$max_running jobs ran at once on the cluster (the profile allows 2)"
start=$(date +%s)
run_workflow local --cores 2
local_s=$(($(date +%s) - start))

"$patina" cache verify --cache-dir "$state/slurm/cache" || fail "damaged entries in the cluster's cache"
/usr/bin/python3 - "$state/local/out/collection.json" "$state/slurm/out/collection.json" <<'EOF' || fail "the tables differ"
import json, sys
def results(path):
    t = json.load(open(path))
    rows = []
    for r in t["rows"]:
        rows.append({k: v for k, v in r.items() if k not in t["timing_columns"]})
    return t["columns"], rows
(ca, a), (cb, b) = results(sys.argv[1]), results(sys.argv[2])
if ca != cb:
    sys.exit(f"columns differ: {ca} vs {cb}")
if len(a) != 12 or any(r["status"] != "ok" for r in a + b):
    sys.exit("expected 12 successful rows in each table")
for x, y in zip(a, b):
    if x != y:
        sys.exit(f"row differs:\n  local {x}\n  slurm {y}")
print(f"test-slurm: the cluster's table equals the local one ({len(a)} rows, timing columns aside)")
EOF
echo "test-slurm: ok (12 Slurm jobs, at most $max_running at once, ${slurm_s} s; local run ${local_s} s)"
