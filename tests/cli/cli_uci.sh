#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_uci.sh EMGSS SRC: the real UCI recordings are read as they are (header lines, tab
# separated, Spanish channel names, trailing empty rows) and the estimate beats the baselines
# on them. Skips (77) when ../shared/data is absent.
set -euo pipefail
emgss=$1 src=$2
data="$src/../shared/data/uci-lower-limb"
[ -d "$data" ] || { echo "SKIP: $data absent"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# every file loads (features of the whole file)
for f in "$data"/*.txt; do
  "$emgss" features "$f" --fs 1000 -o "$work/f.csv" || { echo "FAIL: $f"; exit 1; }
done
# names from the "Channel k: 'NAME'" lines select columns, in both spellings
"$emgss" features "$data/1Nsen.txt" --fs 1000 --emg RF,BF,VM,ST -o "$work/f.csv"
"$emgss" features "$data/11Nsen.txt" --fs 1000 --emg "Recto Femoral,Biceps Femoral" -o "$work/f.csv"
# on three trials, emgss beats both the paper's UKF and the ridge baseline on average
"$emgss" evaluate "$data/10Nsen.txt" --fs 1000 --format json > "$work/a.json"
"$emgss" evaluate "$data/5Npie.txt" --fs 1000 --format json > "$work/b.json"
"$emgss" evaluate "$data/3Nsen.txt" --fs 1000 --format json > "$work/c.json"
get() { grep -o "\"$2\":{\"rmse_deg\":{\"mean\":[0-9.]*" "$1" | head -1 | sed 's/.*://'; }
tot() { awk -v a="$(get "$work/a.json" "$1")" -v b="$(get "$work/b.json" "$1")" -v c="$(get "$work/c.json" "$1")" 'BEGIN { print (a + b + c) / 3 }'; }
e=$(tot emgss) u=$(tot ukf) r=$(tot ridge)
echo "mean RMSE over 3 UCI trials: emgss $e, ukf $u, ridge $r deg"
awk -v e="$e" -v u="$u" -v r="$r" 'BEGIN { exit !(e < u && e < r) }'
# a short walking trial (5.4 s): every fold is scored (issue 15: calibration falls back instead
# of giving up, and says so), and the fallbacks are reported on stderr and in the JSON
if [ -f "$data/1Nmar.txt" ]; then
  "$emgss" evaluate "$data/1Nmar.txt" --fs 1000 --format json > "$work/m.json" 2> "$work/m.err" ||
    { echo "FAIL: 1Nmar evaluate: $(cat "$work/m.err")"; exit 1; }
  grep -q 'calibration fallback' "$work/m.err" || { echo "FAIL: 1Nmar: no fallback note on stderr"; exit 1; }
  grep -q '"fold_notes":\[{"fold":' "$work/m.json" || { echo "FAIL: 1Nmar: no fold_notes in the JSON"; exit 1; }
  grep -q '"emgss":{"rmse_deg":{"mean":[0-9]' "$work/m.json" || { echo "FAIL: 1Nmar: emgss not scored"; exit 1; }
fi
