#!/bin/sh
# The SARCOS benchmark in one command (issue 6, docs/results/sarcos.md): builds ogpoe-sarcos,
# runs the paper's protocol, the shared-theta variant, the baselines, all 7 joints and the Fig. 3
# sweeps on every data set found, and writes the plots to docs/results/. About 5 min of one core
# on the 2-core machine at the 30-iteration update cap (2026-12-15: the Fig. 4 variants 66 s, the
# sweeps 196 s; the paper variant's sweeps are most of it), plus the build.
#   scripts/sarcos.sh [--data-dir DIR] [extra ogpoe-sarcos options]
# DIR defaults to $OGPOE_DATA_DIR, else /work/shared/data. Build dir: $OGPOE_SARCOS_BUILD
# (default build/sarcos). The GPML set needs sarcos_inv_train.csv.gz: convert the official
# sarcos_inv.mat with sim/sarcos/mat_to_csv.py (see the docs).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${OGPOE_SARCOS_BUILD:-$root/build/sarcos}
data=${OGPOE_DATA_DIR:-/work/shared/data}
if [ "${1:-}" = "--data-dir" ]; then data=$2; shift 2; fi
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DOGPOE_M_SWEEP_SHAPES=ON \
  -DOGPOE_EXCLUDE_COMPONENTS="hal;runtime;ctr;devices;experiments;hil;fuzz;wcet;stream" >/dev/null
cmake --build "$build" --target ogpoe-sarcos -j2
mkdir -p "$build/results"
"$build/sim/sarcos/ogpoe-sarcos" --data-dir "$data" --sweep --json "$build/results/sarcos.jsonl" "$@" \
  | tee "$build/results/sarcos.txt"
/usr/bin/python3 "$root/sim/sarcos/plot_sarcos.py" "$build/results/sarcos.jsonl" "$root/docs/results" \
  | tee "$build/results/sarcos_table.md"
