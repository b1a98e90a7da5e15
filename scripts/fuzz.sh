#!/usr/bin/env bash
# Coverage-guided fuzzing of every untrusted input (tests/fuzz/fuzz_*.cpp; docs/fuzzing.md).
#
#   scripts/fuzz.sh [SECONDS]     each harness runs SECONDS (default 600) or 10^6 executions,
#                                 whichever comes first, one harness after the other
#
# Builds the harnesses with clang (installed with apt-get when missing), libFuzzer, ASan and
# UBSan in build-fuzz/ (PATINA_FUZZ=ON), runs each with a 2 s per-input limit and a 2 GB memory
# limit (a hang and an allocation beyond it count like a crash), starting from the committed
# seeds (tests/fuzz/corpus/<harness>/) and regressions (tests/fuzz/regressions/<harness>/).
# Inputs libFuzzer finds go to build-fuzz/corpus/<harness>/ (not committed); every crash,
# timeout, leak or out-of-memory input is copied into tests/fuzz/regressions/<harness>/, which
# the normal test suite replays (fuzz_replay_test). Prints one line per harness (executions,
# coverage, findings) and writes them to build-fuzz/fuzz-summary.md.
#
# Environment: PATINA_FUZZ_ONLY="ply obj" runs only those harnesses; PATINA_FUZZ_RUNS (10^6);
# PATINA_JOBS (build jobs, default 2); PATINA_FUZZ_BUILD_DIR (build-fuzz).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
secs=${1:-600}
runs=${PATINA_FUZZ_RUNS:-1000000}
build=${PATINA_FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${PATINA_JOBS:-2}

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz.sh: installing clang (libFuzzer comes with its runtime)" >&2
  apt-get update -qq && apt-get install -y -qq clang >/dev/null
fi

harnesses=()
for f in "$root"/tests/fuzz/fuzz_*.cpp; do
  n=$(basename "$f" .cpp)
  n=${n#fuzz_}
  [[ $n == support || $n == replay_test ]] && continue
  harnesses+=("$n")
done
if [[ -n ${PATINA_FUZZ_ONLY:-} ]]; then read -r -a harnesses <<<"$PATINA_FUZZ_ONLY"; fi

if [[ ! -f $build/build.ninja ]]; then
  # -O1: what libFuzzer's documentation suggests, and instrumented builds of -O3 take long
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DPATINA_FUZZ=ON \
    -DPATINA_BUILD_VIEWER=OFF -DPATINA_BUILD_TESTS=OFF -DPATINA_BUILD_BENCH=OFF >/dev/null
fi
targets=()
for n in "${harnesses[@]}"; do targets+=("fuzz_$n"); done
ninja -C "$build" -j "$jobs" patina_image_oiio "${targets[@]}" | grep -vE '^\[[0-9]+/[0-9]+\] ' || true
for t in "${targets[@]}"; do test -x "$build/$t" || { echo "fuzz.sh: build failed: $build/$t missing" >&2; exit 1; }; done

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1:abort_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
summary=$build/fuzz-summary.md
{
  echo "| harness | executions | cov | ft | corpus | findings | seconds |"
  echo "|---|---:|---:|---:|---:|---:|---:|"
} >"$summary"
status=0
for n in "${harnesses[@]}"; do
  work=$build/corpus/$n
  art=$build/artifacts/$n
  seeds=$root/tests/fuzz/corpus/$n
  regr=$root/tests/fuzz/regressions/$n
  mkdir -p "$work" "$art" "$regr"
  log=$build/fuzz-$n.log
  start=$(date +%s)
  set +e
  (cd "$build" && "./fuzz_$n" -timeout=2 -rss_limit_mb=2048 -max_total_time="$secs" -runs="$runs" \
    -print_final_stats=1 -artifact_prefix="$art/" "$work" "$seeds" "$regr") >"$log" 2>&1
  rc=$?
  set -e
  elapsed=$(( $(date +%s) - start ))
  found=0
  for a in "$art"/crash-* "$art"/timeout-* "$art"/oom-* "$art"/leak-*; do
    [[ -f $a ]] || continue
    cp "$a" "$regr/"
    found=$((found + 1))
  done
  rm -f "$art"/crash-* "$art"/timeout-* "$art"/oom-* "$art"/leak-*
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' <<<"$last" | awk '{print $2}')
  ft=$(grep -o 'ft: [0-9]*' <<<"$last" | awk '{print $2}')
  corp=$(grep -o 'corp: [0-9]*' <<<"$last" | awk '{print $2}')
  echo "| $n | ${execs:-?} | ${cov:-?} | ${ft:-?} | ${corp:-?} | $found | $elapsed |" >>"$summary"
  echo "fuzz_$n: ${execs:-?} executions in ${elapsed}s, cov ${cov:-?} ft ${ft:-?}, $found findings (exit $rc; log $log)"
  if [[ $rc -ne 0 || $found -ne 0 ]]; then status=1; fi
done
echo "summary: $summary"
exit $status
