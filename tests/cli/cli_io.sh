#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_io.sh EMGSS SRC: issue 14, the rest of point 1 (.sto output, load, channel names, NaN
# gaps), point 3 (joint maps, a bi-articular channel) and point 4 (angle sign and offset).
set -uo pipefail
emgss=$1 src=$2
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
knee=$src/data/models/knee.model
sess=$src/data/sessions/knee_load0_s1.csv

# --- NaN text cells in an angle column are gaps, like empty cells (counted in the report)
awk -F, -v OFS=, 'NR > 2 && ((NR > 2000 && NR < 2600) || (NR > 7000 && NR < 7300)) { $6 = "" } { print }' "$sess" > gap_empty.csv
awk -F, -v OFS=, 'NR > 2 && ((NR > 2000 && NR < 2600) || (NR > 7000 && NR < 7300)) { $6 = (NR % 2 ? "NaN" : " nan") } { print }' "$sess" > gap_nan.csv
"$emgss" evaluate --baselines off gap_empty.csv --folds 2 --format json > ge.json 2> err.txt || fail "evaluate, empty gaps: $(head -2 err.txt)"
"$emgss" evaluate --baselines off gap_nan.csv --folds 2 --format json > gn.json 2> err.txt || fail "evaluate, NaN gaps: $(head -2 err.txt)"
grep -q "gap_nan.csv: 898 angle cells are empty or NaN: gaps" err.txt || fail "NaN gaps not counted: $(head -2 err.txt)"
grep -q '"angle_gaps":898' gn.json || fail "the JSON report has no angle_gaps 898"
sed 's/gap_empty/gap_nan/' ge.json | cmp -s - gn.json || fail "NaN cells do not evaluate as empty cells do"
"$emgss" evaluate --baselines off gap_nan.csv --folds 2 > gt.txt 2> err.txt || fail "evaluate text, NaN gaps"
grep -q "gap_nan.csv: 898 angle gaps (empty or NaN cells), not scored" gt.txt || fail "the text report does not count the gaps"
# the first data row NaN: still a data row (not taken as a header line), a gap
awk -F, -v OFS=, 'NR == 3 { $6 = "NaN" } { print }' "$sess" > gap_first.csv
"$emgss" evaluate --baselines off gap_first.csv --folds 2 --format json > gf.json 2> err.txt || fail "evaluate, first row NaN: $(head -2 err.txt)"
grep -q '"angle_gaps":1' gf.json || fail "a NaN in the first row is not one gap"
# NaN in an EMG column stays an error, naming the cell
awk -F, -v OFS=, 'NR == 50 { $3 = "NaN" } { print }' "$sess" > emg_nan.csv
expect 1 'emg_nan.csv:50:[0-9]+: "nan" in column 3 .VM_mV.: not a number' "$emgss" evaluate --baselines off emg_nan.csv --folds 2
awk -F, -v OFS=, 'NR == 3 { $3 = "nan" } { print }' "$sess" > emg_nan1.csv
expect 1 'emg_nan1.csv:3:[0-9]+: "nan" in column 3 .VM_mV.: not a number' "$emgss" evaluate --baselines off emg_nan1.csv --folds 2

# --- -o x.sto writes an OpenSim .sto (header, endheader, tabs, a time column), read back as such
"$emgss" estimate --model "$knee" "$sess" -o e.csv 2> err.txt || fail "estimate -o e.csv: $(head -2 err.txt)"
"$emgss" estimate --model "$knee" "$sess" -o e.sto 2> err.txt || fail "estimate -o e.sto: $(head -2 err.txt)"
head -5 e.sto | tr '\n' '|' | grep -q '^knee_load0_s1.csv|version=1|nColumns=8|inDegrees=yes|endheader|$' \
  || fail "e.sto header: $(head -5 e.sto | tr '\n' '|')"
sed -n 6p e.sto | grep -q "^time	knee_angle_deg	knee_vel_deg_s	" || fail "e.sto labels: $(sed -n 6p e.sto)"
tail -n +7 e.sto | tr '\t' , | cmp -s - <(tail -n +2 e.csv) || fail "e.sto rows differ from e.csv's"
grep -q ',' e.sto && fail "e.sto has commas"
# round trip: the reader takes it as an OpenSim table (time column, inDegrees) for --angles
"$emgss" evaluate --baselines off "$sess" --angles e.sto --angle knee_angle_deg --folds 2 > out.txt 2> err.txt \
  || fail "e.sto not read back: $(head -2 err.txt)"
expect 2 "features writes CSV only" "$emgss" features "$sess" -o f.sto

# simulate -o x.sto: an OpenSim .sto too (not CSV under that name), read back
"$emgss" simulate --joint knee --duration 2 --fs 1000 --seed 5 --load 3 -o raw.sto || fail "simulate -o raw.sto"
sed -n 5,6p raw.sto | tr '\n' '|' | grep -q "^endheader|time	RF_mV	VM_mV	BF_mV	ST_mV	knee_angle_deg	knee_true_deg|$" \
  || fail "simulate .sto header: $(sed -n 1,6p raw.sto | tr '\n' '|')"
"$emgss" estimate --model "$knee" raw.sto -o raw_e.csv 2> err.txt || fail "raw.sto not read back: $(head -2 err.txt)"
grep -q warning err.txt && fail "raw.sto: its load_kg=3 not read: $(cat err.txt)"

# --- load: from the manifest row or the simulator's header; a warning when a load model gets none
l3=$src/data/sessions/knee_load3_s1.csv
"$emgss" estimate --model "$knee" "$l3" --load 3 -o e3_opt.csv 2> err.txt || fail "estimate --load 3"
"$emgss" estimate --model "$knee" "$l3" -o e3_hdr.csv 2> err.txt || fail "estimate, load from the header"
cmp -s e3_opt.csv e3_hdr.csv || fail "the simulator header's load_kg=3 is not used"
grep -q warning err.txt && fail "a warning with the header's load: $(cat err.txt)"
printf 'emg_file,angle_file,load_kg\n%s,,3\n' "$l3" > l3.manifest.csv
"$emgss" estimate --model "$knee" l3.manifest.csv -o e3_man.csv 2> err.txt || fail "estimate, load from the manifest"
cmp -s e3_opt.csv e3_man.csv || fail "the manifest's load_kg is not used"
grep -v '^#' "$l3" > l3_nohdr.csv
expect 0 "warning: l3_nohdr.csv: the model .*knee.model depends on the load .* assuming 0 kg; give --load" \
  "$emgss" estimate --model "$knee" l3_nohdr.csv -o e3_none.csv
cmp -s e3_opt.csv e3_none.csv && fail "no load gives the 3 kg result"
"$emgss" features "$l3" --model "$knee" -o f_hdr.csv 2> err.txt || fail "features, load from the header"
"$emgss" features "$l3" --model "$knee" --load 3 -o f_opt.csv 2> err.txt || fail "features --load 3"
cmp -s f_hdr.csv f_opt.csv || fail "features: the header's load is not used"

# --- channel names: stored by calibrate, checked or remapped by name
"$emgss" calibrate "$src/data/sessions/knee.manifest.csv" -o k.model 2> err.txt || fail "calibrate"
grep -q '^channel_names = RF_mV VM_mV BF_mV ST_mV$' k.model || fail "no channel_names in the model"
grep -q '^joint_names = knee$' k.model || fail "no joint_names in the model"
# a trial with its EMG columns in another order: remapped by name, with a note, same result
awk -F, -v OFS=, '/^#/ { print; next } { t = $2; $2 = $4; $4 = t; print }' "$sess" > swapped.csv
"$emgss" estimate --model k.model swapped.csv -o e_sw.csv 2> err.txt || fail "estimate, swapped columns: $(head -2 err.txt)"
grep -q "note: swapped.csv: EMG columns taken by name in the model's order (RF_mV, VM_mV, BF_mV, ST_mV)" err.txt \
  || fail "no note on the remap: $(cat err.txt)"
"$emgss" estimate --model k.model "$sess" -o e_k.csv 2> err.txt || fail "estimate with k.model"
cmp -s e_k.csv e_sw.csv || fail "swapped columns not remapped by name (estimate)"
"$emgss" features swapped.csv --model k.model -o f_sw.csv 2> err.txt || fail "features, swapped columns"
"$emgss" features "$sess" --model k.model -o f_or.csv 2> err.txt || fail "features"
head -1 f_or.csv | cut -d, -f2 | grep -q '^RF_mV_rms$' || fail "features header order"
cmp -s f_sw.csv f_or.csv || fail "swapped columns not remapped by name (features)"
# a name the model does not have: an error naming it
sed 's/^time_s,RF_mV,/time_s,XX_mV,/' "$sess" > renamed.csv
expect 1 "renamed.csv: EMG column\(s\) XX_mV are not channels of the model k.model \(its channels: RF_mV, VM_mV, BF_mV, ST_mV\)" \
  "$emgss" estimate --model k.model renamed.csv -o e_rn.csv
[ -e e_rn.csv ] && fail "estimate with a wrong channel name wrote its output"
expect 1 "XX_mV are not channels of the model" "$emgss" features renamed.csv --model k.model -o f_rn.csv
# --- channel names across pooled trials (calibrate, evaluate --by pool and a subject's trials):
#     the same names in another order are taken by name with a note, another name is an error
#     naming both files and the column, --emg-names names the columns of every trial
s2=$src/data/sessions/knee_load0_s2.csv
mkdir -p sw rn
awk -F, -v OFS=, '/^#/ { print; next } { t = $2; $2 = $4; $4 = t; print }' "$s2" > sw/knee_load0_s2.csv
sed 's/^time_s,RF_mV,/time_s,XX_mV,/' "$s2" > rn/knee_load0_s2.csv
"$emgss" calibrate "$sess" "$s2" -o p_or.model 2> err.txt || fail "calibrate two trials"
"$emgss" calibrate "$sess" sw/knee_load0_s2.csv -o p_sw.model 2> err.txt || fail "calibrate, swapped columns: $(head -2 err.txt)"
grep -q "note: sw/knee_load0_s2.csv: EMG columns taken by name in knee_load0_s1.csv's order (RF_mV, VM_mV, BF_mV, ST_mV)" \
  err.txt || fail "calibrate: no note on the pooled remap: $(cat err.txt)"
cmp -s p_or.model p_sw.model || fail "pooled trials with swapped columns not remapped by name (calibrate)"
"$emgss" evaluate "$sess" "$s2" --folds 2 --baselines off > ev_or.txt 2> err.txt || fail "evaluate two trials"
"$emgss" evaluate "$sess" sw/knee_load0_s2.csv --folds 2 --baselines off > ev_sw.txt 2> err.txt || fail "evaluate, swapped"
cmp -s ev_or.txt ev_sw.txt || fail "pooled trials with swapped columns not remapped by name (evaluate)"
expect 1 "rn/knee_load0_s2.csv: EMG column\(s\) XX_mV are not channels of .*knee_load0_s1.csv, the first trial \(its channels: RF_mV, VM_mV, BF_mV, ST_mV\)" \
  "$emgss" calibrate "$sess" rn/knee_load0_s2.csv -o p_rn.model
[ -e p_rn.model ] && fail "calibrate with a wrong channel name wrote its model"
expect 1 "XX_mV are not channels of .*knee_load0_s1.csv, the first trial" \
  "$emgss" evaluate "$sess" rn/knee_load0_s2.csv --folds 2 --baselines off
printf 'emg_file,angle_file,load_kg,subject\n%s,,0,a\n%s,,0,a\n' "$sess" "$work/rn/knee_load0_s2.csv" > rn.manifest.csv
expect 1 "XX_mV are not channels of .*knee_load0_s1.csv, the first trial" \
  "$emgss" evaluate rn.manifest.csv --by subject --folds 2 --baselines off
# --by trial pools nothing: each trial keeps its own names
"$emgss" evaluate "$sess" rn/knee_load0_s2.csv --by trial --folds 2 --baselines off > /dev/null 2> err.txt \
  || fail "evaluate --by trial with other channel names: $(head -2 err.txt)"
# --emg-names: the same names for every trial (the UCI files spell them 'RF' or 'Recto Femoral')
"$emgss" calibrate "$sess" rn/knee_load0_s2.csv --emg-names RF_mV,VM_mV,BF_mV,ST_mV -o p_nm.model 2> err.txt \
  || fail "calibrate --emg-names: $(head -2 err.txt)"
cmp -s p_or.model p_nm.model || fail "--emg-names: another model"
expect 1 "--emg-names names 3 channel\(s\) but there are 4 EMG columns" \
  "$emgss" calibrate "$sess" --emg-names RF,VM,BF -o p_3.model

# the joints likewise: a two-joint trial with its angle columns in another order is taken by
# joint name (the same model), a trial of another joint is an error naming it
b0=$src/data/sessions/both_load0_s1.csv b3=$src/data/sessions/both_load3_s1.csv
mkdir -p js
awk -F, -v OFS=, '/^#/ { print; next } { t = $10; $10 = $11; $11 = t; t = $12; $12 = $13; $13 = t; print }' "$b3" \
  > js/both_load3_s1.csv
"$emgss" calibrate "$b0" "$b3" -o j_or.model 2> err.txt || fail "calibrate two two-joint trials"
"$emgss" calibrate "$b0" js/both_load3_s1.csv -o j_sw.model 2> err.txt \
  || fail "calibrate, swapped angle columns: $(head -2 err.txt)"
grep -q "note: js/both_load3_s1.csv: angle columns taken by joint name in both_load0_s1.csv's order" err.txt \
  || fail "calibrate: no note on the joint remap: $(cat err.txt)"
cmp -s j_or.model j_sw.model || fail "pooled trials with swapped angle columns not remapped by joint name"
"$emgss" simulate --joint knee --fs 1000 --seed 7 --duration 6 -o kn.csv || exit 1
"$emgss" simulate --joint ankle --fs 1000 --seed 7 --duration 6 -o an.csv || exit 1
expect 1 "an.csv: joint 'ankle' \(angle column 'ankle_angle_deg'\) is not a joint of kn.csv, the first trial" \
  "$emgss" calibrate kn.csv an.csv --emg-names A,B,C,D -o ka.model
[ -e ka.model ] && fail "calibrate of a knee and an ankle trial wrote a model"
# estimate against the model's stored joint names: the same output as the file in order
# (streamed, and loaded through a manifest), or refused (was: the knee estimate written and
# scored as the ankle's, 54 deg, exit 0)
"$emgss" estimate --model j_or.model "$b3" -o je_or.csv 2> err.txt || fail "estimate, two joints: $(head -2 err.txt)"
"$emgss" estimate --model j_or.model js/both_load3_s1.csv -o je_sw.csv 2> err.txt || fail "estimate, swapped angles"
grep -q "note: js/both_load3_s1.csv: angle columns taken by joint name in the model's order" err.txt \
  || fail "estimate: no note on the joint remap: $(cat err.txt)"
cmp -s je_or.csv je_sw.csv || fail "estimate: swapped angle columns not remapped by joint name"
printf 'emg_file,angle_file,load_kg\njs/both_load3_s1.csv,,3\n' > js.manifest.csv
"$emgss" estimate --model j_or.model js.manifest.csv -o je_man.csv 2> err.txt || fail "estimate, swapped angles (manifest)"
cmp -s je_or.csv je_man.csv || fail "estimate: swapped angle columns not remapped by joint name (manifest)"
expect 1 "an.csv: joint 'ankle' \(angle column 'ankle_angle_deg'\) is not a joint of the model .*knee.model \(its joints: knee\)" \
  "$emgss" estimate --model "$knee" an.csv --emg-names RF_mV,VM_mV,BF_mV,ST_mV -o je_an.csv
[ -e je_an.csv ] && fail "estimate of an ankle trial with a knee model wrote its output"

# a model without the key (an older file) still reads, and runs the trial's order
sed -e '1s/emgss-model 9/emgss-model 6/' -e '/^channel_names/d' -e '/^joint_names/d' k.model > old.model
"$emgss" estimate --model old.model "$sess" -o e_old.csv 2> err.txt || fail "an old model file: $(head -2 err.txt)"
cmp -s e_k.csv e_old.csv || fail "an old model file gives another result"
expect 1 "old6.model:[0-9]+:1: 'channel_names' needs model-file version 7" sh -c \
  "sed '1s/emgss-model 9/emgss-model 6/' k.model > old6.model && '$emgss' estimate --model old6.model '$sess' -o x.csv"
# export-c: the names in the header; --channels checks the firmware's order
"$emgss" export-c k.model -o k.h 2> err.txt || fail "export-c"
grep -q '^#define EMGSS_MODEL_CHANNEL_NAMES "RF_mV", "VM_mV", "BF_mV", "ST_mV"$' k.h || fail "export-c: no channel names"
"$emgss" export-c k.model -o k2.h --channels RF_mV,VM_mV,BF_mV,ST_mV 2> err.txt || fail "export-c --channels (right order)"
expect 1 "'BF_mV,VM_mV,RF_mV,ST_mV' is not the model's channel order 'RF_mV,VM_mV,BF_mV,ST_mV'" \
  "$emgss" export-c k.model -o k3.h --channels BF_mV,VM_mV,RF_mV,ST_mV
[ -e k3.h ] && fail "export-c with the wrong order wrote its output"

# --- angle sign and zero: applied on read, undone on write; coordinate names kept
awk -F, -v OFS=, '/^#/ || /^time/ { print; next } { $6 = -$6; print }' "$sess" > neg.csv
"$emgss" evaluate --baselines off "$sess" --folds 2 --format json > ev_or.json 2> err.txt || fail "evaluate"
"$emgss" evaluate --baselines off neg.csv --folds 2 --format json --angle-sign knee=-1 > ev_neg.json 2> err.txt || fail "evaluate --angle-sign"
# the command and options lines (1-2) differ by --angle-sign; the results must not
sed -e "s|$sess|neg.csv|" -e '1,2d' ev_or.json | cmp -s - <(sed '1,2d' ev_neg.json) \
  || fail "a negated angle with --angle-sign knee=-1 evaluates differently"
grep -q '"angle_sign":"knee=-1"' ev_neg.json || fail "evaluate JSON options lack --angle-sign"
"$emgss" evaluate --baselines off neg.csv --folds 2 --format json > ev_neg0.json 2> err.txt
sed -e "s|$sess|neg.csv|" -e '1,2d' ev_or.json | cmp -s - <(sed '1,2d' ev_neg0.json) && fail "the negated angle without --angle-sign evaluates the same (test is void)"
awk -F, -v OFS=, '/^#/ || /^time/ { print; next } { $6 = $6 - 10; print }' "$sess" > off.csv
"$emgss" evaluate --baselines off off.csv --folds 2 --format json --angle-offset knee=10 > ev_off.json 2> err.txt || fail "evaluate --angle-offset"
# (x - 10) + 10 is x only to the last bit: the open-loop hmm's angle bins can flip on that bit,
# so it is left out here; every other method must give the same figures
nohmm() { grep -o '"\(mean\|ukf\|ridge\|emgss\)":{"rmse_deg":[^}]*}' "$1"; }
cmp -s <(nohmm ev_or.json) <(nohmm ev_off.json) || fail "an offset angle with --angle-offset knee=10 evaluates differently"
[ "$(nohmm ev_off.json | grep -c '^"ukf":{"rmse_deg":[0-9]')" = 1 ] || fail "the offset comparison lost the ukf figures"
# estimate undoes it: the output is in the file's convention (negated, offset)
"$emgss" estimate --model "$knee" neg.csv --angle-sign knee=-1 -o e_neg.csv 2> err.txt || fail "estimate --angle-sign"
paste -d, e.csv e_neg.csv | awk -F, -v n="$(head -1 e.csv | awk -F, '{ print NF }')" 'NR > 1 {
  if ($2 != -$(n + 2) || $3 != -$(n + 3) || $4 != $(n + 4) || $(n) != -$(2 * n)) bad++ } END { exit bad > 0 }' \
  || fail "estimate --angle-sign: the output is not the negated estimate (angle, velocity, measured)"
"$emgss" estimate --model "$knee" off.csv --angle-offset knee=10 -o e_off.csv 2> err.txt || fail "estimate --angle-offset"
paste -d, e.csv e_off.csv | awk -F, -v n="$(head -1 e.csv | awk -F, '{ print NF }')" 'NR > 1 {
  d = $2 - 10 - $(n + 2); if (d > 1e-4 || d < -1e-4) bad++ } END { exit bad > 0 }' \
  || fail "estimate --angle-offset: the output is not the estimate - 10 deg"
# an OpenSim-style coordinate: knee_angle_r (negative in flexion) stays knee_angle_r
sed 's/,knee_angle_deg,/,knee_angle_r,/' neg.csv > osim.csv
"$emgss" estimate --model "$knee" osim.csv --angle knee_angle_r --angle-sign knee_angle_r=-1 -o e_os.sto 2> err.txt \
  || fail "estimate on knee_angle_r: $(head -2 err.txt)"
sed -n 6p e_os.sto | grep -q "^time	knee_angle_r	knee_angle_r_vel_deg_s	.*	knee_angle_r_measured$" \
  || fail "the coordinate name is not kept: $(sed -n 6p e_os.sto)"
tail -n +7 e_os.sto | cut -f2 | paste -d, - <(tail -n +2 e_neg.csv | cut -d, -f2) | awk -F, '$1 != $2 { bad++ } END { exit bad > 0 }' \
  || fail "knee_angle_r output differs from the negated estimate"
expect 1 "--angle-sign: 'knee=2' is not \[JOINT=\]1 or \[JOINT=\]-1" "$emgss" estimate --model "$knee" neg.csv --angle-sign knee=2 -o x.csv
expect 1 "--angle-sign: 'hip' is not a joint of neg.csv \(its joints: knee\)" "$emgss" estimate --model "$knee" neg.csv --angle-sign hip=-1 -o x.csv

# --- joint maps: names, a channel on two joints; an OpenSim-style two-joint envelope session
# (knee and ankle, nine muscles, both gastrocnemius heads crossing both joints) calibrates and
# evaluates the paper's two-joint model with the bi-articular channels driving both joints
"$emgss" simulate --joint both --envelope --duration 12 --seed 3 --load 0 -o env0.sto || fail "simulate --envelope"
"$emgss" simulate --joint both --envelope --duration 12 --seed 4 --load 3 -o env3.sto || fail "simulate --envelope 3 kg"
sed -n 6p env0.sto | grep -q "^time	RF	VM	BF	ST	TA	GA_med	GA_lat	SO	PL	knee_angle_r	ankle_angle_r$" \
  || fail "envelope session labels: $(sed -n 6p env0.sto)"
printf 'emg_file,angle_file,load_kg\nenv0.sto,,0\nenv3.sto,,3\n' > env.manifest.csv
map=RF=knee,VM=knee,BF=knee,ST=knee,TA=ankle,GA_med=knee+ankle,GA_lat=knee+ankle,SO=ankle,PL=ankle
eo=(--input envelope --model paper --angle knee_angle_r,ankle_angle_r --angle-sign knee=-1)
"$emgss" calibrate env.manifest.csv "${eo[@]}" --map "$map" -o env.model 2> err.txt || fail "calibrate two-joint: $(tail -2 err.txt)"
grep -q '^n_pairs = 11 ' env.model || fail "two-joint model: not 9 + 2 pairs: $(grep '^n_pairs' env.model)"
grep -q '^channel.5 = 2 0 1 ' env.model || fail "GA_med is not a two-joint channel: $(grep '^channel.5 ' env.model)"
[ "$(grep -c '^pair\.[0-9]* = 5 [01] ' env.model)" = 2 ] || fail "GA_med has no pair on each joint"
[ "$(grep -c '^pair\.[0-9]* = 6 [01] ' env.model)" = 2 ] || fail "GA_lat has no pair on each joint"
grep -q '^joint_names = knee ankle$' env.model || fail "two-joint model: joint names"
"$emgss" calibrate env.manifest.csv "${eo[@]}" --map 0,0,0,0,1,0+1,0+1,1,1 -o env_idx.model 2> err.txt || fail "index --map"
cmp -s <(grep -v '^#' env.model) <(grep -v '^#' env_idx.model) || fail "--map by index and by name differ"
"$emgss" evaluate --baselines off env.manifest.csv "${eo[@]}" --map "$map" --folds 2 > ev2.txt 2> err.txt || fail "evaluate two-joint: $(tail -2 err.txt)"
grep -q '^knee: RMSE' ev2.txt && grep -q '^ankle: RMSE' ev2.txt || fail "evaluate two-joint: no knee and ankle tables"
awk '/^mean \+- sd/ { n++; if ($13 + 0 <= 0 || $13 + 0 > 15) bad++ } END { exit n != 2 || bad }' ev2.txt \
  || fail "evaluate two-joint: ukf_irl mean RMSE not in (0, 15] deg: $(grep '^mean' ev2.txt)"
# without --map: the default is said, naming each channel's joint
"$emgss" calibrate env.manifest.csv "${eo[@]}" -o env_def.model 2> err.txt || fail "calibrate, default map"
grep -q "note: no --map: each channel drives one joint, consecutive halves: --map RF=knee,VM=knee,BF=knee,ST=knee,TA=knee,GA_med=ankle,GA_lat=ankle,SO=ankle,PL=ankle" err.txt \
  || fail "the default map is not said: $(grep 'map' err.txt)"
expect 1 "--map '0,0,0,0,1,2,1,1,1': '2' is not a joint" "$emgss" calibrate env.manifest.csv "${eo[@]}" --map 0,0,0,0,1,2,1,1,1 -o x.model
expect 1 "--map 'XX=knee': 'XX' is not an EMG channel" "$emgss" calibrate env.manifest.csv "${eo[@]}" --map XX=knee -o x.model
expect 1 "--map 'RF=knee': 1 items for 9 EMG channels" "$emgss" calibrate env.manifest.csv "${eo[@]}" --map RF=knee -o x.model
expect 1 "'knee\+knee' is not a joint or two different joints" "$emgss" calibrate env.manifest.csv "${eo[@]}" --map 0,0,0,0,1,knee+knee,1,1,1 -o x.model
# the envelope session's load comes from its .sto name line (load_kg=3)
"$emgss" estimate --model env.model env3.sto --angle knee_angle_r,ankle_angle_r --angle-sign knee=-1 -o env_e.sto 2> err.txt \
  || fail "estimate on the envelope session: $(head -2 err.txt)"
grep -q warning err.txt && fail "estimate on env3.sto: $(grep warning err.txt)"
sed -n 6p env_e.sto | grep -q "^time	knee_angle_r	.*	ankle_angle_r	" || fail "envelope estimate: coordinate names: $(sed -n 6p env_e.sto)"

[ "$fails" -eq 0 ] || { echo "$fails failure(s)" >&2; exit 1; }
echo "cli_io: all passed"
