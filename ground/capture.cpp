#include "ground/capture.hpp"

#include "ground/error.hpp"

namespace swarmsat::ground {

std::optional<InputPacket> parse_capture_line(std::string_view line, TextEncoding enc) {
  const std::string_view t = trim(line);
  if (t.empty() || t.front() == '#') return std::nullopt;
  InputPacket p;
  if (t.front() != '{') {
    p.bytes = parse_packet_text(t, enc);
    return p;
  }
  Json j;
  try {
    j = Json::parse(t);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("bad JSON line: ") + e.what());
  }
  if (!j.is_object()) throw InputError("bad JSON line: not an object");
  const auto type = j.find("type");
  if (type != j.end() && !(type->is_string() && type->get<std::string>() == "rx"))
    return std::nullopt;
  const auto hex = j.find("hex");
  if (hex == j.end() || !hex->is_string()) throw InputError("JSON line without a \"hex\" string");
  p.bytes = parse_hex(hex->get<std::string>());
  p.meta = Json::object();
  for (const char* k : {"t_us", "t_s", "station", "rssi_dbm", "snr_db", "crc_ok"}) {
    const auto v = j.find(k);
    if (v != j.end()) p.meta[k] = *v;
  }
  return p;
}

}  // namespace swarmsat::ground
