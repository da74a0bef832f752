#include "ground/script.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "ground/error.hpp"

namespace swarmsat::ground {
namespace {

std::vector<std::string> split_words(std::string_view s) {
  std::vector<std::string> w;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) w.emplace_back(s.substr(i, j - i));
    i = j;
  }
  return w;
}

// A '#' at the start or after a blank starts a comment.
std::string_view strip_comment(std::string_view line) {
  for (size_t i = 0; i < line.size(); ++i)
    if (line[i] == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t'))
      return line.substr(0, i);
  return line;
}

// Decimal with an optional fraction: "500", "0.5". No sign, no exponent.
double parse_decimal(const std::string& s, double max, const std::string& what) {
  bool dot = false, digit = false;
  for (char c : s) {
    if (c == '.' && !dot) {
      dot = true;
    } else if (c >= '0' && c <= '9') {
      digit = true;
    } else {
      throw InputError(what + ": not a number: '" + s + "'");
    }
  }
  if (!digit) throw InputError(what + ": not a number: '" + s + "'");
  double v = 0;
  try {
    v = std::stod(s);
  } catch (const std::exception&) {
    throw InputError(what + ": out of range: '" + s + "'");
  }
  if (v > max)
    throw InputError(what + ": " + s + " is more than " +
                     std::to_string(static_cast<uint64_t>(max)));
  return v;
}

uint8_t parse_sat(const std::string& s) {
  return static_cast<uint8_t>(parse_uint(s, 0xFF, "satellite id"));
}

constexpr double kMaxDelayMs = 86400e3;  // a day: longer is surely a typo
constexpr double kMaxAtSeconds = 3.2e7;  // about a year of simulated time

// "+500", "+500ms", "+1.5s" -> milliseconds.
double parse_delay(const std::string& s) {
  if (s.empty() || s[0] != '+')
    throw InputError("delay: expected +MS (e.g. +500, +500ms, +15s), got '" + s + "'");
  std::string num = s.substr(1);
  double scale = 1;
  if (num.size() > 2 && num.compare(num.size() - 2, 2, "ms") == 0) {
    num.resize(num.size() - 2);
  } else if (num.size() > 1 && num.back() == 's') {
    num.pop_back();
    scale = 1000;
  }
  return parse_decimal(num, kMaxDelayMs / scale, "delay") * scale;
}

}  // namespace

std::optional<Action> parse_script_line(std::string_view line, const std::string& where,
                                        const ScriptContext& ctx) {
  const std::string_view body = trim(strip_comment(line));
  if (body.empty()) return std::nullopt;
  Action a;
  a.where = where;
  a.text = std::string(body);
  try {
    std::vector<std::string> w = split_words(body);
    size_t i = 0;
    auto need = [&](const char* what) -> const std::string& {
      if (i >= w.size()) throw InputError(std::string("missing ") + what);
      return w[i++];
    };
    const std::string& trig = need("trigger");
    if (trig == "on-beacon") {
      a.trigger = Trigger::on_beacon;
      a.satellite_id = parse_sat(need("satellite id"));
      a.beacon_n =
          static_cast<uint32_t>(parse_uint(need("beacon number N"), UINT32_MAX, "beacon number"));
      if (a.beacon_n == 0) throw InputError("beacon number: counts from 1");
      a.delay_ms = parse_delay(need("delay (+MS)"));
    } else if (trig == "at") {
      a.trigger = Trigger::at;
      const double s = parse_decimal(need("time (simulated seconds)"), kMaxAtSeconds, "time");
      a.at_us = static_cast<uint64_t>(std::llround(s * 1e6));
      a.satellite_id = parse_sat(need("satellite id"));
    } else if (trig == "now") {
      a.trigger = Trigger::now;
      a.satellite_id = parse_sat(need("satellite id"));
    } else {
      throw InputError("unknown trigger '" + trig + "' (on-beacon, at, now)");
    }

    // Options of the action may stand anywhere after the trigger.
    std::vector<std::string> words;
    while (i < w.size()) {
      const std::string& x = w[i++];
      if (x == "--key") {
        a.key = load_key_file(need("key file after --key"));
      } else if (x == "--seq") {
        const uint64_t n = parse_uint(need("number after --seq"), UINT32_MAX, "--seq");
        if (n == 0) throw InputError("--seq: sequence numbers start at 1");
        a.seq = static_cast<uint32_t>(n);
      } else if (x.size() > 1 && x[0] == '-' && x[1] == '-') {
        throw InputError("unknown option '" + x + "' (--key FILE, --seq N)");
      } else {
        words.push_back(x);
      }
    }
    if (words.empty()) throw InputError("missing the action (a command, replay, or raw HEX)");
    if (words[0] == "replay" || words[0] == "raw") {
      a.kind = words[0] == "replay" ? ActionKind::replay : ActionKind::raw;
      if (a.key || a.seq)
        throw InputError(words[0] + " sends bytes as they are: --key and --seq do not apply");
      if (a.kind == ActionKind::replay && words.size() != 1)
        throw InputError("replay takes no arguments");
      if (a.kind == ActionKind::raw) {
        if (words.size() < 2) throw InputError("raw: missing HEX");
        std::string hex;
        for (size_t k = 1; k < words.size(); ++k) hex += words[k];
        a.raw = parse_hex(hex);
        if (a.raw.size() > 255) throw InputError("raw: more than 255 bytes");
      }
    } else {
      a.kind = ActionKind::command;
      a.command = parse_command_words(words, nullptr);  // no "now": simulated time has no date
      if (!ctx.have_seq_file)
        throw InputError("a command needs --seq-file (the tool's sequence numbers)");
      if (!ctx.have_key && !a.key)
        throw InputError("a command needs --key (or --key FILE on its line)");
    }
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  return a;
}

std::vector<Action> parse_script(std::string_view text, const std::string& name,
                                 const ScriptContext& ctx) {
  std::vector<Action> out;
  std::string errors;
  int line_no = 0;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++line_no;
    try {
      auto a = parse_script_line(text.substr(start, end - start),
                                 name + ":" + std::to_string(line_no), ctx);
      if (a) out.push_back(std::move(*a));
    } catch (const InputError& e) {
      errors += (errors.empty() ? "" : "\n") + std::string(e.what());
    }
    start = end + 1;
  }
  if (!errors.empty()) throw InputError(errors);
  return out;
}

std::vector<Action> load_script_file(const std::string& path, const ScriptContext& ctx) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the script");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_script(ss.str(), path, ctx);
}

}  // namespace swarmsat::ground
