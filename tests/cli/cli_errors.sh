#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_errors.sh EMGSS SRC: bad input gets a clear error (what, FILE:LINE:COL), a non-zero exit,
# and nothing half-written or lost.
set -uo pipefail
emgss=$1 src=$2
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
"$emgss" simulate --joint knee --seed 1 --duration 4 -o good.csv || exit 1
"$emgss" calibrate good.csv -o m.model 2>/dev/null || exit 1

expect 2 "unknown command" "$emgss" frobnicate
expect 2 "unknown option '--bogus'" "$emgss" estimate --bogus
expect 2 "give --model MODEL TRIAL" "$emgss" estimate good.csv
expect 1 "missing.csv.*(No such file|cannot open)" "$emgss" estimate --model m.model missing.csv -o o.csv
# a non-numeric field in the middle of the data: file, line and column
awk 'NR == 500 { $0 = "0.249,0.1,abc,0.2,0.3,5,5" } { print }' good.csv > badnum.csv
expect 1 "badnum.csv:500:[0-9]+:" "$emgss" estimate --model m.model badnum.csv -o o.csv
# a ragged row
awk 'NR == 300 { $0 = "0.149,0.1,0.2" } { print }' good.csv > ragged.csv
expect 1 "ragged.csv:300:" "$emgss" calibrate ragged.csv -o m2.model
# unknown column name lists the available ones
expect 1 "RF_mV" "$emgss" calibrate good.csv --emg RF,XX -o m2.model
# a model file with a broken line: file and line
ln=$(grep -n '^fs_hz' m.model | head -1 | cut -d: -f1)
sed "${ln}s/=.*/= notanumber/" m.model > broken.model
expect 1 "broken.model:${ln}:" "$emgss" estimate --model broken.model good.csv -o o.csv
expect 1 "broken.model:${ln}:" "$emgss" export-c broken.model -o x.h
# a model the reader takes but the estimator refuses names the field (issue 13: a NaN Q or a
# negative R diagonal passed the reader and init, then every frame failed)
sed 's/^R\.0 = \([0-9]\)/R.0 = -\1/' m.model > negr.model
expect 1 "negr.model: rejected by the estimator: R\[0\]\[0\]: diagonal <= 0" "$emgss" estimate --model negr.model good.csv -o o.csv
expect 1 "negr.model: rejected by the estimator: R\[0\]\[0\]" "$emgss" export-c negr.model -o x.h
expect 1 "negr.model: rejected by the estimator: R\[0\]\[0\]" "$emgss" features good.csv --model negr.model -o f.csv
[ ! -e x.h ] || fail "export-c wrote x.h from a refused model"
# a failing run never replaces a good output
echo "precious" > keep.csv
expect 1 "badnum.csv:500:" "$emgss" estimate --model m.model badnum.csv -o keep.csv
grep -qx precious keep.csv || fail "keep.csv was overwritten by a failed run"
ls -a | grep -q '\.tmp-' && fail "a temporary file was left behind"
# no angle: calibrate refuses clearly
cut -d, -f1-5 good.csv > noangle.csv
expect 1 "no angle column" "$emgss" calibrate noangle.csv --emg 2-5 -o m3.model
# fs unknown (no time column)
cut -d, -f2-6 good.csv > notime.csv
expect 1 "sampling rate unknown" "$emgss" calibrate notime.csv -o m3.model
# bad option values
expect 2 "--folds" "$emgss" evaluate good.csv --folds 1
expect 2 "--split" "$emgss" evaluate good.csv --split random
[ "$fails" -eq 0 ] && echo "cli_errors: ok"
exit $((fails > 0))
