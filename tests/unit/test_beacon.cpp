// firmware/comms/beacon: the V-R3x 45-byte beacon (docs/formats/beacon.md).
//
// Golden vectors are literal packets built by hand from the layout in
// ../shared/reference/vr3x-beacon.md, with the decoded values worked out in
// the comments (packet byte numbers; the reference's body offsets are these
// minus 4). The check byte of each was computed as the XOR of bytes 4..43.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "firmware/comms/beacon.hpp"
#include "firmware/tasks/beacon_task.hpp"
#include "support/hex.hpp"

namespace {

using namespace swarmsat::comms;
using swarmsat::Status;

using swarmsat::test::unhex;
std::string hex(const uint8_t* p, size_t n) { return swarmsat::test::hex(p, n, " "); }

// Tolerances for comparing scaled fields; zero means exact.
struct Tol {
  double solar = 0, gyro = 0, battery = 0, rssi = 0, dosimeter = 0, temp = 0, sband = 0, ecef = 0;
};
constexpr double kEps = 1e-9;
Tol golden_tol() { return {kEps, kEps, kEps, kEps, kEps, kEps, kEps, kEps}; }
// Half a step of each scaling, plus a little for the double arithmetic.
Tol half_step_tol() {
  return {1.0 + kEps,     0.1171875 + kEps,     0.5 + kEps,  0.5 + kEps,
          0.75e-7 + 1e-12, 3.003e-5 + 1e-12, 0.25 + kEps, 0.1220703125 + kEps};
}

void expect_beacon(const Beacon& a, const Beacon& e, const Tol& t) {
  EXPECT_EQ(a.destination, e.destination);
  EXPECT_EQ(a.satellite_id, e.satellite_id);
  EXPECT_EQ(a.packet_id, e.packet_id);
  EXPECT_EQ(a.header_flags, e.header_flags);
  EXPECT_EQ(a.boot_count, e.boot_count);
  EXPECT_EQ(a.time_ms, e.time_ms);
  EXPECT_EQ(a.vbus_resets, e.vbus_resets);
  EXPECT_EQ(a.state_errors, e.state_errors);
  EXPECT_EQ(a.time_rollovers, e.time_rollovers);
  EXPECT_EQ(a.timeouts, e.timeouts);
  EXPECT_EQ(a.gs_messages_received, e.gs_messages_received);
  EXPECT_NEAR(a.solar_current_ma, e.solar_current_ma, t.solar);
  EXPECT_EQ(a.err_discovery, e.err_discovery);
  EXPECT_EQ(a.err_crosslink, e.err_crosslink);
  EXPECT_EQ(a.err_idle, e.err_idle);
  EXPECT_EQ(a.err_beacon, e.err_beacon);
  EXPECT_EQ(a.err_radiation, e.err_radiation);
  EXPECT_EQ(a.err_downlink, e.err_downlink);
  EXPECT_EQ(a.ranging_errors, e.ranging_errors);
  EXPECT_EQ(a.flags2_reserved, e.flags2_reserved);
  EXPECT_EQ(a.gps_fix, e.gps_fix);
  EXPECT_EQ(a.phase, e.phase);
  EXPECT_EQ(a.low_battery_timeout, e.low_battery_timeout);
  EXPECT_EQ(a.mesh_leader, e.mesh_leader);
  EXPECT_EQ(a.gps_on, e.gps_on);
  EXPECT_EQ(a.solar_charging, e.solar_charging);
  EXPECT_EQ(a.low_battery, e.low_battery);
  EXPECT_NEAR(a.gyro_x_dps, e.gyro_x_dps, t.gyro);
  EXPECT_NEAR(a.gyro_y_dps, e.gyro_y_dps, t.gyro);
  EXPECT_NEAR(a.gyro_z_dps, e.gyro_z_dps, t.gyro);
  EXPECT_NEAR(a.battery_percent, e.battery_percent, t.battery);
  EXPECT_EQ(a.radiation_file, e.radiation_file);
  EXPECT_EQ(a.range_file, e.range_file);
  EXPECT_EQ(a.gps_file, e.gps_file);
  EXPECT_NEAR(a.last_gs_rssi_dbm, e.last_gs_rssi_dbm, t.rssi);
  EXPECT_EQ(a.downlink_count, e.downlink_count);
  EXPECT_EQ(a.crc_errors, e.crc_errors);
  const Summary& s = a.summary;
  const Summary& x = e.summary;
  EXPECT_EQ(s.selector, x.selector);
  ASSERT_EQ(s.kind, x.kind);
  switch (x.kind) {
    case SummaryKind::radiation:
      EXPECT_NEAR(s.radiation.dosimeter1_v, x.radiation.dosimeter1_v, t.dosimeter);
      EXPECT_NEAR(s.radiation.temperature_c, x.radiation.temperature_c, t.temp);
      EXPECT_NEAR(s.radiation.dosimeter2_v, x.radiation.dosimeter2_v, t.dosimeter);
      break;
    case SummaryKind::range:
      EXPECT_EQ(s.range.good_exchanges, x.range.good_exchanges);
      EXPECT_EQ(s.range.bad_exchanges, x.range.bad_exchanges);
      EXPECT_EQ(s.range.last_range_raw, x.range.last_range_raw);
      EXPECT_EQ(s.range.freq_error_raw, x.range.freq_error_raw);
      break;
    case SummaryKind::crosslink:
      EXPECT_EQ(s.crosslink.good_uhf, x.crosslink.good_uhf);
      EXPECT_EQ(s.crosslink.good_sband, x.crosslink.good_sband);
      EXPECT_EQ(s.crosslink.last_time_ms, x.crosslink.last_time_ms);
      EXPECT_NEAR(s.crosslink.uhf_rssi_dbm, x.crosslink.uhf_rssi_dbm, t.rssi);
      EXPECT_NEAR(s.crosslink.sband_rssi_dbm, x.crosslink.sband_rssi_dbm, t.sband);
      break;
    case SummaryKind::gps:
      EXPECT_EQ(s.gps.time_of_week_s, x.gps.time_of_week_s);
      EXPECT_NEAR(s.gps.ecef_x_km, x.gps.ecef_x_km, t.ecef);
      EXPECT_NEAR(s.gps.ecef_y_km, x.gps.ecef_y_km, t.ecef);
      EXPECT_NEAR(s.gps.ecef_z_km, x.gps.ecef_z_km, t.ecef);
      break;
    case SummaryKind::health:
      EXPECT_EQ(s.health.overruns, x.health.overruns);
      EXPECT_EQ(s.health.cpu_permille, x.health.cpu_permille);
      EXPECT_EQ(s.health.worst_run_us, x.health.worst_run_us);
      EXPECT_EQ(s.health.reset_cause, x.health.reset_cause);
      EXPECT_EQ(s.health.mode, x.health.mode);
      break;
    case SummaryKind::nav:
      EXPECT_EQ(s.nav.status, x.nav.status);
      EXPECT_EQ(s.nav.fixes, x.nav.fixes);
      EXPECT_EQ(s.nav.pos_sigma_dm, x.nav.pos_sigma_dm);
      EXPECT_EQ(s.nav.vel_sigma_mm_s, x.nav.vel_sigma_mm_s);
      EXPECT_EQ(s.nav.age_s, x.nav.age_s);
      EXPECT_EQ(s.nav.rejected, x.nav.rejected);
      break;
    case SummaryKind::commands:
      EXPECT_EQ(s.commands.malformed, x.commands.malformed);
      EXPECT_EQ(s.commands.wrong_satellite, x.commands.wrong_satellite);
      EXPECT_EQ(s.commands.bad_tag, x.commands.bad_tag);
      EXPECT_EQ(s.commands.replay, x.commands.replay);
      EXPECT_EQ(s.commands.unknown_command, x.commands.unknown_command);
      EXPECT_EQ(s.commands.bad_length, x.commands.bad_length);
      EXPECT_EQ(s.commands.out_of_bounds, x.commands.out_of_bounds);
      EXPECT_EQ(s.commands.storage_error, x.commands.storage_error);
      EXPECT_EQ(s.commands.accepted, x.commands.accepted);
      break;
    case SummaryKind::raw:
      EXPECT_EQ(hex(s.raw, 9), hex(x.raw, 9));
      break;
  }
}

// ---------------------------------------------------------------------------
// Golden vectors.

// Radiation summary ('R').
const char* kRadiationHex =
    "ff 3a 07 00"              // 0 dest broadcast, 1 sat 0x3A, 2 packet id 7, 3 flags 0
    "05 00 00 12 d6 87"        // 4 boot 5; 5..9 time 0x12D687 = 1234567 ms
    "01 02 00 03 04"           // 10 vbus 1, 11 state 2, 12 rollovers 0, 13 timeouts 3, 14 gs 4
    "19"                       // 15 solar 0x19 = 25 x 2 mA = 50 mA
    "12 30 0f"                 // 16 disc 1 | xl 2, 17 idle 3 | beacon 0, 18 rad 0 | down 15
    "51"                       // 19 0101 000 1: ranging errors 5, reserved 0, GPS fix
    "26"                       // 20 001 0 0 1 1 0: cruise, gps_on, solar_charging
    "80 90 70"                 // 21..23 gyro (128-128)*0.234375 = 0, (144-128)*.. = 3.75, (112-128)*.. = -3.75
    "57"                       // 24 battery 87 %
    "00 2a 01 00 ff ff"        // 25 rad file 42, 27 range file 256, 29 GPS file 65535
    "52"                       // 31 selector 'R'
    "0f 42 40"                 // 32..34 dosimeter 1 raw 1000000: 2.5 - 1e6 * 1.49012e-7 = 2.350988 V
    "0d bb a0"                 // 35..37 temp raw 900000: t_mV = 900000 * 1.49012e-4 = 134.1108;
                               //   -(129 - 134.1108) * 0.403 + 25 = 5.1108 * 0.403 + 25 = 27.0596524 C
    "1e 84 80"                 // 38..40 dosimeter 2 raw 2000000: 2.5 - 0.298024 = 2.201976 V
    "2d 0a 01"                 // 41 RSSI 45 - 137 = -92 dBm, 42 downlinks 10, 43 CRC errors 1
    "68";                      // 44 XOR of bytes 4..43

Beacon radiation_expected() {
  Beacon b;
  b.destination = 0xFF;
  b.satellite_id = 0x3A;
  b.packet_id = 7;
  b.header_flags = 0;
  b.boot_count = 5;
  b.time_ms = 1234567;
  b.vbus_resets = 1;
  b.state_errors = 2;
  b.time_rollovers = 0;
  b.timeouts = 3;
  b.gs_messages_received = 4;
  b.solar_current_ma = 50;
  b.err_discovery = 1;
  b.err_crosslink = 2;
  b.err_idle = 3;
  b.err_beacon = 0;
  b.err_radiation = 0;
  b.err_downlink = 15;
  b.ranging_errors = 5;
  b.gps_fix = true;
  b.phase = MissionPhase::cruise;
  b.gps_on = true;
  b.solar_charging = true;
  b.gyro_x_dps = 0.0;
  b.gyro_y_dps = 3.75;
  b.gyro_z_dps = -3.75;
  b.battery_percent = 87;
  b.radiation_file = 42;
  b.range_file = 256;
  b.gps_file = 65535;
  b.summary = Summary::of(RadiationSummary{2.350988, 27.0596524, 2.201976});
  b.last_gs_rssi_dbm = -92;
  b.downlink_count = 10;
  b.crc_errors = 1;
  return b;
}

// Range summary with cera (0x3C), from petrie (0x3B); extreme values.
const char* kRangeHex =
    "ff 3b 08 00"              // sat 0x3B, packet id 8
    "ff ff ff ff ff ff"        // 4 boot 255; 5..9 time 2^40 - 1 = 1099511627775 ms
    "00 00 00 00 00 00"        // 10..14 counters 0, 15 solar 0 mA
    "00 00 00"                 // 16..18 task nibbles 0
    "f0"                       // 19 ranging errors 15, reserved 0, no fix
    "48"                       // 20 010 0 1 0 0 0: late, mesh leader
    "00 ff 81"                 // 21..23 gyro (0-128)*0.234375 = -30, (255-128)*.. = 29.765625, (129-128)*.. = 0.234375
    "64"                       // 24 battery 100 %
    "00 00 00 00 00 00"        // 25..30 file numbers 0
    "3c"                       // 31 selector 0x3C: ranging with cera
    "01 f4 07"                 // 32..33 good 0x01F4 = 500, 34 bad 7
    "01 23 45"                 // 35..37 last raw range 0x012345 = 74565
    "ff ff fe"                 // 38..40 frequency-error estimate 0xFFFFFE = 16777214
    "00 00 00"                 // 41 RSSI 0 - 137 = -137 dBm, 42 downlinks 0, 43 CRC errors 0
    "f5";                      // 44 XOR

Beacon range_expected() {
  Beacon b;
  b.satellite_id = 0x3B;
  b.packet_id = 8;
  b.boot_count = 255;
  b.time_ms = 1099511627775ull;
  b.solar_current_ma = 0;
  b.ranging_errors = 15;
  b.phase = MissionPhase::late;
  b.mesh_leader = true;
  b.gyro_x_dps = -30.0;
  b.gyro_y_dps = 29.765625;
  b.gyro_z_dps = 0.234375;
  b.battery_percent = 100;
  b.summary = Summary::ranging_with(0x3C, RangeSummary{500, 7, 74565, 16777214});
  b.last_gs_rssi_dbm = -137;
  return b;
}

// Crosslink summary with littlefoot (0xFA -> 0x3A), from cera (0x3C).
const char* kCrosslinkHex =
    "ff 3c 09 00"              // sat 0x3C, packet id 9
    "0a 00 00 98 96 80"        // 4 boot 10; 5..9 time 0x989680 = 10000000 ms
    "10 20 30 40 50"           // 10 vbus 16, 11 state 32, 12 rollovers 48, 13 timeouts 64, 14 gs 80
    "fa"                       // 15 solar 250 x 2 = 500 mA
    "21 43 65"                 // 16 disc 2 | xl 1, 17 idle 4 | beacon 3, 18 rad 6 | down 5
    "07"                       // 19 0000 011 1: ranging errors 0, reserved 0b011 = 3, GPS fix
    "71"                       // 20 011 1 0 0 0 1: experimental, low-battery timeout, low battery
    "7f 7f 7f"                 // 21..23 gyro (127-128)*0.234375 = -0.234375 each
    "32"                       // 24 battery 50 %
    "12 34 56 78 9a bc"        // 25 rad file 0x1234 = 4660, 27 range 0x5678 = 22136, 29 GPS 0x9ABC = 39612
    "fa"                       // 31 selector 0xFA: crosslink with (0xFA & 0x0F) | 0x30 = 0x3A
    "0c 22"                    // 32 good UHF 12, 33 good S-band 34
    "00 00 01 e2 40"           // 34..38 last crosslink 0x01E240 = 123456 ms
    "37 b4"                    // 39 UHF RSSI 55 - 137 = -82 dBm, 40 S-band RSSI -180 / 2 = -90 dBm
    "7f fe ff"                 // 41 RSSI 127 - 137 = -10 dBm, 42 downlinks 254, 43 CRC errors 255
    "f6";                      // 44 XOR

Beacon crosslink_expected() {
  Beacon b;
  b.satellite_id = 0x3C;
  b.packet_id = 9;
  b.boot_count = 10;
  b.time_ms = 10000000;
  b.vbus_resets = 16;
  b.state_errors = 32;
  b.time_rollovers = 48;
  b.timeouts = 64;
  b.gs_messages_received = 80;
  b.solar_current_ma = 500;
  b.err_discovery = 2;
  b.err_crosslink = 1;
  b.err_idle = 4;
  b.err_beacon = 3;
  b.err_radiation = 6;
  b.err_downlink = 5;
  b.ranging_errors = 0;
  b.flags2_reserved = 3;
  b.gps_fix = true;
  b.phase = MissionPhase::experimental;
  b.low_battery_timeout = true;
  b.low_battery = true;
  b.gyro_x_dps = b.gyro_y_dps = b.gyro_z_dps = -0.234375;
  b.battery_percent = 50;
  b.radiation_file = 4660;
  b.range_file = 22136;
  b.gps_file = 39612;
  b.summary = Summary::crosslink_with(0x3A, CrosslinkSummary{12, 34, 123456, -82, -90});
  b.last_gs_rssi_dbm = -10;
  b.downlink_count = 254;
  b.crc_errors = 255;
  return b;
}

// GPS summary (0xA8).
const char* kGpsHex =
    "ff 3a fe 80"              // sat 0x3A, packet id 254, header flags 0x80
    "00 00 00 00 00 01"        // 4 boot 0; 5..9 time 1 ms
    "00 00 00 00 00 00"        // 10..14 counters 0, 15 solar 0
    "00 00 00"                 // 16..18 nibbles 0
    "01"                       // 19 GPS fix
    "c4"                       // 20 110 0 0 1 0 0: shutdown, gps_on
    "a0 60 20"                 // 21..23 gyro (160-128)*0.234375 = 7.5, (96-128)*.. = -7.5, (32-128)*.. = -22.5
    "0a"                       // 24 battery 10 %
    "00 01 00 02 00 03"        // 25 rad file 1, 27 range file 2, 29 GPS file 3
    "a8"                       // 31 selector GPS
    "04 9d 40"                 // 32..34 time of week 0x049D40 = 302400 s
    "80 00"                    // 35..36 x (32768 - 32768) * 8000 / 32768 = 0 km
    "c0 00"                    // 37..38 y (49152 - 32768) * 8000 / 32768 = 16384 * 0.244140625 = 4000 km
    "4c cd"                    // 39..40 z (19661 - 32768) * 0.244140625 = -13107 * 0.244140625 = -3199.951171875 km
    "5a 01 02"                 // 41 RSSI 90 - 137 = -47 dBm, 42 downlinks 1, 43 CRC errors 2
    "c7";                      // 44 XOR

Beacon gps_expected() {
  Beacon b;
  b.satellite_id = 0x3A;
  b.packet_id = 254;
  b.header_flags = 0x80;
  b.time_ms = 1;
  b.gps_fix = true;
  b.phase = MissionPhase::shutdown;
  b.gps_on = true;
  b.gyro_x_dps = 7.5;
  b.gyro_y_dps = -7.5;
  b.gyro_z_dps = -22.5;
  b.battery_percent = 10;
  b.radiation_file = 1;
  b.range_file = 2;
  b.gps_file = 3;
  b.summary = Summary::of(GpsSummary{302400, 0.0, 4000.0, -3199.951171875});
  b.last_gs_rssi_dbm = -47;
  b.downlink_count = 1;
  b.crc_errors = 2;
  return b;
}

// An unknown selector ('Z', 0x5A): the summary stays raw, the rest decodes.
const char* kUnknownHex =
    "ff 3b 00 00"              // sat 0x3B, packet id 0
    "2a 00 00 00 03 e8"        // 4 boot 42; 5..9 time 0x3E8 = 1000 ms
    "00 00 00 00 00 00 00 00 00"  // 10..18 zero
    "0e"                       // 19 0000 111 0: reserved bits 0b111 = 7
    "a0"                       // 20 101 00000: phase 5 (unnamed), no flags
    "80 80 80 00"              // 21..23 gyro 0, 0, 0; 24 battery 0 %
    "00 00 00 00 00 00"        // 25..30 file numbers 0
    "5a"                       // 31 selector 0x5A: not known
    "01 02 03 04 05 06 07 08 09"  // 32..40 kept raw
    "80 00 00"                 // 41 RSSI 128 - 137 = -9 dBm
    "34";                      // 44 XOR

Beacon unknown_expected() {
  Beacon b;
  b.satellite_id = 0x3B;
  b.boot_count = 42;
  b.time_ms = 1000;
  b.flags2_reserved = 7;
  b.phase = static_cast<MissionPhase>(5);
  const uint8_t raw[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  b.summary = Summary::unknown(0x5A, raw);
  b.last_gs_rssi_dbm = -9;
  return b;
}

// Our health summary ('H', 0x48).
const char* kHealthHex =
    "ff 3a 08 00"              // sat 0x3A, packet id 8 (even: 'H')
    "03 00 00 00 ea 60"        // 4 boot 3; 5..9 time 0xEA60 = 60000 ms
    "00 00 00 00 00 00 00 00 00"  // 10..18 zero
    "00"                       // 19
    "20"                       // 20 001 00000: phase cruise
    "80 80 80 32"              // 21..23 gyro 0, 0, 0; 24 battery 50 %
    "00 00 00 00 00 00"        // 25..30 file numbers 0
    "48"                       // 31 selector 'H'
    "01 02"                    // 32..33 overruns 0x0102 = 258
    "00 15"                    // 34..35 cpu 21 permille
    "00 13 88"                 // 36..38 worst run 5000 us
    "01"                       // 39 reset cause 1: power_on
    "01"                       // 40 mode 1: nominal
    "00 00 00"                 // 41 RSSI -137 dBm; 42, 43 zero
    "de";                      // 44 XOR

Beacon health_expected() {
  Beacon b;
  b.packet_id = 8;
  b.boot_count = 3;
  b.time_ms = 60000;
  b.phase = MissionPhase::cruise;
  b.battery_percent = 50;
  b.summary = Summary::of(HealthSummary{258, 21, 5000, 1, 1});
  return b;
}

// Our ground-command summary ('C', 0x43), and the two body fields that go
// with it: state_errors (byte 11) = all rejections, gs_messages_received
// (byte 14) = packets heard in windows.
const char* kCommandsHex =
    "ff 3b 09 00"              // sat 0x3B, packet id 9 (odd: 'C')
    "03 00 00 01 5f 90"        // 4 boot 3; 5..9 time 0x15F90 = 90000 ms
    "00 09 00 00 0c"           // 11 state_errors 9 (1+2+3+1+2); 14 heard 12
    "00 00 00 00 00"           // 15..19
    "20"                       // 20 phase cruise
    "80 80 80 32"              // 21..24
    "00 00 00 00 00 00"        // 25..30
    "43"                       // 31 selector 'C'
    "01 02 03 00 01 02 00 00"  // 32..39 rejected: malformed 1, wrong satellite 2, bad tag 3,
                               //   replay 0, unknown command 1, bad length 2, out of bounds 0,
                               //   storage error 0
    "05"                       // 40 accepted 5
    "4d 00 00"                 // 41 RSSI 77 - 137 = -60 dBm
    "52";                      // 44 XOR

// Our navigation summary ('N', 0x4E): tracking, 4321 fixes, 2.5 m and
// 0.120 m/s sigma, a fix this second, 3 measurements gated out.
const char* kNavHex =
    "ff 3a 08 00"              // sat 0x3A, packet id 8
    "03 00 00 00 ea 60"        // 4 boot 3; 5..9 time 60000 ms
    "00 00 00 00 00 00 00 00 00"  // 10..18 zero
    "00"                       // 19
    "20"                       // 20 phase cruise
    "80 80 80 32"              // 21..23 gyro 0; 24 battery 50 %
    "00 00 00 00 00 00"        // 25..30 file numbers 0
    "4e"                       // 31 selector 'N'
    "02"                       // 32 status 2: tracking
    "10 e1"                    // 33..34 fixes 4321
    "00 19"                    // 35..36 position sigma 25 dm
    "00 78"                    // 37..38 velocity sigma 120 mm/s
    "00"                       // 39 age 0 s
    "03"                       // 40 rejected 3
    "00 00 00"                 // 41 RSSI -137 dBm; 42, 43 zero
    "c4";                      // 44 XOR of bytes 4..43

Beacon nav_expected() {
  Beacon b;
  b.packet_id = 8;
  b.boot_count = 3;
  b.time_ms = 60000;
  b.phase = MissionPhase::cruise;
  b.battery_percent = 50;
  b.summary = Summary::of(NavSummary{2, 4321, 25, 120, 0, 3});
  return b;
}

Beacon commands_expected() {
  Beacon b;
  b.satellite_id = 0x3B;
  b.packet_id = 9;
  b.boot_count = 3;
  b.time_ms = 90000;
  b.state_errors = 9;
  b.gs_messages_received = 12;
  b.phase = MissionPhase::cruise;
  b.battery_percent = 50;
  CommandSummary c;
  c.malformed = 1;
  c.wrong_satellite = 2;
  c.bad_tag = 3;
  c.unknown_command = 1;
  c.bad_length = 2;
  c.accepted = 5;
  b.summary = Summary::of(c);
  b.last_gs_rssi_dbm = -60;
  return b;
}

struct Golden {
  const char* name;
  const char* hex;
  Beacon (*expected)();
};
const Golden kGolden[] = {
    {"radiation", kRadiationHex, radiation_expected}, {"range", kRangeHex, range_expected},
    {"crosslink", kCrosslinkHex, crosslink_expected}, {"gps", kGpsHex, gps_expected},
    {"unknown", kUnknownHex, unknown_expected},
    {"health", kHealthHex, health_expected},       {"commands", kCommandsHex, commands_expected},
    {"nav", kNavHex, nav_expected},
};

TEST(BeaconGolden, LiteralsAre45BytesWithAValidCheckByte) {
  for (const auto& g : kGolden) {
    const auto p = unhex(g.hex);
    ASSERT_EQ(p.size(), kBeaconSize) << g.name;
    uint8_t x = 0;
    for (size_t i = 4; i < 44; ++i) x ^= p[i];
    EXPECT_EQ(p[44], x) << g.name;
    EXPECT_EQ(beacon_check_byte(p.data()), x) << g.name;
  }
}

TEST(BeaconGolden, EncodeGivesTheLiteral) {
  for (const auto& g : kGolden) {
    uint8_t out[kBeaconSize];
    ASSERT_EQ(encode_beacon(g.expected(), out), Status::ok) << g.name;
    const auto p = unhex(g.hex);
    EXPECT_EQ(hex(out, kBeaconSize), hex(p.data(), p.size())) << g.name;
  }
}

TEST(BeaconGolden, DecodeGivesTheValues) {
  for (const auto& g : kGolden) {
    SCOPED_TRACE(g.name);
    const auto p = unhex(g.hex);
    auto r = decode_beacon(p.data(), p.size());
    ASSERT_TRUE(r.ok()) << hal::to_string(r.status());
    expect_beacon(r.value(), g.expected(), golden_tol());
    // Summary::raw always holds the received nine bytes.
    EXPECT_EQ(hex(r.value().summary.raw, 9), hex(p.data() + 32, 9));
  }
}

TEST(BeaconGolden, SummaryPeers) {
  const auto range = decode_beacon(unhex(kRangeHex).data(), kBeaconSize);
  ASSERT_TRUE(range.ok());
  EXPECT_EQ(range.value().summary.peer(), 0x3C);
  const auto xl = decode_beacon(unhex(kCrosslinkHex).data(), kBeaconSize);
  ASSERT_TRUE(xl.ok());
  EXPECT_EQ(xl.value().summary.peer(), 0x3A);
  EXPECT_EQ(Summary::crosslink_with(0x3B, {}).selector, 0xFB);
  EXPECT_EQ(Summary::crosslink_with(0x3C, {}).peer(), 0x3C);
  EXPECT_EQ(Summary::of(GpsSummary{}).peer(), 0);
  EXPECT_EQ(summary_kind_for(0x52), SummaryKind::radiation);
  EXPECT_EQ(summary_kind_for(0x39), SummaryKind::raw);
  EXPECT_EQ(summary_kind_for(0x3D), SummaryKind::raw);
  EXPECT_EQ(summary_kind_for(0xF9), SummaryKind::raw);
  EXPECT_EQ(summary_kind_for(0xFD), SummaryKind::raw);
  EXPECT_EQ(summary_kind_for(0xA8), SummaryKind::gps);
  EXPECT_EQ(summary_kind_for('H'), SummaryKind::health);
  EXPECT_EQ(summary_kind_for('C'), SummaryKind::commands);
  EXPECT_EQ(Summary::of(HealthSummary{}).selector, 0x48);
  EXPECT_EQ(Summary::of(CommandSummary{}).selector, 0x43);
}

TEST(BeaconGolden, CommandCountersSaturateAtAByte) {
  Beacon b;
  CommandSummary c;
  c.bad_tag = 1000;
  c.accepted = 256;
  c.replay = 255;
  b.summary = Summary::of(c);
  b.state_errors = 100000;
  uint8_t out[kBeaconSize];
  ASSERT_EQ(encode_beacon(b, out), Status::ok);
  EXPECT_EQ(out[11], 0xFF);
  EXPECT_EQ(out[32 + 2], 0xFF);
  EXPECT_EQ(out[32 + 3], 0xFF);
  EXPECT_EQ(out[32 + 8], 0xFF);
  EXPECT_EQ(out[32 + 0], 0x00);
  HealthSummary h;
  h.overruns = 70000;  // u16: saturates
  h.worst_run_us = 0xFFFFFFFF;
  b.summary = Summary::of(h);
  ASSERT_EQ(encode_beacon(b, out), Status::ok);
  EXPECT_EQ(hex(out + 32, 9), "ff ff 00 00 ff ff ff 00 00");  // worst run: u24
}

// ---------------------------------------------------------------------------
// Rejections.

std::vector<uint8_t> golden_bytes() { return unhex(kRadiationHex); }

TEST(BeaconDecode, RejectsWrongLength) {
  auto p = golden_bytes();
  p.push_back(0);
  EXPECT_EQ(decode_beacon(p.data(), 46).status(), Status::invalid_argument);
  EXPECT_EQ(decode_beacon(p.data(), 44).status(), Status::invalid_argument);
  EXPECT_EQ(decode_beacon(p.data(), 0).status(), Status::invalid_argument);
  EXPECT_EQ(decode_beacon(nullptr, 45).status(), Status::invalid_argument);
  EXPECT_TRUE(decode_beacon(p.data(), 45).ok());
}

TEST(BeaconDecode, RejectsUnknownSatelliteId) {
  auto p = golden_bytes();
  for (int id = 0; id < 256; ++id) {
    p[1] = static_cast<uint8_t>(id);  // the header is not under the XOR
    const bool known = id >= 0x3A && id <= 0x3C;
    EXPECT_EQ(decode_beacon(p.data(), p.size()).status(), known ? Status::ok : Status::no_device)
        << id;
  }
  // A configured list: ours instead of V-R3x's.
  const uint8_t ours[] = {0x51, 0x52};
  p[1] = 0x52;
  auto r = decode_beacon(p.data(), p.size(), ours);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().satellite_id, 0x52);
  p[1] = 0x3A;
  EXPECT_EQ(decode_beacon(p.data(), p.size(), ours).status(), Status::no_device);
  EXPECT_EQ(decode_beacon(p.data(), p.size(), std::span<const uint8_t>{}).status(),
            Status::no_device);
}

TEST(BeaconDecode, RejectsBadCheckByte) {
  const auto good = golden_bytes();
  for (size_t i = 4; i < kBeaconSize; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      auto p = good;
      p[i] ^= static_cast<uint8_t>(1u << bit);
      EXPECT_EQ(decode_beacon(p.data(), p.size()).status(), Status::crc_error) << i << ":" << bit;
    }
  }
  // Bytes 0, 2 and 3 are outside the XOR (as flown): changing them decodes.
  for (size_t i : {0u, 2u, 3u}) {
    auto p = good;
    p[i] ^= 0x5A;
    EXPECT_TRUE(decode_beacon(p.data(), p.size()).ok()) << i;
  }
}

TEST(BeaconDecode, LengthIsCheckedBeforeIdBeforeXor) {
  auto p = golden_bytes();
  p[1] = 0x00;
  p[44] ^= 1;
  EXPECT_EQ(decode_beacon(p.data(), 44).status(), Status::invalid_argument);
  EXPECT_EQ(decode_beacon(p.data(), 45).status(), Status::no_device);
  p[1] = 0x3A;
  EXPECT_EQ(decode_beacon(p.data(), 45).status(), Status::crc_error);
}

TEST(BeaconEncode, RejectsSummaryKindThatDoesNotMatchSelector) {
  uint8_t out[kBeaconSize];
  std::memset(out, 0xEE, sizeof(out));
  Beacon b = radiation_expected();
  b.summary.kind = SummaryKind::gps;  // selector still 'R'
  EXPECT_EQ(encode_beacon(b, out), Status::invalid_argument);
  b.summary.kind = SummaryKind::raw;  // a known selector cannot be sent raw
  EXPECT_EQ(encode_beacon(b, out), Status::invalid_argument);
  b.summary = Summary::ranging_with(0x40, {});  // not a ranging selector: becomes raw, consistent
  EXPECT_EQ(b.summary.kind, SummaryKind::raw);
  for (uint8_t v : out) ASSERT_EQ(v, 0xEE);  // untouched on error
  EXPECT_EQ(encode_beacon(b, out), Status::ok);
}

// ---------------------------------------------------------------------------
// Conversions: saturation, wrapping, rounding.

Beacon decode_ok(const uint8_t* p) {
  auto r = decode_beacon(p, kBeaconSize);
  EXPECT_TRUE(r.ok());
  return r.value_or(Beacon{});
}

TEST(BeaconEncode, SaturatesWrapsAndClamps) {
  Beacon b;
  b.packet_id = 257;         // wraps: 1
  b.boot_count = 256 + 42;   // wraps: 42
  b.time_ms = 1ull << 41;    // saturates at 2^40 - 1
  b.vbus_resets = 1000;      // 255
  b.crc_errors = 0xFFFFFFFFu;
  b.err_beacon = 16;         // nibble: 15
  b.ranging_errors = 99;     // 15
  b.flags2_reserved = 0x0F;  // masked to 3 bits: 7
  b.gyro_x_dps = 100;        // raw 255: 29.765625
  b.gyro_y_dps = -100;       // raw 0: -30
  b.gyro_z_dps = std::numeric_limits<double>::quiet_NaN();  // raw 0
  b.battery_percent = 300;   // 255
  b.solar_current_ma = -5;   // 0
  b.last_gs_rssi_dbm = -200;  // raw 0: -137
  b.summary = Summary::of(GpsSummary{1u << 25, 1e6, -1e6, 8000.0});
  uint8_t out[kBeaconSize];
  ASSERT_EQ(encode_beacon(b, out), Status::ok);
  EXPECT_EQ(out[2], 1);
  EXPECT_EQ(out[4], 42);
  EXPECT_EQ(hex(out + 5, 5), "ff ff ff ff ff");
  EXPECT_EQ(out[10], 255);
  EXPECT_EQ(out[43], 255);
  EXPECT_EQ(out[17] & 0x0F, 15);
  EXPECT_EQ(out[19], 0xF0 | 0x0E);
  EXPECT_EQ(out[21], 255);
  EXPECT_EQ(out[22], 0);
  EXPECT_EQ(out[23], 0);
  EXPECT_EQ(out[24], 255);
  EXPECT_EQ(out[15], 0);
  EXPECT_EQ(out[41], 0);
  EXPECT_EQ(hex(out + 32, 9), "ff ff ff ff ff 00 00 ff ff");  // TOW, x max, y min, z max (8000 > 7999.76)
  const Beacon d = decode_ok(out);
  EXPECT_EQ(d.time_ms, (1ull << 40) - 1);
  EXPECT_EQ(d.flags2_reserved, 7);
  EXPECT_DOUBLE_EQ(d.gyro_x_dps, 29.765625);
  EXPECT_DOUBLE_EQ(d.gyro_y_dps, -30.0);
  EXPECT_DOUBLE_EQ(d.last_gs_rssi_dbm, -137.0);
}

TEST(BeaconEncode, RoundsToNearestHalvesUp) {
  Beacon b;
  uint8_t out[kBeaconSize];
  // Gyro step 0.234375: 0.1171875 is exactly half a step above raw 128.
  b.gyro_x_dps = 0.1171875;         // 128.5 -> 129
  b.gyro_y_dps = 0.1171875 - 1e-9;  // just under half -> 128
  b.gyro_z_dps = -0.1171875;        // 127.5 -> 128
  b.last_gs_rssi_dbm = -92.5;       // 44.5 -> 45
  b.solar_current_ma = 3;           // 1.5 -> 2 (4 mA)
  b.summary = Summary::crosslink_with(0x3B, CrosslinkSummary{0, 0, 0, 0, -90.2});  // 180.4 -> 180
  ASSERT_EQ(encode_beacon(b, out), Status::ok);
  EXPECT_EQ(out[21], 129);
  EXPECT_EQ(out[22], 128);
  EXPECT_EQ(out[23], 128);
  EXPECT_EQ(out[41], 45);
  EXPECT_EQ(out[15], 2);
  EXPECT_EQ(out[40], 180);
}

// ---------------------------------------------------------------------------
// Round trips.

TEST(BeaconRoundTrip, RandomBeaconsWithinScalingResolution) {
  std::mt19937_64 rng(0xBEAC0Du);
  auto u = [&](uint64_t max) { return max == 0 ? 0 : rng() % (max + 1); };
  auto f = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  const uint8_t ids[] = {0x3A, 0x3B, 0x3C};
  for (int i = 0; i < 2000; ++i) {
    Beacon b;
    b.destination = static_cast<uint8_t>(u(255));
    b.satellite_id = ids[u(2)];
    b.packet_id = static_cast<uint32_t>(u(255));
    b.header_flags = static_cast<uint8_t>(u(255));
    b.boot_count = static_cast<uint32_t>(u(255));
    b.time_ms = u((1ull << 40) - 1);
    b.vbus_resets = static_cast<uint32_t>(u(255));
    b.state_errors = static_cast<uint32_t>(u(255));
    b.time_rollovers = static_cast<uint32_t>(u(255));
    b.timeouts = static_cast<uint32_t>(u(255));
    b.gs_messages_received = static_cast<uint32_t>(u(255));
    b.solar_current_ma = f(0, 510);
    b.err_discovery = static_cast<uint32_t>(u(15));
    b.err_crosslink = static_cast<uint32_t>(u(15));
    b.err_idle = static_cast<uint32_t>(u(15));
    b.err_beacon = static_cast<uint32_t>(u(15));
    b.err_radiation = static_cast<uint32_t>(u(15));
    b.err_downlink = static_cast<uint32_t>(u(15));
    b.ranging_errors = static_cast<uint32_t>(u(15));
    b.flags2_reserved = static_cast<uint8_t>(u(7));
    b.gps_fix = u(1);
    const MissionPhase phases[] = {MissionPhase::init, MissionPhase::cruise, MissionPhase::late,
                                   MissionPhase::experimental, MissionPhase::shutdown};
    b.phase = phases[u(4)];
    b.low_battery_timeout = u(1);
    b.mesh_leader = u(1);
    b.gps_on = u(1);
    b.solar_charging = u(1);
    b.low_battery = u(1);
    b.gyro_x_dps = f(-30, 29.765625);
    b.gyro_y_dps = f(-30, 29.765625);
    b.gyro_z_dps = f(-30, 29.765625);
    b.battery_percent = f(0, 100);
    b.radiation_file = static_cast<uint32_t>(u(65535));
    b.range_file = static_cast<uint32_t>(u(65535));
    b.gps_file = static_cast<uint32_t>(u(65535));
    b.last_gs_rssi_dbm = f(-137, 118);
    b.downlink_count = static_cast<uint32_t>(u(255));
    b.crc_errors = static_cast<uint32_t>(u(255));
    switch (u(6)) {
      case 0:
        b.summary = Summary::of(RadiationSummary{f(0.01, 2.5), f(-26.9, 980.0), f(0.01, 2.5)});
        break;
      case 1:
        b.summary = Summary::ranging_with(ids[u(2)],
                                          RangeSummary{static_cast<uint32_t>(u(65535)),
                                                       static_cast<uint32_t>(u(255)),
                                                       static_cast<uint32_t>(u(0xFFFFFF)),
                                                       static_cast<uint32_t>(u(0xFFFFFF))});
        break;
      case 2:
        b.summary = Summary::crosslink_with(
            ids[u(2)], CrosslinkSummary{static_cast<uint32_t>(u(255)), static_cast<uint32_t>(u(255)),
                                        u((1ull << 40) - 1), f(-137, 118), f(-127.5, 0)});
        break;
      case 3:
        b.summary = Summary::of(GpsSummary{static_cast<uint32_t>(u(604799)), f(-8000, 7999.75),
                                           f(-8000, 7999.75), f(-8000, 7999.75)});
        break;
      case 4:
        b.summary = Summary::of(HealthSummary{
            static_cast<uint32_t>(u(65535)), static_cast<uint32_t>(u(65535)),
            static_cast<uint32_t>(u(0xFFFFFF)), static_cast<uint32_t>(u(255)), static_cast<uint32_t>(u(255))});
        break;
      case 5: {
        CommandSummary c;
        for (uint32_t* m : {&c.malformed, &c.wrong_satellite, &c.bad_tag, &c.replay,
                            &c.unknown_command, &c.bad_length, &c.out_of_bounds,
                            &c.storage_error, &c.accepted})
          *m = static_cast<uint32_t>(u(255));
        b.summary = Summary::of(c);
        break;
      }
      default: {
        uint8_t raw[9];
        for (auto& x : raw) x = static_cast<uint8_t>(u(255));
        uint8_t sel;
        do sel = static_cast<uint8_t>(u(255));
        while (summary_kind_for(sel) != SummaryKind::raw);
        b.summary = Summary::unknown(sel, raw);
      }
    }
    uint8_t out[kBeaconSize];
    ASSERT_EQ(encode_beacon(b, out), Status::ok);
    auto r = decode_beacon(out, kBeaconSize);
    ASSERT_TRUE(r.ok()) << i;
    SCOPED_TRACE(i);
    expect_beacon(r.value(), b, half_step_tol());
    if (HasFailure()) return;
  }
}

TEST(BeaconRoundTrip, AnyValidPacketDecodesAndReencodesByteForByte) {
  std::mt19937 rng(45u);
  for (int i = 0; i < 5000; ++i) {
    uint8_t p[kBeaconSize];
    for (auto& x : p) x = static_cast<uint8_t>(rng());
    p[1] = static_cast<uint8_t>(0x3A + rng() % 3);
    if (i % 4 == 0) p[31] = 0x52;  // make sure the known summaries get their share
    if (i % 4 == 1) p[31] = static_cast<uint8_t>(0x3A + rng() % 3);
    if (i % 4 == 2) p[31] = static_cast<uint8_t>(0xFA + rng() % 3);
    if (i % 8 == 3) p[31] = 0xA8;
    p[44] = beacon_check_byte(p);
    auto r = decode_beacon(p, kBeaconSize);
    ASSERT_TRUE(r.ok()) << i;
    uint8_t out[kBeaconSize];
    ASSERT_EQ(encode_beacon(r.value(), out), Status::ok);
    ASSERT_EQ(hex(out, kBeaconSize), hex(p, kBeaconSize)) << i;
  }
}

// ---------------------------------------------------------------------------
// The schema: the tables tile the packet, and the doc lists exactly them.

template <class S, size_t N>
void expect_tiles(const FieldSpec<S> (&table)[N], size_t total_bytes, const char* what) {
  SCOPED_TRACE(what);
  // Bits are numbered from the most significant bit of byte 0. Each field's
  // first bit must be where the previous one ended: contiguous, no overlap,
  // no gap; the last must end at the end of the region.
  size_t cursor = 0;
  std::vector<int> cover(total_bytes * 8, 0);
  for (const auto& f : table) {
    ASSERT_GE(f.size, 1u) << f.name;
    ASSERT_GE(f.width, 1u) << f.name;
    ASSERT_LE(f.shift + f.width, f.size * 8u) << f.name;
    if (f.kind == FieldKind::value) {
      ASSERT_LE(f.size, 8u) << f.name;  // fits the u64 reader
    }
    const size_t first = f.offset * 8u + (f.size * 8u - f.shift - f.width);
    EXPECT_EQ(first, cursor) << f.name << " does not start where the previous field ended";
    cursor = first + f.width;
    ASSERT_LE(cursor, total_bytes * 8) << f.name;
    for (size_t b = first; b < first + f.width; ++b) ++cover[b];
  }
  EXPECT_EQ(cursor, total_bytes * 8);
  for (size_t b = 0; b < cover.size(); ++b) EXPECT_EQ(cover[b], 1) << "byte " << b / 8 << " bit " << 7 - b % 8;
  // Byte view: every byte is covered by whole-byte fields or by fields that
  // together fill it, once.
  std::vector<int> bits_in_byte(total_bytes, 0);
  for (const auto& f : table)
    for (size_t b = 0; b < f.width; ++b) {
      const size_t bit = f.offset * 8u + (f.size * 8u - f.shift - f.width) + b;
      ++bits_in_byte[bit / 8];
    }
  for (size_t i = 0; i < total_bytes; ++i) EXPECT_EQ(bits_in_byte[i], 8) << "byte " << i;
}

TEST(BeaconSchema, TablesTileThePacketExactlyOnce) {
  expect_tiles(kBeaconFields, kBeaconSize, "kBeaconFields");
  expect_tiles(kRadiationFields, kBeaconSummarySize, "kRadiationFields");
  expect_tiles(kRangeFields, kBeaconSummarySize, "kRangeFields");
  expect_tiles(kCrosslinkFields, kBeaconSummarySize, "kCrosslinkFields");
  expect_tiles(kGpsFields, kBeaconSummarySize, "kGpsFields");
  expect_tiles(kHealthFields, kBeaconSummarySize, "kHealthFields");
  expect_tiles(kCommandFields, kBeaconSummarySize, "kCommandFields");
}

TEST(BeaconSchema, SpecialFieldsSitWhereTheCodecExpectsThem) {
  int selector = 0, summary = 0, check = 0;
  for (const auto& f : kBeaconFields) {
    if (f.kind == FieldKind::selector) { ++selector; EXPECT_EQ(f.offset, 31); EXPECT_EQ(f.size, 1); }
    if (f.kind == FieldKind::summary) {
      ++summary;
      EXPECT_EQ(f.offset, kBeaconSummaryOffset);
      EXPECT_EQ(f.size, kBeaconSummarySize);
    }
    if (f.kind == FieldKind::check) { ++check; EXPECT_EQ(f.offset, kBeaconCheckOffset); }
    if (f.kind == FieldKind::value) {
      EXPECT_NE(f.member.type, MemberRef<Beacon>::Type::none) << f.name;
    }
  }
  EXPECT_EQ(selector, 1);
  EXPECT_EQ(summary, 1);
  EXPECT_EQ(check, 1);
}

// One doc row: (packet byte, bits text, size, name).
using DocRow = std::tuple<unsigned, std::string, unsigned, std::string>;

template <class S, size_t N>
void add_rows(const FieldSpec<S> (&table)[N], unsigned base, std::multiset<DocRow>& rows) {
  for (const auto& f : table) {
    std::string bits;
    if (f.width == f.size * 8u) bits = "all";
    else if (f.width == 1) bits = std::to_string(f.shift);
    else bits = std::to_string(f.shift + f.width - 1) + ".." + std::to_string(f.shift);
    rows.insert({base + f.offset, bits, f.size, f.name});
  }
}

TEST(BeaconSchema, DocListsExactlyTheCodeTables) {
  std::ifstream in(SWARMSAT_BEACON_DOC);
  ASSERT_TRUE(in) << "cannot open " << SWARMSAT_BEACON_DOC;
  std::multiset<DocRow> doc;
  const std::regex row(R"(^\| (\d+) \| ([0-9.a-z]+) \| (\d+) \| `([a-z0-9_.]+)` \|)");
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, row))
      doc.insert({static_cast<unsigned>(std::stoul(m[1])), m[2], static_cast<unsigned>(std::stoul(m[3])),
                  m[4]});
  }
  std::multiset<DocRow> code;
  add_rows(kBeaconFields, 0, code);
  add_rows(kRadiationFields, kBeaconSummaryOffset, code);
  add_rows(kRangeFields, kBeaconSummaryOffset, code);
  add_rows(kCrosslinkFields, kBeaconSummaryOffset, code);
  add_rows(kGpsFields, kBeaconSummaryOffset, code);
  add_rows(kHealthFields, kBeaconSummaryOffset, code);
  add_rows(kCommandFields, kBeaconSummaryOffset, code);
  add_rows(kNavFields, kBeaconSummaryOffset, code);
  for (const auto& r : code)
    EXPECT_EQ(doc.count(r), 1u) << "code field not documented once: " << std::get<3>(r) << " byte "
                                << std::get<0>(r) << " bits " << std::get<1>(r) << " size "
                                << std::get<2>(r);
  for (const auto& r : doc)
    EXPECT_EQ(code.count(r), 1u) << "doc row not in code: " << std::get<3>(r) << " byte "
                                 << std::get<0>(r);
  EXPECT_EQ(doc.size(), code.size());
}

}  // namespace

// The beacon task's rotation (firmware/tasks/beacon_task summary_slot): ours
// first, then ranging and crosslink for each teammate with a flown selector.
TEST(BeaconRotation, OursThenEachTeammatesRangingAndCrosslink) {
  using swarmsat::tasks::summary_slot;
  auto kinds = [](bool r, bool n, std::vector<uint8_t> peers, int count) {
    std::string s;
    for (int id = 0; id < count; ++id) {
      const auto slot = summary_slot(static_cast<uint32_t>(id), r, n, peers.data(), peers.size());
      s += slot.kind;
      if (slot.peer) s += static_cast<char>('0' + (slot.peer - 0x39));
    }
    return s;
  };
  EXPECT_EQ(kinds(false, false, {}, 4), "HCHC");  // as flown before: unchanged without teammates
  EXPECT_EQ(kinds(true, true, {}, 4), "HCRN");
  EXPECT_EQ(kinds(false, true, {0x3B, 0x3C}, 7), "HCNr2x2r3x3");
  // A teammate without a flown selector gets no slot.
  EXPECT_EQ(kinds(false, false, {0x44, 0x3A}, 4), "HCr1x1");
}
