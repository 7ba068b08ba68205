#!/usr/bin/env bash
# Downloads (apt-get download, no install) Debian's PREEMPT_RT kernel, busybox-static and
# can-utils into <scratch>/debs and unpacks what the HIL guest needs into <scratch>/x.
# Idempotent: existing downloads/extractions are reused.
# Exit: 0 ok, 77 a package cannot be downloaded (the caller reports the test as skipped).
#   scripts/hil/fetch.sh <scratch>
set -euo pipefail
S="${1:?usage: fetch.sh <scratch dir>}"
mkdir -p "$S/debs" "$S/x"
cd "$S"

# The versioned package changes with every ABI bump: resolve it through the meta-package.
resolve() { apt-cache depends linux-image-rt-amd64 2>/dev/null | awk '/Depends: linux-image-/{print $2; exit}'; }
KPKG=$(resolve)
if [ -z "$KPKG" ] && [ "$(id -u)" -eq 0 ]; then
  # A fresh container has no package lists yet.
  apt-get update -qq -o DPkg::Lock::Timeout=600 >/dev/null 2>&1 && KPKG=$(resolve)
fi
if [ -z "$KPKG" ]; then
  echo "hil: SKIP: apt-cache cannot resolve linux-image-rt-amd64 (no apt lists? run apt-get update)"
  exit 77
fi
echo "$KPKG" > kernel-package.txt
need=()
for p in "$KPKG" busybox-static can-utils; do
  ls debs/${p}_*.deb >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  # apt-get download writes into the current directory; "unsandboxed as root" is harmless.
  if ! (cd debs && apt-get download -qq "${need[@]}" 2>download.err); then
    echo "hil: SKIP: apt-get download ${need[*]} failed:"
    sed 's/^/hil:   /' debs/download.err | head -5
    exit 77
  fi
fi

KDEB=$(ls debs/${KPKG}_*.deb | head -1)
if [ ! -d x/rt/boot ]; then
  rm -rf x/rt.tmp && mkdir -p x/rt.tmp
  # Selective extraction: the kernel image and the CAN modules only (~10 MB instead of 400 MB).
  dpkg-deb --fsys-tarfile "$KDEB" | tar -x -C x/rt.tmp --wildcards \
    './boot/vmlinuz-*' './lib/modules/*/kernel/drivers/net/can/*' \
    './lib/modules/*/kernel/net/can/*' 2>/dev/null || true
  if ! ls x/rt.tmp/boot/vmlinuz-* >/dev/null 2>&1; then
    echo "hil: FAIL: no vmlinuz in $KDEB"
    exit 1
  fi
  mv x/rt.tmp x/rt
fi
[ -d x/bb ] || dpkg -x debs/busybox-static_*.deb x/bb
[ -d x/cu ] || dpkg -x debs/can-utils_*.deb x/cu
echo "hil: kernel $(basename x/rt/boot/vmlinuz-*), busybox $(x/bb/bin/busybox 2>&1 | head -1 | awk '{print $2}')"
