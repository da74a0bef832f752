#!/usr/bin/env python3
"""Writes gps_capture.bin, the small receiver capture of tests/ground's
gps-replay test: '#' comment lines, then raw bytes as a SkyTraq S1216 UART
delivers them. Checked in; rerun only to change it (CI has no python).

Contents, in order (what the driver must make of each):
  1. NMEA epoch 12:35:19 2024-03-23 (GGA GSA GSV RMC)       -> one NMEA fix
  2. noise bytes                                             -> garbage
  3. binary 0xA8, 3D fix at 520 km, week 2300 TOW 345678.00 -> one binary fix
  4. ACK for 0x09                                            -> reply, no record
  5. NMEA GGA with a bad checksum                            -> nmea_checksum
  6. binary 0xA8 cut after 25 bytes, then NMEA epoch 12:35:20
     with the receiver's position lost (RMC V, GGA 0)        -> time-only record
  7. binary 0xA8 with |ECEF| = 1000 km, checksum valid       -> bin_range
  8. binary 0xA8, TOW 345679.00                              -> one binary fix
"""
import math, struct

def nmea(body):
    cs = 0
    for c in body.encode():
        cs ^= c
    return ("$%s*%02X\r\n" % (body, cs)).encode()

def frame(payload):
    cs = 0
    for b in payload:
        cs ^= b
    return b"\xa0\xa1" + struct.pack(">H", len(payload)) + payload + bytes([cs]) + b"\r\n"

def nav(tow_cs, lat=37.4275, lon=-122.1697, h=520000.0, ecef=None):
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    la, lo = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    if ecef is None:
        ecef = [round((n + h) * math.cos(la) * math.cos(lo) * 100),
                round((n + h) * math.cos(la) * math.sin(lo) * 100),
                round((n * (1 - e2) + h) * math.sin(la) * 100)]
    p = struct.pack(">BBBHI", 0xA8, 2, 9, 2300, tow_cs)
    p += struct.pack(">iiii", round(lat * 1e7), round(lon * 1e7), round(h * 100), round((h + 32) * 100))
    p += struct.pack(">HHHHH", 180, 150, 90, 120, 80)
    p += struct.pack(">iii", *ecef) + struct.pack(">iii", -251234, 123456, 712345)
    return frame(p)

out = b"# swarmsat gps-replay test capture (tests/ground/data/make_gps_capture.py)\n"
out += b"# S1216 at 9600 baud, NMEA and binary interleaved\n"
out += nmea("GPGGA,123519.000,4807.0380,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000")
out += nmea("GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1")
out += nmea("GPGSV,2,1,08,01,40,083,46,02,17,308,41,12,07,344,39,14,22,228,45")
out += nmea("GPRMC,123519.000,A,4807.0380,N,01131.0000,E,022.4,084.4,230324,003.1,W,A")
out += b"\x00\xff\x13\x37garbage\r\n"
out += nav(34567800)
out += frame(b"\x83\x09")
bad = bytearray(nmea("GPGGA,123520.000,4807.0380,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000"))
bad[-4] = ord("0") if bad[-4] != ord("0") else ord("1")
out += bytes(bad)
out += nav(34567850)[:25]
out += nmea("GPGGA,123520.000,,,,,0,03,,,M,,M,,")
out += nmea("GPGSA,A,1,,,,,,,,,,,,,,,")
out += nmea("GPRMC,123520.000,V,,,,,,,230324,,,N")
out += nav(34567860, ecef=[100000000, 0, 0])
out += nav(34567900)
open("gps_capture.bin", "wb").write(out)
