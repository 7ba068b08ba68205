#!/usr/bin/env bash
# The main job: installs what is missing, builds (release preset, only the targets it runs) and
# runs the simulated robot learning online — the concentric-tube robot experiments of the OGPoE
# paper (free space and dynamic load, docs/results/ctr.md) and the 1-D toy (docs/results/toy.md) —
# printing the results tables and writing the plots under docs/results/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release --target ogpoe-ctr-experiments ogpoe-toy
out=build/release/results
mkdir -p "$out" docs/results
echo "=== Concentric-tube robot learning online (OGPoE paper Section V, Fig. 6 and 7)"
build/release/sim/experiments/ogpoe-ctr-experiments --csv-dir "$out" "$@" | tee "$out/ctr.txt"
/usr/bin/python3 sim/experiments/plot_ctr.py "$out" docs/results
echo "=== 1-D online learning toy (OGPoE paper Section IV-A, Fig. 2)"
build/release/sim/toy/ogpoe-toy --seeds 20 --plot-data "$out" | tee "$out/toy.txt"
/usr/bin/python3 sim/toy/plot_toy.py "$out" docs/results/toy.png
