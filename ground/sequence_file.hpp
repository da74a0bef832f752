// The ground's command sequence numbers: per satellite id, the last number
// used, in a text file ("0x3a 17" lines; docs/operator.md). A number is
// taken under an exclusive lock (flock on PATH.lock, a file that is never
// renamed) and written back atomically (temp file, fsync, rename, fsync of
// the directory) before the caller may use it, so no number is ever handed
// out twice, even across a crash or by two tools at once.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace swarmsat::ground {

using SequenceMap = std::map<uint8_t, uint32_t>;

// Parses the file's text. Throws InputError("NAME:LINE: ...") for anything
// but comment lines, blank lines and "0xID N" lines with distinct ids, and
// for an empty text (the tool never writes one; it would mean the file was
// damaged, and starting again at 1 would reuse numbers).
SequenceMap parse_sequence_text(std::string_view text, const std::string& name);
std::string format_sequence_text(const SequenceMap& m);

// Takes the next sequence number for `satellite_id` from the file at `path`
// (stored + 1, or `requested` when given, which must be greater than the
// stored one), writes it back and returns it. A missing file starts at 1 and
// is created. Throws InputError (corrupt file, requested <= stored, the
// number space exhausted) or IoError (lock, write, fsync, rename).
uint32_t take_sequence(const std::string& path, uint8_t satellite_id,
                       std::optional<uint32_t> requested = std::nullopt);

// Reads the file without taking anything (0 for a satellite not in it).
// Throws as above; a missing file reads as empty.
SequenceMap read_sequence_file(const std::string& path);

}  // namespace swarmsat::ground
