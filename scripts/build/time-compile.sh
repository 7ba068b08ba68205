#!/usr/bin/env bash
# Compiler launcher that records each compile's wall time and peak memory (CMake
# <LANG>_COMPILER_LAUNCHER). One line per compile is appended to $OGPOE_BUILD_REPORT:
#   <seconds> <peak RSS KiB> <source file>
# Used by scripts/build-report.sh; any launcher after it (ccache) stays in the chain.
set -u
log="${OGPOE_BUILD_REPORT:-/dev/null}"
src="?"
prev=""
for arg in "$@"; do
  if [ "$prev" = "-c" ]; then src="$arg"; fi
  case "$arg" in *.cpp|*.cc|*.c) src="$arg" ;; esac
  prev="$arg"
done
tmp="$(mktemp)"
/usr/bin/time -f '%e %M' -o "$tmp" "$@"
rc=$?
if [ -s "$tmp" ]; then
  printf '%s %s\n' "$(tail -n 1 "$tmp")" "$src" >>"$log"
fi
rm -f "$tmp"
exit "$rc"
