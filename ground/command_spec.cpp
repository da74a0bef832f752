#include "ground/command_spec.hpp"

#include <chrono>
#include <cstdio>

#include "firmware/app/modes.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "ground/error.hpp"
#include "ground/record_types.hpp"

namespace swarmsat::ground {
namespace {

using comms::CommandId;

// The operator's names. The firmware's table names are accepted as aliases.
struct Name {
  const char* word;
  CommandId id;
};
constexpr Name kNames[] = {
    {"ping", CommandId::ping},
    {"set-mode", CommandId::set_mode},
    {"set-param", CommandId::set_parameter},
    {"time-sync", CommandId::time_sync},
    {"telemetry", CommandId::telemetry_snapshot},
    {"reboot-arm", CommandId::reboot_arm},
    {"reboot-confirm", CommandId::reboot_confirm},
    {"downlink-start", CommandId::downlink_start},
    {"range-cal", CommandId::set_range_calibration},
};

std::string join(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) {
    if (!s.empty()) s += ' ';
    s += x;
  }
  return s;
}

void put_be(Bytes& out, uint64_t v, int n) {
  for (int i = n - 1; i >= 0; --i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

std::string mode_names() {
  std::string s;
  for (uint8_t m = comms::kModeMinCommandable; m <= comms::kModeMaxCommandable; ++m) {
    if (!s.empty()) s += '|';
    s += app::to_string(static_cast<app::Mode>(m));
  }
  return s;
}
std::string param_names() {
  std::string s;
  for (const auto& p : comms::kParamTable) {
    if (!s.empty()) s += '|';
    s += p.name;
  }
  return s;
}

void want_args(const std::vector<std::string>& w, size_t lo, size_t hi, const std::string& usage) {
  const size_t n = w.size() - 1;
  if (n < lo || n > hi) throw InputError("'" + join(w) + "': usage: " + usage);
}

}  // namespace

uint64_t wall_clock_ms() {
  using namespace std::chrono;
  return static_cast<uint64_t>(
      duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count());
}

std::string command_name(uint8_t command_id) {
  for (const auto& n : kNames)
    if (static_cast<uint8_t>(n.id) == command_id) return n.word;
  char buf[8];
  std::snprintf(buf, sizeof(buf), "0x%02x", command_id);
  return buf;
}

std::string command_synopsis() {
  return "  ping\n"
         "  set-mode " +
         mode_names() +
         "\n"
         "  set-param " +
         param_names() +
         " VALUE\n"
         "  time-sync UNIX_MS|now\n"
         "  telemetry [SELECTOR 0.." +
         std::to_string(comms::kSnapshotSelectorMax) +
         "]\n"
         "  reboot-arm\n"
         "  reboot-confirm   (within 60 s of the arm, the very next sequence number)\n"
         "  downlink-start TYPES [SEQ_FIRST [SEQ_LAST|last [T_FIRST_S [T_LAST_S|last]]]]\n"
         "                   (TYPES: all, or e.g. power_sample,dosimeter; ranges inclusive;\n"
         "                   `swarmsat-ground downlink` runs whole sessions)\n"
         "  range-cal PEER SCALE_ERROR_PPB OFFSET_MM [SIGMA_PPB SIGMA_MM]\n"
         "                   (the S-band ranging fit with teammate PEER: true = (1 + ppb 1e-9) raw + mm)\n";
}

CommandRequest parse_command_words(const std::vector<std::string>& w, const NowMs& now) {
  if (w.empty()) throw InputError("no command given; commands:\n" + command_synopsis());
  const std::string& name = w[0];
  const comms::CommandSpec* spec = nullptr;
  for (const auto& n : kNames)
    if (name == n.word) spec = comms::find_command(static_cast<uint8_t>(n.id));
  for (const auto& s : comms::kCommandTable)
    if (name == s.name) spec = &s;
  if (spec == nullptr)
    throw InputError("unknown command '" + name + "'; commands:\n" + command_synopsis());

  CommandRequest r;
  r.command_id = static_cast<uint8_t>(spec->id);
  r.text = join(w);
  switch (spec->handler) {
    case comms::HandlerKind::ping:
    case comms::HandlerKind::reboot_arm:
    case comms::HandlerKind::reboot_confirm: want_args(w, 0, 0, name); break;
    case comms::HandlerKind::set_mode: {
      want_args(w, 1, 1, "set-mode " + mode_names());
      bool found = false;
      for (uint8_t m = 0; m < app::kModeCount; ++m)
        if (w[1] == app::to_string(static_cast<app::Mode>(m))) {
          r.args.push_back(m);
          found = true;
        }
      if (!found) throw InputError("set-mode: unknown mode '" + w[1] + "' (" + mode_names() + ")");
      break;
    }
    case comms::HandlerKind::set_parameter: {
      want_args(w, 2, 2, "set-param " + param_names() + " VALUE");
      const comms::ParamSpec* p = nullptr;
      for (const auto& ps : comms::kParamTable)
        if (w[1] == ps.name) p = &ps;
      if (p == nullptr)
        throw InputError("set-param: unknown parameter '" + w[1] + "' (" + param_names() + ")");
      const uint64_t v = parse_uint(w[2], UINT32_MAX, std::string("set-param ") + p->name);
      r.args.push_back(static_cast<uint8_t>(p->id));
      put_be(r.args, v, 4);
      break;
    }
    case comms::HandlerKind::time_sync: {
      want_args(w, 1, 1, "time-sync UNIX_MS|now");
      uint64_t t = 0;
      if (w[1] == "now") {
        if (!now)
          throw InputError(
              "time-sync now: not available here (simulated time has no date); "
              "give milliseconds since the Unix epoch");
        t = now();
      } else {
        t = parse_uint(w[1], UINT64_MAX, "time-sync");
      }
      put_be(r.args, t, 8);
      break;
    }
    case comms::HandlerKind::downlink_start: {
      const char* usage = "downlink-start TYPES [SEQ_FIRST [SEQ_LAST|last [T_FIRST_S [T_LAST_S|last]]]]";
      want_args(w, 1, 5, usage);
      auto at = [&](size_t i, uint32_t dflt, const char* what) -> uint32_t {
        if (w.size() <= i || w[i] == "last") return dflt;
        return static_cast<uint32_t>(parse_uint(w[i], UINT32_MAX, std::string("downlink-start ") + what));
      };
      comms::DownlinkRequest q;
      q.types = parse_record_types(w[1]);
      q.seq_first = at(2, 0, "SEQ_FIRST");
      q.seq_last = at(3, UINT32_MAX, "SEQ_LAST");
      q.t_first_s = at(4, 0, "T_FIRST_S");
      q.t_last_s = at(5, UINT32_MAX, "T_LAST_S");
      r.args.resize(comms::kDownlinkRequestSize);
      comms::encode_downlink_request(q, r.args.data());
      break;
    }
    case comms::HandlerKind::set_range_calibration: {
      want_args(w, 3, 5, "range-cal PEER SCALE_ERROR_PPB OFFSET_MM [SIGMA_PPB SIGMA_MM]");
      auto signed32 = [&](const std::string& t, const char* what) {
        const bool neg = !t.empty() && t[0] == '-';
        const uint64_t m = parse_uint(neg ? t.substr(1) : t, 0x80000000ull, std::string("range-cal ") + what);
        if (!neg && m > 0x7FFFFFFFull) throw InputError(std::string("range-cal ") + what + ": too large");
        return static_cast<int32_t>(neg ? -static_cast<int64_t>(m) : static_cast<int64_t>(m));
      };
      comms::RangeCalibrationArgs a;
      a.peer = static_cast<uint8_t>(parse_uint(w[1], 0xFF, "range-cal PEER"));
      a.scale_error_ppb = signed32(w[2], "SCALE_ERROR_PPB");
      a.offset_mm = signed32(w[3], "OFFSET_MM");
      if (w.size() > 4) a.sigma_scale_ppb = static_cast<uint32_t>(parse_uint(w[4], UINT32_MAX, "range-cal SIGMA_PPB"));
      if (w.size() > 5) a.sigma_offset_mm = static_cast<uint32_t>(parse_uint(w[5], UINT32_MAX, "range-cal SIGMA_MM"));
      r.args.resize(17);
      comms::encode_range_calibration(a, r.args.data());
      break;
    }
    case comms::HandlerKind::telemetry_snapshot:
      want_args(w, 0, 1, "telemetry [SELECTOR]");
      if (w.size() == 2)
        r.args.push_back(static_cast<uint8_t>(parse_uint(w[1], 0xFF, "telemetry selector")));
      break;
  }

  // The firmware's own check, so the tool can never sign what the satellite
  // would refuse as out of bounds.
  switch (comms::validate_command(r.command_id, r.args.data(), r.args.size())) {
    case comms::ArgCheck::ok: break;
    case comms::ArgCheck::unknown_command: throw InputError("'" + r.text + "': unknown command");
    case comms::ArgCheck::bad_length:
      throw InputError("'" + r.text + "': wrong number of argument bytes");
    case comms::ArgCheck::out_of_bounds: {
      std::string bound;
      switch (spec->handler) {
        case comms::HandlerKind::set_mode:
          bound = mode_names() + " (deploy cannot be commanded)";
          break;
        case comms::HandlerKind::set_parameter:
          for (const auto& ps : comms::kParamTable)
            if (w[1] == ps.name) bound = std::to_string(ps.min) + ".." + std::to_string(ps.max);
          break;
        case comms::HandlerKind::time_sync:
          bound = std::to_string(comms::kTimeSyncMinMs) + " (2024-01-01) <= t < " +
                  std::to_string(comms::kTimeSyncMaxMs) + " (2100-01-01)";
          break;
        case comms::HandlerKind::telemetry_snapshot:
          bound = "0.." + std::to_string(comms::kSnapshotSelectorMax);
          break;
        case comms::HandlerKind::downlink_start:
          bound = "SEQ_FIRST <= SEQ_LAST and T_FIRST_S <= T_LAST_S";
          break;
        case comms::HandlerKind::set_range_calibration:
          bound = "PEER 1..254, |SCALE_ERROR_PPB| <= 1e8, |OFFSET_MM| <= 1e6, sigmas no larger";
          break;
        default: break;
      }
      throw InputError("'" + r.text + "': out of bounds" +
                       (bound.empty() ? "" : ", allowed: " + bound));
    }
  }
  return r;
}

}  // namespace swarmsat::ground
