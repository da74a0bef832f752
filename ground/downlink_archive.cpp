#include "ground/downlink_archive.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "firmware/log/log_record.hpp"
#include "ground/error.hpp"
#include "ground/record_types.hpp"

namespace swarmsat::ground {
namespace fs = std::filesystem;
using namespace flight_log;

// ------------------------------------------------------------------ ranges

void SeqRanges::add(uint32_t from, uint32_t to) {
  if (from > to) return;
  uint64_t lo = from, hi = to;
  // Merge with every range that overlaps or touches [lo, hi].
  auto it = r_.upper_bound(static_cast<uint32_t>(lo));
  if (it != r_.begin()) {
    auto prev = std::prev(it);
    if (uint64_t{prev->second} + 1 >= lo) it = prev;
  }
  while (it != r_.end() && it->first <= hi + 1) {
    lo = std::min<uint64_t>(lo, it->first);
    hi = std::max<uint64_t>(hi, it->second);
    it = r_.erase(it);
  }
  r_[static_cast<uint32_t>(lo)] = static_cast<uint32_t>(hi);
}

bool SeqRanges::contains(uint32_t from, uint32_t to) const { return missing(from, to).empty(); }

std::vector<std::pair<uint32_t, uint32_t>> SeqRanges::missing(uint32_t from, uint32_t to) const {
  std::vector<std::pair<uint32_t, uint32_t>> out;
  if (from > to) return out;
  uint64_t at = from;  // first sequence not yet accounted for
  for (const auto& [a, b] : r_) {
    if (b < at) continue;
    if (a > to) break;
    if (a > at) out.emplace_back(static_cast<uint32_t>(at), a - 1);
    at = uint64_t{b} + 1;
    if (at > to) return out;
  }
  if (at <= to) out.emplace_back(static_cast<uint32_t>(at), to);
  return out;
}

// ----------------------------------------------------------------- archive

DownlinkArchive::DownlinkArchive(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw IoError(dir_ + ": cannot create: " + ec.message());
  std::ifstream rin(dir_ + "/records.bin", std::ios::binary);
  if (rin) {
    const Bytes all((std::istreambuf_iterator<char>(rin)), std::istreambuf_iterator<char>());
    size_t at = 0;
    while (at < all.size()) {
      RecordHeader h;
      const uint8_t* payload = nullptr;
      if (!decode_record(all.data() + at, all.size() - at, h, &payload)) {
        load_note_ = "records.bin: " + std::to_string(all.size() - at) +
                     " bytes after the last whole record dropped (a torn write)";
        break;
      }
      add_record(Bytes(all.begin() + static_cast<long>(at), all.begin() + static_cast<long>(at + h.size())));
      at += h.size();
    }
    unsaved_.clear();
    if (at < all.size()) {  // rewrite without the torn tail
      std::ofstream out(dir_ + "/records.bin", std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(all.data()), static_cast<std::streamsize>(at));
    }
  }
  std::ifstream cin(dir_ + "/coverage.txt");
  std::string line;
  size_t n = 0;
  while (std::getline(cin, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    uint64_t a = 0, b = 0;
    // Two numbers and nothing after them (trailing whitespace, a CR, is fine).
    if (!(ls >> a >> b) || !(ls >> std::ws).eof() || a > b || b > 0xFFFFFFFFu)
      throw InputError(dir_ + "/coverage.txt:" + std::to_string(n) + ": not 'FROM TO'");
    coverage_.add(static_cast<uint32_t>(a), static_cast<uint32_t>(b));
  }
}

bool DownlinkArchive::add_record(const Bytes& record) {
  RecordHeader h;
  const uint8_t* payload = nullptr;
  if (!decode_record(record.data(), record.size(), h, &payload) || h.size() != record.size()) return false;
  const auto it = records_.find(h.seq);
  if (it != records_.end()) {
    if (it->second != record) ++conflicts_;
    return it->second == record;
  }
  records_.emplace(h.seq, record);
  unsaved_.push_back(h.seq);
  return true;
}

void DownlinkArchive::add_coverage(uint32_t from, uint32_t to) { coverage_.add(from, to); }

void DownlinkArchive::save() {
  {
    std::ofstream out(dir_ + "/records.bin", std::ios::binary | std::ios::app);
    if (!out) throw IoError(dir_ + "/records.bin: cannot write: " + std::strerror(errno));
    for (uint32_t seq : unsaved_) {
      const Bytes& b = records_.at(seq);
      out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    }
    out.flush();
    if (!out) throw IoError(dir_ + "/records.bin: write failed");
  }
  unsaved_.clear();
  const std::string tmp = dir_ + "/coverage.txt.tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "# sequence ranges the satellite reported complete (inclusive)\n";
    for (const auto& [a, b] : coverage_.ranges()) out << a << ' ' << b << '\n';
    out.flush();
    if (!out) throw IoError(tmp + ": write failed");
  }
  fs::rename(tmp, dir_ + "/coverage.txt");
}

namespace {

std::string csv_text(const char* s, size_t n) {
  std::string t = "\"";
  for (size_t i = 0; i < n; ++i) {
    const char c = s[i];
    if (c == '"') t += "\"\"";
    else if (static_cast<unsigned char>(c) < 0x20) t += ' ';
    else t += c;
  }
  return t + "\"";
}

std::string opaque_row(const RecordHeader& h, const uint8_t* p) {
  std::ostringstream raw;
  raw << h.seq << ',' << h.timestamp_ms << ',' << unsigned(h.type) << ',' << unsigned(h.length) << ','
      << to_hex(p, h.length);
  return raw.str();
}

}  // namespace

std::string record_csv_header(uint8_t type) {
  switch (static_cast<RecordType>(type)) {
    case RecordType::power_sample:
      return "seq,t_ms,battery_mv,battery_ma,solar_mv,solar_ma,bus_mv,battery_temp_cc,mode,flags";
    case RecordType::dosimeter:
      return "seq,t_ms,channel,flags,raw_mv,dose_ugy,sensor_temp_cc,rate_ugy_per_h";
    case RecordType::event: return "seq,t_ms,code,severity,source,arg0,arg1,text";
    case RecordType::nav_state:
      return "seq,t_ms,gps_ms,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,drag_b,srp_c,var_x,var_y,var_z,var_vx,var_vy,var_vz,"
             "var_b,var_c,fixes,rejected";
    default: return "seq,t_ms,type,length,payload_hex";
  }
}

std::string record_csv_row(const Bytes& record, bool* typed) {
  RecordHeader h;
  const uint8_t* p = nullptr;
  if (typed) *typed = false;
  if (!decode_record(record.data(), record.size(), h, &p)) return {};
  if (typed) *typed = true;
  std::ostringstream o;
  o << h.seq << ',' << h.timestamp_ms << ',';
  switch (static_cast<RecordType>(h.type)) {
    case RecordType::power_sample: {
      PowerSample s;
      if (!decode_power_sample(p, h.length, s)) break;
      o << s.battery_mv << ',' << s.battery_ma << ',' << s.solar_mv << ',' << s.solar_ma << ',' << s.bus_mv
        << ',' << s.battery_temp_cc << ',' << unsigned(s.mode) << ',' << unsigned(s.flags);
      return o.str();
    }
    case RecordType::dosimeter: {
      DosimeterSample d;
      if (!decode_dosimeter_sample(p, h.length, d)) break;
      o << unsigned(d.channel) << ',' << unsigned(d.flags) << ',' << d.raw_mv << ',' << d.dose_ugy << ','
        << d.sensor_temp_cc << ',' << d.rate_ugy_per_h;
      return o.str();
    }
    case RecordType::event: {
      EventRecord e;
      if (!decode_event(p, h.length, e)) break;
      o << e.code << ',' << unsigned(e.severity) << ',' << unsigned(e.source) << ',' << e.arg0 << ',' << e.arg1
        << ',' << csv_text(e.text, e.text_len);
      return o.str();
    }
    case RecordType::nav_state: {
      NavStateRecord n;
      if (!decode_nav_state(p, h.length, n)) break;
      o << n.gps_ms;
      for (int32_t c : n.pos_cm) o << ',' << c / 100.0;
      for (int32_t c : n.vel_mm_s) o << ',' << c / 1000.0;
      o << ',' << n.drag_b << ',' << n.srp_c;
      for (float v : n.variance) o << ',' << v;
      o << ',' << n.fixes << ',' << n.rejected;
      return o.str();
    }
    default: return opaque_row(h, p);  // the opaque types' table has these columns
  }
  if (typed) *typed = false;  // its decoder refused it
  return opaque_row(h, p);
}

std::vector<std::pair<std::string, size_t>> DownlinkArchive::write_csvs() const {
  // One table per type; a record whose payload its type's decoder refuses
  // goes to <type>_undecoded.csv with the opaque columns (the bytes, not a
  // guess), so no table mixes layouts.
  std::map<std::string, std::pair<std::string, std::vector<std::string>>> tables;  // name -> header, rows
  for (const auto& [seq, b] : records_) {
    const auto type = static_cast<uint8_t>(b[0] & 0x0F);
    bool typed = true;
    std::string row = record_csv_row(b, &typed);
    const std::string name = record_type_name(type) + (typed ? "" : "_undecoded");
    auto& t = tables[name];
    if (t.first.empty()) t.first = typed ? record_csv_header(type) : record_csv_header(0);
    t.second.push_back(std::move(row));
  }
  std::vector<std::pair<std::string, size_t>> written;
  for (const auto& [name, table] : tables) {
    const std::string file = dir_ + "/" + name + ".csv";
    const std::string tmp = file + ".tmp";
    {
      std::ofstream out(tmp, std::ios::trunc);
      out << table.first << '\n';
      for (const std::string& r : table.second) out << r << '\n';
      out.flush();
      if (!out) throw IoError(tmp + ": write failed");
    }
    fs::rename(tmp, file);
    written.emplace_back(name + ".csv", table.second.size());
  }
  return written;
}

}  // namespace swarmsat::ground
