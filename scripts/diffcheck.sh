#!/usr/bin/env bash
# Differential check of ogpoe-stream against the independent reference implementation
# (../shared/tools/ogpoe_ref, PyTorch + SciPy; not part of this project): both tools on the same
# files with the same flags, in the paper's configuration and in frozen configurations, one
# table. docs/results/diffcheck.md holds a measured run and what it showed. Not part of CI.
#
#   bash scripts/diffcheck.sh [--sarcos DIR] [--ref DIR] [--ogpoe EXE] [--arm-data EXE]
#                             [--out DIR] [--seeds N] [--seeds-2d N] [--configs c1,c2,...]
#                             [--families f1,...] [--jobs N] [--reuse]
#
#   --sarcos DIR   folder with sarcos_real_{train,test}.csv.gz (default $OGPOE_SARCOS_REAL_DIR,
#                  else ../shared/data/sarcos_real); the SARCOS streams are skipped without it
#   --ref DIR      the reference's folder (default $OGPOE_REF_DIR, else ../shared/tools/ogpoe_ref)
#   --ogpoe EXE    ogpoe-stream (default build/diffcheck/sim/stream/ogpoe-stream, built with
#                  shapes 1x10x1;2x20x1;21x50x1, see below)
#   --arm-data EXE ogpoe-arm-data (default next to it: build/diffcheck/sim/arm/ogpoe-arm-data)
#   --configs      paper,zhyper,hyper,it200,issue11,std,default (default: all; diffcheck_table.py)
#   --jobs N       parallel jobs (default 2; every job is single-threaded)
#   --reuse        keep result files that exist (re-print a table, or finish an interrupted run)
#
# Build: cmake -S . -B build/diffcheck -DCMAKE_BUILD_TYPE=Release \
#          -DOGPOE_STREAM_SHAPES="1x10x1;2x20x1;21x50x1" && \
#        cmake --build build/diffcheck --target ogpoe-stream ogpoe-arm-data -j2
# Duration: 50 min on 2 shared cores for paper,zhyper,hyper,issue11,std with 24/20 seeds (the
# reference's runs; --reuse after a change to ogpoe only re-runs ogpoe-stream: under a minute).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
sarcos=${OGPOE_SARCOS_REAL_DIR:-$root/../shared/data/sarcos_real}
ref=${OGPOE_REF_DIR:-$root/../shared/tools/ogpoe_ref}
ogpoe=$root/build/diffcheck/sim/stream/ogpoe-stream
arm=""
out=$root/build/diffcheck-results
seeds=24
seeds2d=20
configs=paper,zhyper,hyper,it200,issue11,std,default
families=""
njobs=2
reuse=0
while [ $# -gt 0 ]; do
  case $1 in
    --sarcos) sarcos=$2; shift 2 ;;
    --ref) ref=$2; shift 2 ;;
    --ogpoe) ogpoe=$2; shift 2 ;;
    --arm-data) arm=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --seeds-2d) seeds2d=$2; shift 2 ;;
    --configs) configs=$2; shift 2 ;;
    --families) families=$2; shift 2 ;;
    --jobs) njobs=$2; shift 2 ;;
    --reuse) reuse=1; shift ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    *) echo "diffcheck.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
py=${OGPOE_DIFFCHECK_PYTHON:-/usr/bin/python3}  # the interpreter with Debian's torch
if ! [ -x "$py" ] || ! "$py" -c "import torch, scipy, numpy" 2>/dev/null; then
  echo "diffcheck.sh: skipped: the reference needs Debian's python3-torch, python3-scipy and" \
       "python3-numpy for $py (apt-get install -y python3-torch python3-scipy)"
  exit 0
fi
if ! [ -f "$ref/ogpoe_ref.py" ]; then
  echo "diffcheck.sh: skipped: no reference implementation at $ref (--ref DIR or OGPOE_REF_DIR)"
  exit 0
fi
if ! [ -x "$ogpoe" ]; then
  echo "diffcheck.sh: $ogpoe not built; build it as the header of this script says (or --ogpoe)" >&2
  exit 2
fi
[ -n "$arm" ] || arm=$(dirname "$(dirname "$ogpoe")")/arm/ogpoe-arm-data
sarcos_arg=()
if [ -f "$sarcos/sarcos_real_train.csv.gz" ] && [ -f "$sarcos/sarcos_real_test.csv.gz" ]; then
  sarcos_arg=(--sarcos "$sarcos")
else
  echo "diffcheck.sh: no real-SARCOS files in $sarcos: the SARCOS streams are left out. Pass" \
       "--sarcos DIR or set OGPOE_SARCOS_REAL_DIR to the folder holding" \
       "sarcos_real_train.csv.gz and sarcos_real_test.csv.gz (docs/results/sarcos.md says where" \
       "they come from)" >&2
fi
arm_arg=()
if [ -x "$arm" ]; then arm_arg=(--arm-data "$arm"); else
  echo "diffcheck.sh: no ogpoe-arm-data at $arm: the arm stream is left out" >&2; fi

export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
start=$(date +%s)
mkdir -p "$out"
"$py" "$root/scripts/diffcheck_streams.py" "$out/data" --seeds "$seeds" --seeds-2d "$seeds2d" \
  "${sarcos_arg[@]}" "${arm_arg[@]}"
fam=()
[ -n "$families" ] && fam=(--families "$families")
"$py" "$root/scripts/diffcheck_table.py" jobs "$out/data" "$out/res" "$ogpoe" "$ref" \
  --configs "$configs" "${fam[@]}" > "$out/jobs.tsv"
[ $reuse = 1 ] || find "$out/res" -name '*.json' -delete
# Runs still to do: the listed jobs without a result (with --reuse, most may be done).
todo=$(cut -f2 "$out/jobs.tsv" | while read -r r; do [ -s "$r" ] || echo "$r"; done | wc -l)
echo "diffcheck.sh: $todo of $(wc -l < "$out/jobs.tsv") runs to do, $njobs at a time (the" \
     "reference is slow: seconds per 1-D stream, minutes per SARCOS stream)" >&2
run_job() {
  local tool=$1 res=$2 cmd=$3
  [ -s "$res" ] && return 0
  bash -c "$cmd" > "$res.tmp" 2> "${res%.json}.log" && mv "$res.tmp" "$res" ||
    echo "diffcheck.sh: failed ($tool): $cmd (log ${res%.json}.log)" >&2
}
export -f run_job
tr '\t' '\037' < "$out/jobs.tsv" |
  xargs -d '\n' -P "$njobs" -I{} bash -c 'IFS=$'"'"'\037'"'"' read -r t r c <<< "$1"; run_job "$t" "$r" "$c"' _ {}
"$py" "$root/scripts/diffcheck_table.py" table "$out/data" "$out/res" --configs "$configs" | tee "$out/table.md"
echo "diffcheck.sh: $(( $(date +%s) - start )) s; table in $out/table.md" >&2
