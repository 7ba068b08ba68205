#!/usr/bin/env bash
# `cmake --install --component robot` into a scratch prefix: the binary (static), the operator
# tools, the systemd unit naming the installed binary and configuration, the example; the
# installed binary accepts the installed example.   install_check.sh <build dir> <scratch dir>
set -euo pipefail
build=$1
prefix=$2/prefix
rm -rf "$prefix"
mkdir -p "$2"
cmake --install "$build" --component robot --prefix "$prefix" > "$2/install.log"
fail=0
for f in bin/ogpoe-robot bin/ogpoe_opview bin/ogpoe_telemetry_decode \
         lib/systemd/system/ogpoe-robot.service etc/ogpoe/robot.conf.example \
         share/doc/ogpoe/examples/robot.conf share/doc/ogpoe/deploy.md; do
  [ -e "$prefix/$f" ] || { echo "FAIL: $f not installed"; fail=1; }
done
if ldd "$prefix/bin/ogpoe-robot" > /dev/null 2>&1; then
  echo "FAIL: ogpoe-robot is dynamically linked"
  fail=1
fi
unit=$prefix/lib/systemd/system/ogpoe-robot.service
for key in '^ExecStartPre=.*/bin/ogpoe-robot --config .*/etc/ogpoe/robot.conf --check-config$' \
           '^ExecStart=.*/bin/ogpoe-robot --config .*/etc/ogpoe/robot.conf$' '^KillSignal=SIGTERM$' \
           '^LimitRTPRIO=99$' '^LimitMEMLOCK=infinity$' '^WantedBy=multi-user.target$'; do
  grep -q "$key" "$unit" || { echo "FAIL: unit lacks $key"; fail=1; }
done
"$prefix/bin/ogpoe-robot" --config "$prefix/etc/ogpoe/robot.conf.example" --check-config ||
  { echo "FAIL: the installed example does not pass --check-config"; fail=1; }
if command -v systemd-analyze > /dev/null; then
  # verify needs the binary at the unit's path; only the syntax is checked here.
  systemd-analyze verify "$unit" 2>&1 | grep -v "Command .* is not executable\|No such file" || true
fi
[ $fail -eq 0 ] && echo "install check: ok ($(du -h "$prefix/bin/ogpoe-robot" | cut -f1) static ogpoe-robot)"
exit $fail
