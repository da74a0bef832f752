#include "ground/record_types.hpp"

#include <sstream>

#include "firmware/log/log_record.hpp"
#include "ground/error.hpp"

namespace swarmsat::ground {

std::string record_type_name(uint8_t type) {
  using flight_log::RecordType;
  switch (static_cast<RecordType>(type)) {
    case RecordType::gps_fix: return "gps_fix";
    case RecordType::ranging: return "ranging";
    case RecordType::crosslink_stats: return "crosslink_stats";
    case RecordType::dosimeter: return "dosimeter";
    case RecordType::power_sample: return "power_sample";
    case RecordType::event: return "event";
    case RecordType::nav_state: return "nav_state";
  }
  return "type" + std::to_string(type);
}

uint16_t parse_record_types(const std::string& list) {
  if (list == "all") return flight_log::kAllTypes;
  uint16_t mask = 0;
  std::stringstream in(list);
  std::string word;
  while (std::getline(in, word, ',')) {
    bool found = false;
    for (uint8_t t = 1; t <= flight_log::kMaxRecordType && !found; ++t) {
      if (word == record_type_name(t) || word == std::to_string(t)) {
        mask = static_cast<uint16_t>(mask | flight_log::type_bit(t));
        found = true;
      }
    }
    if (!found)
      throw InputError("unknown record type '" + word +
                       "' (all, or a list of gps_fix, ranging, crosslink_stats, dosimeter, "
                       "power_sample, event, or numbers 1..15)");
  }
  if (mask == 0) throw InputError("no record type given (all, or a comma-separated list)");
  return mask;
}

}  // namespace swarmsat::ground
