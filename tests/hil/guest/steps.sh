#!/bin/sh
# HIL payload, run by the guest's /init as /tests/steps.sh (busybox sh) with vcan0 up.
# Each step prints "@@TEST <name> rc=<n>"; the exit status is the number of failed steps.
# To add a step (e.g. the runtime loop): pack its binary (OGPOE_HIL_PAYLOAD in
# tests/hil/CMakeLists.txt) and add a `step` line below.
cd /tests || exit 100
fails=0
step() {
  name=$1
  shift
  "$@"
  rc=$?
  echo "@@TEST $name rc=$rc"
  [ "$rc" -eq 0 ] || fails=$((fails + 1))
}

step socketcan_vcan ./ogpoe_hil_socketcan vcan0

# Record the bus with can-utils (an independent recorder), then run master against drives.
candump -L vcan0 > /tmp/bus.log 2> /tmp/candump.err &
CANDUMP=$!
usleep 300000  # candump bound before the drives send their boot-up messages
./ogpoe_hil_drives vcan0 --seconds 90 --fault-node 3 --fault-at-sync 1000 > /tmp/drives.log 2>&1 &
DRIVES=$!
usleep 200000
step cia402_master ./ogpoe_hil_master vcan0 --expect-fault 3:2310
usleep 100000
kill "$DRIVES"
wait "$DRIVES"
cat /tmp/drives.log
usleep 100000
kill "$CANDUMP"
wait "$CANDUMP"
cat /tmp/candump.err
echo "candump: $(wc -l < /tmp/bus.log) frames recorded"
step candump_cia402 ./ogpoe_hil_candump_check /tmp/bus.log --nodes 6 --expect-emcy 3:2310
step ndi_tracker_pty ./ogpoe_hil_tracker
exit "$fails"
