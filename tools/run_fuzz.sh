#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets (clang, -fsanitize=fuzzer,address,undefined) and runs each for
# SECONDS, PARALLEL at a time, printing executions, coverage (edges), features, corpus size and
# findings. Seeds: tests/fuzz/corpus/<t>/ (read-only); the growing corpus and any crash
# artefacts go to BUILD/fuzz-work/<t>/. Exit status 1 if any target found a crash/leak/timeout.
#
#   tools/run_fuzz.sh [-t SECONDS] [-j PARALLEL] [-b BUILD_DIR] [TARGET...]
#   tools/run_fuzz.sh -t 600 -j 2                 # the 10-minute run of docs/robustness.md
#   tools/run_fuzz.sh -t 12 -j 2                  # CI smoke (.ci/run step 9)
# Targets: delim sto manifest model_file cfg (default: all).
set -euo pipefail
cd "$(dirname "$0")/.."
secs=60
par=2
build=build-fuzz-lf
while getopts "t:j:b:h" o; do
  case $o in
    t) secs=$OPTARG ;;
    j) par=$OPTARG ;;
    b) build=$OPTARG ;;
    *) sed -n '3,12p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(delim sto manifest model_file cfg)

CC=clang cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DEMGSS_FUZZ=ON -DEMGSS_BUILD_BENCH=OFF >/dev/null
tlist=()
for t in "${targets[@]}"; do tlist+=(--target "fuzz_${t}_libfuzzer"); done
cmake --build "$build" -j"$par" "${tlist[@]}" >/dev/null

run_one() {
  local t=$1 w="$build/fuzz-work/$1"
  mkdir -p "$w/corpus" "$w/artifacts"
  local extra=() rc
  rm -f "$w/rc"
  # the config target's inputs are small structs; the text formats get room for a few KB
  case $t in cfg) extra=(-max_len=4096) ;; model_file) extra=(-max_len=16384) ;; *) extra=(-max_len=8192) ;; esac
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/tests/fuzz_${t}_libfuzzer" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$w/artifacts/" "${extra[@]}" \
      "$w/corpus" "tests/fuzz/corpus/$t" >"$w/log.txt" 2>&1 && rc=0 || rc=$?
  echo "$rc" >"$w/rc"
}

pids=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!)
  while [ "$(jobs -rp | wc -l)" -ge "$par" ]; do sleep 1; done
done
wait

status=0
printf '%-11s %8s %12s %9s %8s %8s %7s  %s\n' target seconds executions exec/s cov ft corpus result
for t in "${targets[@]}"; do
  w="$build/fuzz-work/$t"
  log="$w/log.txt"
  rc=$(cat "$w/rc")
  execs=$(grep -oE 'stat::number_of_executed_units: +[0-9]+' "$log" | awk '{print $2}' | tail -1)
  eps=$(grep -oE 'stat::average_exec_per_sec: +[0-9]+' "$log" | awk '{print $2}' | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | awk '{print $2}')
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | awk '{print $2}')
  corp=$(echo "$last" | grep -o 'corp: [0-9]*' | awk '{print $2}')
  res=ok
  if [ "$rc" != 0 ] || ls "$w/artifacts/" 2>/dev/null | grep -q .; then
    res="FINDING (rc $rc): $(ls "$w/artifacts/" | tr '\n' ' ') see $log"
    status=1
  fi
  printf '%-11s %8s %12s %9s %8s %8s %7s  %s\n' "$t" "$secs" "${execs:-?}" "${eps:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$res"
done
exit $status
