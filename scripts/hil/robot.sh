#!/usr/bin/env bash
# The robot HIL test (ctest hil_qemu_robot): ogpoe-robot, the very binary `cmake --install`
# installs, in the PREEMPT_RT qemu guest against the simulated drives and tracker processes
# (tests/hil/guest/robot_steps.sh: the free-space run and the fault runs, each asserted in the
# guest), then the free-space run's errors against the in-process lock-step run of the same
# trajectory over 16 tracker-noise seeds (ogpoe-ctr-experiments --points N --passes 1
# --tracker-seed S): within the seeds' median +- 4 sd.
#   scripts/hil/robot.sh --scratch DIR --reference ogpoe-ctr-experiments --steps robot_steps.sh
#                        <static binaries and files for the guest...>
# Exit: 0 pass, 1 fail, 77 skipped (run.sh's reasons).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
S="" REF="" STEPS=""
POINTS=96  # = POINTS in tests/hil/guest/robot_steps.sh
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scratch) S="$2"; shift 2 ;;
    --reference) REF="$2"; shift 2 ;;
    --steps) STEPS="$2"; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
[ -n "$S" ] && [ -x "$REF" ] && [ -n "$STEPS" ] || { echo "usage: robot.sh --scratch D --reference BIN --steps F files..."; exit 2; }
mkdir -p "$S"

# The guest: 2 vCPUs (the RT loop's CPU and the rest), more memory for the locked models.
guest() {
  OGPOE_HIL_SMP=2 OGPOE_HIL_MEMORY=1G \
  OGPOE_HIL_QEMU_TIMEOUT_S="${OGPOE_HIL_QEMU_TIMEOUT_S:-900}" \
  OGPOE_HIL_GUEST_TIMEOUT_S="${OGPOE_HIL_GUEST_TIMEOUT_S:-840}" \
    bash "$here/run.sh" --scratch "$S" --steps "$STEPS" "${args[@]}" | tee "$S/hil.log"
  return "${PIPESTATUS[0]}"
}
guest
rc=$?
[ "$rc" -eq 77 ] && exit 77
# Under TCG the guest's 1 kHz loop needs the host's cores. When the host itself runs slow (seen
# 2026-12-21: the same binaries passed in 135-148 s of guest time and failed in 326 s and 538 s,
# each time with the drives' heartbeat timing out), the failure says nothing about the code. Such
# a run -- failed, heartbeat timeouts, guest uptime over 1.5x the usual 150 s -- is run once more,
# and said so; the second run's verdict is final.
uptime_s=$(sed -n 's/.*@@EXIT rc=[0-9]* uptime=\([0-9]*\).*/\1/p' "$S/hil.log" | tail -1)
if [ "$rc" -ne 0 ] && grep -q "heartbeat timeout" "$S/hil.log" && [ "${uptime_s:-0}" -gt 225 ]; then
  echo "hil-robot: the guest ran starved (uptime ${uptime_s} s, drive heartbeat timeouts): once more"
  mv "$S/hil.log" "$S/hil-starved.log"
  guest
  rc=$?
fi

# The reference is a distribution, not one run: the guest's run draws the tracker's noise at other
# frames than the lock-step run does, which is a different noise seed. Over 64 seeds (measured
# 2026-12-24) the lock-step mean errors spread 0.71-0.85 mm learned and 0.51-0.61 mm hybrid, sd
# 3.5 % of the median; the default seed sits at 0.83 / 0.58, so a fixed 10 % band around it failed
# a good guest run at 0.513 mm hybrid (CI, stop 26). The band is the seeds' median +- 4 sd (sd at
# least 2 % of the median: the reference prints two decimals); a broken learner is off by far more
# (the analytical model's error is 4.1 mm).
SEEDS=16
echo "hil-robot: in-process lock-step reference (${POINTS} points, 1 pass, tracker-noise seeds 1-${SEEDS})"
ref_rc=0
: > "$S/reference.tsv"
for seed in $(seq 1 "$SEEDS"); do
  "$REF" --only free --points "$POINTS" --passes 1 --no-tick-predictions --tracker-seed "$seed" \
    > "$S/reference-$seed.log" 2>&1 || { ref_rc=$?; echo "hil-robot: reference seed $seed: rc $ref_rc"; }
  for m in learned hybrid; do
    v=$(sed -n "s/.*all  $m vs measured *\([0-9.]*\) +-.*/\1/p" "$S/reference-$seed.log" | head -1)
    [ -n "$v" ] && printf '%s\t%s\n' "$m" "$v" >> "$S/reference.tsv"
  done
done
hil() { grep -a '@@RESULT' "$S/hil.log" | sed -n "s/.*mean error $1 \([0-9.]*\) mm.*/\1/p" | head -1; }
fail=0
[ "$ref_rc" -eq 0 ] || { echo "hil-robot: FAIL: a reference run failed (rc $ref_rc)"; fail=1; }
for m in learned hybrid; do
  h=$(hil $m)
  n=$(awk -v m="$m" '$1 == m' "$S/reference.tsv" | wc -l)
  if [ -z "$h" ] || [ "$n" -ne "$SEEDS" ]; then
    echo "hil-robot: FAIL: $m: no error (HIL '$h', $n of $SEEDS reference runs)"
    fail=1
    continue
  fi
  verdict=$(awk -v m="$m" -v h="$h" '$1 == m { x[n++] = $2; s += $2; ss += $2 * $2 }
    END {
      for (i = 1; i < n; i++) for (j = i; j > 0 && x[j - 1] > x[j]; j--) { t = x[j]; x[j] = x[j - 1]; x[j - 1] = t }
      med = (n % 2) ? x[int(n / 2)] : (x[n / 2 - 1] + x[n / 2]) / 2
      mean = s / n; sd = sqrt((ss - n * mean * mean) / (n - 1)); if (sd < 0.02 * med) sd = 0.02 * med
      lo = med - 4 * sd; hi = med + 4 * sd
      printf "lock-step %.3f-%.3f, median %.3f, sd %.3f: band %.3f-%.3f, HIL at %+.1f sd %s", x[0], x[n - 1], med, sd, lo, hi, (h - med) / sd, (h >= lo && h <= hi) ? "ok" : "FAIL"
    }' "$S/reference.tsv")
  echo "hil-robot: $m mean error vs measured: HIL $h mm; $verdict"
  case "$verdict" in *FAIL) fail=1 ;; esac
done
[ "$rc" -eq 0 ] || { echo "hil-robot: FAIL: guest steps failed (run.sh rc $rc)"; fail=1; }
[ "$fail" -eq 0 ] && echo "hil-robot: PASS" || echo "hil-robot: FAIL"
exit "$fail"
