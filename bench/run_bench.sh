#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Run the benchmarks and merge their timings with callgrind instruction counts.
#   bench/run_bench.sh BUILD_DIR [REPS]
# prints module,case,ns_per_frame_median,ns_p10,ns_p90,instructions_per_frame,sizeof_obj,buf_bytes
# for bench_stages and bench_estimator, then bench_calib's rows. Instruction counts: each case's
# measured loop runs once under
#   valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file=OUT BENCH --callgrind
# where the binary toggles collection around the loop and dumps it under "module/case/frames"
# (CALLGRIND_TOGGLE_COLLECT, CALLGRIND_DUMP_STATS_AT); Ir of the dump / frames is the figure.
# The dumps stay in BUILD_DIR/bench/cg/ for callgrind_annotate.
set -euo pipefail
B=${1:?usage: run_bench.sh BUILD_DIR [REPS]}
REPS=${2:-31}
D="$B/bench"
CG="$D/cg"
rm -rf "$CG" && mkdir -p "$CG"
declare -A IR
if command -v valgrind >/dev/null; then
  for b in bench_stages bench_estimator; do
    valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="$CG/$b.out" "$D/$b" --callgrind \
      >/dev/null 2>"$CG/$b.log"
    for f in "$CG/$b.out".*; do
      tag=$(sed -n 's/^desc: Trigger: Client Request: //p' "$f")
      ir=$(sed -n 's/^summary: //p' "$f")
      frames=${tag##*/}
      IR[${tag%/*}]=$(( (ir + frames / 2) / frames ))
    done
  done
fi
echo "module,case,ns_per_frame_median,ns_p10,ns_p90,instructions_per_frame,sizeof_obj,buf_bytes"
for b in bench_stages bench_estimator; do
  "$D/$b" --reps "$REPS" 2>/dev/null | tail -n +2 | while IFS=, read -r mod cas med p10 p90 _ so bb; do
    echo "$mod,$cas,$med,$p10,$p90,${IR[$mod/$cas]:--1},$so,$bb"
  done
done
"$D/bench_calib" --reps 7
