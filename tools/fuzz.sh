#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz, SCANTOUR_FUZZ=ON, clang, ASan + UBSan) in
# build-fuzz and runs each for a bounded time, two at a time; prints executions per second and
# total executions per target and writes them to benchmarks/results/fuzz-cpp-2core.json.
# Exit 0 when no target found anything, 1 when one crashed, leaked, ran out of memory or timed
# out (the input is saved as build-fuzz/fuzz-run/TARGET/crash-*, leak-*, oom-*, timeout-*).
#
# usage: tools/fuzz.sh [TARGET...]   (default: all; pcd ply las text kitti bt scenario tsplib coverage)
# env:   FUZZ_SECONDS  time per target (default 30)      FUZZ_JOBS  targets at a time (default 2)
#        FUZZ_BUILD    build folder (default build-fuzz)  FUZZ_JSON  results file ("" = none)
#        FUZZ_MAX_LEN  largest input in bytes (default 16384)
#        FUZZ_ARGS     further libFuzzer options, e.g. "-seed=1"
#        FUZZ_ASAN_OPTIONS  further ASan options, appended (e.g. malloc_context_size=30)
#        CCACHE_DIR    when set, the build goes through ccache
# A target's working corpus (build-fuzz/fuzz-run/TARGET/corpus) starts from the seeds in
# tests/fuzz/corpus/TARGET and is kept between runs; the seeds themselves are never written.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${FUZZ_SECONDS:-30}
jobs=${FUZZ_JOBS:-2}
build=${FUZZ_BUILD:-build-fuzz}
json=${FUZZ_JSON-benchmarks/results/fuzz-cpp-2core.json}
max_len=${FUZZ_MAX_LEN:-16384}
all_targets=(pcd ply las text kitti bt scenario tsplib coverage)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [ -d "tests/fuzz/corpus/$t" ] || { echo "tools/fuzz.sh: unknown target '$t' (known: ${all_targets[*]})" >&2; exit 2; }
done
command -v clang++ >/dev/null || { echo "tools/fuzz.sh: clang++ is needed (libFuzzer)" >&2; exit 1; }

start=$(date +%s)
launcher=()
[ -n "${CCACHE_DIR:-}" ] && command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCANTOUR_FUZZ=ON \
  -DSCANTOUR_BUILD_TESTS=OFF -DSCANTOUR_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" -j2 --target fuzz_all
built=$(date +%s)
echo "== fuzz build done in $((built - start)) s; $seconds s per target, $jobs at a time"

run_dir="$build/fuzz-run"
mkdir -p "$run_dir"
run_one() {
  local t=$1 d="$run_dir/$1" rc=0
  mkdir -p "$d/corpus" "$d/tmp"
  rm -f "$d"/crash-* "$d"/leak-* "$d"/oom-* "$d"/timeout-* "$d"/slow-unit-*
  local extra=()
  [ -f "tests/fuzz/dict/$t.dict" ] && extra=("-dict=tests/fuzz/dict/$t.dict")
  # The .bt reader points fd 2 at /dev/null while OctoMap runs (OctoMap's chatter), which would
  # swallow a report from inside it: libFuzzer and the sanitizers then write to a copy of fd 2.
  [ "$t" = bt ] && extra+=(-close_fd_mask=2)
  local t0
  t0=$(date +%s)
  # shellcheck disable=SC2086
  # malloc_context_size=1: ASan's fast unwinder reads garbage frames through libraries built
  # without frame pointers (yaml-cpp), so nearly every allocation stored a new stack in the
  # never-freed StackDepot (360,000 in 18,000 runs of fuzz_scenario: its RSS grew to the 500 MB
  # limit). One frame keeps the depot at a few ids; reproduce a finding without these options
  # for full stacks. quarantine_size_mb=64 bounds the freed memory held back (default 256).
  TMPDIR="$d/tmp" \
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0:malloc_context_size=1:quarantine_size_mb=64${FUZZ_ASAN_OPTIONS:+:$FUZZ_ASAN_OPTIONS} \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS="suppressions=$root/.ci/lsan.supp" \
    "$build/bin/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=500 -timeout=5 \
      -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$d/" "${extra[@]}" \
      ${FUZZ_ARGS:-} "$d/corpus" "tests/fuzz/corpus/$t" >"$d/log" 2>&1 || rc=$?
  echo "$rc" >"$d/rc"
  echo $(($(date +%s) - t0)) >"$d/wall"
}

running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  echo "-- fuzz_$t"
  run_one "$t" &
  running=$((running + 1))
done
wait || true

# The table, from libFuzzer's final stats.
final_stat() { sed -n "s/^stat::$2: *//p" "$run_dir/$1/log" | tail -1; }
failed=0
rows=()
printf '\n%-10s %6s %10s %12s %8s %8s %8s  %s\n' target "s" "exec/s" executions cov corpus "rss MB" result
for t in "${targets[@]}"; do
  d="$run_dir/$t"
  rc=$(cat "$d/rc" 2>/dev/null || echo 1)
  wall=$(cat "$d/wall" 2>/dev/null || echo 0)
  execs=$(final_stat "$t" number_of_executed_units); execs=${execs:-0}
  eps=$(final_stat "$t" average_exec_per_sec); eps=${eps:-0}
  rss=$(final_stat "$t" peak_rss_mb); rss=${rss:-0}
  last=$(grep -E '^#[0-9]+' "$d/log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last"); cov=${cov:-0}
  corp=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<<"$last"); corp=${corp:-0}
  artifacts=$(find "$d" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'oom-*' \
                 -o -name 'timeout-*' -o -name 'slow-unit-*' \) -printf '%f ')
  result=ok
  if [ "$rc" != 0 ] || [ -n "$artifacts" ]; then
    result="FAILED (exit $rc): ${artifacts:-no input saved}"
    failed=1
  fi
  printf '%-10s %6s %10s %12s %8s %8s %8s  %s\n' "$t" "$wall" "$eps" "$execs" "$cov" "$corp" "$rss" "$result"
  rows+=("{\"name\": \"fuzz_$t\", \"seconds\": $wall, \"executions\": $execs, \"exec_per_sec\": $eps, \"coverage\": $cov, \"corpus_units\": $corp, \"peak_rss_mb\": $rss, \"result\": \"$( [ "$result" = ok ] && echo ok || echo failed )\", \"artifacts\": \"${artifacts% }\"}")
done

if [ -n "$json" ]; then
  mkdir -p "$(dirname "$json")"
  {
    echo "{"
    echo "  \"context\": {\"date\": \"$(date -u +%Y-%m-%dT%H:%M:%S+00:00)\", \"host_name\": \"$(hostname)\","
    echo "    \"num_cpus\": $(nproc), \"jobs\": $jobs, \"seconds_per_target\": $seconds,"
    echo "    \"compiler\": \"$(clang++ --version | head -1)\","
    echo "    \"options\": \"-fsanitize=fuzzer,address,undefined ASAN_OPTIONS=malloc_context_size=1:quarantine_size_mb=64 -rss_limit_mb=500 -timeout=5 -max_len=$max_len ${FUZZ_ARGS:-}\"},"
    echo "  \"targets\": ["
    for i in "${!rows[@]}"; do
      sep=,; [ "$i" -eq $((${#rows[@]} - 1)) ] && sep=
      echo "    ${rows[$i]}$sep"
    done
    echo "  ]"
    echo "}"
  } >"$json"
  echo "wrote $json"
fi
echo "== fuzzing done in $(($(date +%s) - start)) s"
if [ "$failed" = 1 ]; then
  echo "tools/fuzz.sh: a target failed; its log and saved input are in $run_dir/TARGET/" >&2
  for t in "${targets[@]}"; do
    [ "$(cat "$run_dir/$t/rc" 2>/dev/null || echo 1)" = 0 ] || grep -m3 -E 'ERROR|SUMMARY|runtime error|==[0-9]+==' "$run_dir/$t/log" | sed "s|^|  $t: |" >&2 || true
  done
  exit 1
fi
