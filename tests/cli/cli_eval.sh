#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cli_eval.sh EMGSS CC LDFLAGS: evaluate beyond 1,024 trials, JSON that parses whatever the file
# names, --dump written atomically, and out of memory as an ordinary error (exit 1, no
# temporary left behind).
set -uo pipefail
emgss=$1 cc=${2:-cc} ldflags=${3:-}
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

# frame-rate trials (envelopes, 100 rows/s): a 12 s session, and 1.5 s pieces of it
"$emgss" simulate --joint knee --fs 1000 --seed 3 --duration 12 -o sim.csv || exit 1
"$emgss" features sim.csv -o feat.csv || exit 1
grep -v '^#' sim.csv | awk -F, 'NR > 1 { s += $6; n++; if (n == 10) { print s / 10; s = n = 0 } }' > ang.txt
awk -F, 'NR == FNR { a[FNR] = $1; next }
         FNR == 1 { print "time_s,RF,VM,BF,ST,knee_angle_deg"; next }
         { print $1 "," $2 "," $5 "," $8 "," $11 "," a[FNR - 1] }' ang.txt feat.csv > env.csv
head -151 env.csv > short.csv

# 1. more than 1,024 trials (the fold bounds were a fixed lo[1024]/hi[1024], the training
#    masks of the trials beyond left unset): 4 long trials train, 1,021 short ones (too
#    short to train) are only tested; every short trial, the same file, scores the same
{ echo "emg_file,angle_file,load_kg"
  for i in 1 2 3 4; do echo "env.csv,,0"; done
  for i in $(seq 1 1021); do echo "short.csv,,0"; done; } > big.manifest.csv
if "$emgss" evaluate --baselines off big.manifest.csv --input envelope --folds 2 --format json > big.json 2> big.err; then
  n=$(grep -c '^{"file":' big.json)
  [ "$n" -eq 1025 ] || fail "1025 trials: $n in the JSON"
  short=$(grep '^{"file":"short.csv"' big.json | sed 's/[],]*$//' | sort -u)
  [ "$(grep -c '^{"file":"short.csv"' big.json)" -eq 1021 ] || fail "1025 trials: short trials missing"
  [ "$(printf '%s\n' "$short" | wc -l)" -eq 1 ] || fail "1025 trials: the same trial scores differently beyond 1,024"
  printf '%s\n' "$short" | grep -q '"emgss":{"rmse_deg":[0-9]' || fail "1025 trials: no emgss score"
else
  fail "evaluate of 1025 trials exits $? ($(head -2 big.err))"
fi

# 2. JSON strings are escaped (RFC 8259): a file name with '"', '\' and a tab
odd=$(printf 'we"ird\\na\tme.csv')
cp env.csv "$odd"
"$emgss" evaluate --baselines off "$odd" --input envelope --folds 2 --format json > odd.json 2> odd.err || fail "evaluate '$odd': $(head -2 odd.err)"
grep -qF '{"file":"we\"ird\\na\tme.csv",' odd.json || fail "file name not escaped: $(grep -o '"file":[^,]*' odd.json)"
# structurally: with the strings removed, only numbers, literals and punctuation remain
left=$(sed -e 's/"\([^"\\]\|\\["\\/bfnrt]\|\\u[0-9a-fA-F]\{4\}\)*"/S/g' odd.json |
       sed -E 's/-?[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?//g; s/null|true|false//g; s/[][{}:,S]//g' | tr -d '\n')
[ -z "$left" ] || fail "evaluate JSON has text outside strings: '$left'"
if command -v python3 > /dev/null && python3 -c 'import json' 2> /dev/null; then
  python3 -c 'import json,sys; json.load(open(sys.argv[1]))' odd.json || fail "evaluate JSON does not parse"
fi

# 3. --dump is written to a temporary and renamed over the destination (as -o): a hard link
#    to the old file keeps the old contents, and no temporary stays behind
echo old > dump.csv
ln dump.csv dump_link.csv
"$emgss" evaluate --baselines off env.csv --input envelope --folds 2 --dump dump.csv > /dev/null 2> dump.err || fail "evaluate --dump: $(head -2 dump.err)"
head -1 dump.csv | grep -q '^file,trial,frame,time_s,joint,scored,measured_deg,mean_deg,' || fail "--dump header"
grep -qx old dump_link.csv || fail "--dump was written in place, not renamed over"
# a failing run leaves the destination and no temporary
"$emgss" evaluate --baselines off env.csv --input envelope --folds 2 --dump nodir/dump.csv > /dev/null 2>&1 && fail "--dump into a missing folder succeeded"
ls -a | grep -q '\.tmp-' && fail "a temporary file was left behind"

# 4. out of memory: "out of memory", exit 1 (documented), the output untouched, no temporary.
#    An LD_PRELOAD shim fails allocations over a limit (glibc, not with sanitizers).
if [ -z "$ldflags" ] && [ "$(uname -s)" = Linux ]; then
  cat > shim.c << 'C'
#include <errno.h>
#include <stddef.h>
#include <stdlib.h>
extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t s);
extern void *__libc_realloc(void *p, size_t n);
static int too_big(size_t n)
{
    static size_t limit = (size_t)-1;
    if (limit == (size_t)-1) {
        const char *s = getenv("EMGSS_TEST_MALLOC_LIMIT");
        limit = s ? (size_t)strtoull(s, NULL, 10) : 0;
    }
    if (limit && n > limit) { errno = ENOMEM; return 1; }
    return 0;
}
void *malloc(size_t n) { return too_big(n) ? NULL : __libc_malloc(n); }
void *calloc(size_t n, size_t s) { return (s && n > (size_t)-1 / s) || too_big(n * s) ? NULL : __libc_calloc(n, s); }
void *realloc(void *p, size_t n) { return too_big(n) ? NULL : __libc_realloc(p, n); }
C
  if "$cc" -shared -fPIC -O2 -o shim.so shim.c 2> /dev/null; then
    # 40 s of 4 channels: the trial's EMG grows past 2 MB while the reader needs 1 MB
    "$emgss" simulate --joint knee --fs 1000 --duration 40 -o long.csv || exit 1
    echo precious > keep.csv
    for cmd in "features long.csv -o keep.csv" "calibrate long.csv -o keep.csv" "evaluate long.csv --dump keep.csv"; do
      # shellcheck disable=SC2086
      EMGSS_TEST_MALLOC_LIMIT=1500000 LD_PRELOAD=./shim.so "$emgss" $cmd > /dev/null 2> oom.err
      rc=$?
      [ "$rc" -eq 1 ] && grep -q 'out of memory' oom.err || fail "emgss $cmd out of memory: exit $rc, $(head -2 oom.err)"
    done
    grep -qx precious keep.csv || fail "out of memory replaced the output"
    ls -a | grep -q '\.tmp-' && fail "out of memory left a temporary file"
  else
    echo "note: no shared-library compiler: out-of-memory checks skipped"
  fi
fi

# A trial too short for any fold to train on: refused, and the error says why (the fold's
# reason, not a bare status), never a score.
"$emgss" simulate --joint knee --seed 1 --duration 4 -o short4.csv || exit 1
if "$emgss" evaluate --baselines off short4.csv --folds 2 > short4.out 2> short4.err; then
  fail "evaluate of a 4 s trial in 2 folds exited 0"
fi
grep -q 'no method could be calibrated in any fold.*no trial with 2 s of training frames' short4.err \
  || fail "short trial: the error does not say why: $(tail -1 short4.err)"
[ -s short4.out ] && fail "short trial: a table was printed"

# 5. progress on a terminal (stderr a tty, under script(1)): shown there, never on stdout; the
#    output the same, byte for byte, as without a terminal. The display waits 2 s, so it is
#    required only of a run that lasted 4 s or more. One trial, one load, no baselines: 5 folds
#    x 4 methods (hmm, ukf, ridge, emgss) = 20 steps.
if command -v script > /dev/null; then
  "$emgss" simulate --joint knee --fs 1000 --seed 4 --duration 40 -o long.csv || exit 1
  "$emgss" evaluate --baselines off long.csv > plain.txt 2> plain.err || fail "evaluate long.csv: $(head -2 plain.err)"
  t0=$(date +%s%N)
  script -qec "'$emgss' evaluate --baselines off long.csv > tty.txt" /dev/null > tty.err 2>&1 < /dev/null \
    || fail "evaluate under script: $(head -2 tty.err)"
  ms=$((($(date +%s%N) - t0) / 1000000))
  cmp -s plain.txt tty.txt || fail "evaluate's output differs when stderr is a terminal"
  grep -q 'steps done' plain.txt tty.txt plain.err && fail "progress on stdout, or on stderr that is no terminal"
  if [ "$ms" -ge 4000 ]; then
    grep -q 'emgss evaluate: fold [1-5], [a-z_]* ([0-9]* of 20 steps done)' tty.err \
      || fail "no progress on the terminal in $ms ms: $(tr '\r' '\n' < tty.err | tail -2)"
  fi
fi

[ "$fails" -eq 0 ] && echo "cli_eval: ok"
exit $((fails > 0))
