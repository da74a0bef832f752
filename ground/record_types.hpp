// The flight log's record types by name, for the operator: the downlink
// command's type list and the CSV file names (docs/formats/log-records.md).
#pragma once
#include <cstdint>
#include <string>

namespace swarmsat::ground {

// "gps_fix", "ranging", "crosslink_stats", "dosimeter", "power_sample",
// "event"; "type7" .. "type15" for the reserved ones.
std::string record_type_name(uint8_t type);

// "all", or a comma-separated list of names or numbers 1..15, to the
// flight_log::type_bit() mask. Throws InputError naming what is wrong.
uint16_t parse_record_types(const std::string& list);

}  // namespace swarmsat::ground
