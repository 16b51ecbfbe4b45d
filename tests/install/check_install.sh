#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# check_install.sh BUILD_DIR: installs BUILD_DIR to a temporary prefix, moves the installed
# tree to another directory (the packages must be relocatable), then builds and runs, against
# the moved tree:
#   - the firmware example of docs/estimator.md (tests/firmware/example.c, checked here to be
#     the doc's text) with find_package(emgss) -> emgss::emgss_core, and with pkg-config
#     (`pkg-config --cflags --libs emgss`) against the shared and against the static library;
#   - tests/install/consumer/hosted.c (emgss_io + emgss_offline: reads data/models/knee.model,
#     estimates a simulated session) both ways (emgss_io.pc, emgss_offline.pc);
# and checks that no installed package file names the first prefix or libm by path, and that
# -ffp-contract=off reaches the consumers' compile lines. Needs cmake, a C compiler (CC, default
# cc) and pkg-config (pkgconf). Exit status non-zero on the first failure.
set -euo pipefail
build=$(cd "${1:?usage: check_install.sh BUILD_DIR}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
cc=${CC:-cc}
example=$src/tests/firmware/example.c
model=$src/data/models/knee.model
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "check_install: $*" >&2; exit 1; }
command -v pkg-config >/dev/null || fail "pkg-config not installed (apt-get install pkgconf)"

# The example is the doc's: the same test as ctest's firmware_example_in_sync.
cmake -DREADME="$src/docs/estimator.md" -DEXAMPLE="$example" -P "$src/tests/readme/check_sync.cmake"

# ---- install, then move the tree ----
cmake --install "$build" --prefix "$work/first" >/dev/null
mv "$work/first" "$work/moved"
prefix=$work/moved
pcdir=$(dirname "$(ls "$prefix"/lib*/pkgconfig/emgss.pc "$prefix"/lib/*/pkgconfig/emgss.pc 2>/dev/null | head -1)")
[ -f "$pcdir/emgss.pc" ] || fail "no emgss.pc under $prefix"
for pc in emgss emgss_io emgss_offline; do
  [ -f "$pcdir/$pc.pc" ] || fail "$pc.pc not installed"
done
if grep -rn -e "$work/first" -e '/libm\.' "$prefix"/lib* --include='*.cmake' --include='*.pc'; then
  fail "an installed package file names the install prefix or libm by path (not relocatable)"
fi
echo "installed to $work/first, moved to $prefix: package files relocatable"

# ---- CMake consumer ----
cmake -S "$here/consumer" -B "$work/cm" -DCMAKE_PREFIX_PATH="$prefix" \
  -DEMGSS_FIRMWARE_EXAMPLE="$example" >/dev/null
cmake --build "$work/cm" -v >"$work/cm.log" 2>&1 || { cat "$work/cm.log"; fail "CMake consumer does not build"; }
grep -q -- '-ffp-contract=off' "$work/cm.log" || { cat "$work/cm.log"; fail "-ffp-contract=off not in the CMake consumer's compile lines"; }
"$work/cm/firmware" | tee "$work/out.txt"; grep -q "after 100 frames: angle" "$work/out.txt"
"$work/cm/hosted" "$model"
echo "find_package(emgss): firmware example and hosted consumer built and ran"

# ---- pkg-config consumer ----
export PKG_CONFIG_PATH=$pcdir
cflags=$(pkg-config --cflags emgss)
case " $cflags " in *" -ffp-contract=off "*) ;; *) fail "pkg-config --cflags emgss lacks -ffp-contract=off: $cflags";; esac
# shellcheck disable=SC2046
$cc -std=c11 -Wall -Wextra -Werror $cflags -o "$work/fw_pc" "$example" $(pkg-config --libs emgss)
libdir=$(pkg-config --variable=libdir emgss)
LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$work/fw_pc" | grep "after 100 frames: angle"
# shellcheck disable=SC2046
$cc -std=c11 -Wall -Wextra -Werror $(pkg-config --cflags emgss_io emgss_offline) -o "$work/hosted_pc" \
  "$here/consumer/hosted.c" $(pkg-config --libs emgss_io emgss_offline)
LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$work/hosted_pc" "$model"
# The static library alone (a tree without the shared one): the same `pkg-config --libs emgss`
# must link it (libemgss_core.a needs -lm).
cp -a "$prefix" "$work/static"
rm -f "$work"/static/lib*/libemgss_core.so* "$work"/static/lib/*/libemgss_core.so*
spc=$work/static/${pcdir#"$prefix"/}
# shellcheck disable=SC2046
$cc -std=c11 -Wall -Wextra -Werror $(PKG_CONFIG_PATH=$spc pkg-config --cflags emgss) -o "$work/fw_static" \
  "$example" $(PKG_CONFIG_PATH=$spc pkg-config --libs emgss)
if readelf -d "$work/fw_static" 2>/dev/null | grep -q 'libemgss_core\.so'; then
  fail "the static-only tree linked a shared libemgss_core"
fi
"$work/fw_static" | grep "after 100 frames: angle"
echo "pkg-config: firmware example (shared and static libemgss_core) and hosted consumer built and ran"
