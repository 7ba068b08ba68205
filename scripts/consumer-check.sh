#!/usr/bin/env bash
# Checks the installed package the way an application uses it: configures and builds a lib-only
# tree (one precompiled shape, 1x10x1x200:32, to keep it short), installs it into
# build/consumer-prefix, builds tests/consumer against that prefix with find_package(ogpoe) and
# runs its two programs (ogpoe::shapes with the precompiled shape; ogpoe::lib header-only with a
# shape that is not precompiled).
#   scripts/consumer-check.sh            build with $(nproc) jobs
#   JOBS=1 scripts/consumer-check.sh     fewer jobs on a shared machine
# Trees: build/consumer-lib, build/consumer-prefix (recreated every run), build/consumer.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
jobs="${JOBS:-$(nproc)}"
lib=build/consumer-lib
prefix="$PWD/build/consumer-prefix"
consumer=build/consumer
mkdir -p build
bash scripts/install-deps.sh

echo "consumer-check: lib-only build in $lib"
cmake -S . -B "$lib" -DOGPOE_LIB_ONLY=ON -DCMAKE_BUILD_TYPE=Release \
  -DOGPOE_LIB_SHAPES=1x10x1x200:32
cmake --build "$lib" -j "$jobs"

echo "consumer-check: installing into $prefix"
rm -rf "$prefix"
cmake --install "$lib" --prefix "$prefix"

echo "consumer-check: building tests/consumer in $consumer"
cmake -S tests/consumer -B "$consumer" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix"
cmake --build "$consumer" -j "$jobs"

# The precompiled shape must come from the archive: ogpoe/shapes/1x10x1x200.hpp declares it
# extern, so the consumer's object only references the model's members.
obj="$consumer/CMakeFiles/consumer_shapes.dir/main.cpp.o"
# (grep reads a file, not a pipe: `nm | grep -q` under pipefail fails when nm dies of SIGPIPE.)
nm -C "$obj" > "$consumer/symbols.txt"
if ! grep -q " U ogpoe::OgpoeModel<1, 10, 1, 32, 200>::add_batch(" "$consumer/symbols.txt"; then
  echo "consumer-check: $obj compiles OgpoeModel<1, 10, 1, 32, 200> itself (extern not seen)"
  exit 1
fi

"$consumer/consumer_shapes"
"$consumer/consumer_header_only"
echo "consumer check passed"
