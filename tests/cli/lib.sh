# SPDX-License-Identifier: MIT
# lib.sh: sourced by the CLI test scripts that count their failures (cli_batch, cli_errors,
# cli_eval, cli_io, cli_traps): a work folder, removed on exit, as the current folder; `fails`;
# `fail MSG` (prints it, counts it); `expect CODE REGEX CMD...` (runs CMD with its stdout in
# out.txt and its stderr in err.txt: a failure unless it exits CODE with REGEX in err.txt).
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }
expect() { # expect CODE REGEX CMD...
  local code=$1 re=$2; shift 2
  "$@" > out.txt 2> err.txt
  local rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -Eq -- "$re" err.txt; then
    fail "'$*' gave exit $rc (want $code), stderr: $(head -3 err.txt)"
  fi
}
