#!/usr/bin/python3
"""Writes the seed inputs of the fuzz corpus (tests/fuzz/corpus/<target>/seed_*).

Seeds are valid protocol traffic, so libFuzzer starts from deep parser states. Crash inputs
found later are added next to them (crash-*, kept forever as regression cases).
Run: /usr/bin/python3 tests/fuzz/make_seeds.py
"""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def crc16(data: bytes, crc: int = 0) -> int:
    """CRC-16 of the NDI API (poly 0xA001 reflected, init 0)."""
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
    return crc


def ascii_reply(text: str) -> bytes:
    b = text.encode()
    return b + b"%04X\r" % crc16(b)


def bx(handles, system_status=0) -> bytes:
    body = bytes([len(handles)])
    for h, status, xf, port, frame in handles:
        body += bytes([h, status])
        if status == 1:
            body += struct.pack("<8f", *xf)
        if status != 4:
            body += struct.pack("<II", port, frame)
    body += struct.pack("<H", system_status)
    head = b"\xc4\xa5" + struct.pack("<H", len(body))
    return head + struct.pack("<H", crc16(head)) + body + struct.pack("<H", crc16(body))


def rec(can_id, data=b"", flags=0, length=None) -> bytes:
    n = len(data) if length is None else length
    return struct.pack("<IBB", can_id, flags, n) + data.ljust(8, b"\0")


def write(target, name, blob):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(blob)


valid = (0x0A, 1, (1, 0, 0, 0, 10.0, -5.0, -300.0, 0.3), 0x31, 42)
missing = (0x0B, 2, None, 0x71, 42)
disabled = (0x0C, 4, None, 0, 0)
write("ndi_parser", "seed_bx_one_tool", b"\x07" + bx([valid]))
write("ndi_parser", "seed_bx_three_tools", b"\x01" + bx([valid, missing, disabled], 2))
write("ndi_parser", "seed_bringup_replies",
      b"\x3f" + ascii_reply("OKAY") + ascii_reply("010A001") + ascii_reply("OKAY") +
      ascii_reply("010A011") + ascii_reply("OKAY") + ascii_reply("OKAY") + bx([valid]))
write("ndi_parser", "seed_error_reply", b"\x05" + ascii_reply("ERROR0C"))
write("ndi_parser", "seed_garbage_then_bx", b"\x02\xc4\xa5\x10\x00\x99junk\r" + bx([valid]))

nodes = range(1, 7)
boot = b"".join(rec(0x700 + n, b"\x00") for n in nodes)
acks = b"".join(rec(0x580 + n, bytes([0x60, 0x17, 0x10, 0]) + b"\0" * 4) for n in nodes)
hb_op = b"".join(rec(0x700 + n, b"\x05") for n in nodes)
tpdo = b"".join(rec(0x180 + n, struct.pack("<Hi", 0x0250, 1000 * n)) for n in nodes)
write("canopen", "seed_bringup", boot + acks + hb_op + tpdo)
write("canopen", "seed_master_traffic",
      rec(0x000, b"\x01\x00") + rec(0x080) + rec(0x203, struct.pack("<Hi", 0x000F, -5)) +
      rec(0x603, bytes([0x2F, 0x60, 0x60, 0, 8, 0, 0, 0])) +
      rec(0x603, bytes([0x40, 0x41, 0x60, 0, 0, 0, 0, 0])))
write("canopen", "seed_faults",
      rec(0x083, struct.pack("<HB5s", 0x2310, 1, b"")) +
      rec(0x183, struct.pack("<Hi", 0x0218, 7)) +
      rec(0x583, bytes([0x80, 0x60, 0x60, 0]) + struct.pack("<I", 0x06090030)) +
      rec(0x20000040, b"\0" * 8, flags=0x80) + rec(0x181, b"\1\2\3", length=12))


def checkpoint(payload: bytes, fmt: int = 1, seq: int = 7) -> bytes:
    """A checkpoint file (runtime/include/ogpoe/runtime/checkpoint.hpp): 40-byte header."""
    head = b"OGPCKPT1" + struct.pack("<IIQQI", fmt, 0, seq, len(payload), zlib.crc32(payload))
    return head + struct.pack("<I", zlib.crc32(head)) + payload


# Checkpoint loader: an empty and a junk payload in valid files, a bad format, and (not a file,
# first byte odd: the target wraps the rest in a valid header) raw payload bytes.
write("checkpoint", "seed_empty_payload", checkpoint(b""))
write("checkpoint", "seed_junk_payload", checkpoint(bytes(range(64))))
write("checkpoint", "seed_other_format", checkpoint(b"abc", fmt=2))
write("checkpoint", "seed_wrapped_zeros", b"\x01" + b"\x00" * 256)
# Configuration files: the demo's keys and every kind of value, then broken lines.
write("config", "seed_every_kind",
      b"period_us = 1000\nrealtime = best-effort\nrt_priority = 80\nrt_cpu = 1\n"
      b"trainer_priority = 0\ntrainer_cpu = -1\nmax_consecutive_overruns = 50\n"
      b"n_init = 50\nn_new = 10\njoints = 6\n"
      b"joint_kinds = translation, translation, translation, rotation, rotation, rotation\n"
      b"home = 0, 0, 0, 0, 0, 0\nmin_position = -1, -1, -1, -3, -3, -3\n"
      b"max_position = 1, 1, 1, 3, 3, 3\nsaturation = clamp\ncheckpoint_dir = /tmp/x\n"
      b"# comment\n\ninit_rotation_amplitude_deg = 5.0\n")
write("config", "seed_errors", b"period_us 1000\nfoo = 1\nn_new = 5\nn_new = 6\nhome = 1,2\n")
# ogpoe-robot's configuration: the example file, the HIL's, and broken rig keys.
for name, path in (("seed_example", "runtime/robot/robot.conf"),
                   ("seed_hil", "tests/hil/guest/robot-hil.conf")):
    with open(os.path.join(ROOT, path), "rb") as f:
        write("robot_config", name, f.read())
write("robot_config", "seed_errors",
      b"tracker_baud = 7\ncan_node_ids = 1, 1, 2, 3, 4, 5\nlambda = x\nlambda = 2\n"
      b"trajectory = file\npdo_timeout_ms = 3\njoints = 5\nn_new = 2\n")
# Telemetry: first byte odd puts a valid file header in front of the rest (record bytes).
write("telemetry", "seed_header_and_zero_records", b"\x01" + b"\x00" * 600)
write("telemetry", "seed_not_a_telemetry_file", b"\x00OGPTLM\x00\x01\x02")
# ogpoe-stream CSV: a table, CRLF and blanks, and the refusals (ragged, text, NaN).
write("stream_csv", "seed_table", b"0.5,1.25,-3\n1e-3, 2 ,4.5\n\n-0.0,7,8\r\n")
write("stream_csv", "seed_refusals", b"1,2,3\n4,5\nx,y,z\nnan,1,2\n1e999,0,0\n")


def err_rec(can_id: int, data: bytes, length: int = 8) -> bytes:
    """One 13-byte record of the can_error target: can_id LE, len, 8 data bytes."""
    return struct.pack("<IB", can_id, length) + data.ljust(8, b"\0")[:8]


ERR = 0x20000000
# Error frames: warning -> passive -> bus-off -> restarted, then counters and a non-error id.
write("can_error", "seed_escalation",
      err_rec(ERR | 0x004, bytes([0, 0x08])) + err_rec(ERR | 0x004, bytes([0, 0x20])) +
      err_rec(ERR | 0x040, b"") + err_rec(ERR | 0x100, b"") + err_rec(ERR | 0x204, bytes([0, 0x40, 0, 0, 0, 0, 5, 3])))
write("can_error", "seed_protocol_and_junk",
      err_rec(ERR | 0x008, bytes([0, 0, 0x02, 0x08])) + err_rec(0x123, b"\1\2") +
      err_rec(ERR | 0x3FF, b"\xff" * 8, length=15))
