// Fuzz target: firmware/app/config_parse.{hpp,cpp}, the "key=value" string a
// node gets in HELLO_ACK.
//
// Input: [name_cap] [text...]. The text is parsed from a NUL-terminated heap
// copy of exactly its size, into a name buffer of exactly name_cap bytes
// (0: no buffer). Checked: no out-of-bounds access; at most one result per
// token; cfg.name is the default or the caller's buffer, NUL-terminated inside
// it; values that are range-checked stay in range.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>

#include "firmware/app/config_parse.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace swarmsat::app;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const size_t cap = data[0] % 40;
  const size_t len = size - 1;
  std::unique_ptr<char[]> text(new char[len + 1]);
  std::memcpy(text.get(), data + 1, len);
  text[len] = 0;
  std::unique_ptr<char[]> name(cap ? new char[cap] : nullptr);
  if (cap) std::memset(name.get(), 'X', cap);

  AppConfig cfg;
  const AppConfig defaults;
  const ConfigParseResult r = parse_config(text.get(), cfg, name.get(), cap);

  // Tokens are what lies between spaces (a NUL inside the input ends the text).
  const size_t tlen = std::strlen(text.get());
  size_t tokens = 0;
  for (size_t i = 0; i < tlen; ++i)
    if (text[i] != ' ' && (i == 0 || text[i - 1] == ' ')) ++tokens;
  FUZZ_CHECK(r.applied + r.rejected <= tokens);
  if (tlen > 0 && tokens > 0) FUZZ_CHECK(r.applied + r.rejected >= 1);

  if (cfg.name != defaults.name) {
    FUZZ_CHECK(cap > 0 && cfg.name == name.get());
    FUZZ_CHECK(::strnlen(name.get(), cap) < cap);
    FUZZ_CHECK(std::strlen(cfg.name) > 0);
  }
  FUZZ_CHECK(cfg.heartbeat_period_s > 0 && cfg.heartbeat_period_s <= 4294);
  FUZZ_CHECK(cfg.health_period_ms > 0 && cfg.health_period_ms <= 4294000);
  FUZZ_CHECK(cfg.battery_sample_s > 0);
  FUZZ_CHECK(cfg.watchdog_timeout_ms > 0);

  // The null text is the empty configuration.
  AppConfig c2;
  const ConfigParseResult z = parse_config(nullptr, c2, name.get(), cap);
  FUZZ_CHECK(z.applied == 0 && z.rejected == 0);
  return 0;
}
