// What a packet is and everything it says, as JSON (field names as in
// the schema tables of firmware/comms/beacon.hpp and docs/formats/).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ground/bytes.hpp"
#include "ground/key_file.hpp"

namespace swarmsat::ground {

using Json = nlohmann::ordered_json;  // keeps the schema's field order

// kind, by the first rule that holds:
//   beacon   45 bytes, byte 0 = 0xFF (broadcast)
//   downlink_data, downlink_poll, downlink_ack   the bulk downlink's frames
//            (docs/formats/downlink.md; an ack's tag checked when `key` is given)
//   reply    23..87 bytes whose tag verifies with the ack key of `key`
//   command  a well-formed command frame (tag checked when `key` is given)
//   unknown  anything else ("reason" says why)
// Never throws for any bytes (the fuzz target checks it).
Json decode_packet(const Bytes& packet, const Key* key);

// The beacon fields alone (kind beacon), in schema order; the check byte is
// verified, and the fields are decoded even when it is wrong (check_ok false).
Json decode_beacon_json(const uint8_t* p, size_t len);

// A human table of decode_packet()'s output, one "name  value" line per field.
std::string format_text(const Json& decoded);

}  // namespace swarmsat::ground
