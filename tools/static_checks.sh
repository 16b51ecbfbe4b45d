#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Static checks on src/ and tools/: cppcheck and clang-tidy with the check set below. Known
# false positives are listed, each with its reason, in tools/static_checks.fp (matched by
# tool, check, file and the flagged line's text). Exit 1 on any other finding.
#   tools/static_checks.sh [BUILD_DIR]    (default build-static; configured with clang and
#                                          compile_commands.json; about 3 min on 2 cores)
#
# cppcheck: --enable=warning,performance,portability (bugs, UB, portability; "style" is left
#   out: it mostly restates -Wall/-Wshadow, which the build already enforces with -Werror).
# clang-tidy:
#   clang-analyzer-*     path-sensitive bug finding (null, uninitialised, leaks, div by 0)
#     - security.insecureAPI.DeprecatedOrUnsafeBufferHandling / .strcpy: flags every memcpy,
#       memset, snprintf (C11 Annex K advice; the bounds are checked by hand and by ASan)
#     - optin.portability.UnixAPI: malloc(0) "implementation-defined"; every such call site
#       treats NULL as out of memory, which is correct either way
#     - valist.Uninitialized: false positive on va_start/vsnprintf pairs (clang 14)
#   bugprone-*           likely bugs
#     - easily-swappable-parameters: (pointer, length) pairs are the API convention
#     - reserved-identifier: emgss__ internal names are the STYLE.md convention (stb's)
#     - narrowing-conversions, implicit-widening-of-multiplication-result: DSP code in
#       emgss_real; -Wfloat-conversion/-Wdouble-promotion already cover the float build
#     - branch-clone: flags deliberate if/else-if chains that report errors the same way
#     - suspicious-memory-comparison: bit-exact memcmp of floats is intended (round trips)
#     - assignment-in-if-condition: `if ((p = f()) != NULL)` idiom
#   cert-err34-c (atoi/atof without error checks), cert-flp30-c (float loop counters),
#   cert-str34-c, cert-msc30-c/msc50-cpp (rand()), misc-redundant-expression,
#   misc-misleading-indentation, performance-*, portability-*
#   (cert-err33-c, unchecked printf/fclose results, is left out: the CLI checks its output
#   through emgss_io_writer_close, and printing to a closed stderr has no remedy)
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-static}
jobs=2
fp=tools/static_checks.fp

CC=clang cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DEMGSS_BUILD_BENCH=OFF >/dev/null || exit 1
cmake --build "$build" --target emgss_core >/dev/null || exit 1   # generates emgss_config.h
files=$(ls src/*.c src/internal/*.c src/io/*.c src/offline/*.c tools/cli/*.c tools/*.c 2>/dev/null)

checks='-*,clang-analyzer-*,-clang-analyzer-security.insecureAPI.DeprecatedOrUnsafeBufferHandling,-clang-analyzer-security.insecureAPI.strcpy,-clang-analyzer-optin.portability.UnixAPI,-clang-analyzer-valist.Uninitialized,bugprone-*,-bugprone-easily-swappable-parameters,-bugprone-reserved-identifier,-bugprone-narrowing-conversions,-bugprone-implicit-widening-of-multiplication-result,-bugprone-branch-clone,-bugprone-suspicious-memory-comparison,-bugprone-assignment-in-if-condition,cert-err34-c,cert-flp30-c,cert-str34-c,cert-msc30-c,cert-msc50-cpp,misc-redundant-expression,misc-misleading-indentation,performance-*,portability-*'

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

echo "== cppcheck $(cppcheck --version | awk '{print $2}')"
# shellcheck disable=SC2086
cppcheck --quiet --std=c11 --enable=warning,performance,portability --inline-suppr \
  --suppress=missingIncludeSystem -I include -I "$build/include" -I src -I tools/cli -I tests/common -j$jobs \
  --template='{file}:{line}:{column}: {severity}: {message} [{id}]' $files 2>"$out/cppcheck.txt"

echo "== clang-tidy $(clang-tidy --version | grep -o 'version [0-9.]*')"
# shellcheck disable=SC2086
printf '%s\n' $files | xargs -P$jobs -n3 clang-tidy -p "$build" --quiet --checks="$checks" \
  >"$out/tidy.txt" 2>/dev/null

# keep findings "file:line:col: warning|error: msg [check]" that are not listed false positives
filter() { # tool file
  local tool=$1 n=0
  while IFS= read -r l; do
    f=$(echo "$l" | cut -d: -f1); ln=$(echo "$l" | cut -d: -f2)
    chk=$(echo "$l" | sed -n 's/.*\[\([^]]*\)\]$/\1/p')
    rel=${f#"$PWD"/}
    src=$(sed -n "${ln}p" "$rel" 2>/dev/null)
    known=0
    while IFS='|' read -r t c ff pat why; do
      case $t in ''|\#*) continue ;; esac
      if [ "$t" = "$tool" ] && [ "$c" = "$chk" ] && [ "$ff" = "$rel" ] && [[ "$src" == *"$pat"* ]]; then known=1; fi
    done <"$fp"
    case $rel in src/*|tools/*|include/*) ;; *) known=1 ;; esac   # tests/ helpers pulled in by tools/soak.c are out of scope
    if [ $known = 0 ]; then echo "$tool: ${l#"$PWD"/}"; echo "    $src"; n=$((n + 1)); fi
  done < <(grep -E '^[^ ]+:[0-9]+:[0-9]+: (warning|error|portability|performance|style)' "$2" | sort -u)
  echo "$n" >"$out/$tool.n"
}
filter cppcheck "$out/cppcheck.txt"
filter clang-tidy "$out/tidy.txt"
nc=$(cat "$out/cppcheck.n"); nt=$(cat "$out/clang-tidy.n")
echo "static checks: cppcheck $nc finding(s), clang-tidy $nt finding(s) ($(grep -vc '^#\|^$' $fp) known false positives listed in $fp)"
[ "$nc" = 0 ] && [ "$nt" = 0 ]
