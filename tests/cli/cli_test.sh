#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_test.sh EMGSS SRC CC INCLUDE_BUILD LIBCORE: simulate -> calibrate -> estimate -> export-c
# (compiled and run) -> features -> evaluate (json), checking outputs, not only exit codes.
set -euo pipefail
emgss=$1 src=$2 cc=$3 incb=$4 lib=$5 ldflags=${6:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$work"

"$emgss" --version | grep -q '^emgss ' || fail "--version"
for c in simulate calibrate estimate evaluate features export-c; do
  # to a file, not a pipe: grep -q stops reading at its match and the writer may get SIGPIPE (pipefail)
  "$emgss" $c --help > help.txt && grep -q "usage: emgss $c" help.txt || fail "$c --help"
done

# two knee sessions at 2 kHz: deterministic per seed
"$emgss" simulate --joint knee --seed 5 --duration 10 -o a.csv
"$emgss" simulate --joint knee --seed 5 --duration 10 -o a2.csv
cmp -s a.csv a2.csv || fail "simulate is not deterministic"
"$emgss" simulate --joint knee --seed 6 --duration 10 -o b.csv
head -2 a.csv | tail -1 | grep -q '^time_s,RF_mV,VM_mV,BF_mV,ST_mV,knee_angle_deg,knee_true_deg$' || fail "simulate header"
rows=$(grep -vc '^#' a.csv)
[ "$rows" -eq 20001 ] || fail "simulate rows $rows"

"$emgss" calibrate a.csv -o m.model 2> calib.log
head -1 m.model | grep -q '^emgss-model 9' || fail "model magic"
"$emgss" estimate --model m.model b.csv -o est.csv --plot est.svg
head -1 est.csv | grep -q '^time_s,knee_angle_deg,knee_vel_deg_s,knee_angle_sd_deg,knee_vel_sd_deg_s,ch_in_use,flags,knee_measured_deg$' || fail "estimate header"
[ "$(wc -l < est.csv)" -eq 1001 ] || fail "estimate rows"
grep -q '<svg' est.svg || fail "plot"
# RMSE of the estimate against the truth of b.csv (frame means of knee_true_deg): < 10 deg
awk -F, 'NR==FNR { if ($1 ~ /^[0-9]/) { s[int(n/20)] += $7; n++ } next }
         FNR > 1 { k = FNR - 2; if (k >= 50) { d = $2 - s[k] / 20; e += d * d; m++ } }
         END { r = sqrt(e / m); print "estimate RMSE vs truth: " r " deg"; exit !(r < 10) }' b.csv est.csv || fail "estimate accuracy"

# export-c: the header compiles against the build and holds the model
"$emgss" export-c m.model -o model.h --name subject_model
cat > main.c <<'C'
#include <stdio.h>
#include "model.h"
int main(void)
{
    static emgss_est est;
    static emgss_real buf[16384];
    if (emgss_est_buf_len(&subject_model) > sizeof buf / sizeof buf[0]) return 3;
    if (emgss_est_init(&est, &subject_model, buf, sizeof buf / sizeof buf[0]) != EMGSS_OK) return 2;
    printf("%u %u %.9g\n", (unsigned)subject_model.n_ch, (unsigned)subject_model.n_joints, (double)subject_model.fs_hz);
    return 0;
}
C
# shellcheck disable=SC2086
"$cc" -std=c11 -Wall -Wextra -Werror $ldflags -I. -I"$src/include" -I"$incb" main.c "$lib" -lm -o fw
[ "$(./fw)" = "4 1 2000" ] || fail "exported model"

"$emgss" features b.csv --model m.model -o feat.csv
head -1 feat.csv | grep -q '^time_s,RF_mV_rms,RF_mV_wc,RF_mV_mav' || fail "features header"
# --model adds the activation and the joint model's input per channel; --load is applied (the
# bundled model is load-normalised: its activations at 3 kg differ from those at 0 kg)
head -1 feat.csv | grep -q 'RF_mV_act,.*RF_mV_u,.*,flat,saturated,nonfinite$' || fail "features --model header"
"$emgss" features "$src/data/sessions/knee_load3_s1.csv" --model "$src/data/models/knee.model" --load 0 -o f0.csv
"$emgss" features "$src/data/sessions/knee_load3_s1.csv" --model "$src/data/models/knee.model" --load 3 -o f3.csv
cmp -s f0.csv f3.csv && fail "features ignores --load"

# evaluate, JSON shape
"$emgss" simulate --joint knee --seed 7 --load 3 --duration 10 -o c.csv
printf 'emg_file,angle_file,load_kg\na.csv,,0\nc.csv,,3\n' > two.manifest.csv
"$emgss" evaluate two.manifest.csv --folds 3 --format json > ev.json
for key in '"protocol":' '"trials":' '"summary":' '"knee":' '"ukf":' '"hmm":' '"ridge":' '"emgss":' '"ukf_irl":' '"rmse_deg":' '"cc":' '"mean":' '"sd":' \
           '"coverage_1sd":' '"coverage_2sd":' '"rms_sd_deg":' '"nll":'; do
  grep -q "$key" ev.json || fail "evaluate json lacks $key"
done
# the sd's scores only for the methods with a variance (ukf, ukf_irl, emgss)
grep -o '"ridge":{[^}]*}' ev.json | grep -q coverage && fail "evaluate json: ridge has sd scores"
grep -o '"emgss":{"rmse_deg":[^}]*}' ev.json | head -1 | grep -q '"coverage_2sd":0\.[0-9]' \
  || fail "evaluate json: the coverage_2sd of emgss is not a share"
if command -v python3 >/dev/null && python3 -c 'import json' 2>/dev/null; then
  python3 -c 'import json,sys; d=json.load(open("ev.json")); assert len(d["trials"])==2; assert d["summary"]["knee"]["emgss"]["rmse_deg"]["mean"] > 0' \
    || fail "evaluate json does not parse"
fi

# evaluate --blocks: the per-block rows cover every scored frame, and their RMSEs combine to the
# trial's (sqrt of the scored-weighted mean square); JSON has the block keys
"$emgss" evaluate two.manifest.csv --folds 3 --baselines off --blocks > evb.txt
awk '/per test block/ {on = 1; next}
     on && $2 ~ /^[0-9]+$/ {n[$1] += $3; s[$1] += $3 * $4 * $4; rows[$1]++}
     on && $2 == "all" {tn[$1] = $3; tr[$1] = $4}
     END {if (length(tn) != 2) exit 1
          for (t in tn) {if (rows[t] != 3 || n[t] != tn[t]) exit 1
                         d = sqrt(s[t] / n[t]) - tr[t]; if (d > 0.02 || d < -0.02) exit 1}}' evb.txt \
  || fail "evaluate --blocks: block rows do not combine to the trial RMSE"
"$emgss" evaluate two.manifest.csv --folds 3 --baselines off --blocks --format json > evb.json
for key in '"blocks":' '"angle_sd_deg":' '"bias_deg":' '"train_min_deg":' '"outside_share":' '"sensor_rmse_deg":'; do
  grep -q "$key" evb.json || fail "evaluate --blocks json lacks $key"
done
grep -q '"blocks":' ev.json && fail "evaluate json has blocks without --blocks"
echo "cli_roundtrip: ok"
