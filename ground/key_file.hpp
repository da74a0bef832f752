// The command key file, the format the flight build reads too
// (cmake/command_key.cmake): hex digits, whitespace ignored, '#' to the end
// of its line a comment, 16..64 bytes once decoded (docs/operator.md).
#pragma once
#include <string>
#include <string_view>

#include "firmware/comms/command_frame.hpp"
#include "ground/bytes.hpp"

namespace swarmsat::ground {

inline constexpr size_t kKeyMinBytes = comms::kCommandMinKeySize;  // 16
inline constexpr size_t kKeyMaxBytes = 64;  // one HMAC block: longer keys would be hashed first

// A key held by the tool; wiped when destroyed.
class Key {
 public:
  Key() = default;
  explicit Key(Bytes b, std::string source) : bytes_(std::move(b)), source_(std::move(source)) {}
  Key(const Key&) = default;
  Key& operator=(const Key&) = default;
  ~Key();
  comms::KeyRef ref() const { return {bytes_.data(), bytes_.size()}; }
  size_t size() const { return bytes_.size(); }
  const std::string& source() const { return source_; }  // the file it came from

 private:
  Bytes bytes_;
  std::string source_;
};

// Parses key text; `name` is used in messages ("FILE:LINE: ..."). Throws InputError.
Key parse_key_text(std::string_view text, const std::string& name);
// Reads and parses a key file. Throws InputError (missing, unreadable, bad).
Key load_key_file(const std::string& path);

}  // namespace swarmsat::ground
