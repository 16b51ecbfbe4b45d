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
  # issue 16 point 3: the walking band's width: 1Nmar's RMS sd was 208 deg against an RMSE of 19.6
  # (a level spread from two CV blocks, no cap); now at most the training angles' spread
  grep -o '"emgss":{"rmse_deg":[0-9.e+-]*,"cc":[^,]*,"coverage_1sd":[^,]*,"coverage_2sd":[^,]*,"rms_sd_deg":[^,]*' \
    "$work/m.json" | head -1 | tr ':,' '  ' | awk '{ printf "1Nmar: RMS sd %.1f deg, RMSE %.1f deg\n", $11, $3; exit !($11 > 0 && $11 < 1.5 * $3) }' ||
    { echo "FAIL: 1Nmar: the angle sd is far wider than the error"; exit 1; }
fi
# issue 16 point 3: the calibrated angle sd holds out of sample on the standing trials (pie 1,
# 3-10, docs/estimator.md 5.1): mean share inside +-2 sd 90-98 %, inside +-1 sd 60-76 %, RMS sd
# 0.8-1.5 x the RMSE, no trial below 70 % at +-2 sd (it was 89 % at +-2 sd with the eq. 18 fit
# seen by the CV quarters)
: > "$work/cov.txt"
for i in 1 3 4 5 6 7 8 9 10; do
  f="$data/${i}Npie.txt"
  [ -f "$f" ] || continue
  "$emgss" evaluate "$f" --baselines off --format json > "$work/p.json" 2> "$work/p.err" ||
    { echo "FAIL: ${i}Npie evaluate: $(cat "$work/p.err")"; exit 1; }
  grep -o '"emgss":{"rmse_deg":[0-9.e+-]*,"cc":[^,]*,"coverage_1sd":[^,]*,"coverage_2sd":[^,]*,"rms_sd_deg":[^,]*' \
    "$work/p.json" | head -1 | tr ':,' '  ' | awk '{ print $3, $7, $9, $11 }' >> "$work/cov.txt"
done
awk '{ n++; c1 += $2; c2 += $3; r += $4 / $1; if (n == 1 || $3 < lo) lo = $3 }
     END { printf "pie: %d trials, inside +-1 sd %.3f, +-2 sd %.3f (lowest %.3f), RMS sd / RMSE %.2f\n", n, c1 / n, c2 / n, lo, r / n
           exit !(n == 9 && c2 / n >= 0.90 && c2 / n <= 0.98 && c1 / n >= 0.60 && c1 / n <= 0.76 && r / n >= 0.8 && r / n <= 1.5 && lo >= 0.70) }' "$work/cov.txt" ||
  { echo "FAIL: the angle sd's coverage on the pie trials is outside issue 16's targets"; exit 1; }
