#!/usr/bin/env bash
# Builds the HIL guest initramfs: a base archive (busybox-static, the CAN modules, /init) and a
# payload archive (/tests: the steps script, the test binaries, candump with its libraries),
# concatenated (the kernel unpacks concatenated cpio archives in order).
#   scripts/hil/mkinitramfs.sh <scratch> <steps.sh> <binary>...   -> <scratch>/initrd.gz
# Needs root for mknod /dev/console (CI runs as root).
set -euo pipefail
S="$(cd "${1:?scratch}" && pwd)"
STEPS="${2:?steps.sh}"
shift 2
BB="$S/x/bb/bin/busybox"
[ -x "$BB" ] || { echo "hil: busybox-static not extracted (run fetch.sh)"; exit 1; }
KVER=$(basename "$(ls -d "$S"/x/rt/lib/modules/*)")

# --- base: busybox + modules + /init ------------------------------------------------------
R="$S/root.base"
rm -rf "$R" && mkdir -p "$R"/{bin,dev,proc,sys,tmp,lib/modules,tests,usr/bin}
cp "$BB" "$R/bin/busybox"
for a in $("$BB" --list); do [ "$a" = busybox ] || ln -sf busybox "$R/bin/$a"; done
mknod -m 600 "$R/dev/console" c 5 1
mknod -m 666 "$R/dev/null" c 1 3
# Dependency order (6.1: vcan depends on can-dev; can-raw on can). No modules.dep in the .deb.
MODS="can-dev can can-raw vcan"
for m in $MODS; do
  f=$(find "$S/x/rt/lib/modules/$KVER" -name "$m.ko*" | head -1)
  [ -n "$f" ] || { echo "hil: module $m missing in $KVER"; exit 1; }
  case "$f" in
    *.xz) xz -dc "$f" > "$R/lib/modules/$m.ko" ;;
    *) cp "$f" "$R/lib/modules/$m.ko" ;;
  esac
done
cat > "$R/init" <<INIT
#!/bin/busybox sh
export PATH=/bin:/usr/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mkdir -p /dev/pts /dev/shm
mount -t devpts devpts /dev/pts
mount -t tmpfs tmpfs /dev/shm
mount -t tmpfs tmpfs /tmp
echo "@@BOOTED uptime=\$(cut -d' ' -f1 /proc/uptime)"
echo "@@KERNEL \$(uname -r) \$(uname -v)"
echo "@@RT realtime=\$(cat /sys/kernel/realtime 2>/dev/null || echo 0)"
for m in $MODS; do insmod /lib/modules/\$m.ko || echo "@@MODULE \$m failed"; done
ip link add dev vcan0 type vcan && ip link set up vcan0 && ip -o link show vcan0
tt=\$(sed -n 's/.*testtimeout=\([0-9]*\).*/\1/p' /proc/cmdline)
if [ -n "\$tt" ]; then timeout -s KILL "\$tt" sh /tests/steps.sh; rc=\$?; else sh /tests/steps.sh; rc=\$?; fi
echo "@@EXIT rc=\$rc uptime=\$(cut -d' ' -f1 /proc/uptime)"
poweroff -f
INIT
chmod +x "$R/init"
(cd "$R" && find . | "$BB" cpio -o -H newc 2>/dev/null | gzip -1) > "$S/base.cpio.gz"

# --- payload: /tests ------------------------------------------------------------------------
P="$S/root.tests"
rm -rf "$P" && mkdir -p "$P/tests" "$P/usr/bin"
cp "$STEPS" "$P/tests/steps.sh"
for b in "$@"; do
  if ldd "$b" >/dev/null 2>&1; then echo "hil: $b is dynamically linked"; exit 1; fi
  cp "$b" "$P/tests/"
done
# candump is dynamic: copy it with the libraries ldd lists, at their absolute paths.
cp "$S/x/cu/usr/bin/candump" "$P/usr/bin/"
for lib in $(ldd "$S/x/cu/usr/bin/candump" | grep -o '/[^ ]*'); do
  mkdir -p "$P$(dirname "$lib")"
  cp -L "$lib" "$P$lib"
done
(cd "$P" && find . | "$BB" cpio -o -H newc 2>/dev/null | gzip -1) > "$S/tests.cpio.gz"
cat "$S/base.cpio.gz" "$S/tests.cpio.gz" > "$S/initrd.gz"
echo "hil: initrd $(du -h "$S/initrd.gz" | cut -f1) (kernel $KVER, modules: $MODS, payload: $# binaries + candump)"
