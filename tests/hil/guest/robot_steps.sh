#!/bin/sh
# HIL payload of the robot test (tests/hil/CMakeLists.txt, hil_qemu_robot): the installed
# ogpoe-robot binary against six simulated CiA 402 drives (a process on vcan0) and the simulated
# NDI tracker of the CTR's true robot (a process serving a pty), in the PREEMPT_RT guest.
# Each step prints "@@TEST <name> rc=<n>"; the exit status is the number of failed steps.
# The free-space run prints "@@RESULT ..." for the host's comparison with the lock-step run.
cd /tests || exit 100
fails=0
check() {  # check <name> <condition...>: one asserted fact (leaves the caller's $rc alone)
  local name=$1 r=0
  shift
  "$@" || r=1
  echo "@@TEST $name rc=$r"
  [ "$r" -eq 0 ] || fails=$((fails + 1))
}
has() { grep -q "$2" "$1"; }
CONF=/tests/robot-hil.conf
# The free-space run's length; scripts/hil/robot.sh runs the lock-step reference with the same.
# 96 points: the mean error's spread over tracker-noise seeds is about +-7 % (docs/deploy.md).
POINTS=96
start_devices() {  # start_devices [drive options]: fresh drives at the CTR home + tracker
  ./ogpoe_hil_drives vcan0 --seconds 600 --ctr-home "$@" > /tmp/drives.log 2>&1 &
  DRIVES=$!
  ./ogpoe_hil_ctr_tracker vcan0 --link /tmp/ndi-tty --frames /tmp/frames.csv > /tmp/tracker.log 2>&1 &
  TRACKER=$!
  usleep 300000
}
stop_devices() {
  kill "$DRIVES" "$TRACKER" 2>/dev/null
  wait "$DRIVES" "$TRACKER" 2>/dev/null
}
robot() {  # robot <log> [options]: ogpoe-robot in the background, pid in $ROBOT
  log=$1
  shift
  ./ogpoe-robot --config $CONF "$@" > "$log" 2>&1 &
  ROBOT=$!
}
status() { ./ogpoe_opview --socket /tmp/operator.sock status 2>/dev/null; }
wait_for() {  # wait_for <seconds> <command...>: poll every 0.2 s
  n=$(( $1 * 5 ))
  shift
  while [ "$n" -gt 0 ]; do
    "$@" && return 0
    usleep 200000
    n=$((n - 1))
  done
  return 1
}
learning() { status | grep -q "^state: learning"; }
batches_over() { b=$(status | sed -n 's/^batches: \([0-9]*\).*/\1/p'); [ -n "$b" ] && [ "$b" -gt "$1" ]; }
ckpts() { ls /tmp/ckpt 2>/dev/null | grep -c '\.bin$'; }
last_ckpt() { ls /tmp/ckpt 2>/dev/null | grep '\.bin$' | sort | tail -1; }

check config_ok ./ogpoe-robot --config $CONF --check-config

# 1. Free space: the first $POINTS workspace points, once, from scratch.
rm -rf /tmp/ckpt
sed "s/^trajectory = workspace/trajectory = workspace\ntrajectory_points = $POINTS/" $CONF > /tmp/free.conf
start_devices
./ogpoe-robot --config /tmp/free.conf > /tmp/free.log 2>&1
rc=$?
cat /tmp/free.log
check free_space_exit_0 [ "$rc" -eq 0 ]
check free_space_end_of_run has /tmp/free.log "^reason: end of run"
check free_space_all_points has /tmp/free.log "^points measured $POINTS of $POINTS"
check free_space_results [ "$(wc -l < /tmp/results.csv)" -eq $((POINTS + 1)) ]
check free_space_final_checkpoint [ "$(ckpts)" -ge 1 ]
echo "@@RESULT points=$POINTS $(grep '^mean error' /tmp/free.log | tr '\n' ' ')"
stop_devices
# The tracker's latency as the robot sees it: each measured point's frame timestamp (the
# client's edge time) minus the time the tracker process measured that frame (same clock).
awk -F, 'NR == FNR { t[$1] = $2; next } FNR > 1 && ($20 in t) { printf "%.3f\n", ($21 - t[$20]) / 1e6 }' \
  /tmp/frames.csv /tmp/results.csv | sort -n > /tmp/latency.txt
n=$(wc -l < /tmp/latency.txt)
echo "@@LATENCY tracker frames=$n min_ms=$(head -1 /tmp/latency.txt) median_ms=$(sed -n "$(( (n + 1) / 2 ))p" /tmp/latency.txt) max_ms=$(tail -1 /tmp/latency.txt)"
check tracker_latency_measured [ "$n" -eq "$POINTS" ]
# Frames are measured at 40 Hz whatever the polls; the client back-dates each reply by its wire
# time at the configured baud, which a pty does not have (so a little below 0 is possible).
check tracker_latency_plausible awk '$1 < -20 || $1 > 100 { bad = 1 } END { exit bad }' /tmp/latency.txt
cat /tmp/tracker.log

# 2. SIGTERM mid-run: orderly stop (reason signal) and a final checkpoint newer than the last.
# The bus is recorded by can-utils' candump (an independent recorder) for the independent decoder.
candump -L vcan0 > /tmp/robot-bus.log 2> /tmp/candump.err &
CANDUMP=$!
usleep 300000
start_devices
before=$(last_ckpt)
robot /tmp/term.log
wait_for 60 learning
wait_for 60 batches_over 3
kill -TERM "$ROBOT"
wait "$ROBOT"
rc=$?
cat /tmp/term.log
check sigterm_resumed has /tmp/term.log "resumed from a checkpoint"
check sigterm_exit_0 [ "$rc" -eq 0 ]
check sigterm_reason_signal has /tmp/term.log "^reason: SIGINT/SIGTERM"
check sigterm_final_checkpoint [ "$(last_ckpt)" \> "$before" ]
kill "$CANDUMP"
wait "$CANDUMP" 2>/dev/null
echo "candump: $(wc -l < /tmp/robot-bus.log) frames recorded"
check candump_robot ./ogpoe_hil_candump_check /tmp/robot-bus.log --nodes 6

# 3. SIGKILL mid-run: the restart resumes from the last checkpoint on disk.
robot /tmp/kill.log
wait_for 60 learning
wait_for 60 batches_over 3
usleep 2500000  # one periodic checkpoint (checkpoint_period_s = 2)
kill -KILL "$ROBOT"
wait "$ROBOT" 2>/dev/null
killed_at=$(last_ckpt)
echo "after SIGKILL: newest checkpoint $killed_at"
robot /tmp/restart.log
wait_for 60 learning
check sigkill_restart_resumes has /tmp/restart.log "resumed from a checkpoint"
status | grep -E "^(state|checkpoints|batches)"
kill -TERM "$ROBOT"
wait "$ROBOT"
check sigkill_restart_orderly [ $? -eq 0 ]
stop_devices

# 4. A drive's EMCY mid-motion: safe hold, fault state, the cause in ogpoe_opview.
start_devices --fault-node 3 --fault-at-sync 8000
robot /tmp/emcy.log
wait_for 90 sh -c "./ogpoe_opview --socket /tmp/operator.sock status 2>/dev/null | grep -q '^state: fault'"
status > /tmp/emcy.status
cat /tmp/emcy.status
wait "$ROBOT"
rc=$?
cat /tmp/emcy.log
check emcy_fault_state has /tmp/emcy.status "^state: fault"
check emcy_cause_in_opview has /tmp/emcy.status "io_fault: drives: drive fault, joint 2 (tube3_translation_m), EMCY 0x2310"
check emcy_exit_1 [ "$rc" -eq 1 ]
stop_devices

# 5. The tracker process killed (pty closed): stale detection and hold (tracker_loss = hold),
# then a new tracker process behind the same path: the robot re-opens it and learns again.
start_devices
robot /tmp/trk.log
wait_for 60 learning
batches_over_at_loss=$(status | sed -n 's/^batches: \([0-9]*\).*/\1/p')
kill -KILL "$TRACKER"
wait "$TRACKER" 2>/dev/null
wait_for 30 sh -c "./ogpoe_opview --socket /tmp/operator.sock status 2>/dev/null | grep -q '^state: tracker-hold'"
status > /tmp/trk.status
cat /tmp/trk.status
usleep 1500000
./ogpoe_hil_ctr_tracker vcan0 --link /tmp/ndi-tty > /tmp/tracker2.log 2>&1 &
TRACKER=$!
wait_for 90 learning
status > /tmp/trk2.status
cat /tmp/trk2.status
wait_for 60 batches_over $((batches_over_at_loss + 2))
recovered_batches=$?
kill -TERM "$ROBOT"
wait "$ROBOT"
rc=$?
cat /tmp/trk.log
check tracker_lost_holds has /tmp/trk.status "^state: tracker-hold"
check tracker_lost_reason has /tmp/trk.status "^last_transition: tracker lost (holding)"
check tracker_reopened has /tmp/trk.log "tracker lost: re-opened /tmp/ndi-tty"
check tracker_recovered_learning has /tmp/trk2.status "^state: learning"
check tracker_recovered_trains [ "$recovered_batches" -eq 0 ]
check tracker_recovered_orderly_stop [ "$rc" -eq 0 ]
stop_devices

# 6./7. CAN error-passive and bus-off reported by the controller: hold and fault.
for kind in passive busoff; do
  start_devices
  robot /tmp/can-$kind.log
  wait_for 60 learning
  ./ogpoe_hil_can_error vcan0 $kind
  wait_for 30 sh -c "./ogpoe_opview --socket /tmp/operator.sock status 2>/dev/null | grep -q '^state: fault'"
  status > /tmp/can-$kind.status
  cat /tmp/can-$kind.status
  wait "$ROBOT"
  rc=$?
  cat /tmp/can-$kind.log
  [ $kind = passive ] && want="bus error-passive" || want="bus-off"
  check can_${kind}_fault has /tmp/can-$kind.status "^state: fault"
  check can_${kind}_cause has /tmp/can-$kind.status "io_fault: drives: $want"
  check can_${kind}_exit_1 [ "$rc" -eq 1 ]
  stop_devices
done
exit "$fails"
