// Writes the seed corpora of fuzz_command_parser and fuzz_ground_decode into
// DIR/command_parser and DIR/ground_decode (C++, so no python is needed):
// valid frames signed with the test key, replies, a snapshot, beacons as
// the text forms the ground tool reads. Usage: make_fuzz_corpus tests/fuzz/corpus
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/telemetry_snapshot.hpp"

using namespace swarmsat::comms;
using Bytes = std::vector<uint8_t>;

namespace {

const std::string kKeyText = "swarmsat-test-key-not-for-flight";
const KeyRef kKey{reinterpret_cast<const uint8_t*>(kKeyText.data()), kKeyText.size()};
std::string g_dir;

void write(const std::string& sub, const std::string& name, const Bytes& b) {
  const std::string d = g_dir + "/" + sub;
  ::mkdir(d.c_str(), 0755);
  FILE* f = std::fopen((d + "/" + name).c_str(), "wb");
  if (f == nullptr || std::fwrite(b.data(), 1, b.size(), f) != b.size()) {
    std::perror(name.c_str());
    std::exit(1);
  }
  std::fclose(f);
}
void write_text(const std::string& name, uint8_t mode, const std::string& text) {
  Bytes b{mode};
  b.insert(b.end(), text.begin(), text.end());
  write("ground_decode", name, b);
}

Bytes command(uint8_t sat, uint8_t id, uint32_t seq, const Bytes& args) {
  Bytes out(kCommandMaxFrameSize);
  const auto r =
      encode_command(sat, id, seq, args.data(), args.size(), kKey, out.data(), out.size());
  if (!r.ok()) std::exit(1);
  out.resize(r.value());
  return out;
}
Bytes with_control(uint8_t control, const Bytes& frame) {
  Bytes b{control};
  b.insert(b.end(), frame.begin(), frame.end());
  return b;
}

std::string hex(const Bytes& b, const char* sep = "") {
  std::string s;
  char x[4];
  for (size_t i = 0; i < b.size(); ++i) {
    std::snprintf(x, sizeof(x), "%02x", b[i]);
    s += x;
    if (i + 1 < b.size()) s += sep;
  }
  return s;
}
std::string base64(const Bytes& b) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  for (size_t i = 0; i < b.size(); i += 3) {
    uint32_t v = uint32_t(b[i]) << 16;
    if (i + 1 < b.size()) v |= uint32_t(b[i + 1]) << 8;
    if (i + 2 < b.size()) v |= b[i + 2];
    s += a[v >> 18];
    s += a[(v >> 12) & 63];
    s += i + 1 < b.size() ? a[(v >> 6) & 63] : '=';
    s += i + 2 < b.size() ? a[v & 63] : '=';
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (e.g. tests/fuzz/corpus)\n", argv[0]);
    return 64;
  }
  g_dir = argv[1];

  // --- command_parser: control byte + frame
  const Bytes ping = command(0x3A, 0x01, 1, {});
  const Bytes set_param =
      command(0x3A, 0x03, 0x01020304, {0x01, 0, 0, 0, 60});  // the documented golden
  write("command_parser", "ping", with_control(0x00, ping));
  write("command_parser", "set_parameter_golden", with_control(0x00, set_param));
  write("command_parser", "set_mode_low_power", with_control(0x00, command(0x3A, 0x02, 7, {2})));
  write("command_parser", "time_sync",
        with_control(0x00, command(0x3A, 0x04, 8, {0, 0, 1, 0x9b, 0x76, 0xda, 0xa8, 0})));
  write("command_parser", "telemetry", with_control(0x00, command(0x3A, 0x05, 9, {})));
  write("command_parser", "telemetry_selector", with_control(0x00, command(0x3A, 0x05, 10, {1})));
  write("command_parser", "reboot_arm_confirm", with_control(0x00, command(0x3A, 0x06, 11, {})));
  write("command_parser", "out_of_bounds",
        with_control(0x00, command(0x3A, 0x03, 12, {0x01, 0, 0, 0, 5})));
  write("command_parser", "unknown_command",
        with_control(0x00, command(0x3A, 0x09, 13, {1, 2, 3})));
  write("command_parser", "max_args", with_control(0x01, command(0x3A, 0x09, 14, Bytes(64, 0xA5))));
  write("command_parser", "wrong_satellite", with_control(0x00, command(0x3B, 0x01, 1, {})));
  write("command_parser", "replay_preloaded", with_control(0x04, command(0x3A, 0x01, 5, {})));
  Bytes bad_tag = ping;
  bad_tag.back() ^= 0x80;
  write("command_parser", "bad_tag", with_control(0x00, bad_tag));
  write("command_parser", "resign_me", with_control(0x03, bad_tag));
  Bytes ack(kAckSize);
  if (!encode_ack({0x3A, 0x01, 1, 0}, kKey, ack.data(), ack.size()).ok()) return 1;
  write("command_parser", "ack", with_control(0x00, ack));
  TelemetrySnapshot snap;
  snap.mode = 1;
  snap.uptime_ms = 3600000;
  snap.battery_mv = 7400;
  Bytes data(kTelemetrySnapshotSize);
  if (encode_snapshot(snap, data.data(), data.size()) != swarmsat::Status::ok) return 1;
  Bytes reply(kReplyMaxSize);
  const auto rn =
      encode_reply({0x3A, 0x05, 9, 0}, data.data(), data.size(), kKey, reply.data(), reply.size());
  reply.resize(rn.value_or(0));
  write("command_parser", "snapshot_reply", with_control(0x00, reply));
  write("command_parser", "resign_reply",
        with_control(0x08, Bytes(reply.begin(), reply.end() - 1)));

  // --- ground_decode: mode byte + text
  Beacon b;
  b.packet_id = 3;
  b.time_ms = 1234567;
  b.battery_percent = 87;
  b.summary = Summary::of(GpsSummary{302400, 10.0, 4000.0, -3200.0});
  Bytes beacon(kBeaconSize);
  if (encode_beacon(b, beacon.data()) != swarmsat::Status::ok) return 1;
  write_text("beacon_hex", 0, hex(beacon));
  write_text("beacon_spaced_hex", 0, hex(beacon, " "));
  write_text("beacon_colon_hex", 1, hex(beacon, ":"));
  write_text("beacon_base64", 0, base64(beacon));
  write_text("beacon_base64_forced", 2, base64(beacon));
  write_text("rx_json_line", 0,
             "{\"type\":\"rx\",\"t_us\":1830034123,\"station\":\"stanford\",\"rssi_dbm\":-104.25,"
             "\"snr_db\":6.5,"
             "\"crc_ok\":true,\"freq_hz\":915600000,\"hex\":\"" +
                 hex(beacon) + "\",\"truth\":{\"node\":\"littlefoot\"}}");
  write_text("sent_json_line", 0,
             "{\"type\":\"sent\",\"t_us\":1830534000,\"end_us\":1830566000,\"id\":7}");
  write_text("comment", 0, "# a capture of the pass\n");
  write_text("command_hex", 0, hex(set_param));
  write_text("ack_hex", 0, "0x" + hex(ack));
  write_text("snapshot_reply_hex", 0, hex(reply));
  write_text("number_hex", 3, "0x3a");
  write_text("number_decimal", 3, "4294967295");
  return 0;
}
