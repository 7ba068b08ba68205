#!/usr/bin/env bash
# HIL test over vcan in a qemu guest running Debian's PREEMPT_RT kernel (see docs/hal.md):
# fetch the packages, build the initramfs with the CAN modules and the static test binaries,
# boot under qemu-system-x86_64 (TCG), and take the verdict from the serial-console markers.
#   scripts/hil/run.sh --scratch <dir> --steps <steps.sh> <static binaries...>
# Exit: 0 pass, 1 fail, 77 skipped (qemu or a package unavailable; the reason is printed).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
S=""
STEPS=""
bins=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scratch) S="$2"; shift 2 ;;
    --steps) STEPS="$2"; shift 2 ;;
    *) bins+=("$1"); shift ;;
  esac
done
[ -n "$S" ] && [ -n "$STEPS" ] && [ ${#bins[@]} -gt 0 ] || { echo "usage: run.sh --scratch D --steps F bins..."; exit 2; }
QEMU_TIMEOUT_S="${OGPOE_HIL_QEMU_TIMEOUT_S:-150}"
GUEST_TIMEOUT_S="${OGPOE_HIL_GUEST_TIMEOUT_S:-120}"
mkdir -p "$S"
S="$(cd "$S" && pwd)"

if ! command -v qemu-system-x86_64 >/dev/null; then
  echo "hil: SKIP: qemu-system-x86_64 not installed (Debian package qemu-system-x86, scripts/deps/hal.txt)"
  exit 77
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "hil: SKIP: building the initramfs needs root (mknod /dev/console)"
  exit 77
fi
t0=$(date +%s.%N)
bash "$here/fetch.sh" "$S"
rc=$?
[ $rc -eq 0 ] || exit $rc
bash "$here/mkinitramfs.sh" "$S" "$STEPS" "${bins[@]}" || { echo "hil: FAIL: initramfs"; exit 1; }

VMLINUZ=$(ls "$S"/x/rt/boot/vmlinuz-* | head -1)
KARGS=(-kernel "$VMLINUZ")
QBOOT=$(ls /usr/share/qemu/qboot.rom 2>/dev/null || true)
# PVH boot of the uncompressed ELF with qboot: ~3 s instead of ~8 s to the payload.
if [ -n "$QBOOT" ] && { [ -s "$S/vmlinux" ] || bash "$here/extract-vmlinux.sh" "$VMLINUZ" "$S/vmlinux"; }; then
  KARGS=(-bios "$QBOOT" -kernel "$S/vmlinux")
fi
echo "hil: booting $(basename "$VMLINUZ") (${KARGS[*]:0:2}) under qemu, timeout ${QEMU_TIMEOUT_S}s"
# -cpu max: the payload is built for the host's instruction set (OGPOE_TARGET_ARCH=auto may pick
# x86-64-v3); QEMU >= 7.2's TCG emulates AVX2/FMA, its default qemu64 model does not.
timeout "$QEMU_TIMEOUT_S" qemu-system-x86_64 -nographic -no-reboot -m "${OGPOE_HIL_MEMORY:-512M}" -smp "${OGPOE_HIL_SMP:-1}" -nic none \
  -cpu "${HIL_QEMU_CPU:-max}" \
  "${KARGS[@]}" -initrd "$S/initrd.gz" \
  -append "console=ttyS0 panic=-1 quiet testtimeout=$GUEST_TIMEOUT_S" </dev/null > "$S/console.log" 2>&1
qrc=$?
tr -d '\r' < "$S/console.log" | grep -a -v '^\s*$' | sed 's/^/guest| /'
t1=$(date +%s.%N)
marker=$(tr -d '\r' < "$S/console.log" | grep -a -o '@@EXIT rc=[0-9]*' | tail -1)
echo "hil: qemu exit $qrc, $(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.1f", b-a}') s total"
if [ -z "$marker" ]; then
  [ $qrc -eq 124 ] && echo "hil: FAIL: qemu timed out after ${QEMU_TIMEOUT_S}s (no @@EXIT marker)" \
                   || echo "hil: FAIL: no @@EXIT marker (kernel panic or guest crash)"
  exit 1
fi
grc=${marker#@@EXIT rc=}
tests=$(tr -d '\r' < "$S/console.log" | grep -a -c '^@@TEST ')
# No `tr | grep -q` here: grep -q exits at the first match, tr then dies of SIGPIPE, and with
# pipefail the pipeline "fails" -- a passing run reported as not PREEMPT_RT whenever tr had
# not finished writing (the flakiness seen under load).
if ! grep -a -q 'PREEMPT_RT' "$S/console.log"; then
  echo "hil: FAIL: the guest kernel is not PREEMPT_RT"
  exit 1
fi
if [ "$grc" = "0" ] && [ "$tests" -gt 0 ]; then
  echo "hil: PASS ($tests steps)"
  exit 0
fi
echo "hil: FAIL (guest rc=$grc, $tests steps reported)"
exit 1
