#!/usr/bin/env bash
# Builds and runs the whole test suite for one CMake preset (default: release).
#   scripts/test.sh            host release build, every ctest test
#   scripts/test.sh aarch64    cross build, tests under qemu-aarch64
#   scripts/test.sh debug      ASan + UBSan;  scripts/test.sh tsan: ThreadSanitizer
#   scripts/test.sh cortex-m7  bare-metal build of lib/ (no tests to run: it proves the build)
# Extra arguments go to ctest (e.g. scripts/test.sh release -L lib).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
preset="${1:-release}"
shift || true
bash scripts/install-deps.sh
cmake --preset "$preset"
cmake --build --preset "$preset"
if [ "$preset" = "cortex-m7" ]; then
  echo "cortex-m7: lib/ built for arm-none-eabi and passed the no-heap symbol check"
  exit 0
fi
ctest --preset "$preset" "$@"
