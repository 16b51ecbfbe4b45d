#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_traps.sh EMGSS SRC: issue 14 point 1, no silent wrong results: each trap is refused with
# a message naming what is wrong and a non-zero exit, or handled correctly.
set -uo pipefail
emgss=$1 src=$2
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
knee=$src/data/models/knee.model

# --- 1. sampling rate: the file's own rate, never the model's forced on it
"$emgss" simulate --joint knee --seed 1 --duration 3 -o sim2k.csv || exit 1    # 2 kHz
"$emgss" simulate --joint knee --seed 1 --duration 3 --fs 1000 -o sim1k.csv || exit 1
# streaming estimate: the time column says 2000 Hz, the model 1000 Hz
expect 1 "sim2k.csv: sampled at 2000 Hz \(from its time column\).*knee.model is for 1000 Hz" \
  "$emgss" estimate --model "$knee" sim2k.csv -o e.csv
[ -e e.csv ] && fail "estimate at the wrong rate left e.csv"
ls -a | grep -q '\.tmp-' && fail "estimate at the wrong rate left a temporary file"
# loaded (manifest) estimate and features: the same check
printf 'emg_file,angle_file,load_kg\n%s,,0\n' "$work/sim2k.csv" > m2k.manifest.csv
expect 1 "sampled at 2000 Hz.*is for 1000 Hz" "$emgss" estimate --model "$knee" m2k.manifest.csv -o e.csv
expect 1 "sampled at 2000 Hz.*is for 1000 Hz" "$emgss" features --model "$knee" sim2k.csv -o f.csv
# --fs is the trial's rate, not ignored
expect 1 "sampled at 2000 Hz \(from --fs\)" "$emgss" estimate --model "$knee" sim1k.csv --fs 2000 -o e.csv
# the right rate still runs, one row per 10 ms frame
"$emgss" estimate --model "$knee" sim1k.csv -o e.csv 2> err.txt || fail "estimate at 1 kHz: $(cat err.txt)"
[ "$(wc -l < e.csv)" -eq 301 ] || fail "estimate at 1 kHz: $(wc -l < e.csv) lines, want 301"
# no time column: the header's "N samples per second" (the UCI DataLOG header)
{ echo "Channel 1: 'RF', 3000 values, units mV, no filters (a header in the UCI DataLOG style)."
  echo "Channel 2: 'VM', 3000 values, units mV, no filters (a header in the UCI DataLOG style)."
  echo "Channel 3: 'BF', 3000 values, units mV, no filters (a header in the UCI DataLOG style)."
  echo "Channel 4: 'ST', 3000 values, units mV, no filters (a header in the UCI DataLOG style)."
  echo "Channel 5: 'FX', 150 values, engineering units: deg, extrapolated from 50 to 2000 samples per second."
  echo
  tail -n +3 sim2k.csv | cut -d, -f2-6 | tr , '\t'; } > uci2k.txt
expect 1 "uci2k.txt: sampled at 2000 Hz \(from its header\).*is for 1000 Hz" \
  "$emgss" estimate --model "$knee" uci2k.txt -o e.csv
expect 1 "sampled at 2000 Hz \(from its header\)" "$emgss" features --model "$knee" uci2k.txt -o f.csv
"$emgss" features uci2k.txt -o f.csv 2> err.txt || fail "features reads the header's rate: $(cat err.txt)"
# --fs outside the estimator's range is refused when parsed
expect 2 "--fs: '100000' is not a number in \[10, 4000\]" "$emgss" features sim1k.csv --fs 100000 -o f.csv

# --- 2. envelope models: rows are frames (1 / frame_s), the model's fs_hz is not their rate
"$emgss" simulate --joint knee --seed 2 --duration 6 --fs 1000 -o s.csv || exit 1
# 10-sample frame means of |EMG| and of the angle: a 100 Hz envelope trial
awk -F, 'NR <= 2 { if (NR == 2) print "time_s,RF,VM,BF,ST,knee_angle_deg"; next }
  { for (c = 2; c <= 5; c++) a[c] += ($c < 0 ? -$c : $c); g += $6; n++
    if (n == 10) { printf "%.2f", k * 0.01; k++; for (c = 2; c <= 5; c++) { printf ",%.6g", a[c] / 10; a[c] = 0 }
                   printf ",%.5g\n", g / 10; g = 0; n = 0 } }' s.csv > env.csv
"$emgss" calibrate --input envelope env.csv -o env.model 2> err.txt || { fail "calibrate envelope: $(cat err.txt)"; }
sed 's/^fs_hz = [0-9]*/fs_hz = 0/' env.model > env0.model
sed 's/^fs_hz = [0-9]*/fs_hz = 200/' env.model > env200.model
printf 'emg_file,angle_file,load_kg\n%s,,0\n' "$work/env.csv" > env.manifest.csv
for m in env env0 env200; do
  for in in env.csv env.manifest.csv; do
    rm -f e.csv
    timeout 60 "$emgss" estimate --model $m.model $in -o e.csv 2> err.txt || fail "estimate --model $m.model $in: $(head -2 err.txt)"
    [ -f e.csv ] && [ "$(wc -l < e.csv)" -eq 601 ] || fail "estimate --model $m.model $in: $(wc -l < e.csv 2>/dev/null) lines, want 601"
  done
done
ls -a | grep -q '\.tmp-' && fail "estimate on an envelope model left a temporary file"
# a 200 Hz envelope trial (two rows per 10 ms frame) is refused, not read as twice the frames
awk -F, -v OFS=, 'NR == 1 { print; next } { print; $1 = sprintf("%.3f", $1 + 0.005); print }' env.csv > env200.csv
expect 1 "env200.csv: sampled at 200 Hz \(from its time column\).*env.model is for 100 Hz" \
  "$emgss" estimate --model env.model env200.csv -o e.csv

# --- 3. columns: a blank, missing or constant angle column is named, never shifted
awk -F, -v OFS=, 'NR == 1 { next } NR > 2 { $6 = "" } { NF = 6; print }' sim1k.csv > blank.csv  # header kept, cells empty
expect 1 "blank.csv: angle column 6 'knee_angle_deg' has no values \(empty or NaN in every row\)" "$emgss" calibrate blank.csv -o b.model
expect 1 "angle column 6 'knee_angle_deg' has no values" "$emgss" evaluate --baselines off blank.csv --fs 1000 --folds 2
grep -q "no data rows" err.txt && fail "an all-empty angle column said 'no data rows'"
# estimate needs no angle: the 4 EMG channels at 1 kHz, exactly as without the blank column
"$emgss" estimate --model "$knee" blank.csv --fs 1000 -o e.csv 2> err.txt || fail "estimate with a blank angle column: $(cat err.txt)"
cut -d, -f2-5 sim1k.csv | tail -n +2 > noang.csv
"$emgss" estimate --model "$knee" noang.csv --fs 1000 --emg 1-4 -o e0.csv || fail "estimate without an angle column"
# (e.csv has the measured angle's column too, knee_measured_deg, all empty: compare the estimate)
cmp -s <(cut -d, -f1-7 e.csv) e0.csv || fail "a blank angle column changed the estimate (columns shifted)"
[ "$(cut -d, -f8 e.csv | sort -u | tr '\n' ' ')" = " knee_measured_deg " ] || fail "blank angle column: measured column not empty"
# an empty EMG column is named
awk -F, -v OFS=, 'NR > 2 { $3 = "" } { print }' sim1k.csv > blankemg.csv
expect 1 "no complete data row: column 3 'VM_mV' is empty" "$emgss" estimate --model "$knee" blankemg.csv -o e.csv
awk -F, -v OFS=, 'NR > 2 { $6 = "7" } { print }' sim1k.csv > const.csv
expect 1 "const.csv: angle column 6 'knee_angle_deg' is constant \(7 in every row\)" "$emgss" calibrate const.csv -o b.model
expect 1 "angle column 6 'knee_angle_deg' is constant" "$emgss" evaluate --baselines off const.csv --folds 2
expect 1 "--angle.*'hip_angle_deg'.*knee_angle_deg" "$emgss" calibrate sim1k.csv --angle hip_angle_deg -o b.model

# --- 4. options: whole numbers, --opt=value, outputs checked before the run, foreign formats
sess=$src/data/sessions/knee_load0_s1.csv
expect 2 "--folds: '2.5' is not a whole number" "$emgss" evaluate --baselines off "$sess" --folds 2.5
expect 2 "--wc-window: '7.5' is not a whole number" "$emgss" features sim1k.csv --wc-window 7.5 -o f.csv
expect 2 "--seed: '1.5' is not a whole number" "$emgss" simulate --seed 1.5 -o x.csv
"$emgss" estimate --model "$knee" sim1k.csv -o e1.csv --init measured || fail "estimate --opt value"
"$emgss" estimate --model="$knee" sim1k.csv -o e2.csv --init=measured 2> err.txt || fail "estimate --opt=value: $(cat err.txt)"
cmp -s e1.csv e2.csv || fail "estimate --model=M differs from --model M"
"$emgss" evaluate --baselines off "$sess" --folds 2 --format json > j1.json || fail "evaluate --folds 2"
"$emgss" evaluate --baselines off "$sess" --folds=2 --format=json > j2.json 2> err.txt || fail "evaluate --folds=2: $(cat err.txt)"
cmp -s j1.json j2.json || fail "evaluate --folds=2 differs from --folds 2"
expect 1 "-o nodir/e.csv: cannot write: No such file or directory" "$emgss" estimate --model "$knee" sim1k.csv -o nodir/e.csv
expect 1 "--plot nodir/e.svg: cannot write: No such file or directory" \
  "$emgss" estimate --model "$knee" sim1k.csv -o e.csv --plot nodir/e.svg
expect 1 "--dump nodir/d.csv: cannot write: No such file or directory" "$emgss" evaluate --baselines off "$sess" --folds 2 --dump=nodir/d.csv
expect 1 "-o nodir/m.model: cannot write" "$emgss" calibrate sim1k.csv -o nodir/m.model
expect 1 "-o .: cannot write: is a folder" "$emgss" simulate --duration 1 -o .
expect 1 "-o nodir/x.h: cannot write" "$emgss" export-c "$knee" -o nodir/x.h
expect 1 "-o nodir/f.csv: cannot write" "$emgss" features sim1k.csv -o nodir/f.csv
printf '\377BIOSEMI\0\0\0\0' > rec.dat                                   # BDF magic
expect 1 "rec.dat: unsupported format \(BDF\): convert to CSV or .sto" "$emgss" calibrate rec.dat -o m.model
printf '\002\120\0\0\0\0' > walk.dat                                    # C3D magic
expect 1 "unsupported format \(C3D\): convert to CSV or .sto" "$emgss" estimate --model "$knee" walk.dat -o e.csv
{ printf '0       %176s768     %60s2   ' '' ''; printf '\0\1%.0s' $(seq 50); } > eeg.dat   # EDF header
expect 1 "unsupported format \(EDF\): convert to CSV or .sto" "$emgss" features eeg.dat -o f.csv
cp sim1k.csv rec.edf
expect 1 "rec.edf: unsupported format \(EDF\)" "$emgss" evaluate --baselines off rec.edf --folds 2

# --- 5. gaps: empty angle cells inside the data are gaps, skipped and counted, not an error
awk -F, -v OFS=, 'NR > 2 && ((NR > 2000 && NR < 2600) || (NR > 7000 && NR < 7300)) { $6 = "" } { print }' "$sess" > gaps.csv
"$emgss" evaluate --baselines off gaps.csv --folds 2 --format json > g.json 2> err.txt || fail "evaluate with angle gaps: $(head -2 err.txt)"
grep -q "gaps.csv: 898 angle cells are empty or NaN: gaps, skipped in fitting and scoring" err.txt || fail "gaps not counted: $(head -2 err.txt)"
grep -q '"rmse_deg":[0-9]' g.json || grep -q '"rmse' g.json || fail "evaluate with gaps: no RMSE"
grep -qi 'nan' g.json && fail "evaluate with gaps: NaN in the results"
"$emgss" calibrate gaps.csv -o g.model 2> err.txt || fail "calibrate with angle gaps: $(head -2 err.txt)"
"$emgss" estimate --model g.model gaps.csv --init measured -o e.csv 2> err.txt || fail "estimate with angle gaps: $(head -2 err.txt)"
grep -qi 'nan' e.csv && fail "estimate with gaps: NaN in the output"
# the first row's angle empty too (a gap from the start)
awk -F, -v OFS=, 'NR > 2 && NR < 200 { $6 = "" } { print }' "$sess" > gap0.csv
"$emgss" estimate --model "$knee" gap0.csv --init measured -o e.csv 2> err.txt || fail "estimate, gap at the start: $(head -2 err.txt)"
grep -qi 'nan' e.csv && fail "estimate, gap at the start: NaN in the output"

[ "$fails" -eq 0 ] && echo "cli_traps: ok"
exit $((fails > 0))
