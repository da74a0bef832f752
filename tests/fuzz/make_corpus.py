#!/usr/bin/env python3
"""Writes the seed corpora under tests/fuzz/corpus/ (checked in; rerun only
to change them). Each seed is a small valid input, built from the golden
vectors of the unit tests, so the fuzzer starts past the CRCs and checks.

    python3 tests/fuzz/make_corpus.py
"""
import os
import re
import shutil
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(HERE, "corpus")


def crc16(data):  # CRC-16/CCITT-FALSE, as hal/crc.hpp
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


def frame(t, payload=b""):  # hal/wire/codec.hpp
    body = bytes([t]) + struct.pack("<H", len(payload)) + payload
    return b"\xA5" + body + struct.pack("<H", crc16(body))


def write(name, fname, data):
    d = os.path.join(OUT, name)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, fname), "wb") as f:
        f.write(data)


# --- wire_decoder: [4 chunk sizes] + stream
WAIT = bytes.fromhex("a5520c00 0200000001000000 01000080 52d7".replace(" ", ""))
KICK = bytes.fromhex("a5510000 62a5".replace(" ", ""))
assert frame(0x52, bytes.fromhex("020000000100000001000080")) == WAIT
assert frame(0x51) == KICK
write("wire_decoder", "wait", b"\x00\x00\x00\x00" + WAIT)
write("wire_decoder", "wait_kick_chunked", b"\x01\x03\x07\x02" + WAIT + KICK + WAIT)
write("wire_decoder", "junk_then_frames", b"\x05\x00\x10\x01" + b"\x00\xa5\xff\x12" + KICK
      + frame(0x21, b"\x00hello\n") + b"\xa5\x52\x0c")
# Bit 7 of the fourth byte: the harness fixes the CRCs (these are wrong).
write("wire_decoder", "fix_crcs", b"\x00\x02\x00\x80" + frame(0x21, b"\x00abc")[:-2] + b"\0\0" + KICK)
write("wire_decoder", "oversized_then_ok", b"\x00\x00\x00\x00" + b"\xa5\x90\x01\x04" + WAIT)

# --- wire_link: [chunk][nops][ops] + the simulator's replies
# Every reply starts with (u64 now, u64 horizon); a WAKE then has u32 fired
# and its records (hal/wire/link.cpp).
def reply(t, now, body=b"", horizon=None):
    return frame(t, struct.pack("<QQ", now, now if horizon is None else horizon) + body)

HELLO_ACK = reply(0x81, 0, struct.pack("<HHBI", 1, 2, 4, 0xDEADBEEF) + b"name=sat-1 deploy_wait_s=5")
def wake(now, fired, horizon, records=b""):
    return reply(0xD2, now, struct.pack("<I", fired) + records, horizon)
# The default script (nops = 0): ops 0..8 with arg 0, in order, three rounds.
def round_replies(t0):
    r = b""
    r += reply(0xC9, t0 + 1, b"\x00\x42")                     # 0 store_read 1 byte
    r += reply(0xC8, t0 + 2, b"\x00" + struct.pack("<III", 65536, 256, 4096))  # 1 geometry
    r += reply(0xC0, t0 + 3, b"\x00" + struct.pack("<I", 3700))  # 2 adc
    r += reply(0xB2, t0 + 4, b"\x01")                         # 3 gpio_read
    r += reply(0xB3, t0 + 5, b"\x00")                         # 4 gpio_wait_level
    r += wake(t0 + 6, 1 << 4, t0 + 6, b"\x01\x00\x03\x00abc")  # 5 wait: uart rx "abc"
    r += reply(0x90, t0 + 7, b"\x00\x00")                     # 6 spi 1 byte
    r += reply(0x92, t0 + 8, b"\x00")                         # 7 i2c 0 bytes
    r += reply(0xCA, t0 + 9, b"\x00")                         # 8 program 0 bytes
    return r
# Geometry is asked once (cached), so later rounds have no store_geometry.
def later_round(t0):
    r = round_replies(t0)
    geo = reply(0xC8, t0 + 2, b"\x00" + struct.pack("<III", 65536, 256, 4096))
    return r.replace(geo, b"")
write("wire_link", "default_script", b"\x00\x00" + HELLO_ACK + round_replies(100)
      + later_round(200) + later_round(300))
write("wire_link", "default_script_fix_crcs", b"\x00\x80" + HELLO_ACK[:-2] + b"\0\0"
      + round_replies(100))
write("wire_link", "default_script_chunk3", b"\x03\x00" + HELLO_ACK + round_replies(100))
# Custom script: wait (op 5, arg 3 -> 5 + 27 = 32), adc (2), storage read arg 1 (9) = 38 bytes.
write("wire_link", "wait_adc_read", b"\x00\x03" + bytes([32, 2, 9]) + HELLO_ACK
      + wake(50, 0, 10_000_000) + reply(0xC0, 60, b"\x00" + struct.pack("<I", 1234), 10_000_000)
      + reply(0xC9, 70, b"\x00" + bytes(range(38)), 10_000_000))
write("wire_link", "hello_only", b"\x00\x01\x05" + HELLO_ACK)
write("wire_link", "version_mismatch", b"\x00\x00" + reply(0x81, 0, struct.pack("<HHBI", 2, 0, 1, 1)))

# --- beacon_decoder: the golden packets of tests/unit/test_beacon.cpp
src = open(os.path.join(ROOT, "tests", "unit", "test_beacon.cpp")).read()
for name in ("Radiation", "Range", "Crosslink", "Gps", "Unknown"):
    start = src.index("const char* k%sHex =" % name)
    hexes = ""
    for line in src[start:].splitlines()[1:]:
        code = line.split("//")[0]
        hexes += "".join(re.findall(r'"([0-9a-f ]*)"', code))
        if code.rstrip().endswith(";"):
            break
    pkt = bytes.fromhex(hexes.replace(" ", ""))
    assert len(pkt) == 45, (name, len(pkt))
    chk = 0
    for b in pkt[4:44]:
        chk ^= b
    assert chk == pkt[44], name
    write("beacon_decoder", name.lower(), pkt)
write("beacon_decoder", "radiation_with_ids", open(os.path.join(OUT, "beacon_decoder", "radiation"), "rb").read()
      + b"\x3a\x51")

# --- boot_record: the golden record of tests/unit/test_boot_record.cpp, and two copies
rec = bytes([0x53, 0x57, 0x42, 0x52, 0x01, 0x04, 0x02, 0x85, 0x0D, 0x0C, 0x0B, 0x0A,
             0x04, 0x03, 0x02, 0x01])
rec += struct.pack("<I", zlib.crc32(rec))
assert rec[16:] == bytes([0x80, 0x2B, 0x3F, 0x66])
write("boot_record", "golden", rec)
first = bytes([0x53, 0x57, 0x42, 0x52, 0x01, 0x01, 0x00, 0x01]) + struct.pack("<II", 1, 0)
first += struct.pack("<I", zlib.crc32(first))
write("boot_record", "two_slots", first + b"\xff" * 3 + rec)

# --- config_parse: [name_cap] + text
write("config_parse", "every_key", b"\x10name=sat-2 deploy_wait_s=5 safe_dwell_s=7 heartbeat_period_s=3 "
      b"health_period_ms=250 battery_sample_s=4 watchdog_timeout_ms=2000 inject_selftest_fault=1")
write("config_parse", "rejections", b"\x04colour=blue  deploy_wait_s=4294967296 name=toolong =5 x")
write("config_parse", "no_name_buf", b"\x00name=a deploy_wait_s=0000000012")

# --- scenario: the test scenarios
for f in sorted(os.listdir(os.path.join(ROOT, "tests", "sim"))):
    if f.endswith(".json"):
        d = os.path.join(OUT, "scenario")
        os.makedirs(d, exist_ok=True)
        shutil.copyfile(os.path.join(ROOT, "tests", "sim", f), os.path.join(d, f))
# One with everything a node may have (devices included).
with open(os.path.join(OUT, "scenario", "all_fields.json"), "w") as f:
    f.write('{"name":"all","seed":7,"duration_s":60.5,"launch":"thread","description":"x",'
            '"nodes":[{"name":"a","kind":"host","battery_v":7.4,"devices":["sx1276"],'
            '"config":{"deploy_wait_s":5,"inject_selftest_fault":true,"note":"n"}},'
            '{"name":"b","kind":"qemu","elf":"x.elf"}],'
            '"faults":[{"at_s":9,"node":"b","kind":"reset"},{"at_s":1,"node":"a","kind":"power_cut","off_s":2}]}\n')

# --- crosslink_frame: control byte + frame, written from docs/formats/crosslink.md
# with hmac/struct (the goldens' recipe): frames for 0x3B, the target's receiver.
import hashlib
import hmac

XKEY = hmac.new(b"swarmsat-test-key-not-for-flight", b"swarmsat crosslink v1", hashlib.sha256).digest()


def xl(typ, src, dst, seq, payload, flags=0):
    body = struct.pack(">BBBBBQ", 1, typ, flags, src, dst, seq) + payload
    return body + hmac.new(XKEY, body, hashlib.sha256).digest()[:16]


def u48(v):
    return struct.pack(">HI", v >> 32, v & 0xFFFFFFFF)


STATE = (u48(1400000000000) + struct.pack(">3i3iHh8HB", 384964158, -596575606, -378777, -89893794,
                                          -58478379, 741558129, 1650, 5000, *range(100, 108), 0))
state = xl(1, 0x3A, 0xFF, (7 << 32) | 42, STATE)
write("crosslink_frame", "state_share", b"\x00" + state)
write("crosslink_frame", "state_share_preloaded", b"\x08" + state)  # a replay-window neighbour
write("crosslink_frame", "state_share_resign_me", b"\x01" + state[:63] + b"\x04" + state[64:])
sched = bytes([0x3A, 0x3C]) + struct.pack(">I", 12) + u48(1400000060000) + struct.pack(">HBB", 250, 4, 2)
write("crosslink_frame", "ranging_schedule", b"\x00" + xl(2, 0x3A, 0xFF, (7 << 32) | 43, sched + b"\x3b\x3c", 1))
# One peer more than the count says: bits 0 and 2 fix the count and re-sign.
write("crosslink_frame", "ranging_schedule_fix_count", b"\x05" + xl(2, 0x3A, 0xFF, 1, sched + b"\x3b\x3c\x3d"))
relay = bytes([0x3A, 1, 1]) + struct.pack(">Q", (7 << 32) | 17)
write("crosslink_frame", "relay", b"\x00" + xl(3, 0x3C, 0x3B, (3 << 32) | 1000, relay + bytes(range(45))))
write("crosslink_frame", "relay_255", b"\x00" + xl(3, 0x3C, 0x3B, (3 << 32) | 1001, relay + bytes(215)))
write("crosslink_frame", "ack", b"\x00" + xl(4, 0x3A, 0x3B, (7 << 32) | 44,
                                             bytes([5]) + struct.pack(">QI", (9 << 32) | 5, 0xFFF7)))
write("crosslink_frame", "ack_to_other_resign_me", b"\x03" + xl(4, 0x3A, 0x3C, 1,
                                                                bytes([1]) + struct.pack(">QI", 7, 0)))
bulk = struct.pack(">IBII", 0x00010002, 2, 426, 1000) + bytes(200)
write("crosslink_frame", "bulk", b"\x00" + xl(5, 0x3C, 0x3B, (3 << 32) | 1002, bulk, 1))
cal = bytes([0x3B, 10, 2]) + u48(1400000120000) + struct.pack(">iiHHhH", 1234, -43210, 50, 120, -16000, 240)
write("crosslink_frame", "range_calibration", b"\x00" + xl(6, 0x3C, 0xFF, (3 << 32) | 1003, cal))
# Replay-table programs (bit 4): peer byte (top bit: next epoch), signed 16-bit move.
write("crosslink_frame", "table_in_order", bytes([0x10, 1, 0, 1, 1, 0, 1, 1, 0, 1, 2, 0, 5, 2, 0, 1]))
write("crosslink_frame", "table_out_of_order", bytes([0x10, 1, 0, 10, 1, 0xFF, 0xFB, 1, 0xFF, 0xFB,
                                                      1, 0xFF, 0xC0, 1, 0, 0]))
write("crosslink_frame", "table_new_epoch", bytes([0x10, 3, 0, 9, 0x83, 0, 0, 3, 0xFF, 0xFF, 3, 0, 1]))
write("crosslink_frame", "table_full", bytes([0x10] + [b for p in range(18) for b in (p, 0, 1)]))
