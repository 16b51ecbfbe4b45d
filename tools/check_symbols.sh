#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# check_symbols.sh LIB.a [NM]: fail if the core library references heap, stdio, exit or abort.
set -euo pipefail
lib=${1:?usage: check_symbols.sh libemgss_core.a [nm]}
nm=${2:-nm}
bad='^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|printf|fprintf|sprintf|snprintf|vprintf|vfprintf|vsprintf|vsnprintf|puts|fputs|putchar|fputc|fwrite|fopen|fclose|perror|exit|_exit|_Exit|abort|__assert_func|__assert_fail|_sbrk|sbrk)$'
undef=$("$nm" -u "$lib" | awk '{print $NF}' | sort -u)
hits=$(printf '%s\n' "$undef" | grep -E "$bad" || true)
if [ -n "$hits" ]; then
  echo "check_symbols: $lib references forbidden symbols:" >&2
  printf '  %s\n' $hits >&2
  exit 1
fi
echo "check_symbols: $lib: OK ($(printf '%s\n' "$undef" | grep -c . || true) undefined symbols, none forbidden)"
