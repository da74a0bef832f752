// swarmsat-ground gps-replay: a captured SkyTraq receiver byte stream (raw
// bytes as the UART delivers them, NMEA and binary mixed) fed through the
// flight GPS driver (firmware/drivers/gps) over a UART that serves the file,
// one JSON line per committed record, and a summary with every rejection
// reason. docs/operator.md §7 and docs/formats/gps.md.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <string>

#include "firmware/drivers/gps/gps_parser.hpp"
#include "ground/bytes.hpp"
#include "ground/decode.hpp"

namespace swarmsat::ground {

// The stream after the '#' comment lines at the top (each up to and
// including its '\n'). Bytes after the first line that is not a comment
// are returned as they are, '#' or not.
Bytes strip_capture_comments(const Bytes& file);

// One record as JSON: source, validity, fix mode, satellites, the time
// (GPS week/TOW or UTC), position and velocity in the fields the stream
// gave, DOPs that are present, and end_offset: the byte offset just after
// the byte that committed it (the end of its frame; for an NMEA epoch
// closed by the next one, the end of that next sentence).
Json gps_fix_json(const drivers::GpsFix& fix, uint64_t end_offset);

struct GpsReplaySummary {
  drivers::GpsCounters parser;
  uint64_t comment_bytes = 0;
};

// Replays `stream` (comments already stripped), one JSON line per record
// to `out`; offsets count from `base_offset` (the comments' length, so they
// are offsets in the file). Never throws for any bytes.
GpsReplaySummary replay_gps_stream(const Bytes& stream, std::ostream& out, uint64_t base_offset = 0);

// "N bytes, ...; rejected: reason=count ..." for stderr.
std::string format_gps_summary(const std::string& name, const GpsReplaySummary& s);

}  // namespace swarmsat::ground
