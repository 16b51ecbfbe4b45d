#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# check_install.sh PREFIX: a consumer project finds emgss by CMake package config and by
# pkg-config, builds against the installed headers and runs.
set -euo pipefail
prefix=${1:?usage: check_install.sh PREFIX}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake -S "$here/consumer" -B "$work/b" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work/b" >/dev/null
"$work/b/consumer"
if command -v pkg-config >/dev/null 2>&1; then
  flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig:$prefix/lib64/pkgconfig" pkg-config --cflags --libs --static emgss)
  # shellcheck disable=SC2086
  cc -std=c11 -o "$work/consumer_pc" "$here/consumer/main.c" $flags
  LD_LIBRARY_PATH="$prefix/lib:$prefix/lib64${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$work/consumer_pc"
else
  echo "pkg-config not installed: checked the .pc file exists only"
  ls "$prefix"/lib*/pkgconfig/emgss.pc
fi
