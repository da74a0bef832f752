// The swarmsat-ground binary as an operator runs it: --help with the exit
// codes, decode of arguments, stdin and capture files, errors (exit 2, a
// message, never a crash), sign and keygen.
#include <gtest/gtest.h>

#include "firmware/app/sequence_store.hpp"
#include "firmware/comms/command_auth.hpp"
#include "ground/decode.hpp"
#include "support.hpp"
#include "tests/unit/support/fake_hal.hpp"

namespace {

using namespace swarmsat;
using namespace swarmsat::ground;
using swarmsat::ground::test::golden_beacons;
using swarmsat::ground::test::json_lines;
using swarmsat::ground::test::run_tool;
using swarmsat::ground::test::TempDir;
using swarmsat::ground::test::test_key_path;
using swarmsat::ground::test::write_file;

TEST(GroundCli, HelpListsSubcommandsAndExitCodes) {
  const auto r = run_tool({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* s :
       {"decode", "sign", "station", "keygen", "exit codes", "  2  bad input", "set-param"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  EXPECT_EQ(run_tool({"sign", "--help"}).code, 0);
  EXPECT_EQ(run_tool({}).code, 2);
  const auto bad = run_tool({"frobnicate"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("unknown subcommand 'frobnicate'"), std::string::npos) << bad.err;
}

TEST(GroundCli, DecodeArgumentsStdinAndCaptureFile) {
  const Bytes radiation = golden_beacons().at("Radiation");
  const Bytes gps = golden_beacons().at("Gps");
  // Hex split by the shell into words, as typed.
  std::vector<std::string> args = {"decode"};
  for (uint8_t b : radiation) args.push_back(to_hex(&b, 1));
  auto r = run_tool(args);
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = json_lines(r.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["kind"], "beacon");
  EXPECT_EQ(j[0]["time_ms"], 1234567);

  r = run_tool({"decode", "--base64", to_base64(gps)});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json_lines(r.out)[0]["gps"]["time_of_week_s"], 302400);

  // stdin, one packet per line.
  r = run_tool({"decode"}, to_hex(radiation) + "\n\n# c\n" + to_base64(gps) + "\n");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json_lines(r.out).size(), 2u);

  // A capture file mixing forms, with a station log's lines.
  TempDir d;
  write_file(
      d.file("cap"),
      "# capture\n" + to_hex(radiation) +
          "\n{\"type\":\"hello\",\"t_us\":0}\n"
          "{\"type\":\"rx\",\"t_us\":7000000,\"station\":\"svalbard\",\"crc_ok\":true,\"hex\":\"" +
          to_hex(gps) + "\"}\n" + "ff:3a:00\n");
  r = run_tool({"decode", "--file", d.file("cap")});
  ASSERT_EQ(r.code, 0) << r.err;
  j = json_lines(r.out);
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[0]["line"], 2);
  EXPECT_EQ(j[1]["station"], "svalbard");
  EXPECT_EQ(j[1]["t_us"], 7000000);
  EXPECT_EQ(j[1]["summary_kind"], "gps");
  EXPECT_EQ(j[2]["kind"], "unknown");

  r = run_tool({"decode", "--text", to_hex(radiation)});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("radiation.temperature_c"), std::string::npos) << r.out;
}

TEST(GroundCli, BadInputIsExitTwoWithTheProblemNamed) {
  auto r = run_tool({"decode", "ff3a0g"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a hex digit: 'g'"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());

  TempDir d;
  write_file(d.file("cap"), "ff00\nzz!\nff01\n");
  r = run_tool({"decode", "--file", d.file("cap")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(d.file("cap") + ":2:"), std::string::npos) << r.err;
  EXPECT_EQ(json_lines(r.out).size(), 2u);  // the good lines still decode

  EXPECT_EQ(run_tool({"decode", "--file", d.file("missing")}).code, 2);
  EXPECT_EQ(run_tool({"decode"}, "").code, 2);  // no packets
  EXPECT_EQ(run_tool({"decode", "--key", d.file("missing"), "ff"}).code, 2);
  EXPECT_EQ(run_tool({"decode", "--bogus", "ff"}).code, 2);
  EXPECT_EQ(run_tool({"decode", "--hex", "--base64", "ff"}).code, 2);
  // Binary junk on stdin: an error per line, never a crash.
  std::string junk;
  for (int i = 0; i < 512; ++i) junk += static_cast<char>((i * 37) & 0xFF);
  r = run_tool({"decode"}, junk);
  EXPECT_EQ(r.code, 2);
}

TEST(GroundCli, SignPrintsAFrameTheSatelliteAccepts) {
  TempDir d;
  const std::string seq = d.file("seq");
  auto r = run_tool({"sign", "--key", test_key_path(), "--seq-file", seq, "--sat", "0x3a",
                     "set-param", "beacon_period_s", "60"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("sequence 1"), std::string::npos) << r.err;
  swarmsat::test::FakeStorage mem;
  app::SequenceStore store(mem, 0);
  ASSERT_EQ(store.load(), Status::no_device);
  const std::string key = "swarmsat-test-key-not-for-flight";
  comms::CommandAuthenticator auth({reinterpret_cast<const uint8_t*>(key.data()), key.size()},
                                   store, 0x3A);
  Bytes f = parse_hex(r.out);
  EXPECT_TRUE(auth.check(f.data(), f.size()).accepted);

  r = run_tool({"sign", "--key", test_key_path(), "--seq-file", seq, "--sat", "0x3a", "--out",
                d.file("f.bin"), "ping"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  const std::string raw = swarmsat::ground::test::read_file(d.file("f.bin"));
  f.assign(raw.begin(), raw.end());
  const comms::Verdict v = auth.check(f.data(), f.size());
  EXPECT_TRUE(v.accepted);
  EXPECT_EQ(v.frame.sequence, 2u);

  // Refusals: out of bounds, --seq not above, a corrupt sequence file.
  r = run_tool({"sign", "--key", test_key_path(), "--seq-file", seq, "--sat", "0x3a", "set-param",
                "window_length_s", "25"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("out of bounds, allowed: 2..20"), std::string::npos) << r.err;
  EXPECT_EQ(run_tool({"sign", "--key", test_key_path(), "--seq-file", seq, "--sat", "0x3a", "--seq",
                      "2", "ping"})
                .code,
            2);
  EXPECT_EQ(run_tool({"sign", "--key", test_key_path(), "--seq-file", seq, "--sat", "0x3a", "--seq",
                      "9", "ping"})
                .code,
            0);
  write_file(seq, "0x3a nine\n");
  r = run_tool({"sign", "--key", test_key_path(), "--seq-file", seq, "--sat", "0x3a", "ping"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("corrupt sequence file"), std::string::npos) << r.err;
  EXPECT_EQ(run_tool({"sign", "--seq-file", seq, "--sat", "0x3a", "ping"}).code, 2);  // no key
  EXPECT_EQ(
      run_tool({"sign", "--key", test_key_path(), "--seq-file", seq, "--sat", "0x13a", "ping"})
          .code,
      2);
}

TEST(GroundCli, KeygenWritesAKeyOnceAndSignUsesIt) {
  TempDir d;
  const std::string k = d.file("swarm.key");
  auto r = run_tool({"keygen", "--out", k});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(load_key_file(k).size(), 32u);
  EXPECT_EQ(std::filesystem::status(k).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  EXPECT_EQ(run_tool({"keygen", "--out", k}).code, 2);  // never overwritten
  EXPECT_EQ(
      run_tool({"sign", "--key", k, "--seq-file", d.file("seq"), "--sat", "0x3a", "ping"}).code, 0);
}

TEST(GroundCli, StationScriptErrorsBeforeConnecting) {
  TempDir d;
  write_file(d.file("s"),
             "on-beacon 0x3a 2 +500 ping\non-beacon 0x3a 3 +500 set-param beacon_period_s 5\n");
  // The socket does not exist: the script is refused first, with exit 2.
  const auto r =
      run_tool({"station", "--socket", d.file("none.sock"), "--key", test_key_path(), "--seq-file",
                d.file("seq"), "--script", d.file("s"), "--connect-timeout", "0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(d.file("s") + ":2: "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("cannot connect"), std::string::npos) << r.err;
}

}  // namespace
