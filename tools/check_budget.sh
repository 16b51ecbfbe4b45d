#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Firmware budget of the streaming estimator on a Cortex-M4F (float build), checked in CI
# (issue 6, docs/performance.md). For -Os and -O2 with arm-none-eabi-gcc:
#   1. flash: .text + .data of the emgss_core code a firmware that calls the estimator links
#      (a tiny firmware main linked with --gc-sections; libc/libm counted apart) <= 32 KB
#   2. RAM:   sizeof(emgss_est) + emgss_est_buf_len() elements for 8 channels / 2 joints at
#      2 kHz, capacities EMGSS_UKF_MAX_N=6, EMGSS_UKF_MAX_M=16 <= 8 KB
#   3. stack: worst depth of every public emgss_ call of the firmware, from -fstack-usage
#      (.su files) along the call graph of the linked image (indirect calls: every function
#      whose address is taken; library functions: their prologue) <= 2 KB
#   4. no double precision: no __aeabi_d* (soft double) routine reachable from
#      emgss_est_process in the linked image.
# Usage: tools/check_budget.sh [build-dir-prefix]   (default build-budget; needs cmake, a host
# C compiler, arm-none-eabi-gcc/objdump/nm/size). Exit status 1 if a limit is exceeded.
set -euo pipefail
cd "$(dirname "$0")/.."
PFX=${1:-build-budget}
# Limits: issue 6 targets by default; CI may override RAM and stack to guard the measured
# values against regression while the targets are not yet met (see .ci/run).
FLASH_MAX=${EMGSS_BUDGET_FLASH_MAX:-$((32 * 1024))}
# per optimisation level (a regression guard where the target is not met: see .ci/run)
FLASH_MAX_Os=${EMGSS_BUDGET_FLASH_MAX_OS:-$FLASH_MAX}
FLASH_MAX_O2=${EMGSS_BUDGET_FLASH_MAX_O2:-$FLASH_MAX}
RAM_MAX=${EMGSS_BUDGET_RAM_MAX:-$((8 * 1024))}
STACK_MAX=${EMGSS_BUDGET_STACK_MAX:-2048}
NCH=8; NJ=2; FS=2000
CAPS="-DEMGSS_UKF_MAX_N=6 -DEMGSS_UKF_MAX_M=16"
fail=0
t0=$(date +%s)

# ---- the buffer length: a pure function of the configuration, counted in elements ----
# (the same on every target; computed by a host float build with the firmware capacities)
host=$PFX-host
cmake -S . -B "$host" -DCMAKE_BUILD_TYPE=Release -DEMGSS_REAL_FLOAT=ON $CAPS -DEMGSS_BUILD_CLI=OFF \
  -DEMGSS_BUILD_TESTS=OFF -DEMGSS_BUILD_BENCH=OFF -DEMGSS_WERROR=OFF >/dev/null
cmake --build "$host" -j2 --target emgss_core >/dev/null
cat >"$host/buflen.c" <<EOF
#include <stdio.h>
#include "emgss/estimator.h"
int main(void) {
    static emgss_est_cfg c;
    emgss_est_cfg_default(&c, $NCH, $NJ, $FS);
    printf("%zu %zu %zu\n", emgss_est_buf_len(&c), emgss_est_state_len(&c), emgss_est_meas_len(&c));
    return 0;
}
EOF
cc -std=c11 -Iinclude -I"$host/include" "$host/buflen.c" "$host/libemgss_core.a" -lm -o "$host/buflen"
read -r BUF_LEN NSTATE NMEAS < <("$host/buflen")

report() { printf '%-44s %10s  (limit %s)  %s\n' "$1" "$2" "$3" "$4"; }

for OPT in Os O2; do
  dir=$PFX-m4-$OPT
  echo "== Cortex-M4F, float, -$OPT ($dir) =="
  cmake -S . -B "$dir" -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_FLAGS_RELEASE="-$OPT -DNDEBUG" -DCMAKE_C_FLAGS="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffunction-sections -fdata-sections -fstack-usage" \
    -DEMGSS_REAL_FLOAT=ON $CAPS -DEMGSS_BUILD_CLI=OFF -DEMGSS_BUILD_TESTS=OFF -DEMGSS_BUILD_BENCH=OFF \
    -DEMGSS_WERROR=OFF >/dev/null
  cmake --build "$dir" -j2 --target emgss_core >/dev/null
  # A firmware-like main: the estimator object, its buffer and one frame of samples in RAM,
  # the configuration const (flash). Every public call a device makes is referenced.
  cat >"$dir/fw_main.c" <<EOF
#include "emgss/estimator.h"
extern const emgss_est_cfg fw_cfg;
emgss_est fw_est;
emgss_real fw_buf[$BUF_LEN];
emgss_real fw_in[20 * $NCH];
emgss_est_out fw_out;
volatile emgss_real fw_sink;
int main(void) {
    if (emgss_est_init(&fw_est, &fw_cfg, fw_buf, $BUF_LEN) != EMGSS_OK) return 1;
    for (;;) {
        emgss_est_process(&fw_est, fw_in, 20, &fw_out, 1);
        fw_sink = fw_out.angle_rad[0];
        if (fw_sink > 100) { emgss_est_reset(&fw_est); (void)emgss_est_set_state(&fw_est, 0, 0);
                             (void)emgss_est_set_load(&fw_est, 1.0); }
    }
}
EOF
  # The cfg lives in another translation unit so the compiler cannot fold it into main.
  printf '#include "emgss/estimator.h"\nconst emgss_est_cfg fw_cfg = {EMGSS_EST_CFG_VERSION};\n' >"$dir/fw_cfg.c"
  AFL="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -$OPT -std=c11 -ffunction-sections -fdata-sections"
  arm-none-eabi-gcc $AFL -Iinclude -I"$dir/include" -c "$dir/fw_main.c" -o "$dir/fw_main.o"
  arm-none-eabi-gcc $AFL -Iinclude -I"$dir/include" -c "$dir/fw_cfg.c" -o "$dir/fw_cfg.o"
  arm-none-eabi-gcc $AFL --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections \
    -Wl,-Map="$dir/fw.map" "$dir/fw_main.o" "$dir/fw_cfg.o" "$dir/libemgss_core.a" -lm -o "$dir/fw.elf"
  # sizes of the parts of the estimator object, as the target lays them out
  printf '#include "emgss/estimator.h"\nchar sz_est[sizeof(emgss_est)], sz_ukf[sizeof(emgss_ukf)], sz_dyn[sizeof(emgss_dyn_model)], sz_cfg[sizeof(emgss_est_cfg)];\n' >"$dir/fw_probe.c"
  arm-none-eabi-gcc $AFL -fcommon -Iinclude -I"$dir/include" -c "$dir/fw_probe.c" -o "$dir/fw_probe.o"
  arm-none-eabi-nm -S "$dir/fw_probe.o" | while read -r _ sz _ name; do
    printf '  sizeof %-33s %8d B\n' "$name" $((16#$sz)); done |
    sed 's/sz_est /emgss_est /;s/sz_ukf /emgss_ukf /;s/sz_dyn /emgss_dyn_model /;s/sz_cfg /emgss_est_cfg /'
  arm-none-eabi-objdump -d --no-show-raw-insn "$dir/fw.elf" >"$dir/fw.dis"
  arm-none-eabi-nm -S --size-sort "$dir/fw.elf" >"$dir/fw.nm"
  # address-taken code (the UKF's f and h callbacks): non-call relocations to code symbols
  arm-none-eabi-objdump -r "$dir/libemgss_core.a" "$dir/fw_main.o" |
    awk '$2 ~ /^R_ARM_/ && $2 !~ /THM_CALL|THM_JUMP|ARM_CALL|ARM_JUMP/ {print $3}' | sed 's/^\.text\.//' | sort -u >"$dir/fw.taken"
  flash_lim=FLASH_MAX_$OPT
  python3 - "$dir" "$BUF_LEN" "${!flash_lim}" "$RAM_MAX" "$STACK_MAX" "$OPT" <<'PY' || fail=1
import re, sys, glob, os
d, buf_len, flash_max, ram_max, stack_max, opt = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
bad = 0
# --- 1. flash: input sections kept from libemgss_core.a members (map file) ---
core = {"text": 0, "data": 0, "rodata": 0, "bss": 0}
lib = {"text": 0, "data": 0}
per_obj = {}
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
flash = core["text"] + core["rodata"] + core["data"]
print("  emgss_core objects linked: " + ", ".join("%s %d" % (k.replace(".c.obj", ""), v) for k, v in sorted(per_obj.items(), key=lambda kv: -kv[1])))
print("  %-40s %8d B  (limit %d)  %s" % ("flash: emgss_core .text+.rodata+.data", flash, flash_max, "OK" if flash <= flash_max else "FAIL"))
print("  %-40s %8d B  (.text %d, .rodata %d, .data %d; .bss %d)" % ("", flash, core["text"], core["rodata"], core["data"], core["bss"]))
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
done
echo "estimator 8 ch / 2 joints @ $FS Hz: n = $NSTATE states, m = $NMEAS measurements, buf_len = $BUF_LEN elements"
echo "check_budget: $(( $(date +%s) - t0 )) s, $([ $fail = 0 ] && echo 'all limits met' || echo 'LIMIT EXCEEDED')"
exit $fail
