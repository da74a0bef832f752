#include "ground/cli.hpp"

#include <fcntl.h>
#include <sys/random.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <set>

#include "ground/capture.hpp"
#include "ground/command_spec.hpp"
#include "ground/decode.hpp"
#include "ground/downlink.hpp"
#include "ground/error.hpp"
#include "ground/gps_replay.hpp"
#include "ground/key_file.hpp"
#include "ground/record_types.hpp"
#include "ground/script.hpp"
#include "ground/sign.hpp"
#include "ground/station.hpp"

namespace swarmsat::ground {
namespace {

struct Args {
  std::map<std::string, std::string> values;
  std::set<std::string> flags;
  std::vector<std::string> positional;
  std::optional<std::string> get(const std::string& k) const {
    const auto it = values.find(k);
    return it == values.end() ? std::nullopt : std::optional<std::string>(it->second);
  }
  bool has(const std::string& f) const { return flags.count(f) != 0; }
};

// Options may stand anywhere ("--opt VALUE" or "--opt=VALUE"); "--" ends them.
Args parse_args(const std::vector<std::string>& a, size_t from,
                const std::set<std::string>& with_value, const std::set<std::string>& flags) {
  Args r;
  bool options = true;
  for (size_t i = from; i < a.size(); ++i) {
    const std::string& w = a[i];
    if (options && w == "--") {
      options = false;
      continue;
    }
    if (!options || w.size() < 2 || w.compare(0, 2, "--") != 0) {
      r.positional.push_back(w);
      continue;
    }
    std::string name = w, value;
    bool inline_value = false;
    if (const size_t eq = w.find('='); eq != std::string::npos) {
      name = w.substr(0, eq);
      value = w.substr(eq + 1);
      inline_value = true;
    }
    if (with_value.count(name)) {
      if (!inline_value) {
        if (i + 1 >= a.size()) throw InputError(name + ": missing its value");
        value = a[++i];
      }
      if (!r.values.emplace(name, value).second) throw InputError(name + ": given twice");
    } else if (flags.count(name) && !inline_value) {
      r.flags.insert(name);
    } else {
      throw InputError("unknown option '" + w + "' (see --help)");
    }
  }
  return r;
}

std::string require(const Args& a, const std::string& k) {
  const auto v = a.get(k);
  if (!v || v->empty()) throw InputError(k + " is required (see --help)");
  return *v;
}

std::string join(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) {
    if (!s.empty()) s += ' ';
    s += x;
  }
  return s;
}

// ------------------------------------------------------------------ decode

int cmd_decode(const Args& a, Streams io) {
  std::optional<Key> key;
  if (auto k = a.get("--key")) key = load_key_file(*k);
  if (a.has("--hex") && a.has("--base64"))
    throw InputError("--hex and --base64 exclude each other");
  const TextEncoding enc = a.has("--hex")      ? TextEncoding::hex
                           : a.has("--base64") ? TextEncoding::base64
                                               : TextEncoding::automatic;
  const bool text = a.has("--text");
  int rc = kExitOk;
  // `line` is the packet's line in a capture (0 for an argument).
  auto emit = [&](const InputPacket& p, int line, const std::string& where) {
    Json j = p.meta.is_object() ? p.meta : Json::object();
    if (line > 0) j["line"] = line;
    const Json d = decode_packet(p.bytes, key ? &*key : nullptr);
    for (auto it = d.begin(); it != d.end(); ++it) j[it.key()] = *it;
    if (text) {
      io.out << (line > 0 ? where + ":" + std::to_string(line) + ": " : "") << format_text(j) << "\n";
    } else {
      io.out << j.dump() << "\n";
    }
  };

  const auto file = a.get("--file");
  if (file && !a.positional.empty())
    throw InputError("give the packet as an argument or --file, not both");
  if (!a.positional.empty()) {
    // The words of one packet ("ff 3a 07 ..." split by the shell).
    const auto p = parse_capture_line(join(a.positional), enc);
    if (!p) throw InputError("no packet in the argument");
    emit(*p, 0, "");
    return rc;
  }
  std::ifstream fin;
  if (file) {
    fin.open(*file, std::ios::binary);
    if (!fin) throw InputError(*file + ": cannot read the capture file");
  }
  std::istream& in = file ? fin : io.in;
  const std::string name = file ? *file : "stdin";
  std::string line;
  int n = 0, packets = 0;
  while (std::getline(in, line)) {
    ++n;
    try {
      if (const auto p = parse_capture_line(line, enc)) {
        emit(*p, n, name);
        ++packets;
      }
    } catch (const InputError& e) {
      // Report and go on: the rest of a long capture still decodes.
      io.err << "swarmsat-ground decode: " << name << ":" << n << ": " << e.what() << "\n";
      rc = kExitBadInput;
    }
  }
  if (in.bad()) throw InputError(name + ": read error");
  if (packets == 0 && rc == kExitOk) {
    io.err << "swarmsat-ground decode: " << name << ": no packets\n";
    rc = kExitBadInput;
  }
  return rc;
}

// -------------------------------------------------------------------- sign

int cmd_sign(const Args& a, Streams io) {
  const Key key = load_key_file(require(a, "--key"));
  const std::string seq_file = require(a, "--seq-file");
  const auto sat = static_cast<uint8_t>(parse_uint(require(a, "--sat"), 0xFF, "--sat"));
  std::optional<uint32_t> seq;
  if (auto s = a.get("--seq")) {
    seq = static_cast<uint32_t>(parse_uint(*s, UINT32_MAX, "--seq"));
    if (*seq == 0) throw InputError("--seq: sequence numbers start at 1");
  }
  // Checked against the firmware's tables before a number is taken.
  const CommandRequest cmd = parse_command_words(a.positional, wall_clock_ms);
  const SignedFrame f = sign_command(sat, cmd, key, seq_file, seq);  // sequence on disk from here
  if (auto out = a.get("--out")) {
    std::ofstream o(*out, std::ios::binary | std::ios::trunc);
    o.write(reinterpret_cast<const char*>(f.bytes.data()),
            static_cast<std::streamsize>(f.bytes.size()));
    o.close();
    if (!o)
      throw IoError(*out + ": cannot write the frame (sequence " + std::to_string(f.sequence) +
                    " is used up)");
  } else {
    io.out << to_hex(f.bytes) << "\n";
    io.out.flush();
  }
  io.err << "signed '" << cmd.text << "' for " << sat_hex(sat) << ": sequence " << f.sequence
         << ", " << f.bytes.size() << " bytes\n";
  return kExitOk;
}

// ----------------------------------------------------------------- station

int cmd_station(const Args& a, Streams io) {
  StationConfig cfg;
  if (auto k = a.get("--key")) cfg.key = load_key_file(*k);
  if (auto s = a.get("--seq-file")) cfg.seq_file = *s;
  StationRun run;
  run.socket_path = require(a, "--socket");
  if (auto t = a.get("--connect-timeout"))
    run.connect_timeout_s = static_cast<double>(parse_uint(*t, 3600, "--connect-timeout"));
  if (!a.positional.empty())
    throw InputError("station: unexpected argument '" + a.positional[0] + "'");
  const ScriptContext ctx{cfg.key.has_value(), !cfg.seq_file.empty()};
  if (auto s = a.get("--script")) {
    cfg.actions = load_script_file(*s, ctx);  // every line checked before connecting
  } else {
    run.read_stdin = true;
    run.stdin_fd = io.stdin_fd;
  }
  std::ofstream log_file;
  if (auto l = a.get("--log")) {
    log_file.open(*l, std::ios::trunc);
    if (!log_file) throw InputError(*l + ": cannot write the log");
  }
  StationSession session(std::move(cfg), a.get("--log") ? log_file : io.out, io.err);
  return run_station(run, session, io.err);
}

// ---------------------------------------------------------------- downlink

int cmd_downlink(const Args& a, Streams io) {
  DownlinkToolConfig cfg(load_key_file(require(a, "--key")));
  cfg.seq_file = require(a, "--seq-file");
  cfg.satellite_id = static_cast<uint8_t>(parse_uint(require(a, "--sat"), 0xFF, "--sat"));
  cfg.out_dir = require(a, "--out");
  if (auto t = a.get("--types")) cfg.types = parse_record_types(*t);
  if (auto v = a.get("--from-seq")) cfg.seq_first = static_cast<uint32_t>(parse_uint(*v, UINT32_MAX, "--from-seq"));
  if (auto v = a.get("--to-seq")) cfg.seq_last = static_cast<uint32_t>(parse_uint(*v, UINT32_MAX, "--to-seq"));
  if (auto v = a.get("--from-time")) cfg.t_first_s = static_cast<uint32_t>(parse_uint(*v, UINT32_MAX, "--from-time"));
  if (auto v = a.get("--to-time")) cfg.t_last_s = static_cast<uint32_t>(parse_uint(*v, UINT32_MAX, "--to-time"));
  if (auto v = a.get("--after-s")) cfg.after_s = static_cast<double>(parse_uint(*v, UINT32_MAX, "--after-s"));
  if (auto v = a.get("--max-sessions"))
    cfg.max_sessions = static_cast<uint32_t>(parse_uint(*v, 100000, "--max-sessions"));
  if (cfg.seq_last && *cfg.seq_last < cfg.seq_first) throw InputError("--to-seq is below --from-seq");
  if (cfg.t_last_s < cfg.t_first_s) throw InputError("--to-time is below --from-time");
  if (!a.positional.empty()) throw InputError("downlink: unexpected argument '" + a.positional[0] + "'");
  StationRun run;
  run.tool = "downlink";
  run.socket_path = require(a, "--socket");
  if (auto t = a.get("--connect-timeout"))
    run.connect_timeout_s = static_cast<double>(parse_uint(*t, 3600, "--connect-timeout"));
  std::ofstream log_file;
  if (auto l = a.get("--log")) {
    log_file.open(*l, std::ios::trunc);
    if (!log_file) throw InputError(*l + ": cannot write the log");
  }
  std::ofstream discard;  // no --log: the session's JSON lines go nowhere
  DownlinkSession session(std::move(cfg), a.get("--log") ? log_file : discard, io.err);
  const int rc = run_station(run, session, io.err);
  if (rc != kExitOk) return rc;
  return session.complete() ? kExitOk : kExitPartial;
}

// -------------------------------------------------------------- gps-replay

int cmd_gps_replay(const Args& a, Streams io) {
  if (a.positional.size() != 1) throw InputError("give one capture FILE ('-' for stdin)");
  const std::string& path = a.positional[0];
  Bytes file;
  if (path == "-") {
    file.assign(std::istreambuf_iterator<char>(io.in), std::istreambuf_iterator<char>());
    if (io.in.bad()) throw InputError("stdin: read error");
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot read the capture file");
    try {
      file.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    } catch (const std::exception&) {  // libstdc++ throws from underflow() for a directory
      throw InputError(path + ": cannot read the capture file");
    }
    if (in.bad()) throw InputError(path + ": read error");
  }
  const Bytes stream = strip_capture_comments(file);
  const uint64_t comments = file.size() - stream.size();
  GpsReplaySummary s = replay_gps_stream(stream, io.out, comments);
  s.comment_bytes = comments;
  io.out.flush();
  io.err << format_gps_summary(path == "-" ? "stdin" : path, s);
  return kExitOk;
}

// ------------------------------------------------------------------ keygen

int cmd_keygen(const Args& a, Streams io) {
  const std::string path = require(a, "--out");
  uint8_t k[32];
  size_t got = 0;
  while (got < sizeof(k)) {
    const ssize_t n = ::getrandom(k + got, sizeof(k) - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(std::string("getrandom: ") + std::strerror(errno));
    }
    got += static_cast<size_t>(n);
  }
  const std::string text = "# swarmsat command key (32 random bytes). Secret: never commit it.\n" +
                           to_hex(k, sizeof(k)) + "\n";
  std::memset(k, 0, sizeof(k));
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno == EEXIST) throw InputError(path + ": exists; a key is never overwritten");
    throw IoError(path + ": " + std::strerror(errno));
  }
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) throw IoError(path + ": cannot write the key");
  io.err << "wrote a new 32-byte key to " << path << " (mode 0600)\n";
  return kExitOk;
}

}  // namespace

std::string usage() {
  return "usage: swarmsat-ground SUBCOMMAND [OPTIONS]\n"
         "\n"
         "  decode [--text] [--key FILE] [--hex|--base64] [--file CAPTURE | PACKET...]\n"
         "      Decode packets: a beacon (45 bytes, byte 0 = 0xff), a signed reply (with --key),\n"
         "      a command frame, else 'unknown'. PACKET is hex (spaces/colons allowed) or base64;\n"
         "      CAPTURE (or stdin when neither is given) has one packet per line: hex, base64, or\n"
         "      the JSON lines 'station' logs (their \"hex\"). One JSON object per packet, or a\n"
         "      table with --text.\n"
         "  sign --key FILE --seq-file FILE --sat ID [--seq N] [--out FILE] COMMAND [ARGS...]\n"
         "      Sign a command frame with the next sequence number for satellite ID (written to\n"
         "      the sequence file before the frame is printed) and print its hex, or write the\n"
         "      raw bytes to --out. --seq N: use N (must exceed the last used). Commands:\n" +
         command_synopsis() +
         "  station --socket PATH [--key FILE] [--seq-file FILE] [--script FILE] [--log FILE]\n"
         "          [--connect-timeout S]\n"
         "      Operate a simulated ground station (docs/ground-station-protocol.md): log every\n"
         "      packet heard as a JSON line (to --log, else stdout) and send what the script says\n"
         "      (--script, else lines typed on stdin). Script grammar: docs/operator.md.\n"
         "  downlink --socket PATH --key FILE --seq-file FILE --sat ID --out DIR [--types LIST]\n"
         "           [--from-seq N] [--to-seq N] [--from-time S] [--to-time S] [--after-s S]\n"
         "           [--max-sessions N] [--log FILE] [--connect-timeout S]\n"
         "      Fetch the satellite's flight log through a simulated station\n"
         "      (docs/formats/downlink.md): at each beacon, ask for what DIR still lacks; ack\n"
         "      every burst; keep records.bin + coverage.txt in DIR (a later run resumes), one\n"
         "      CSV per record type and summary.json. --to-seq default: the newest record when\n"
         "      the first session starts. Exit 3 when the range is only partly received.\n"
         "  gps-replay FILE\n"
         "      Feed a captured GPS receiver byte stream (raw UART bytes, NMEA and SkyTraq binary;\n"
         "      '#' comment lines at the top skipped; '-' reads stdin) through the flight GPS\n"
         "      driver and print one JSON line per committed record (time, ECEF position and\n"
         "      velocity, lat/lon/alt, fix mode, satellites, DOPs); a summary with every\n"
         "      rejection reason on stderr (docs/formats/gps.md).\n"
         "  keygen --out FILE\n"
         "      Write a new random 32-byte key file (mode 0600; never overwrites).\n"
         "\n"
         "exit codes:\n"
         "  0  done\n"
         "  1  failure: I/O (sequence file, socket), the simulator closed or broke the protocol,\n"
         "     or a station action could not be carried out (see the log's error/refused lines)\n"
         "  2  bad input: usage, unreadable or malformed packet/key/sequence/script file\n"
         "     or GPS capture,\n"
         "     unknown or out-of-bounds command, --seq not above the last used\n"
         "  3  downlink: the run ended with part of the range still missing (listed)\n";
}

int run_cli(const std::vector<std::string>& args, Streams io) {
  const std::string prog = "swarmsat-ground";
  if (args.empty()) {
    io.err << usage();
    return kExitBadInput;
  }
  const std::string& sub = args[0];
  if (sub == "--help" || sub == "-h" || sub == "help") {
    io.out << usage();
    return kExitOk;
  }
  for (size_t i = 1; i < args.size() && args[i] != "--"; ++i)
    if (args[i] == "--help" || args[i] == "-h") {
      io.out << usage();
      return kExitOk;
    }
  try {
    if (sub == "decode")
      return cmd_decode(parse_args(args, 1, {"--key", "--file"}, {"--text", "--hex", "--base64"}),
                        io);
    if (sub == "sign")
      return cmd_sign(parse_args(args, 1, {"--key", "--seq-file", "--sat", "--seq", "--out"}, {}),
                      io);
    if (sub == "station")
      return cmd_station(
          parse_args(args, 1,
                     {"--socket", "--key", "--seq-file", "--script", "--log", "--connect-timeout"},
                     {}),
          io);
    if (sub == "downlink")
      return cmd_downlink(parse_args(args, 1,
                                     {"--socket", "--key", "--seq-file", "--sat", "--out", "--types",
                                      "--from-seq", "--to-seq", "--from-time", "--to-time", "--after-s",
                                      "--max-sessions", "--log", "--connect-timeout"},
                                     {}),
                          io);
    if (sub == "gps-replay") return cmd_gps_replay(parse_args(args, 1, {}, {}), io);
    if (sub == "keygen") return cmd_keygen(parse_args(args, 1, {"--out"}, {}), io);
    throw InputError("unknown subcommand '" + sub +
                     "' (decode, sign, station, downlink, gps-replay, keygen; see --help)");
  } catch (const InputError& e) {
    io.err << prog << " " << sub << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const IoError& e) {
    io.err << prog << " " << sub << ": " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    io.err << prog << " " << sub << ": " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace swarmsat::ground
