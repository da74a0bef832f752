// Shared helpers of the ground tool's tests: the test key, a scratch
// directory, the golden beacons read out of tests/unit/test_beacon.cpp (so
// the two tests cannot disagree on the vectors), and running the binary.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/comms/command_frame.hpp"
#include "ground/bytes.hpp"
#include "ground/decode.hpp"
#include "ground/key_file.hpp"

namespace swarmsat::ground::test {

// The fixed test key: the 32 ASCII bytes "swarmsat-test-key-not-for-flight".
inline const std::string kTestKeyAscii = "swarmsat-test-key-not-for-flight";
inline Key test_key() { return Key(Bytes(kTestKeyAscii.begin(), kTestKeyAscii.end()), "test-key"); }
inline std::string test_key_path() {
  return std::string(SWARMSAT_SOURCE_DIR) + "/tests/keys/test-command.key";
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
// One JSON object per line of a tool's output.
inline std::vector<Json> json_lines(const std::string& out) {
  std::vector<Json> v;
  std::istringstream in(out);
  std::string l;
  while (std::getline(in, l)) v.push_back(Json::parse(l));
  return v;
}

inline void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// A fresh directory under the build tree, removed afterwards.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "swarmsat-ground-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The golden packets of tests/unit/test_beacon.cpp, by name ("Radiation"
// for kRadiationHex): the string literals of each `const char* kXHex =`
// up to its semicolon, comments dropped.
inline std::map<std::string, Bytes> golden_beacons() {
  std::map<std::string, Bytes> out;
  std::istringstream src(
      read_file(std::string(SWARMSAT_SOURCE_DIR) + "/tests/unit/test_beacon.cpp"));
  std::string line, name, hex;
  bool in = false;
  while (std::getline(src, line)) {
    if (!in) {
      const size_t a = line.find("const char* k");
      const size_t b = line.find("Hex =");
      if (a == 0 && b != std::string::npos) {
        name = line.substr(13, b - 13);
        hex.clear();
        in = true;
      }
      continue;
    }
    const std::string code = line.substr(0, line.find("//"));
    for (size_t q = code.find('"'); q != std::string::npos; q = code.find('"', q + 1)) {
      const size_t e = code.find('"', q + 1);
      if (e == std::string::npos) break;
      hex += code.substr(q + 1, e - q - 1);
      q = e;
    }
    if (code.find(';') != std::string::npos) {
      out[name] = parse_hex(hex);
      in = false;
    }
  }
  return out;
}

// Runs the tool with `args`, feeding `input` on stdin; stdout and stderr
// are captured, the exit code returned (-1 when it did not exit normally).
struct RunResult {
  int code = -1;
  std::string out, err;
};
inline RunResult run_tool(const std::vector<std::string>& args, const std::string& input = "") {
  TempDir d;
  write_file(d.file("in"), input);
  std::string cmd = std::string("'") + SWARMSAT_GROUND_BIN + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " <'" + d.file("in") + "' >'" + d.file("out") + "' 2>'" + d.file("err") + "'";
  const int st = std::system(cmd.c_str());
  RunResult r;
  if (st != -1 && WIFEXITED(st)) r.code = WEXITSTATUS(st);
  r.out = read_file(d.file("out"));
  r.err = read_file(d.file("err"));
  return r;
}

}  // namespace swarmsat::ground::test
