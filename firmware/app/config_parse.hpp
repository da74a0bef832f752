// Parses a node's configuration string, "key=value key=value", into an
// AppConfig. Hosts and the QEMU image get it from the simulator's HELLO_ACK;
// a board could keep one in flash. Unknown keys and bad values are counted,
// never fatal: the defaults stay.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/app/board.hpp"

namespace swarmsat::app {

struct ConfigParseResult {
  unsigned applied = 0;
  unsigned rejected = 0;  // unknown key or malformed value
};

// len decimal digits, the whole of them, to a u32 (false on anything else
// or an overflow).
bool parse_u32(const char* s, size_t len, uint32_t& out);

// `name_buf` receives the value of name= (the AppConfig keeps a pointer to it).
ConfigParseResult parse_config(const char* text, AppConfig& cfg, char* name_buf, size_t name_cap);

}  // namespace swarmsat::app
