#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_plot.sh EMGSS: what people look at. estimate's summary (RMSE and CC per joint, recomputed
# here from its CSV), its measured-angle columns, evaluate --dump's time, file and SD columns,
# and the SVG plot: well-formed, one panel per joint, title, legend, axis titles, round ticks,
# a y-range covering the +-2 SD band, the unscored start, the scores; rendered by headless
# Chromium when it is installed (exit 77, skipped, after the other checks when it is not).
set -u
emgss=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

# a two-joint subject: calibrate on one session, estimate another (not in-sample)
"$emgss" simulate --joint both --fs 1000 --duration 20 --seed 3 -o a.csv 2> /dev/null || fail "simulate a"
"$emgss" simulate --joint both --fs 1000 --duration 12 --seed 4 -o b.csv 2> /dev/null || fail "simulate b"
"$emgss" calibrate a.csv -o m.model 2> /dev/null || fail "calibrate"
"$emgss" estimate --model m.model b.csv -o est.csv --plot est.svg 2> est.err || fail "estimate: $(head -3 est.err)"

# --- 1. the CSV carries the measured angle: the frame mean of the trial's angle column
head -1 est.csv | grep -q ',ch_in_use,flags,knee_measured_deg,ankle_measured_deg$' || fail "estimate header: $(head -1 est.csv)"
# frame k (1-based data row k+1 of est.csv) averages rows (k-1) 10 + 1 .. k 10 of b.csv
awk -F, 'NR == FNR { if ($1 ~ /^[0-9]/) { s[int(n / 10)] += $10; n++ } next }
         FNR > 1 { k = FNR - 2; d = $12 - s[k] / 10; if (d < 0) d = -d; if (d > 1e-4 * (1 + s[k] / 10)) bad++ ; m++ }
         END { exit !(m == 1200 && bad == 0) }' b.csv est.csv || fail "knee_measured_deg is not the frame-mean angle"

# --- 2. the summary: RMSE and CC per joint over the frames from the stated one, recomputed
grep -q "not one of the 1 trial(s) m.model was calibrated on" est.err || fail "no out-of-sample note: $(cat est.err)"
grep -q "estimated by m.model (causal, streaming; init prior); not one of its 1 calibration trial(s)" est.svg ||
    fail "no out-of-sample note in the plot"
# in-sample: estimate on the calibration trial itself (read as a manifest: loaded, not streamed)
grep -q '^# calibration trial: emg-fnv1a64 [0-9a-f]\{16\}, 20000 rows, a.csv$' m.model || fail "no trial id in m.model"
printf 'emg_file,angle_file,load_kg\na.csv,,0\n' > a.manifest.csv
"$emgss" estimate --model m.model a.manifest.csv -o ea.csv 2> ea.err || fail "estimate a: $(cat ea.err)"
grep -q "IN-SAMPLE: m.model was calibrated on this trial's EMG (a.csv)" ea.err || fail "in-sample not detected: $(cat ea.err)"
# a model without the ids (older emgss): the reader is told to judge
grep -v '^# calibration trial:' m.model > old.model
"$emgss" estimate --model old.model b.csv -o eo.csv 2> eo.err || fail "estimate old.model: $(cat eo.err)"
grep -q "in-sample if this trial was used to calibrate old.model" eo.err || fail "no in-sample caveat: $(cat eo.err)"
first=$(sed -n 's/.*from frame \([0-9]*\) .*/\1/p' est.err)
[ -n "$first" ] && [ "$first" -gt 1 ] || fail "the unscored start is not stated: $(cat est.err)"
for jc in "knee 2 12" "ankle 6 13"; do
    set -- $jc
    line=$(grep "b.csv: $1: RMSE" est.err) || fail "no $1 score: $(cat est.err)"
    rmse=$(echo "$line" | sed 's/.*RMSE \([0-9.]*\) deg.*/\1/')
    cc=$(echo "$line" | sed 's/.*CC \([0-9.-]*\) over.*/\1/')
    awk -F, -v e="$2" -v m="$3" -v f="$first" -v r="$rmse" -v c="$cc" '
        FNR > 1 && FNR - 1 >= f { x = $e; y = $m; se += (x - y) ^ 2; sx += x; sy += y; sxx += x * x; syy += y * y; sxy += x * y; n++ }
        END { rm = sqrt(se / n); cp = sxx - sx * sx / n; cr = syy - sy * sy / n; k = (sxy - sx * sy / n) / sqrt(cp * cr)
              d1 = rm - r; d2 = k - c; if (d1 < 0) d1 = -d1; if (d2 < 0) d2 = -d2
              if (d1 > 0.01 || d2 > 0.002) { print "recomputed RMSE " rm " CC " k; exit 1 } }' est.csv ||
        fail "$1: the printed RMSE $rmse / CC $cc disagree with est.csv"
done

# --- 3. the SVG: well-formed, structure and content
if command -v xmllint > /dev/null; then
    xmllint --noout est.svg || fail "est.svg is not well-formed XML"
else
    head -1 est.svg | grep -q '^<?xml' && tail -1 est.svg | grep -q '^</svg>$' || fail "est.svg: no XML prologue or </svg>"
    [ "$(grep -c '<g ' est.svg)" -eq "$(grep -c '</g>' est.svg)" ] || fail "est.svg: unbalanced <g>"
fi
grep -q 'font-weight="bold">b.csv</text>' est.svg || fail "title is not the file's base name"
for s in '>measured</text>' '>estimate</text>' '>estimate +- 2 SD</text>' '>not scored</text>' \
         '>time (s)</text>' '>knee angle (deg)</text>' '>ankle angle (deg)</text>' \
         "RMSE $(grep 'knee: RMSE' est.err | sed 's/.*RMSE \([0-9.]*\) deg.*/\1/') deg"; do
    grep -qF "$s" est.svg || fail "est.svg lacks '$s'"
done
[ "$(grep -c '<clipPath' est.svg)" -eq 2 ] || fail "est.svg: not one panel per joint"
# y ticks of each panel (text-anchor end, in order): round values, even steps of 1, 2 or 5 x 10^k,
# and the range covers estimate +- 2 SD and the measured angle over the scored frames
grep 'text-anchor="end">' est.svg | grep -v 'font-weight' | sed 's/.*>\([-0-9.]*\)<\/text>/\1/' > ticks.txt
awk 'NR == 1 { p = $1; next } { s = $1 - p; if (s > 0) { if (!step) step = s; else if (s - step > 1e-9 || step - s > 1e-9) bad = 1 } else { n++ ; step = 0 } p = $1 }
     END { exit bad }' ticks.txt || fail "uneven y ticks: $(tr '\n' ' ' < ticks.txt)"
awk 'NR > 1 { d = $1 - p; if (d > 0) { m = d / 10 ^ int(log(d) / log(10) - (d < 1)); if (m > 9.999) m /= 10
              if (!(m > 0.999 && m < 1.001 || m > 1.999 && m < 2.001 || m > 4.999 && m < 5.001)) bad = 1 } } { p = $1 }
     END { exit bad }' ticks.txt || fail "y ticks not round: $(tr '\n' ' ' < ticks.txt)"
# panel 1 (knee) is the first run of increasing ticks, panel 2 (ankle) the second
for jc in "1 2 4 12" "2 6 8 13"; do
    set -- $jc
    range=$(awk -v want="$1" 'NR == 1 || $1 < p { panel++ } panel == want { if (!got) { lo = $1; got = 1 } hi = $1 } { p = $1 } END { print lo, hi }' ticks.txt)
    awk -F, -v e="$2" -v sd="$3" -v m="$4" -v f="$first" -v lo="${range% *}" -v hi="${range#* }" '
        FNR > 1 && FNR - 1 >= f { a = $e - 2 * $sd; b = $e + 2 * $sd; if (a < lo - 1e-6 || b > hi + 1e-6 || $m < lo || $m > hi) bad++ }
        END { exit bad > 0 }' est.csv || fail "panel $1: y range $range does not cover the +-2 SD band and the measured angle"
done

# --- 4. without a measured angle: no scores, no measured columns, a plot all the same
cut -d, -f1-9 b.csv > noang.csv
"$emgss" estimate --model m.model noang.csv --emg 2-9 -o e0.csv --plot e0.svg 2> e0.err || fail "estimate without angle: $(cat e0.err)"
grep -q "RMSE" e0.err e0.svg && fail "scores without a measured angle"
grep -q measured e0.csv && fail "measured columns without a measured angle"
grep -q '>measured</text>' e0.svg && fail "a legend entry for a measured angle that is not there"

# --- 5. evaluate --dump: file, time_s and the SD of the methods with a variance
"$emgss" evaluate b.csv --folds 2 --dump d.csv > /dev/null 2> d.err || fail "evaluate --dump: $(head -2 d.err)"
head -1 d.csv | grep -q '^file,trial,frame,time_s,joint,scored,measured_deg,' || fail "dump header: $(head -1 d.csv)"
for c in ukf_sd_deg emgss_sd_deg; do head -1 d.csv | grep -q ",$c" || fail "dump lacks $c"; done
head -1 d.csv | grep -q 'ridge_sd_deg\|mean_sd_deg' && fail "dump: an SD for a method without a variance"
# time_s = (frame + 1) 10 ms; every SD in emgss's column finite and > 0 in scored frames
col=$(head -1 d.csv | tr ',' '\n' | grep -nx emgss_sd_deg | cut -d: -f1)
awk -F, -v c="$col" 'NR > 1 { if ($1 != "\"b.csv\"") bad++; d = $4 - ($3 + 1) * 0.01; if (d < 0) d = -d; if (d > 1e-9) bad++
                              if ($6 == 1 && !($c > 0 && $c < 1000)) bad++; n++ }
                     END { exit !(n == 2400 && bad == 0) }' d.csv || fail "dump: file, time_s or emgss_sd_deg wrong"

# --- 6. headless Chromium renders the plot (no network needed: a local file)
chrome=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chrome" ]; then echo "chromium absent: render skipped"; exit 77; fi
timeout 120 "$chrome" --headless --disable-gpu --no-sandbox --user-data-dir="$tmp/chrome" --no-first-run \
    --disable-background-networking --disable-extensions --hide-scrollbars \
    --screenshot="$tmp/est.png" --window-size=1000,700 "file://$tmp/est.svg" > chrome.log 2>&1
[ -s est.png ] || fail "chromium wrote no screenshot: $(tail -3 chrome.log)"
[ "$(head -c 8 est.png | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "est.png is not a PNG"
# a blank or error page compresses to a few kB; the two panels with their lines do not
[ "$(wc -c < est.png)" -gt 30000 ] || fail "est.png is $(wc -c < est.png) bytes: nothing drawn?"
echo "cli_plot: ok"
