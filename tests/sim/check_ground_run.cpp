// Checks a run of a scenario with ground-station tools (issue 4 acceptance),
// from what the simulator and the tools wrote, decoding the radio bytes
// itself rather than trusting the tool's decoder:
//  - every node ran and shut down cleanly;
//  - every beacon a station logged decodes (XOR good), comes from the
//    satellite the simulator says sent it, carries its clock, was heard
//    above the station's mask, and follows the previous one from that
//    satellite by a whole number of 30 s periods; each station hears every
//    satellite on more than one pass;
//  - every command the operator sent has the outcome its script line asks
//    for: a verified signed reply for a normal command; no reply for a
//    replay, a frame signed with another key, or one sent after the window
//    (and the satellite's radio was not listening when it arrived);
//  - the satellites counted the rejections (telemetry snapshot, 'C' beacon).
//
//   check_ground_run OUT KEY STATION...
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_frame.hpp"
#include "ground/key_file.hpp"

namespace {

using nlohmann::json;
int failures = 0;

void fail(const std::string& what) {
  std::fprintf(stderr, "FAIL: %s\n", what.c_str());
  ++failures;
}

std::vector<uint8_t> unhex(const std::string& h) {
  std::vector<uint8_t> b;
  for (size_t i = 0; i + 1 < h.size(); i += 2) b.push_back(static_cast<uint8_t>(std::stoul(h.substr(i, 2), nullptr, 16)));
  return b;
}

std::vector<json> read_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail("cannot read " + path);
  std::vector<json> v;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) v.push_back(json::parse(line));
  return v;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: check_ground_run OUT KEY STATION...\n");
    return 2;
  }
  const std::string out = argv[1];
  const swarmsat::ground::Key key = swarmsat::ground::load_key_file(argv[2]);
  const json summary = json::parse(slurp(out + "/summary.json"));
  const std::string events = slurp(out + "/events.log");

  if (!summary.value("ok", false)) fail("summary.json: not every node ran and shut down cleanly");
  std::map<uint8_t, std::string> node_of_id;
  for (const json& n : summary["nodes"]) {
    if (n["exit_code"] != 0 || !n["clean_shutdown"].get<bool>()) fail(n["name"].get<std::string>() + " did not end cleanly");
  }

  for (int s = 3; s < argc; ++s) {
    const std::string station = argv[s];
    const std::vector<json> log = read_lines(out + "/" + station + ".jsonl");
    double mask = 0;
    std::map<uint8_t, uint64_t> last_beacon_us;
    std::map<uint8_t, int> beacons, exact_30s, passes;
    std::map<int64_t, json> sent_by_id, tx_by_id;
    std::map<std::pair<int, uint32_t>, std::vector<json>> replies;  // (sat, seq)
    for (const json& j : log) {
      const std::string type = j.value("type", "");
      if (type == "hello") mask = j.value("min_elevation_deg", 0.0);
      if (type == "tx") tx_by_id[j["id"].get<int64_t>()] = j;
      if (type == "sent" && j.contains("id")) sent_by_id[j["id"].get<int64_t>()] = j;
      if (type != "rx" || !j.value("crc_ok", false)) continue;
      const std::vector<uint8_t> bytes = unhex(j["hex"].get<std::string>());
      const uint64_t t_us = j["t_us"].get<uint64_t>();
      const std::string truth = j["truth"].value("node", "");
      const double el = j["truth"].value("elevation_deg", -90.0);
      if (el < mask) fail(station + ": packet heard at elevation " + std::to_string(el) + " below the mask");
      if (bytes.size() == swarmsat::comms::kBeaconSize) {
        const auto b = swarmsat::comms::decode_beacon(bytes.data(), bytes.size());
        if (!b.ok()) {
          fail(station + ": a beacon at t_us " + std::to_string(t_us) + " does not decode");
          continue;
        }
        const uint8_t sat = b.value().satellite_id;
        if (!node_of_id.count(sat)) node_of_id[sat] = truth;
        if (node_of_id[sat] != truth) fail(station + ": satellite id " + std::to_string(sat) + " sent by " + truth);
        if (j.value("satellite_id", -1) != sat || j.value("time_ms", uint64_t{0}) != b.value().time_ms)
          fail(station + ": the tool decoded a beacon differently from comms::decode_beacon");
        // The beacon carries the time its transmission started: one time on
        // air (34 ms) and the propagation delay before the station's t_us.
        const double lag_ms = t_us / 1e3 - static_cast<double>(b.value().time_ms);
        if (lag_ms < 30 || lag_ms > 45) fail(station + ": beacon clock off by " + std::to_string(lag_ms) + " ms");
        if (b.value().boot_count < 1) fail(station + ": boot count 0");
        ++beacons[sat];
        if (last_beacon_us.count(sat)) {
          const double gap_s = (t_us - last_beacon_us[sat]) / 1e6;
          const double periods = gap_s / 30.0;
          if (gap_s < 600 && std::fabs(periods - std::round(periods)) * 30.0 > 0.05)
            fail(station + ": beacons from " + truth + " " + std::to_string(gap_s) + " s apart");
          if (std::fabs(gap_s - 30.0) < 0.05) ++exact_30s[sat];
          if (gap_s >= 600) ++passes[sat];
        } else {
          ++passes[sat];
        }
        last_beacon_us[sat] = t_us;
        continue;
      }
      const auto r = swarmsat::comms::verify_reply(bytes.data(), bytes.size(), key.ref());
      if (r.ok()) replies[{r.value().ack.satellite_id, r.value().ack.sequence}].push_back(j);
    }
    for (const auto& [sat, n] : beacons) {
      std::printf("%s: %d beacons from %s on %d passes, %d at exactly 30 s\n", station.c_str(), n,
                  node_of_id[sat].c_str(), passes[sat], exact_30s[sat]);
      if (passes[sat] < 2 || exact_30s[sat] < 5) fail(station + ": too few beacons from " + node_of_id[sat]);
    }
    if (beacons.size() != summary["nodes"].size()) fail(station + ": did not hear every satellite");

    // Commands and their outcomes.
    std::set<std::pair<int, uint32_t>> replied_before;
    for (const auto& [id, sent] : sent_by_id) {
      const json& tx = tx_by_id[id];
      const std::string action = tx.value("action", "");
      const int sat = tx["satellite_id"].get<int>();
      const double delay_ms = tx.value("delay_ms", 0.0);
      const std::vector<uint8_t> frame = unhex(tx["hex"].get<std::string>());
      const uint32_t seq = (uint32_t{frame[2]} << 24) | (uint32_t{frame[3]} << 16) | (uint32_t{frame[4]} << 8) | frame[5];
      const uint64_t sent_us = sent["t_us"].get<uint64_t>();
      int answers = 0;
      for (const json& rj : replies[{sat, seq}]) answers += rj["t_us"].get<uint64_t>() > sent_us;
      const bool expect_silence = action.find("--key") != std::string::npos ||
                                  action.find(" replay") != std::string::npos || delay_ms >= 10000;
      std::printf("%s: %-60s seq %u: %d signed answer(s)\n", station.c_str(), action.c_str(), seq, answers);
      if (expect_silence && answers) fail(station + ": '" + action + "' was answered");
      if (!expect_silence && answers != 1) fail(station + ": '" + action + "' got " + std::to_string(answers) + " answers");
      if (delay_ms >= 10000) {
        const std::string who = node_of_id[static_cast<uint8_t>(sat)];
        const uint64_t end_us = sent["end_us"].get<uint64_t>();
        char at[32];
        std::snprintf(at, sizeof at, "%llu.", static_cast<unsigned long long>(end_us / 1000000));
        if (events.find(std::string(at)) == std::string::npos ||
            events.find(" " + who + " radio rx uhf not_listening from=" + station) == std::string::npos)
          fail(station + ": '" + action + "' is not logged as arriving while " + who + " was not listening");
      }
    }
    // The rejections, as the satellites counted them.
    for (const json& j : log) {
      if (j.value("type", "") != "rx" || !j.contains("snapshot")) continue;
      const json& sn = j["snapshot"];
      std::printf("%s: snapshot from 0x%02x: replay %d, bad_tag %d, accepted %d\n", station.c_str(),
                  j["satellite_id"].get<int>(), sn["rejected_replay"].get<int>(), sn["rejected_bad_tag"].get<int>(),
                  sn["commands_accepted"].get<int>());
      if (sn["rejected_replay"] != 1 || sn["rejected_bad_tag"] != 1)
        fail(station + ": the snapshot does not show one replay and one bad tag");
    }
  }
  std::printf("%s\n", failures ? "ground run: FAILED" : "ground run: OK");
  return failures ? 1 : 0;
}
