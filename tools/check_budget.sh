#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Firmware budget of the streaming estimator on a Cortex-M4F (float build), checked in CI
# (issues 6 and 17, docs/performance.md, docs/firmware.md), for the models a user deploys:
# `emgss calibrate` with its defaults on a simulated 8-channel 2-joint 2 kHz session
# (`simulate --joint both`) and on a 4-channel 1-joint 1 kHz one (`--joint knee --fs 1000`),
# exported by `emgss export-c --real float` and linked, with arm-none-eabi-gcc at -Os and -O2
# (-ffunction-sections -fdata-sections, --gc-sections, newlib-nano), into a firmware image built
# at the capacities the header asks for. Per model:
#   1. flash: .text + .rodata + .data of the emgss_core code the image links, plus the model
#      constant (libc/libm counted apart)                   <= 32 KB (8 ch) / 24 KB (4 ch)
#   2. RAM:   sizeof(emgss_est) + <VAR>_BUF_LEN elements    <= 8 KB / 4 KB
#   3. stack: worst depth of every public emgss_ call of the image, from -fstack-usage (.su
#      files) along the call graph of the linked image (indirect calls: every function whose
#      address is taken; library functions: their prologue) <= 2 KB
#   4. no double precision: no __aeabi_d* (soft double) routine reachable from
#      emgss_est_process in the linked image;
#   5. host instructions per frame: callgrind, inside emgss_est_process, of a host float build
#      running the same exported model over a simulated 5 s trial (tests/firmware/qemu/
#      qemu_main.c)                                          <= 60,000 / 20,000.
# Usage: tools/check_budget.sh [build-dir-prefix]   (default build-budget; needs cmake, a host
# C compiler, arm-none-eabi-gcc/objdump/nm/size, valgrind). EMGSS_BUDGET_HOST: a host float
# build with the CLI to reuse (default <prefix>-host, configured if missing). Limits can be
# overridden (a regression guard while a target is not met: see .ci/run):
# EMGSS_BUDGET_{FLASH,RAM,INSTR}_MAX_{8CH,4CH}, EMGSS_BUDGET_FLASH_MAX_{8CH,4CH}_{OS,O2},
# EMGSS_BUDGET_STACK_MAX.
# EMGSS_BUDGET_TRIAL=FILE (optional): also measure the model `emgss calibrate FILE
# $EMGSS_BUDGET_TRIAL_OPTS` writes (default options --fs 1000), e.g. a UCI walking trial whose
# calibration picks the kernel read-out (/work/shared/data/uci-lower-limb/3Nmar.txt); its
# instructions per frame run on a simulated trial of EMGSS_BUDGET_TRIAL_SIM (default "knee 1000":
# 4 channels, 1 joint, 1 kHz). Reported against the 4-channel limits, not counted in the status.
# Exit status 1 if a limit is exceeded.
set -euo pipefail
cd "$(dirname "$0")/.."
PFX=${1:-build-budget}
STACK_MAX=${EMGSS_BUDGET_STACK_MAX:-2048}
fail=0
t0=$(date +%s)
summary=""

# ---- the host float build: the CLI that makes the models, the reference for instructions ----
host=${EMGSS_BUDGET_HOST:-$PFX-host}
if [ ! -f "$host/CMakeCache.txt" ]; then
  cmake -S . -B "$host" -DCMAKE_BUILD_TYPE=Release -DEMGSS_REAL_FLOAT=ON -DEMGSS_BUILD_TESTS=OFF \
    -DEMGSS_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$host" -j2 --target emgss emgss_core >/dev/null
grep -q '#define EMGSS_REAL_IS_FLOAT 1' "$host/include/emgss/emgss_config.h" ||
  { echo "check_budget: $host is not a float build" >&2; exit 2; }
Q=tests/firmware/qemu
mkdir -p "$PFX-tools"
cc -std=c11 -O2 -Wall -Wextra -Werror "$Q/csv2c.c" -o "$PFX-tools/csv2c"

# model name, simulate options, limits (flash, RAM, instructions per frame)
for spec in "8ch both 2000 ${EMGSS_BUDGET_FLASH_MAX_8CH:-32768} ${EMGSS_BUDGET_RAM_MAX_8CH:-8192} ${EMGSS_BUDGET_INSTR_MAX_8CH:-60000}" \
            "4ch knee 1000 ${EMGSS_BUDGET_FLASH_MAX_4CH:-24576} ${EMGSS_BUDGET_RAM_MAX_4CH:-4096} ${EMGSS_BUDGET_INSTR_MAX_4CH:-20000}" \
            ${EMGSS_BUDGET_TRIAL:+"trial ${EMGSS_BUDGET_TRIAL_SIM:-knee 1000} 24576 4096 20000"}; do
  read -r NAME JOINT FS FLASH_MAX RAM_MAX INSTR_MAX <<<"$spec"
  md=$PFX-$NAME
  mkdir -p "$md"
  if [ "$NAME" = trial ]; then
    # shellcheck disable=SC2086
    echo "== model trial: emgss calibrate $EMGSS_BUDGET_TRIAL ${EMGSS_BUDGET_TRIAL_OPTS:---fs 1000}; export-c --real float (informative) =="
    # shellcheck disable=SC2086
    "$host/emgss" calibrate "$EMGSS_BUDGET_TRIAL" ${EMGSS_BUDGET_TRIAL_OPTS:---fs 1000} -o "$md/fw.model" 2>"$md/calibrate.log"
    sed -n 's/^\(kread_n_k\|kread_n_lags\|ridge_n_lags\) *= *\([0-9]*\).*/  model: \1 = \2/p' "$md/fw.model"
  else
    echo "== model $NAME: emgss simulate --joint $JOINT --fs $FS --duration 20 --seed 3; calibrate (defaults); export-c --real float =="
    "$host/emgss" simulate --joint "$JOINT" --fs "$FS" --duration 20 --seed 3 -o "$md/cal.csv"
    "$host/emgss" calibrate "$md/cal.csv" -o "$md/fw.model" 2>"$md/calibrate.log"
  fi
  "$host/emgss" export-c "$md/fw.model" --real float --name fw_model -o "$md/fw_model.h"
  hv() { sed -n "s/^#define FW_MODEL_$1 \([0-9]*\)u\$/\1/p" "$md/fw_model.h"; }
  # BUF_LEN: the second definition, a library without the design code (the WC matrix from the constant)
  BUF_LEN=$(hv BUF_LEN | tail -1); NSTATE=$(hv N_STATE); NMEAS=$(hv N_MEAS); NCH=$(hv N_CH)
  echo "  n = $NSTATE states, m = $NMEAS measurements, buf_len = $BUF_LEN elements"
  # ---- 5. host instructions per frame (callgrind) ----
  "$host/emgss" simulate --joint "$JOINT" --fs "$FS" --duration 5 --seed 4 -o "$md/trial.csv"
  "$PFX-tools/csv2c" "$md/trial.csv" 1 "$NCH" 1000000 "$md/fw_trial.c" "$md/fw_trial.h"
  cc -std=c11 -O2 -ffp-contract=off -I"$Q" -I"$md" -Iinclude -I"$host/include" "$Q/qemu_main.c" "$md/fw_trial.c" \
    "$host/libemgss_core.a" -lm -o "$md/fw_host"
  valgrind --tool=callgrind --toggle-collect=emgss_est_process --callgrind-out-file="$md/callgrind.out" \
    "$md/fw_host" --clean >"$md/host.out" 2>"$md/callgrind.log"
  frames=$(grep -c '^F ' "$md/host.out")
  ir=$(awk '/^(summary|totals):/ {print $2; exit}' "$md/callgrind.out")
  ipf=$(( ir / frames ))
  st=OK; [ "$ipf" -le "$INSTR_MAX" ] || { st=FAIL; [ "$NAME" = trial ] || fail=1; }
  printf '  %-40s %8d    (limit %d)  %s\n' "host instructions per frame (callgrind)" "$ipf" "$INSTR_MAX" "$st"
  summary+="$NAME: host instructions per frame $ipf (limit $INSTR_MAX) $st"$'\n'
  # the capacities the header asks for (UKF n, m; channels, joints, ridge weights): no padding
  CAPS=$(sed -n 's/^#define FW_MODEL_CAPS "\(.*\)"$/\1/p' "$md/fw_model.h")
  [ -n "$CAPS" ] || { echo "check_budget: $md/fw_model.h states no capacities" >&2; exit 2; }
  for OPT in Os O2; do
  dir=$md-m4-$OPT
  # a per-level flash limit (EMGSS_BUDGET_FLASH_MAX_8CH_OS, ..._O2) overrides the model's
  lim_var=EMGSS_BUDGET_FLASH_MAX_${NAME^^}_${OPT^^}
  FLASH_LIM=${!lim_var:-$FLASH_MAX}
  echo "  -- Cortex-M4F, float, -$OPT, $CAPS ($dir) --"
  # shellcheck disable=SC2086
  cmake -S . -B "$dir" -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_FLAGS_RELEASE="-$OPT -DNDEBUG" -DCMAKE_C_FLAGS="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffunction-sections -fdata-sections -fstack-usage" \
    -DEMGSS_REAL_FLOAT=ON $CAPS -DEMGSS_FILTER_DESIGN=OFF -DEMGSS_FULL_CFG_CHECK=OFF -DEMGSS_BUILD_CLI=OFF -DEMGSS_BUILD_TESTS=OFF -DEMGSS_BUILD_BENCH=OFF \
    -DEMGSS_WERROR=OFF >/dev/null
  cmake --build "$dir" -j2 --target emgss_core >/dev/null
  # A firmware-like main: the estimator object, its buffer and one frame of samples in RAM,
  # the exported model const (flash). Every public call a device makes is referenced.
  cat >"$dir/fw_main.c" <<EOF
#include "emgss/estimator.h"
extern const emgss_est_cfg *const fw_cfg;
emgss_est fw_est;
emgss_real fw_buf[$BUF_LEN];
emgss_real fw_in[20 * $NCH];
emgss_est_out fw_out;
volatile emgss_real fw_sink;
int main(void) {
    if (emgss_est_init(&fw_est, fw_cfg, fw_buf, $BUF_LEN) != EMGSS_OK) return 1;
    for (;;) {
        emgss_est_process(&fw_est, fw_in, 20, &fw_out, 1);
        fw_sink = fw_out.angle_rad[0];
        if (fw_sink > 100) { emgss_est_reset(&fw_est); (void)emgss_est_set_state(&fw_est, 0, 0);
                             (void)emgss_est_set_load(&fw_est, 1.0); }
    }
}
EOF
  # The model lives in another translation unit so the compiler cannot fold it into main.
  printf '#include "fw_model.h"\nconst emgss_est_cfg *const fw_cfg = &fw_model;\n' >"$dir/fw_cfg.c"
  AFL="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -$OPT -std=c11 -ffunction-sections -fdata-sections"
  # shellcheck disable=SC2086
  arm-none-eabi-gcc $AFL -Iinclude -I"$dir/include" -c "$dir/fw_main.c" -o "$dir/fw_main.o"
  # shellcheck disable=SC2086
  arm-none-eabi-gcc $AFL -Iinclude -I"$dir/include" -I"$md" -c "$dir/fw_cfg.c" -o "$dir/fw_cfg.o"
  # shellcheck disable=SC2086
  arm-none-eabi-gcc $AFL --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections \
    -Wl,-Map="$dir/fw.map" "$dir/fw_main.o" "$dir/fw_cfg.o" "$dir/libemgss_core.a" -lm -o "$dir/fw.elf"
  # sizes of the parts of the estimator object, as the target lays them out
  printf '#include "emgss/estimator.h"\nchar sz_est[sizeof(emgss_est)], sz_ukf[sizeof(emgss_ukf)], sz_dyn[sizeof(emgss_dyn_model)], sz_cfg[sizeof(emgss_est_cfg)];\n' >"$dir/fw_probe.c"
  # shellcheck disable=SC2086
  arm-none-eabi-gcc $AFL -fcommon -Iinclude -I"$dir/include" -c "$dir/fw_probe.c" -o "$dir/fw_probe.o"
  arm-none-eabi-nm -S "$dir/fw_probe.o" | while read -r _ sz _ name; do
    printf '  sizeof %-33s %8d B\n' "$name" $((16#$sz)); done |
    sed 's/sz_est /emgss_est /;s/sz_ukf /emgss_ukf /;s/sz_dyn /emgss_dyn_model /;s/sz_cfg /emgss_est_cfg /'
  arm-none-eabi-objdump -d --no-show-raw-insn "$dir/fw.elf" >"$dir/fw.dis"
  arm-none-eabi-nm -S --size-sort "$dir/fw.elf" >"$dir/fw.nm"
  # address-taken code (the UKF's f and h callbacks): non-call relocations to code symbols
  arm-none-eabi-objdump -r "$dir/libemgss_core.a" "$dir/fw_main.o" |
    awk '$2 ~ /^R_ARM_/ && $2 !~ /THM_CALL|THM_JUMP|ARM_CALL|ARM_JUMP/ {print $3}' | sed 's/^\.text\.//' | sort -u >"$dir/fw.taken"
  rc=0
  out=$(python3 - "$dir" "$BUF_LEN" "$FLASH_LIM" "$RAM_MAX" "$STACK_MAX" "$OPT" <<'PY'
import re, sys, glob, os
d, buf_len, flash_max, ram_max, stack_max, opt = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
bad = 0
# --- 1. flash: input sections kept from libemgss_core.a members (map file) ---
core = {"text": 0, "data": 0, "rodata": 0, "bss": 0}
lib = {"text": 0, "data": 0}
per_obj = {}
model = 0
cur = None
for line in open(os.path.join(d, "fw.map")):
    if line.startswith("Discarded input sections"):
        skip = True
    m = re.match(r"^ (\.\w+)(\.\S*)?\s*$", line)
    if m:
        cur = m.group(1); continue
    m = re.match(r"^ (\.[\w.]+)?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)", line)
    if not m: continue
    sec = m.group(1) or cur or ""
    if m.group(1): cur = m.group(1).split(".")[1] if m.group(1).count(".") > 1 else m.group(1)
    size, src = int(m.group(3), 16), m.group(4)
    addr = int(m.group(2), 16)
    if size == 0 or addr == 0: continue
    base = sec.split(".")[1] if sec.startswith(".") else sec
    kind = {"text": "text", "rodata": "rodata", "data": "data", "bss": "bss"}.get(base)
    if not kind: continue
    if "libemgss_core.a" in src:
        core[kind] += size
        o = re.search(r"\(([^)]+)\)", src).group(1)
        per_obj[o] = per_obj.get(o, 0) + (size if kind in ("text", "rodata", "data") else 0)
    elif ("libm" in src or "libc" in src or "libgcc" in src) and kind in ("text", "rodata", "data"):
        lib["text" if kind != "data" else "data"] += size
    elif src.endswith("fw_cfg.o") and kind in ("rodata", "data"):
        model += size
code = core["text"] + core["rodata"] + core["data"]
flash = code + model
print("  emgss_core objects linked: " + ", ".join("%s %d" % (k.replace(".c.obj", ""), v) for k, v in sorted(per_obj.items(), key=lambda kv: -kv[1])))
print("  %-40s %8d B  (limit %d)  %s" % ("flash: emgss_core + model constant", flash, flash_max, "OK" if flash <= flash_max else "FAIL"))
print("  %-40s %8d B  (code: .text %d, .rodata %d, .data %d; .bss %d) + model constant %d B" % ("", flash, core["text"], core["rodata"], core["data"], core["bss"], model))
print("  %-40s %8d B  (not counted in the limit)" % ("flash: libc/libm/libgcc pulled in", lib["text"] + lib["data"]))
if flash > flash_max: bad = 1
# --- 2. RAM: the object and its buffer ---
sizes = {}
for line in open(os.path.join(d, "fw.nm")):
    p = line.split()
    if len(p) == 4: sizes[p[3]] = int(p[1], 16)
ram = sizes["fw_est"] + 4 * buf_len
print("  %-40s %8d B  (limit %d)  %s" % ("RAM: sizeof(emgss_est) + buf", ram, ram_max, "OK" if ram <= ram_max else "FAIL"))
print("  %-40s %8d B + %d x 4 B (buf_len %d)" % ("", sizes["fw_est"], buf_len, buf_len))
if ram > ram_max: bad = 1
# --- call graph of the linked image ---
funcs, order = {}, []
addr_of = {}
cur = None
for line in open(os.path.join(d, "fw.dis")):
    m = re.match(r"^([0-9a-f]+) <([^>]+)>:", line)
    if m:
        cur = m.group(2); funcs[cur] = {"calls": set(), "ind": False, "push": 0, "sub": 0, "vpush": 0, "words": []}
        addr_of[int(m.group(1), 16)] = cur; order.append(cur); continue
    if cur is None: continue
    f = funcs[cur]
    m = re.search(r"\s(bl|b|b\.w|beq|bne|bgt|blt|bge|ble|bhi|bls|bcs|bcc|bmi|bpl|b\w\w\.w|cbz|cbnz)\s+(?:\w+,\s*)?[0-9a-f]+ <([^>+]+)(\+0x[0-9a-f]+)?>", line)
    if m and m.group(2) != cur:
        f["calls"].add(m.group(2))
    if re.search(r"\sblx\s+r\d+", line) or re.search(r"\sbx\s+r([0-9]|1[0-2])\b", line):
        f["ind"] = True
    m = re.search(r"\s(?:push(?:\.w)?|stmdb\s+sp!,)\s*\{([^}]*)\}", line)
    if m and f["push"] == 0: f["push"] = 4 * len(m.group(1).split(","))
    m = re.search(r"\svpush\s+\{([^}]*)\}", line)
    if m and f["vpush"] == 0:
        regs = m.group(1).split(",")
        n = 0
        for r in regs:
            r = r.strip()
            if "-" in r:
                a, b = r.split("-"); n += int(b[1:]) - int(a[1:]) + 1
            else: n += 1
        f["vpush"] = 4 * n if regs[0].strip().startswith("s") else 8 * n
    m = re.search(r"\ssub(?:\.w|w)?\s+sp,\s*(?:sp,\s*)?#(\d+)", line)
    if m and f["sub"] == 0: f["sub"] = int(m.group(1))
    m = re.match(r"^\s*[0-9a-f]+:\s+\.word\s+0x([0-9a-f]+)", line)
    if m: f["words"].append(int(m.group(1), 16))
# address-taken functions (callbacks such as the UKF's f and h): Thumb addresses | 1 in literal pools
taken = set(l.strip() for l in open(os.path.join(d, "fw.taken")) if l.strip() in funcs)
# --- 3. stack: .su where available, else the prologue ---
su = {}
for path in glob.glob(os.path.join(d, "CMakeFiles", "emgss_core.dir", "**", "*.su"), recursive=True):
    for line in open(path):
        p = line.rstrip("\n").split("\t")
        if len(p) >= 2:
            name = p[0].split(":")[-1]
            su[name] = max(su.get(name, 0), int(p[1]))
def frame(fn):
    base = fn.split(".")[0]
    if base in su: return su[base]
    f = funcs[fn]; return f["push"] + f["vpush"] + f["sub"]
memo, onstack = {}, set()
def depth(fn):
    if fn in memo: return memo[fn]
    if fn in onstack: return (0, [])  # recursion (none expected): counted once
    onstack.add(fn)
    f = funcs.get(fn)
    best, path = 0, []
    if f:
        callees = set(f["calls"]) | (taken if f["ind"] else set())
        for c in callees:
            if c in funcs:
                dd, pp = depth(c)
                if dd > best: best, path = dd, pp
    onstack.discard(fn)
    memo[fn] = (frame(fn) + best, [fn] + path) if f else (0, [])
    return memo[fn]
pub = [fn for fn in order if fn.startswith("emgss_") and not fn.startswith("emgss__")]
worst = max(((depth(fn)[0], fn) for fn in pub))
for fn in ("emgss_est_init", "emgss_est_process", "emgss_est_reset", "emgss_est_set_state", "emgss_est_set_load"):
    if fn in funcs:
        dd, pp = depth(fn)
        print("  stack %-34s %8d B  path %s" % (fn, dd, " > ".join("%s(%d)" % (p, frame(p)) for p in pp)))
print("  %-40s %8d B  (limit %d)  %s  [%s]" % ("stack: worst public call", worst[0], stack_max, "OK" if worst[0] <= stack_max else "FAIL", worst[1]))
if worst[0] > stack_max: bad = 1
# --- 4. no soft double reachable from emgss_est_process ---
seen, stack, parent = set(), ["emgss_est_process"], {}
while stack:
    fn = stack.pop()
    if fn in seen or fn not in funcs: continue
    seen.add(fn)
    f = funcs[fn]
    for c in (set(f["calls"]) | (taken if f["ind"] else set())):
        if c not in seen:
            parent.setdefault(c, fn); stack.append(c)
dbl = sorted(fn for fn in seen if re.match(r"__aeabi_d|__aeabi_[lu]?[if]2d|__aeabi_f2d|__aeabi_d2|__(add|sub|mul|div)df3|__extendsfdf2|__truncdfsf2", fn))
def chain(fn):
    out = [fn]
    while out[-1] in parent and len(out) < 12: out.append(parent[out[-1]])
    return " < ".join(out)
print("  %-40s %8d functions reachable (incl. callbacks %s)" % ("double: from emgss_est_process", len(seen), ",".join(sorted(taken & seen))))
if dbl:
    for fn in dbl: print("    soft double reachable: " + chain(fn))
    print("  %-40s %8d  FAIL" % ("double: __aeabi_d* reachable", len(dbl)))
    bad = 1
else:
    print("  %-40s %8d  OK" % ("double: __aeabi_d* reachable", 0))
sys.exit(bad)
PY
) || rc=1
  [ $rc = 0 ] || [ "$NAME" = trial ] || fail=1
  echo "$out"
  summary+=$(printf '%s\n' "$out" | grep -E '^  (flash: emgss_core|RAM: sizeof|stack: worst|double: __aeabi)' |
    awk -v p="$NAME -$OPT:" '{ sub(/^ +/, ""); print p, $0 }')$'\n'
  done
done
echo "== summary =="
printf '%s' "$summary"
echo "check_budget: $(( $(date +%s) - t0 )) s, $([ $fail = 0 ] && echo 'all limits met' || echo 'LIMIT EXCEEDED')"
exit $fail
