#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The estimator on the target's instruction set (issue 17): a firmware image for QEMU's
# mps2-an386 (Cortex-M4F, hard float) with a default-calibrated exported model and a simulated
# trial in flash runs under qemu-system-arm with semihosting; its angles are compared frame by
# frame with the host float build running the same program on the same input, and the Thumb-2
# instructions per frame (QEMU -icount: SysTick ticks, converted with a calibration loop of known
# length) are reported beside the host's (callgrind, instructions inside emgss_est_process).
#
# Usage: tools/run_qemu.sh [HOST_FLOAT_BUILD] [WORK_DIR]
#   HOST_FLOAT_BUILD  a host build with -DEMGSS_REAL_FLOAT=ON and the CLI (default build-float;
#                     configured and built if missing)
#   WORK_DIR          default build-qemu
# Tolerance: every frame's angles within 1e-4 rad (0.006 deg; velocities 1e-3 rad/s), flags and
# channels in use equal. Both sides compute in IEEE float with contraction off; they differ only
# where newlib's and glibc's float libm (logf, expf, sinf) round differently, which the filters
# and the UKF carry on (measured: 1.2e-6 rad at most over 500 frames). 1e-4 rad is 100 times
# that and a thousandth of the estimator's own error (degrees).
# Environment: EMGSS_QEMU_OPT (Os, the deployed image; or O2), EMGSS_QEMU_TOL_RAD (1e-4),
#   EMGSS_QEMU_JOINT (both: 8 channels, 2 joints, 2 kHz; knee: 4 channels, 1 joint, with
#   EMGSS_QEMU_FS=1000), EMGSS_QEMU_TRIAL_S (5).
# Needs cmake, a host C compiler, arm-none-eabi-gcc with newlib, qemu-system-arm (Debian:
# apt-get install qemu-system-arm); valgrind for the host figure (skipped when missing).
# Exit status 1 when the angles differ beyond the tolerance or the image faults.
set -euo pipefail
cd "$(dirname "$0")/.."
HOST=${1:-build-float}
W=${2:-build-qemu}
OPT=${EMGSS_QEMU_OPT:-Os}
TOL=${EMGSS_QEMU_TOL_RAD:-1e-4}
JOINT=${EMGSS_QEMU_JOINT:-both}
FS=${EMGSS_QEMU_FS:-2000}
TRIAL_S=${EMGSS_QEMU_TRIAL_S:-5}
SHIFT=6   # -icount shift: 2^6 ns of virtual time per instruction
Q=tests/firmware/qemu
t0=$SECONDS
command -v qemu-system-arm >/dev/null || { echo "run_qemu: qemu-system-arm missing (apt-get install qemu-system-arm)" >&2; exit 2; }
mkdir -p "$W"

# ---- host float build (the reference) and the model ----
if [ ! -x "$HOST/emgss" ] || [ ! -f "$HOST/libemgss_core.a" ]; then
  cmake -S . -B "$HOST" -DCMAKE_BUILD_TYPE=Release -DEMGSS_REAL_FLOAT=ON -DEMGSS_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$HOST" -j2 --target emgss emgss_core >/dev/null
grep -q '#define EMGSS_REAL_IS_FLOAT 1' "$HOST/include/emgss/emgss_config.h" ||
  { echo "run_qemu: $HOST is not a float build" >&2; exit 2; }
E=$HOST/emgss
"$E" simulate --joint "$JOINT" --fs "$FS" --duration 20 --seed 3 -o "$W/cal.csv"
"$E" calibrate "$W/cal.csv" -o "$W/fw.model" 2>"$W/calibrate.log"
"$E" export-c "$W/fw.model" --real float --name fw_model -o "$W/fw_model.h"
# the recorded trial: another simulated session (seed 4), its EMG columns in flash
"$E" simulate --joint "$JOINT" --fs "$FS" --duration "$TRIAL_S" --seed 4 -o "$W/trial.csv"
hv() { sed -n "s/^#define FW_MODEL_$1 \([0-9]*\)u\$/\1/p" "$W/fw_model.h"; }
NCH=$(hv N_CH); NSTATE=$(hv N_STATE); NMEAS=$(hv N_MEAS)
cc -std=c11 -O2 -Wall -Wextra -Werror "$Q/csv2c.c" -o "$W/csv2c"
"$W/csv2c" "$W/trial.csv" 1 "$NCH" 1000000 "$W/fw_trial.c" "$W/fw_trial.h"

# ---- the firmware image (the library at the capacities the header asks for; init checks the
# structure and the export seal, EMGSS_FULL_CFG_CHECK OFF, as deployed: the target recomputes
# the host's fingerprint of the model) ----
M4=$W/m4-$OPT
cmake -S . -B "$M4" -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_FLAGS_RELEASE="-$OPT -DNDEBUG" -DEMGSS_UKF_MAX_N="$NSTATE" -DEMGSS_UKF_MAX_M="$NMEAS" \
  -DEMGSS_FULL_CFG_CHECK=OFF -DEMGSS_FILTER_DESIGN=OFF -DEMGSS_BUILD_CLI=OFF -DEMGSS_BUILD_TESTS=OFF -DEMGSS_BUILD_BENCH=OFF >/dev/null
cmake --build "$M4" -j2 --target emgss_core >/dev/null
AFL="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -$OPT -std=c11 -ffp-contract=off -ffunction-sections -fdata-sections -Wall -Wextra -Werror"
INC="-I$Q -I$W -Iinclude -I$M4/include"
# shellcheck disable=SC2086
arm-none-eabi-gcc $AFL -DFW_TARGET $INC "$Q/qemu_main.c" "$Q/startup.c" "$W/fw_trial.c" -T "$Q/mps2_an386.ld" \
  -nostartfiles --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections -Wl,-Map="$W/fw.map" \
  "$M4/libemgss_core.a" -lm -o "$W/fw.elf"
arm-none-eabi-size "$W/fw.elf"

# ---- run it ----
rc=0
rm -f "$W/qemu.out"
timeout 300 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -display none -monitor none -serial null \
  -chardev file,id=semi,path="$W/qemu.out" -semihosting-config enable=on,target=native,chardev=semi \
  -icount shift=$SHIFT -kernel "$W/fw.elf" || rc=$?
if [ $rc -ne 0 ] || ! grep -q '^T ' "$W/qemu.out"; then
  echo "run_qemu: the image failed under QEMU (status $rc):" >&2; tail -5 "$W/qemu.out" >&2; exit 1
fi

# ---- the host float build on the same input, and the comparison ----
# shellcheck disable=SC2086
cc -std=c11 -O2 -ffp-contract=off -Wall -Wextra -Werror -I$Q -I$W -Iinclude -I"$HOST/include" \
  "$Q/qemu_main.c" "$W/fw_trial.c" "$HOST/libemgss_core.a" -lm -o "$W/fw_host"
ok=0
"$W/fw_host" "$W/qemu.out" "$TOL" || ok=1
# the comparison can fail: frame 100 with its first angle set to 1 rad must be caught
awk '/^F 100 / { $5 = "3f800000" } { print }' "$W/qemu.out" >"$W/qemu.bad"
if "$W/fw_host" "$W/qemu.bad" "$TOL" >/dev/null 2>&1; then echo "run_qemu: the comparison missed a changed angle" >&2; ok=1; fi

# ---- instructions per frame ----
read -r _ frames sum mx cal_ticks cal_insn < <(grep '^T ' "$W/qemu.out")
read -r _ st_init st_run < <(grep '^S ' "$W/qemu.out")
awk -v f="$frames" -v s="$sum" -v m="$mx" -v ct="$cal_ticks" -v ci="$cal_insn" -v opt="$OPT" 'BEGIN {
  k = ci / ct;  # instructions per SysTick tick
  printf "Thumb-2 (QEMU mps2-an386, -%s): %d frames, %.0f instructions per frame (mean), %.0f max; %.1f us per frame at 168 MHz if 1 instruction/cycle\n", opt, f, s * k / f, m * k, s * k / f / 168
}'
echo "target stack below main (high-water mark of a fill pattern): emgss_est_init $st_init B, the frame loop (emgss_est_process + output) $st_run B"
if command -v valgrind >/dev/null; then
  valgrind --tool=callgrind --toggle-collect=emgss_est_process --callgrind-out-file="$W/callgrind.out" \
    "$W/fw_host" --clean >/dev/null 2>"$W/callgrind.log"
  ir=$(awk '/^(summary|totals):/ {print $2; exit}' "$W/callgrind.out")
  awk -v ir="$ir" -v f="$frames" 'BEGIN { printf "host x86-64 (callgrind, float build, Release): %.0f instructions per frame inside emgss_est_process\n", ir / f }'
else
  echo "host instructions: valgrind missing, skipped"
fi
echo "run_qemu: $((SECONDS - t0)) s, $([ $ok = 0 ] && echo 'angles match the host float build' || echo 'ANGLES DIFFER')"
exit $ok
