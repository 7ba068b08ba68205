#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan, whole HAL instrumented for coverage)
# and runs each for a while over its corpus.
#   scripts/fuzz.sh            CI: 20 s per target
#   scripts/fuzz.sh 600        the long job: 10 minutes per target
# Crashes are written into tests/fuzz/corpus/<target>/crash-* (commit them: the corpus
# replay gtest then keeps them as regression tests). New coverage-increasing inputs go to
# the scratch corpus under build/fuzz (not committed; merge interesting ones by hand).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
secs="${1:-20}"
B=build/fuzz
command -v clang++ >/dev/null || { echo "fuzz: clang++ not installed (scripts/deps/hal.txt)"; exit 1; }
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined -g -O1"
mkdir -p "$B"  # a fresh clone has no build/: the configure log goes inside it
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DOGPOE_BUILD_FUZZERS=ON -DOGPOE_BUILD_BENCHMARKS=OFF -DOGPOE_LIB_SHAPES="1x10x1x200:512,32" > "$B/configure.log" 2>&1 ||
  { tail -20 "$B/configure.log"; exit 1; }
targets=(ndi_parser canopen can_error checkpoint config telemetry stream_csv robot_config)
cmake --build "$B" -j2 --target "${targets[@]/#/ogpoe_fuzz_}"
rc=0
for t in "${targets[@]}"; do
  work="$B/corpus/$t"
  mkdir -p "$work"
  echo "fuzz: $t for ${secs}s"
  if ! "$B/tests/fuzz/ogpoe_fuzz_$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="tests/fuzz/corpus/$t/" \
      "$work" "tests/fuzz/corpus/$t" 2>&1 | tee "$B/$t.log" | grep -E '^#[0-9]+.*(DONE|pulse)|stat::|ERROR|SUMMARY'; then
    :
  fi
  if grep -q -E 'ERROR: (AddressSanitizer|libFuzzer)|SUMMARY: UndefinedBehaviorSanitizer|fuzz property violated' "$B/$t.log"; then
    echo "fuzz: $t FOUND A CRASH (see tests/fuzz/corpus/$t/crash-*)"
    rc=1
  fi
done
exit $rc
