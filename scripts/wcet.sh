#!/usr/bin/env bash
# WCET evidence (docs/wcet.md). Release build in build/wcet, only the wcet targets, -j2.
#   scripts/wcet.sh            quick run (10^4 predict calls per case), results + PNGs in
#                              build/wcet/results
#   scripts/wcet.sh --long     the documented run: 10^6 predict calls per shape and condition,
#                              2x10^4 bound evaluations, 200 optimiser runs, 1000 full updates;
#                              PNGs to docs/results/wcet_*.png
#   scripts/wcet.sh --record   re-records tests/wcet/callgrind_recorded.txt (after an intended
#                              change of lib/'s predict or bound code); commit the file
#   scripts/wcet.sh --check    the ctest label wcet (callgrind comparison, memory bounds, smoke)
#   scripts/wcet.sh --aarch64  cross build, harness --smoke under qemu-aarch64 (functional only)
#   scripts/wcet.sh --m7       Cortex-M7 build of the predict path and its code size
# Extra arguments after the mode go to the harness (e.g. --cpu 1 --flush-mib 128).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
mode="${1:---quick}"
[ $# -gt 0 ] && shift
exclude="hal;runtime;devices;experiments;fuzz;hil"
build=build/wcet

configure_host() {
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DOGPOE_EXCLUDE_COMPONENTS="$exclude" >/dev/null
}

case "$mode" in
  --quick | --long)
    configure_host
    cmake --build "$build" -j2 --target ogpoe_wcet_harness
    out="$build/results"
    [ "$mode" = --long ] && out="$build/results-long"
    args=()
    [ "$mode" = --quick ] && args=(--quick)
    "$build/tests/wcet/ogpoe_wcet_harness" "${args[@]}" --out "$out" "$@"
    dest="$out"
    [ "$mode" = --long ] && dest=docs/results
    /usr/bin/python3 tests/wcet/plot_wcet.py "$out" "$dest"
    echo "histograms: $dest/wcet_predict.png $dest/wcet_training.png"
    ;;
  --record)
    configure_host
    cmake --build "$build" -j2 --target ogpoe_wcet_test_callgrind ogpoe_wcet_probe
    OGPOE_WCET_RECORD=1 "$build/tests/wcet/ogpoe_wcet_test_callgrind"
    cat tests/wcet/callgrind_recorded.txt
    ;;
  --check)
    configure_host
    cmake --build "$build" -j2 --target ogpoe_wcet_test_callgrind ogpoe_wcet_probe \
      ogpoe_wcet_test_memory_bounds ogpoe_wcet_harness
    ctest --test-dir "$build" -L wcet --output-on-failure
    ;;
  --aarch64)
    b=build/wcet-aarch64
    cmake -S . -B "$b" --toolchain cmake/toolchains/aarch64-linux-gnu.cmake \
      -DCMAKE_BUILD_TYPE=Release -DOGPOE_BUILD_BENCHMARKS=OFF \
      -DOGPOE_EXCLUDE_COMPONENTS="$exclude;sarcos;experiments;stream;toy;ctr;integration;lib" \
      >/dev/null
    cmake --build "$b" -j2 --target ogpoe_wcet_harness ogpoe_wcet_test_memory_bounds
    qemu-aarch64 -L /usr/aarch64-linux-gnu "$b/tests/wcet/ogpoe_wcet_test_memory_bounds"
    qemu-aarch64 -L /usr/aarch64-linux-gnu "$b/tests/wcet/ogpoe_wcet_harness" --smoke \
      --out "$b/results" "$@"
    ;;
  --m7)
    b=build/wcet-m7
    cmake -S tests/wcet/m7 -B "$b" --toolchain "$PWD/cmake/toolchains/cortex-m7.cmake" \
      -DCMAKE_BUILD_TYPE=MinSizeRel >/dev/null
    cmake --build "$b" -j2 --target ogpoe_wcet_m7_predict
    echo "== predict-only image (text = predict path at both shapes + libm + start-up):"
    arm-none-eabi-size "$b/ogpoe_wcet_m7_predict"
    obj=$(find "$b/CMakeFiles/ogpoe_wcet_m7_rt.dir" -name 'rt_path.cpp.o*' ! -name '*.d' | head -1)
    echo "== rt_path.cpp object (every RT and training entry point):"
    arm-none-eabi-size "$obj"
    echo "== largest functions of the predict image:"
    arm-none-eabi-nm -C --size-sort -S "$b/ogpoe_wcet_m7_predict" | tail -8
    echo "== stack frames (Cortex-M7):"
    grep -E 'wcet::|fused_predict|predict_from_cache|ogpoe::fuse' "${obj%.o*}.su" |
      awk -F'\t' '{ sub(/ \[with.*/, "", $1); sub(/^.*:[0-9]+:[0-9]+:/, "", $1);
                    printf "  %7d  %-16s %.100s\n", $2, $3, $1 }'
    ;;
  *)
    sed -n '2,15p' "$0"
    exit 2
    ;;
esac
