// ground/decode, bytes, capture: the golden beacons of tests/unit/test_beacon.cpp
// decode to the values worked out there, by schema name; the XOR check;
// hex, base64 and capture-line inputs; replies and commands; bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/telemetry_snapshot.hpp"
#include "ground/capture.hpp"
#include "ground/decode.hpp"
#include "ground/error.hpp"
#include "support.hpp"

namespace {

using namespace swarmsat;
using namespace swarmsat::ground;
using swarmsat::ground::test::golden_beacons;
using swarmsat::ground::test::test_key;

Json decode_golden(const std::string& name) {
  const auto g = golden_beacons();
  const auto it = g.find(name);
  EXPECT_NE(it, g.end()) << name << " not found in tests/unit/test_beacon.cpp";
  if (it == g.end()) return {};
  return decode_packet(it->second, nullptr);
}

TEST(GroundDecode, FindsEveryGoldenBeaconOfTheUnitTest) {
  const auto g = golden_beacons();
  for (const char* n : {"Radiation", "Range", "Crosslink", "Gps", "Unknown"}) {
    ASSERT_TRUE(g.count(n)) << n;
    EXPECT_EQ(g.at(n).size(), comms::kBeaconSize) << n;
  }
}

TEST(GroundDecode, RadiationGoldenToTheSameValues) {
  const Json j = decode_golden("Radiation");
  EXPECT_EQ(j["kind"], "beacon");
  EXPECT_EQ(j["destination"], 0xFF);
  EXPECT_EQ(j["satellite_id"], 0x3A);
  EXPECT_EQ(j["packet_id"], 7);
  EXPECT_EQ(j["boot_count"], 5);
  EXPECT_EQ(j["time_ms"], 1234567);
  EXPECT_EQ(j["vbus_resets"], 1);
  EXPECT_EQ(j["state_errors"], 2);
  EXPECT_EQ(j["timeouts"], 3);
  EXPECT_EQ(j["gs_messages_received"], 4);
  EXPECT_DOUBLE_EQ(j["solar_current_ma"].get<double>(), 50);
  EXPECT_EQ(j["err_discovery"], 1);
  EXPECT_EQ(j["err_crosslink"], 2);
  EXPECT_EQ(j["err_idle"], 3);
  EXPECT_EQ(j["err_downlink"], 15);
  EXPECT_EQ(j["ranging_errors"], 5);
  EXPECT_EQ(j["gps_fix"], true);
  EXPECT_EQ(j["phase"], 1);
  EXPECT_EQ(j["phase_name"], "cruise");
  EXPECT_EQ(j["gps_on"], true);
  EXPECT_EQ(j["solar_charging"], true);
  EXPECT_EQ(j["low_battery"], false);
  EXPECT_DOUBLE_EQ(j["gyro_x_dps"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["gyro_y_dps"].get<double>(), 3.75);
  EXPECT_DOUBLE_EQ(j["gyro_z_dps"].get<double>(), -3.75);
  EXPECT_DOUBLE_EQ(j["battery_percent"].get<double>(), 87);
  EXPECT_EQ(j["radiation_file"], 42);
  EXPECT_EQ(j["range_file"], 256);
  EXPECT_EQ(j["gps_file"], 65535);
  EXPECT_EQ(j["summary_selector"], 0x52);
  EXPECT_EQ(j["summary_kind"], "radiation");
  EXPECT_NEAR(j["radiation"]["dosimeter1_v"].get<double>(), 2.350988, 1e-9);
  EXPECT_NEAR(j["radiation"]["temperature_c"].get<double>(), 27.0596524, 1e-9);
  EXPECT_NEAR(j["radiation"]["dosimeter2_v"].get<double>(), 2.201976, 1e-9);
  EXPECT_DOUBLE_EQ(j["last_gs_rssi_dbm"].get<double>(), -92);
  EXPECT_EQ(j["downlink_count"], 10);
  EXPECT_EQ(j["crc_errors"], 1);
  EXPECT_EQ(j["check"], 0x68);
  EXPECT_EQ(j["check_ok"], true);
  EXPECT_FALSE(j.contains("check_expected"));
}

TEST(GroundDecode, RangeCrosslinkGpsUnknownGoldens) {
  Json r = decode_golden("Range");
  EXPECT_EQ(r["satellite_id"], 0x3B);
  EXPECT_EQ(r["boot_count"], 255);
  EXPECT_EQ(r["time_ms"], 1099511627775ull);
  EXPECT_EQ(r["phase_name"], "late");
  EXPECT_EQ(r["mesh_leader"], true);
  EXPECT_DOUBLE_EQ(r["gyro_x_dps"].get<double>(), -30.0);
  EXPECT_DOUBLE_EQ(r["gyro_y_dps"].get<double>(), 29.765625);
  EXPECT_EQ(r["summary_kind"], "range");
  EXPECT_EQ(r["summary_peer"], 0x3C);
  EXPECT_EQ(r["range"]["good_exchanges"], 500);
  EXPECT_EQ(r["range"]["bad_exchanges"], 7);
  EXPECT_EQ(r["range"]["last_range_raw"], 74565);
  EXPECT_EQ(r["range"]["freq_error_raw"], 16777214);
  EXPECT_DOUBLE_EQ(r["last_gs_rssi_dbm"].get<double>(), -137);

  Json c = decode_golden("Crosslink");
  EXPECT_EQ(c["satellite_id"], 0x3C);
  EXPECT_EQ(c["flags2_reserved"], 3);
  EXPECT_EQ(c["phase_name"], "experimental");
  EXPECT_EQ(c["summary_peer"], 0x3A);
  EXPECT_EQ(c["crosslink"]["good_uhf"], 12);
  EXPECT_EQ(c["crosslink"]["good_sband"], 34);
  EXPECT_EQ(c["crosslink"]["last_time_ms"], 123456);
  EXPECT_DOUBLE_EQ(c["crosslink"]["uhf_rssi_dbm"].get<double>(), -82);
  EXPECT_DOUBLE_EQ(c["crosslink"]["sband_rssi_dbm"].get<double>(), -90);
  EXPECT_EQ(c["crc_errors"], 255);

  Json g = decode_golden("Gps");
  EXPECT_EQ(g["header_flags"], 0x80);
  EXPECT_EQ(g["phase_name"], "shutdown");
  EXPECT_EQ(g["gps"]["time_of_week_s"], 302400);
  EXPECT_DOUBLE_EQ(g["gps"]["ecef_x_km"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(g["gps"]["ecef_y_km"].get<double>(), 4000.0);
  EXPECT_DOUBLE_EQ(g["gps"]["ecef_z_km"].get<double>(), -3199.951171875);

  Json u = decode_golden("Unknown");
  EXPECT_EQ(u["summary_selector"], 0x5A);
  EXPECT_EQ(u["summary_kind"], "raw");
  EXPECT_EQ(u["summary_raw"], "010203040506070809");
  EXPECT_EQ(u["phase"], 5);
  EXPECT_FALSE(u.contains("phase_name"));  // 5 is not named by the flown layout
  EXPECT_EQ(u["flags2_reserved"], 7);
}

// Every golden, whatever its summary: each field of the code's tables is in
// the JSON under its schema name with the decoded struct's value.
TEST(GroundDecode, EveryTableFieldAppearsByItsSchemaName) {
  for (const auto& [name, bytes] : golden_beacons()) {
    const Json j = decode_packet(bytes, nullptr);
    ASSERT_EQ(j["kind"], "beacon") << name;
    for (const auto& f : comms::kBeaconFields) {
      if (f.kind == comms::FieldKind::summary) continue;
      EXPECT_TRUE(j.contains(f.name)) << name << ": " << f.name;
    }
    const std::string kind = j["summary_kind"];
    if (kind != "raw") {
      EXPECT_TRUE(j.contains(kind) && j[kind].is_object()) << name << ": " << kind;
    }
  }
}

TEST(GroundDecode, FlippedByteFailsTheXorButStillDecodes) {
  Bytes p = golden_beacons().at("Radiation");
  p[24] ^= 0x01;  // battery 87 -> 86
  const Json j = decode_packet(p, nullptr);
  EXPECT_EQ(j["kind"], "beacon");
  EXPECT_EQ(j["check_ok"], false);
  EXPECT_EQ(j["check"], 0x68);
  EXPECT_EQ(j["check_expected"], 0x69);
  EXPECT_DOUBLE_EQ(j["battery_percent"].get<double>(), 86);
  // The header is not covered by the XOR (docs/formats/beacon.md).
  Bytes h = golden_beacons().at("Radiation");
  h[2] ^= 0xFF;
  EXPECT_EQ(decode_packet(h, nullptr)["check_ok"], true);
}

TEST(GroundDecode, AnySatelliteIdDecodes) {
  Bytes p = golden_beacons().at("Radiation");
  p[1] = 0x51;  // not one of the flown three
  const Json j = decode_packet(p, nullptr);
  EXPECT_EQ(j["kind"], "beacon");
  EXPECT_EQ(j["satellite_id"], 0x51);
}

TEST(GroundBytes, HexWithSeparatorsAndBase64) {
  EXPECT_EQ(parse_hex("ff 3a:07\t00"), (Bytes{0xFF, 0x3A, 0x07, 0x00}));
  EXPECT_EQ(parse_hex("0xFF3A"), (Bytes{0xFF, 0x3A}));
  EXPECT_THROW(parse_hex("f f"), InputError);  // a separator inside a byte
  EXPECT_THROW(parse_hex("ff3"), InputError);
  EXPECT_THROW(parse_hex("ffzz"), InputError);
  EXPECT_THROW(parse_hex(""), InputError);
  const Bytes p = golden_beacons().at("Radiation");
  const std::string b64 = to_base64(p);
  EXPECT_EQ(b64.size(), 60u);
  EXPECT_EQ(parse_base64(b64), p);
  EXPECT_EQ(parse_packet_text(b64), p);  // detected: not hex
  EXPECT_EQ(parse_packet_text(to_hex(p)), p);
  EXPECT_EQ(parse_base64("/zo="), (Bytes{0xFF, 0x3A}));
  EXPECT_EQ(parse_base64("/zo"), (Bytes{0xFF, 0x3A}));  // padding optional
  EXPECT_THROW(parse_base64("/zp="), InputError);       // bits after the last byte
  EXPECT_THROW(parse_base64("/z=o"), InputError);
  EXPECT_THROW(parse_base64("a"), InputError);
  EXPECT_THROW(parse_packet_text("not a packet!"), InputError);
  EXPECT_THROW(parse_packet_text("ff3a0g"), InputError);  // a hex typo is not read as base64
  EXPECT_EQ(parse_packet_text("ff3a0g", TextEncoding::base64).size(), 4u);
  EXPECT_EQ(parse_packet_text("deadbeef", TextEncoding::base64), parse_base64("deadbeef"));
}

TEST(GroundCapture, LinesOfEveryForm) {
  const Bytes p = golden_beacons().at("Gps");
  EXPECT_FALSE(parse_capture_line("", TextEncoding::automatic));
  EXPECT_FALSE(parse_capture_line("   # a comment", TextEncoding::automatic));
  EXPECT_EQ(parse_capture_line(to_hex(p), TextEncoding::automatic)->bytes, p);
  EXPECT_EQ(parse_capture_line("  " + to_base64(p) + "\r", TextEncoding::automatic)->bytes, p);
  const auto rx = parse_capture_line(
      R"({"type":"rx","t_us":5,"station":"stanford","rssi_dbm":-100.5,"crc_ok":true,"hex":")" +
          to_hex(p) + "\"}",
      TextEncoding::automatic);
  ASSERT_TRUE(rx);
  EXPECT_EQ(rx->bytes, p);
  EXPECT_EQ(rx->meta["station"], "stanford");
  EXPECT_EQ(rx->meta["t_us"], 5);
  // The log's other lines hold no packet heard.
  EXPECT_FALSE(
      parse_capture_line(R"({"type":"sent","t_us":5,"hex":"3a01"})", TextEncoding::automatic));
  EXPECT_FALSE(parse_capture_line(R"({"type":"hello","t_us":0})", TextEncoding::automatic));
  EXPECT_EQ(parse_capture_line(R"({"hex":"ff00"})", TextEncoding::automatic)->bytes,
            (Bytes{0xFF, 0}));
  EXPECT_THROW(parse_capture_line(R"({"type":"rx"})", TextEncoding::automatic), InputError);
  EXPECT_THROW(parse_capture_line(R"({"type":"rx","hex":"xyz"})", TextEncoding::automatic),
               InputError);
  EXPECT_THROW(parse_capture_line("{not json", TextEncoding::automatic), InputError);
  EXPECT_THROW(parse_capture_line("[1,2]", TextEncoding::automatic), InputError);
}

TEST(GroundDecode, CommandsWithAndWithoutTheKey) {
  const Key k = test_key();
  // The golden vector of docs/formats/commands.md.
  const Bytes f = parse_hex(
      "3A 03 01 02 03 04 05 01 00 00 00 3C 16 B7 97 BC 30 6D 67 50 DA 4A 21 C1 0F 6B 18 46");
  Json j = decode_packet(f, nullptr);
  EXPECT_EQ(j["kind"], "command");
  EXPECT_EQ(j["command"], "set-param");
  EXPECT_EQ(j["sequence"], 0x01020304);
  EXPECT_EQ(j["parameter"], "beacon_period_s");
  EXPECT_EQ(j["value"], 60);
  EXPECT_EQ(j["args_check"], "ok");
  EXPECT_FALSE(j.contains("tag_ok"));
  EXPECT_EQ(decode_packet(f, &k)["tag_ok"], true);
  Bytes bad = f;
  bad.back() ^= 1;
  EXPECT_EQ(decode_packet(bad, &k)["tag_ok"], false);
  EXPECT_EQ(decode_packet(bad, &k)["kind"], "command");
}

TEST(GroundDecode, AcksAndRepliesVerifyWithTheKey) {
  const Key k = test_key();
  const Key other(Bytes(32, 7), "other");
  uint8_t buf[comms::kReplyMaxSize];
  comms::AckFrame a{0x3A, 0x06, 41, 2};  // reboot_arm armed
  const size_t n = comms::encode_ack(a, k.ref(), buf, sizeof(buf)).value();
  const Bytes ack(buf, buf + n);
  Json j = decode_packet(ack, &k);
  EXPECT_EQ(j["kind"], "reply");
  EXPECT_EQ(j["command"], "reboot-arm");
  EXPECT_EQ(j["sequence"], 41);
  EXPECT_EQ(j["result_name"], "armed");
  EXPECT_EQ(j["tag_ok"], true);
  // Without the key (or with another) it is no reply; byte 6 = 2 makes it no command either.
  EXPECT_EQ(decode_packet(ack, nullptr)["kind"], "unknown");
  EXPECT_EQ(decode_packet(ack, &other)["kind"], "unknown");

  // A telemetry snapshot reply.
  comms::TelemetrySnapshot s;
  s.mode = 1;
  s.uptime_ms = 123456789;
  s.boot_count = 4;
  s.battery_mv = 7400;
  s.rejections[2] = 3;  // bad_tag
  s.time_offset_ms = -5;
  s.last_uplink_rssi_dbm = -104;
  uint8_t data[comms::kTelemetrySnapshotSize];
  ASSERT_EQ(comms::encode_snapshot(s, data, sizeof(data)), Status::ok);
  comms::AckFrame t{0x3B, 0x05, 42, 0};
  const size_t m = comms::encode_reply(t, data, sizeof(data), k.ref(), buf, sizeof(buf)).value();
  j = decode_packet(Bytes(buf, buf + m), &k);
  EXPECT_EQ(j["kind"], "reply");
  EXPECT_EQ(j["command"], "telemetry");
  EXPECT_EQ(j["result_name"], "executed");
  EXPECT_EQ(j["data_len"], 64);
  EXPECT_EQ(j["snapshot"]["uptime_ms"], 123456789);
  EXPECT_EQ(j["snapshot"]["mode_name"], "nominal");
  EXPECT_EQ(j["snapshot"]["battery_mv"], 7400);
  EXPECT_EQ(j["snapshot"]["rejected_bad_tag"], 3);
  EXPECT_EQ(j["snapshot"]["time_offset_ms"], -5);
  EXPECT_EQ(j["snapshot"]["last_uplink_rssi_dbm"], -104);
}

TEST(GroundDecode, UnknownSaysWhyAndNeverThrows) {
  EXPECT_EQ(decode_packet({}, nullptr)["kind"], "unknown");
  Bytes p = golden_beacons().at("Radiation");
  p[0] = 0x3A;  // not broadcast
  const Json j = decode_packet(p, nullptr);
  EXPECT_EQ(j["kind"], "unknown");
  EXPECT_NE(j["reason"].get<std::string>().find("not 0xff"), std::string::npos);
  const Key k = test_key();
  for (size_t n = 0; n < 100; ++n) {
    const Bytes b(n, static_cast<uint8_t>(n));
    EXPECT_NO_THROW(decode_packet(b, &k).dump()) << n;
  }
}

TEST(GroundDecode, TextTableNamesEveryField) {
  const std::string t = format_text(decode_golden("Crosslink"));
  EXPECT_NE(t.find("beacon (45 bytes)"), std::string::npos);
  EXPECT_NE(t.find("satellite_id"), std::string::npos);
  EXPECT_NE(t.find("60 (0x3c)"), std::string::npos);
  EXPECT_NE(t.find("crosslink.good_sband"), std::string::npos);
  EXPECT_NE(t.find("check_ok"), std::string::npos);
}

}  // namespace
