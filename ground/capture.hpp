// Where decode's packets come from: command-line text, or capture lines
// (hex, base64, or the JSON lines `station` logs and the simulator sends,
// taking their "hex").
#pragma once
#include <optional>
#include <string>
#include <string_view>

#include "ground/bytes.hpp"
#include "ground/decode.hpp"

namespace swarmsat::ground {

struct InputPacket {
  Bytes bytes;
  Json meta;  // from a JSON line: t_us, t_s, station, rssi_dbm, snr_db, crc_ok (else null)
};

// One capture line. nullopt for lines that hold no received packet: blank,
// '#' comments, JSON lines whose "type" is not "rx" (a log's hello, sent,
// tx, refused, end lines). Throws InputError for anything else that is not
// a packet (bad hex/base64, bad JSON, an rx line without "hex").
std::optional<InputPacket> parse_capture_line(std::string_view line, TextEncoding enc);

}  // namespace swarmsat::ground
