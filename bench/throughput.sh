#!/bin/sh
# SPDX-License-Identifier: MIT
# bench/throughput.sh BUILD_DIR [SECONDS [REPS]]: `emgss estimate` end to end on a simulated
# 8-channel 2 kHz recording of SECONDS (default 3600), beside pandas `read_csv` of the same
# file (parse only), REPS runs each in turn (default 3). Prints each run's wall and CPU
# seconds and peak RSS (GNU time) and the medians (docs/performance.md, "End to end").
# Files go to $TMPDIR/emgss-throughput (the one-hour CSV is 911 MB; it is kept for reruns).
set -eu
B=${1:-build}
D=${2:-3600}
N=${3:-3}
E=$B/emgss
T=${TMPDIR:-/tmp}/emgss-throughput
mkdir -p "$T"
if [ ! -f "$T/cal.model" ]; then
    "$E" simulate --joint both --duration 10 --seed 1 -o "$T/cal.csv" >/dev/null
    "$E" calibrate "$T/cal.csv" -o "$T/cal.model" >/dev/null
fi
CSV=$T/rec$D.csv
[ -f "$CSV" ] || "$E" simulate --joint both --duration "$D" --seed 9 -o "$CSV" >/dev/null
echo "file: $CSV, $(wc -c <"$CSV") bytes, $(wc -l <"$CSV") lines; model: $T/cal.model"
PANDAS=1
/usr/bin/python3 -c "import pandas" 2>/dev/null || { PANDAS=0; echo "(no pandas: python3-pandas is not installed)"; }

# run NAME CMD...: one timed run, appends "wall user sys maxrss_kb" to $T/NAME.times
run() {
    name=$1
    shift
    /usr/bin/time -f "%e %U %S %M" -o "$T/last.time" "$@" >/dev/null 2>>"$T/$name.err"
    cat "$T/last.time" >>"$T/$name.times"
}
rm -f "$T/emgss.times" "$T/pandas.times" "$T/emgss.err" "$T/pandas.err"
i=0
while [ "$i" -lt "$N" ]; do
    run emgss "$E" estimate "$CSV" --model "$T/cal.model" -o "$T/est.csv"
    [ "$PANDAS" = 1 ] && run pandas /usr/bin/python3 -c "import pandas; pandas.read_csv('$CSV', comment='#')"
    i=$((i + 1))
done
# median of column $2 of file $1
med() { awk -v c="$2" '{print $c}' "$1" | sort -g | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}'; }
printf '%-8s %8s %8s %8s %10s   (median of %s runs)\n' run wall_s user_s sys_s peak_rss_MB "$N"
for name in emgss pandas; do
    [ -f "$T/$name.times" ] || continue
    printf '%-8s %8s %8s %8s %10.1f\n' "$name" "$(med "$T/$name.times" 1)" "$(med "$T/$name.times" 2)" \
        "$(med "$T/$name.times" 3)" "$(echo "$(med "$T/$name.times" 4)" | awk '{print $1 / 1024}')"
done
if [ -f "$T/pandas.times" ]; then
    paste "$T/emgss.times" "$T/pandas.times" | awk '{print $5 / $1}' >"$T/ratio.times"
    echo "pandas wall / emgss wall, run by run: median $(med "$T/ratio.times" 1)"
fi
