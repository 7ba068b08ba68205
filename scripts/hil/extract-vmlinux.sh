#!/usr/bin/env bash
# Extracts the uncompressed ELF kernel from an xz-compressed bzImage, for PVH direct boot
# (qemu -kernel vmlinux: skips the ~3 s xz decompressor under TCG).
#   scripts/hil/extract-vmlinux.sh <vmlinuz> <out>
set -euo pipefail
IN="${1:?vmlinuz}"
OUT="${2:?out}"
off=$(grep -abo $'\xfd7zXZ\x00' "$IN" | head -1 | cut -d: -f1)
[ -n "$off" ] || { echo "hil: no xz stream in $IN"; exit 1; }
# xz complains about the trailing bzImage data after the stream: ignore, check the ELF magic.
tail -c +$((off + 1)) "$IN" | xz -dc > "$OUT" 2>/dev/null || true
[ "$(head -c 4 "$OUT" | od -An -tx1 | tr -d ' ')" = "7f454c46" ] || { echo "hil: not an ELF"; exit 1; }
