#include "ground/key_file.hpp"

#include <fstream>
#include <sstream>

#include "ground/error.hpp"

namespace swarmsat::ground {

Key::~Key() {
  volatile uint8_t* p = bytes_.data();
  for (size_t i = 0; i < bytes_.size(); ++i) p[i] = 0;
}

Key parse_key_text(std::string_view text, const std::string& name) {
  Bytes key;
  int line_no = 0;
  int high = -1;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    ++line_no;
    start = end + 1;
    // As cmake/command_key.cmake reads it: '#' to the end of the line is a comment.
    const std::string_view t = line.substr(0, line.find('#'));
    for (char c : t) {
      if (c == ' ' || c == '\t' || c == '\r') continue;
      int v = -1;
      if (c >= '0' && c <= '9') v = c - '0';
      if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
      if (c >= 'A' && c <= 'F') v = c - 'A' + 10;
      if (v < 0)
        throw InputError(
            name + ":" + std::to_string(line_no) +
            ": not a hex digit in the key (only hex digits, whitespace and # comments)");
      if (high < 0) {
        high = v;
      } else {
        key.push_back(static_cast<uint8_t>(high << 4 | v));
        high = -1;
      }
    }
  }
  if (high >= 0) throw InputError(name + ": an odd number of hex digits in the key");
  if (key.size() < kKeyMinBytes || key.size() > kKeyMaxBytes)
    throw InputError(name + ": the key is " + std::to_string(key.size()) + " bytes; it must be " +
                     std::to_string(kKeyMinBytes) + ".." + std::to_string(kKeyMaxBytes) +
                     " (32 random bytes recommended)");
  Key k(std::move(key), name);
  return k;
}

Key load_key_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the key file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the key file");
  std::string text = ss.str();
  Key k = parse_key_text(text, path);
  for (char& c : text) c = 0;  // do not leave the key's text in freed memory
  return k;
}

}  // namespace swarmsat::ground
