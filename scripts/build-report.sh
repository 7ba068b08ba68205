#!/usr/bin/env bash
# Clean build with every compile timed (scripts/build/time-compile.sh as the compiler launcher):
# prints the wall time, the compile seconds added up, the slowest and the largest translation
# units and the seconds per folder (docs/CONTRIBUTING.md, "Build time").
#   scripts/build-report.sh [preset] [jobs]     default: release, 2
# The build goes to build/report-<preset> (removed first); the per-TU log to
# build/report-<preset>/compile-times.txt ("seconds peak-KiB source" per line).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
preset="${1:-release}"
jobs="${2:-2}"
dir="build/report-$preset"
bash scripts/install-deps.sh >/dev/null
rm -rf "$dir"
mkdir -p "$dir"
log="$PWD/$dir/compile-times.txt"
: >"$log"
launcher="$PWD/scripts/build/time-compile.sh"
cmake --preset "$preset" -B "$dir" -DCMAKE_CXX_COMPILER_LAUNCHER="$launcher" \
  -DCMAKE_C_COMPILER_LAUNCHER="$launcher" >"$dir/configure.log"
start=$(date +%s.%N)
OGPOE_BUILD_REPORT="$log" cmake --build "$dir" -j "$jobs" >"$dir/build.log"
end=$(date +%s.%N)
python3 - "$log" "$start" "$end" "$PWD" <<'EOF'
import collections, os, sys
log, start, end, root = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
rows = []
for line in open(log):
    parts = line.split(maxsplit=2)
    if len(parts) == 3:
        rows.append((float(parts[0]), int(parts[1]), os.path.relpath(parts[2].strip(), root)))
total = sum(r[0] for r in rows)
print(f"wall {end - start:.0f} s for {len(rows)} compiles adding up to {total:.0f} CPU-seconds")
print(f"largest compile: {max(r[1] for r in rows) / 1024**2:.2f} GB peak memory")
print("slowest translation units (seconds, peak GB):")
for s, m, f in sorted(rows, reverse=True)[:15]:
    print(f"  {s:7.1f}  {m / 1024**2:5.2f}  {f}")
folders = collections.Counter()
for s, _, f in rows:
    parts = f.split(os.sep)
    key = os.sep.join(parts[:2]) if parts[0] in ("tests", "sim", "build") else parts[0]
    folders[key] += s
print("seconds per folder:")
for k, v in folders.most_common():
    print(f"  {v:7.1f}  {k}")
EOF
