#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_batch.sh EMGSS SRC: `emgss evaluate --by trial|subject|pool` (issue 14, points 2 and 6):
# each trial of --by trial scores exactly as evaluated alone; a manifest's subject column groups
# trials (pooled within the subject); the JSON carries the version and the options; pooling
# trials whose angle ranges disagree warns; one trial's spread is n/a; the table explains itself.
set -uo pipefail
emgss=$1 src=$2
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
# simulated sessions like the bundled ones (data/sessions), shorter: 7 s, 0 and 3 kg, 3 folds
for i in 1 2; do
  "$emgss" simulate --joint knee --fs 1000 --duration 7 --seed "$i" --load 0 -o "knee_load0_s$i.csv" || exit 1
  "$emgss" simulate --joint knee --fs 1000 --duration 7 --seed "$((i + 10))" --load 3 -o "knee_load3_s$i.csv" || exit 1
done
trials="knee_load0_s1.csv knee_load3_s1.csv knee_load0_s2.csv"
# the Table IV baselines are left out (--baselines off: they about double each run, and
# more under ASan); section 7 checks the option itself
K="--folds 3 --baselines off"

# 1. --by trial: every trial's row and JSON object are those of the trial evaluated alone
# shellcheck disable=SC2086
"$emgss" evaluate --by trial $K $trials > bt.txt 2> bt.err || fail "--by trial exits $? ($(head -2 bt.err))"
# shellcheck disable=SC2086
"$emgss" evaluate --by trial $K $trials --format json > bt.json 2> /dev/null || fail "--by trial json exits $?"
for f in $trials; do
  # shellcheck disable=SC2086
  "$emgss" evaluate $K "$f" > "alone_$f.txt" 2> /dev/null || fail "evaluate $f alone"
  row=$(grep "^$f " "alone_$f.txt")
  [ -n "$row" ] || fail "no row for $f alone"
  [ "$(grep -c "^$f " bt.txt)" -eq 1 ] || fail "--by trial: not one row for $f"
  grep -qxF "$row" bt.txt || fail "--by trial row of $f differs from alone: '$(grep "^$f " bt.txt)' vs '$row'"
done
# shellcheck disable=SC2086
"$emgss" evaluate $K knee_load0_s1.csv --format json > alone.json 2> /dev/null || fail "evaluate alone (json)"
obj=$(grep '^{"file":"knee_load0_s1.csv"' alone.json | sed 's/[],]*$//')
[ -n "$obj" ] && grep -qF "$obj" bt.json || fail "--by trial JSON of knee_load0_s1.csv differs from alone"
grep -q "each trial evaluated on its own (--by trial)" bt.txt || fail "--by trial header: $(head -1 bt.txt)"
grep -q '^mean +- sd (3 trials) ' bt.txt || fail "--by trial: no summary over 3 trials"
grep -q 'pooled' bt.txt && fail "--by trial says it pools"

# 2. the table explains itself: every method printed, the protocol with its folds and guards
for m in mean hmm ukf ridge emgss; do
  grep -Eq "^(methods:)? +$m +[a-z(]" bt.txt || fail "no line says what $m is"
done
grep -q '^protocol: 3-fold cross-validation (--split blocks)' bt.txt || fail "no protocol line"
grep -q 'frames before and [0-9]* after the block' bt.txt || fail "protocol does not give the guards"
grep -q 'starts from the training prior (--init prior)' bt.txt || fail "protocol does not give the init"
"$emgss" evaluate --help > help.txt || fail "evaluate --help"
for m in mean hmm ukf ukf_irl ridge emgss; do grep -Eq "^  $m +[a-z(]" help.txt || fail "--help: no line for $m"; done
grep -q -- '--by pool' help.txt || fail "--help does not describe --by"

# 3. one trial: the spread is n/a, not +- 0.00 (text), null (JSON)
cp alone_knee_load0_s1.csv.txt one.txt
grep '^mean +- sd ' one.txt | grep -q '+-  n/a' || fail "one trial: spread not n/a: $(grep '^mean +- sd' one.txt)"
grep -q '+- 0\.00' one.txt && fail "one trial: spread printed as +- 0.00"
grep '^CC mean +- sd ' one.txt | grep -q '+-   n/a' || fail "one trial: CC spread not n/a"
grep -q '"sd":null' alone.json || fail "one trial: JSON sd not null"
grep -q '"sd":0[,}]' alone.json && fail "one trial: JSON sd 0"
"$emgss" evaluate --by trial $K knee_load0_s1.csv > one_bt.txt 2> /dev/null
grep '^mean +- sd (1 trials)' one_bt.txt | grep -q 'n/a' || fail "--by trial, one trial: spread not n/a"

# 4. a manifest's subject column: per subject by default, the subject's trials pooled
{ echo "emg_file,angle_file,load_kg,subject"
  echo "knee_load0_s1.csv,,0,S1"; echo "knee_load0_s2.csv,,0,S2"
  echo "knee_load3_s1.csv,,3,S1"; echo "knee_load3_s2.csv,,3,S2"; } > subj.manifest.csv
"$emgss" evaluate $K subj.manifest.csv > bs.txt 2> bs.err || fail "subject manifest exits $? ($(head -2 bs.err))"
grep -q '4 trial(s) of 2 subject(s), each subject evaluated on its own (--by subject)' bs.txt ||
  fail "subject manifest: not per subject by default: $(head -1 bs.txt)"
grep -q '^S1 ' bs.txt && grep -q '^S2 ' bs.txt || fail "subject manifest: no S1 and S2 rows"
grep -q '^  knee_load3_s1.csv ' bs.txt || fail "subject manifest: S1's trials not listed under it"
grep -q '^mean +- sd (2 subjects)' bs.txt || fail "subject manifest: no summary over 2 subjects"
"$emgss" evaluate $K subj.manifest.csv --format json > bs.json 2> /dev/null || fail "subject json"
# S1 is its two trials pooled: the same objects as evaluating the pair together
{ echo "emg_file,angle_file,load_kg"; echo "knee_load0_s1.csv,,0"; echo "knee_load3_s1.csv,,3"; } > s1.manifest.csv
"$emgss" evaluate $K s1.manifest.csv --format json > s1.json 2> /dev/null || fail "S1 pair"
for f in knee_load0_s1.csv knee_load3_s1.csv; do
  obj=$(grep "^{\"file\":\"[^\"]*$f\"" s1.json | sed 's/[],]*$//')
  [ -n "$obj" ] && grep -qF "$obj" bs.json || fail "subject S1: $f is not scored as in the pooled pair"
done
grep -q '"unit":"S1","n_trials":2' bs.json || fail "subject json: no unit S1 with 2 trials"
# the subject's score is the mean of its trials' (emgss RMSE)
awk '{ v = "" } match($0, /"emgss":\{"rmse_deg":[0-9.]+/) { v = substr($0, RSTART + 20, RLENGTH - 20) }
     /^\{"unit":"S1"/ { u = v } /^\{"file":"[^"]*knee_load[03]_s1.csv"/ { s += v; n++ }
     END { if (n != 2 || u == "" || (u - s / n) ^ 2 > 1e-8) { print "S1 " u " vs mean " s / n " of " n; exit 1 } }' \
  bs.json > awk.out || fail "subject score is not the mean of its trials: $(cat awk.out)"
# --by pool pools them, and says so
"$emgss" evaluate $K subj.manifest.csv --by pool > bp.txt 2> /dev/null || fail "--by pool on the subject manifest"
grep -q '^pooled (--by pool): the 4 trials are calibrated together' bp.txt || fail "--by pool does not say it pools"

# 5. JSON: version and the exact options
ver=$("$emgss" --version | awk '{ print $2 }')
grep -q "^{\"emgss_version\":\"$ver\",\"command\":\[\"evaluate\",\"--by\",\"trial\",\"--folds\",\"3\"," bt.json ||
  fail "JSON lacks the version $ver or the command: $(head -c 200 bt.json)"
grep -q '"options":{"by":"trial","by_given":true,"folds":3,"split":"blocks","init":"prior","irl":"auto"' bt.json ||
  fail "JSON options: $(grep -o '"options":{[^}]*}' bt.json)"
grep -q '"options":{"by":"subject","by_given":false,' bs.json || fail "JSON options of the default subject mode"
grep -q '"options":{"by":"pool",' alone.json || fail "pooled JSON lacks the options"
if command -v python3 > /dev/null && python3 -c 'import json' 2> /dev/null; then
  for j in bt.json bs.json; do python3 -c 'import json,sys; json.load(open(sys.argv[1]))' $j || fail "$j does not parse"; done
fi

# 6. pooling trials whose angle ranges disagree warns (here: one trial's angle negated, as
#    another subject's goniometer might be); the bundled sessions, which agree, do not
awk -F, 'BEGIN { OFS = "," } /^#/ || /^time/ { print; next } { $6 = -$6; $7 = -$7; print }' knee_load0_s2.csv > neg.csv
"$emgss" evaluate $K knee_load0_s1.csv neg.csv > neg.txt 2> neg.err || fail "pooled with a negated trial exits $?"
grep -q 'disagree' bp.txt && fail "the simulated sessions (agreeing ranges) warn"
grep -q 'warning: evaluate: the pooled trials.* knee angle ranges disagree' neg.err || fail "no range warning: $(cat neg.err)"
grep -q '^warning: the pooled trials' neg.txt || fail "the range warning is not in the output"
"$emgss" evaluate $K knee_load0_s1.csv neg.csv --format json > neg.json 2> /dev/null
grep -q '"range_disagreements":1' neg.json || fail "JSON lacks the range disagreement"
# within a subject too
{ echo "emg_file,angle_file,load_kg,subject"; echo "knee_load0_s1.csv,,0,A"; echo "neg.csv,,0,A"
  echo "knee_load3_s2.csv,,3,B"; } > negs.manifest.csv
"$emgss" evaluate $K negs.manifest.csv > negs.txt 2> negs.err || fail "subject with a negated trial exits $?"
grep -q 'warning: evaluate: A: the pooled trials' negs.err || fail "no range warning for subject A"
grep -q '^warning: subject A: its trials' negs.txt || fail "subject A's warning is not in the output"
grep -q 'B: the pooled' negs.err && fail "subject B (one trial) warned"

# 7. refusals and no progress when stderr is not a terminal
"$emgss" evaluate --by trial --split trials $K $trials > /dev/null 2> e.err && fail "--by trial --split trials accepted"
grep -q 'split trials needs at least 2 trials per unit' e.err || fail "--split trials message: $(cat e.err)"
"$emgss" evaluate --by trial --dump d.csv $K $trials > /dev/null 2> e.err && fail "--by trial --dump accepted"
[ -e d.csv ] && fail "--by trial --dump wrote a file"
"$emgss" evaluate --by everything $K $trials > /dev/null 2> e.err; [ $? -eq 2 ] || fail "--by everything: not a usage error"
grep -q $'\r' bt.err && fail "progress printed to a stderr that is not a terminal"

# 7. --baselines on|off: the option is in the JSON options, off drops the three columns, on
# (the default) has them; a bad value is a usage error
"$emgss" evaluate --folds 3 knee_load0_s1.csv > bl_on.txt 2> /dev/null || fail "baselines on exits $?"
grep -q ' grnn .* bpnn .* narx' bl_on.txt || fail "the default run lacks the baselines"
"$emgss" evaluate --folds 3 --baselines off knee_load0_s1.csv > bl_off.txt 2> /dev/null || fail "baselines off exits $?"
grep -q 'grnn' bl_off.txt && fail "--baselines off still shows grnn"
"$emgss" evaluate --folds 3 --baselines off knee_load0_s1.csv --format json > bl_off.json 2> /dev/null
grep -q '"baselines":false' bl_off.json || fail "the JSON options lack baselines:false"
"$emgss" evaluate --baselines maybe knee_load0_s1.csv > /dev/null 2>&1; [ $? -eq 2 ] || fail "--baselines maybe: not a usage error"

[ "$fails" -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "cli_batch: all checks passed"
