#!/usr/bin/env bash
# The robot HIL test (ctest hil_qemu_robot): ogpoe-robot, the very binary `cmake --install`
# installs, in the PREEMPT_RT qemu guest against the simulated drives and tracker processes
# (tests/hil/guest/robot_steps.sh: the free-space run and the fault runs, each asserted in the
# guest), then the free-space run's errors against the in-process lock-step run of the same
# trajectory with the same seeds (ogpoe-ctr-experiments --points N --passes 1): within 10 %.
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

echo "hil-robot: in-process lock-step reference (${POINTS} points, 1 pass)"
"$REF" --only free --points "$POINTS" --passes 1 --no-tick-predictions > "$S/reference.log" 2>&1
ref_rc=$?
grep -E "all  (learned|hybrid) vs measured" "$S/reference.log"
ref() { sed -n "s/.*all  $1 vs measured *\([0-9.]*\) +-.*/\1/p" "$S/reference.log" | head -1; }
hil() { grep -a '@@RESULT' "$S/hil.log" | sed -n "s/.*mean error $1 \([0-9.]*\) mm.*/\1/p" | head -1; }
fail=0
[ "$ref_rc" -eq 0 ] || { echo "hil-robot: FAIL: the reference run failed (rc $ref_rc)"; fail=1; }
for m in learned hybrid; do
  r=$(ref $m) h=$(hil $m)
  if [ -z "$r" ] || [ -z "$h" ]; then
    echo "hil-robot: FAIL: $m: no error (reference '$r', HIL '$h')"
    fail=1
    continue
  fi
  verdict=$(awk -v r="$r" -v h="$h" 'BEGIN { d = (h - r) / r; printf "%+.1f%% %s", 100 * d, (d <= 0.10 && d >= -0.10) ? "ok" : "FAIL" }')
  echo "hil-robot: $m mean error vs measured: HIL $h mm, lock-step $r mm: $verdict"
  case "$verdict" in *FAIL) fail=1 ;; esac
done
[ "$rc" -eq 0 ] || { echo "hil-robot: FAIL: guest steps failed (run.sh rc $rc)"; fail=1; }
[ "$fail" -eq 0 ] && echo "hil-robot: PASS" || echo "hil-robot: FAIL"
exit "$fail"
