#!/bin/sh
# The CTR experiments (issue 9, docs/results/ctr.md): builds ogpoe-ctr-experiments, runs the
# free-space and dynamic-load experiments through the runtime (RT loop, training worker, snapshot
# triple buffer, HAL over the simulated CiA 402 drives and NDI tracker; lock-step simulated time,
# ~10 s), prints the results table and writes the plots to docs/results/.
#   scripts/ctr-experiments.sh [BUILD_DIR] [-- ARGS]   or   scripts/ctr-experiments.sh ARGS
# ARGS go to ogpoe-ctr-experiments, e.g. --realtime (1 kHz wall clock, SCHED_FIFO when
# permitted, ~2 min), --direct (models called directly, no runtime), --quick,
# --learned-mean linear, --max-iterations N, --signal-variance-upper MM2.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$ROOT/build/experiments
case "${1:-}" in
  "" | -*) ;;
  *) BUILD=$1; shift ;;
esac
[ "${1:-}" = "--" ] && shift
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release \
  -DOGPOE_EXCLUDE_COMPONENTS="fuzz;hil;stream;sarcos;wcet" >/dev/null
cmake --build "$BUILD" --target ogpoe-ctr-experiments -j2
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
"$BUILD/sim/experiments/ogpoe-ctr-experiments" --csv-dir "$OUT" "$@"
/usr/bin/python3 "$ROOT/sim/experiments/plot_ctr.py" "$OUT" "$ROOT/docs/results"
echo "plots: $ROOT/docs/results/ctr_free_space.png ctr_dynamic_load.png ctr_experts.png"
