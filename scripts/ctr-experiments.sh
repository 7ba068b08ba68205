#!/bin/sh
# The CTR experiments (issue 9, docs/results/ctr.md): builds ogpoe-ctr-experiments, runs the
# free-space and dynamic-load experiments (results table on stdout) and writes the plots.
#   scripts/ctr-experiments.sh [BUILD_DIR] [-- extra arguments for ogpoe-ctr-experiments]
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build/experiments}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release \
  -DOGPOE_EXCLUDE_COMPONENTS="fuzz;hil;stream;sarcos;wcet" >/dev/null
cmake --build "$BUILD" --target ogpoe-ctr-experiments -j2
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
"$BUILD/sim/experiments/ogpoe-ctr-experiments" --csv-dir "$OUT" "$@"
/usr/bin/python3 "$ROOT/sim/experiments/plot_ctr.py" "$OUT" "$ROOT/docs/results"
echo "plots: $ROOT/docs/results/ctr_free_space.png ctr_dynamic_load.png ctr_experts.png"
