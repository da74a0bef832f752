// The operator's script for `station` (grammar: docs/operator.md):
//
//   on-beacon SAT N +DELAY ACTION   after the Nth beacon heard from SAT, DELAY later
//   at SECONDS SAT ACTION           at the first message at or after that simulated time
//   now SAT ACTION                  at the next message (for lines typed on stdin)
//   ACTION := COMMAND [ARGS...] [--key FILE] [--seq N] | replay | raw HEX
//
// Parsing is strict: every error names its line, and a script file is
// parsed completely before the tool connects.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ground/bytes.hpp"
#include "ground/command_spec.hpp"
#include "ground/key_file.hpp"

namespace swarmsat::ground {

enum class Trigger { on_beacon, at, now };
enum class ActionKind { command, replay, raw };

struct Action {
  std::string where;  // "FILE:LINE"
  std::string text;   // the line, without its comment
  Trigger trigger = Trigger::now;
  uint8_t satellite_id = 0;
  uint32_t beacon_n = 0;  // on_beacon: the Nth beacon (1-based)
  double delay_ms = 0;    // on_beacon: the tx delay after the beacon's t_us
  uint64_t at_us = 0;     // at: simulated time
  ActionKind kind = ActionKind::command;
  CommandRequest command;       // kind command
  Bytes raw;                    // kind raw
  std::optional<Key> key;       // --key: this line signs with another key
  std::optional<uint32_t> seq;  // --seq: this sequence (must exceed the stored one)
  bool fired = false;
};

// What the tool was started with, so that a line that cannot be carried
// out (a command without a sequence file) is refused when it is parsed.
struct ScriptContext {
  bool have_key = false;
  bool have_seq_file = false;
};

// One line; nullopt for blank and comment lines. Throws InputError
// ("WHERE: message").
std::optional<Action> parse_script_line(std::string_view line, const std::string& where,
                                        const ScriptContext& ctx);

// A whole script; every bad line is reported (one InputError listing all).
std::vector<Action> parse_script(std::string_view text, const std::string& name,
                                 const ScriptContext& ctx);
std::vector<Action> load_script_file(const std::string& path, const ScriptContext& ctx);

}  // namespace swarmsat::ground
