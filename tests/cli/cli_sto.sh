#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_sto.sh EMGSS: OpenSim-style trials: EMG envelopes in one .sto file, angles in another,
# aligned on time (--angles), calibrated and estimated at the frame rate (--input envelope).
set -euo pipefail
emgss=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
# to_sto IN.csv OUT.sto NAME: envelopes (the RMS columns of `emgss features`) as a .sto
to_sto() {
  awk -F, -v name="$3" 'NR == 1 { n = 0; for (i = 2; i <= NF; i++) if ($i ~ /_rms$/) col[++n] = i; next }
    { rows[++m] = $0 }
    END { printf "%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\nendheader\ntime", name, m, n + 1;
          for (i = 1; i <= n; i++) printf "\tenv%d", i; printf "\n";
          for (r = 1; r <= m; r++) { split(rows[r], f, ","); printf "%s", f[1]; for (i = 1; i <= n; i++) printf "\t%s", f[col[i]]; printf "\n" } }' "$1" > "$2"
}
# angles at 100 Hz (every 20th row of the 2 kHz session), a time column, in degrees
to_ang() {
  awk -F, 'NR == 1 { next } (NR - 2) % 20 == 0 { printf "%s\t%s\n", $1, $6 }' "$1" |
    awk 'BEGIN { } { rows[++m] = $0 } END { printf "angles\nversion=1\nnRows=%d\nnColumns=2\ninDegrees=yes\nendheader\ntime\tknee_angle\n", m;
                                          for (r = 1; r <= m; r++) print rows[r] }' > "$2"
}
for s in 1 2; do
  "$emgss" simulate --joint knee --seed $((40 + s)) --duration 12 -o s$s.csv
  "$emgss" features s$s.csv -o f$s.csv
  to_sto f$s.csv env$s.sto "emg envelopes"
  grep -v '^#' s$s.csv > s${s}_nc.csv
  to_ang s${s}_nc.csv ang$s.sto
done
head -8 env1.sto | grep -q '^endheader$' || fail "sto writer"
"$emgss" calibrate env1.sto --angles ang1.sto --input envelope -o env.model 2> calib.log || { cat calib.log; fail "calibrate"; }
grep -q '^input = envelope' env.model || fail "model input kind"
"$emgss" estimate --model env.model env2.sto --angles ang2.sto -o est.csv --plot est.svg
[ "$(wc -l < est.csv)" -ge 1100 ] || fail "estimate rows $(wc -l < est.csv)"
# RMSE against the 100 Hz angles of session 2 (frame k ends at (k+1)/100 s), after 1.5 s: < 15 deg
awk -F'\t' 'NR == FNR { if ($1 ~ /^[0-9.]+$/) ang[sprintf("%.2f", $1)] = $2; next }
            FNR > 1 { split($0, f, ","); t = sprintf("%.2f", f[1] - 0.01); if (f[1] > 1.5 && (t in ang)) { d = f[2] - ang[t]; e += d * d; n++ } }
            END { r = sqrt(e / n); print "envelope-mode RMSE: " r " deg over " n " frames"; exit !(n > 900 && r < 15) }' ang2.sto est.csv \
  || fail "envelope-mode accuracy"
"$emgss" evaluate env1.sto --angles ang1.sto --input envelope --folds 3 > ev.txt || fail "evaluate"
grep -q 'emgss' ev.txt || fail "evaluate table"
echo "cli_sto: ok"
