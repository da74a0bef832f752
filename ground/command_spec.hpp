// An operator's command as words ("set-param beacon_period_s 60") turned
// into a command id and argument bytes, checked against the firmware's own
// tables (comms::validate_command) before anything is signed.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ground/bytes.hpp"

namespace swarmsat::ground {

struct CommandRequest {
  uint8_t command_id = 0;
  Bytes args;
  std::string text;  // the words, for logs and messages
};

// Source of "now" for `time-sync now`, in ms since the Unix epoch; empty
// when "now" is not allowed (the station: simulated time has no epoch).
using NowMs = std::function<uint64_t()>;
uint64_t wall_clock_ms();

// Parses the words (command name first). Names: ping, set-mode MODE,
// set-param NAME VALUE, time-sync UNIX_MS|now, telemetry [SELECTOR],
// reboot-arm, reboot-confirm (the table's own names, e.g. set_parameter,
// are accepted too). Throws InputError naming the word and the bound.
CommandRequest parse_command_words(const std::vector<std::string>& words, const NowMs& now);

// The operator's name of a command id ("set-param"), or "0xNN".
std::string command_name(uint8_t command_id);

// One line per command for --help.
std::string command_synopsis();

}  // namespace swarmsat::ground
