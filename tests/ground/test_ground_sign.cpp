// ground/key_file, sequence_file, command_spec, sign: frames the satellite's
// CommandAuthenticator accepts; the sequence file increments, persists, is
// never silently reset, and hands a number out once even to concurrent signers.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <set>

#include "firmware/app/sequence_store.hpp"
#include "firmware/comms/command_auth.hpp"
#include "firmware/comms/command_table.hpp"
#include "ground/command_spec.hpp"
#include "ground/error.hpp"
#include "ground/key_file.hpp"
#include "ground/sequence_file.hpp"
#include "ground/sign.hpp"
#include "support.hpp"
#include "tests/unit/support/fake_hal.hpp"

namespace {

using namespace swarmsat;
using namespace swarmsat::ground;
using swarmsat::ground::test::read_file;
using swarmsat::ground::test::TempDir;
using swarmsat::ground::test::test_key;
using swarmsat::ground::test::write_file;

CommandRequest words(std::initializer_list<std::string> w) {
  return parse_command_words(std::vector<std::string>(w), [] { return uint64_t{1767225600000}; });
}

TEST(GroundKeyFile, TheRepositoryTestKeyIsTheTestKey) {
  const Key k = load_key_file(swarmsat::ground::test::test_key_path());
  ASSERT_EQ(k.size(), 32u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(k.ref().data), k.size()),
            swarmsat::ground::test::kTestKeyAscii);
}

TEST(GroundKeyFile, FormatAndBounds) {
  EXPECT_EQ(parse_key_text("# c\n00112233 44556677\n8899aabb ccddeeff # trailing\n", "k").size(),
            16u);
  EXPECT_EQ(parse_key_text(std::string(128, 'a'), "k").size(), 64u);
  EXPECT_THROW(parse_key_text(std::string(30, 'a'), "k"), InputError);   // 15 bytes
  EXPECT_THROW(parse_key_text(std::string(130, 'a'), "k"), InputError);  // 65 bytes
  EXPECT_THROW(parse_key_text(std::string(33, 'a'), "k"), InputError);   // odd
  EXPECT_THROW(parse_key_text("0011223344556677 8899aabbccddeeff:", "k"), InputError);
  try {
    parse_key_text("# ok\nzz00112233445566778899aabbccddeeff\n", "my.key");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("my.key:2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_key_file("/nonexistent/key"), InputError);
}

TEST(GroundCommandSpec, NamesArgumentsAndBounds) {
  CommandRequest r = words({"set-param", "beacon_period_s", "60"});
  EXPECT_EQ(r.command_id, 0x03);
  EXPECT_EQ(r.args, (Bytes{0x01, 0, 0, 0, 60}));
  EXPECT_EQ(words({"set_parameter", "window_length_s", "0x14"}).args, (Bytes{0x02, 0, 0, 0, 20}));
  EXPECT_EQ(words({"set-mode", "safe"}).args, (Bytes{4}));
  EXPECT_EQ(words({"set-mode", "low_power"}).args, (Bytes{2}));
  EXPECT_EQ(words({"ping"}).args.size(), 0u);
  EXPECT_EQ(words({"telemetry"}).args.size(), 0u);
  EXPECT_EQ(words({"telemetry", "3"}).args, (Bytes{3}));
  EXPECT_EQ(words({"time-sync", "now"}).args, (Bytes{0, 0, 0x01, 0x9b, 0x76, 0xda, 0xa8, 0x00}));
  EXPECT_EQ(words({"time-sync", "1704067200000"}).command_id, 0x04);
  EXPECT_EQ(words({"reboot-arm"}).command_id, 0x06);
  EXPECT_EQ(words({"reboot-confirm"}).command_id, 0x07);
  for (auto bad : std::vector<std::vector<std::string>>{
           {},
           {"launch"},
           {"ping", "1"},
           {"set-mode"},
           {"set-mode", "deploy"},  // cannot be commanded
           {"set-mode", "warp"},
           {"set-param", "beacon_period_s", "29"},
           {"set-param", "beacon_period_s", "601"},
           {"set-param", "window_length_s", "21"},
           {"set-param", "ranging_period_s", "60"},
           {"set-param", "beacon_period_s", "-1"},
           {"set-param", "beacon_period_s", "4294967296"},
           {"time-sync", "1704067199999"},
           {"time-sync", "4102444800000"},
           {"telemetry", "4"},
           {"telemetry", "1", "2"},
       }) {
    EXPECT_THROW(parse_command_words(bad, wall_clock_ms), InputError)
        << ::testing::PrintToString(bad);
  }
  // "now" is refused where there is no clock (the station).
  EXPECT_THROW(parse_command_words({"time-sync", "now"}, nullptr), InputError);
  try {
    words({"set-param", "beacon_period_s", "5"});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("30..600"), std::string::npos) << e.what();
  }
}

TEST(GroundSequenceFile, MissingStartsAtOneThenIncrementsAndPersists) {
  TempDir d;
  const std::string f = d.file("seq");
  EXPECT_EQ(take_sequence(f, 0x3A), 1u);
  EXPECT_EQ(take_sequence(f, 0x3A), 2u);
  EXPECT_EQ(take_sequence(f, 0x3B), 1u);
  EXPECT_EQ(take_sequence(f, 0x3A, 10), 10u);
  EXPECT_THROW(take_sequence(f, 0x3A, 10), InputError);  // not above the stored one
  EXPECT_THROW(take_sequence(f, 0x3A, 3), InputError);
  EXPECT_EQ(take_sequence(f, 0x3A), 11u);
  const SequenceMap m = read_sequence_file(f);
  EXPECT_EQ(m.at(0x3A), 11u);
  EXPECT_EQ(m.at(0x3B), 1u);
  const std::string text = read_file(f);
  EXPECT_NE(text.find("0x3a 11\n"), std::string::npos) << text;
  EXPECT_NE(text.find("0x3b 1\n"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(f + ".tmp"));
}

TEST(GroundSequenceFile, CorruptFilesAreRefusedAndLeftAlone) {
  TempDir d;
  const std::string f = d.file("seq");
  for (const std::string bad : {"", "0x3a\n", "0x3a 17 x\n", "3a 17\n", "0x3a -1\n",
                                "0x3a 4294967296\n", "0x3a 17\n0x3a 18\n", "0x13a 1\n",
                                "0x3a 0x11\n", "0x3a 017\n", "garbage\n", "0x3a 17\n\x01\n"}) {
    write_file(f, bad);
    EXPECT_THROW(take_sequence(f, 0x3A), InputError) << "'" << bad << "'";
    EXPECT_EQ(read_file(f), bad);  // never rewritten
  }
  write_file(f, "# comment\n\n0x3A 17\n  0x3c\t4294967294  \n");
  EXPECT_EQ(take_sequence(f, 0x3A), 18u);
  EXPECT_EQ(take_sequence(f, 0x3C), 4294967295u);
  EXPECT_THROW(take_sequence(f, 0x3C), InputError);  // exhausted: a new key is needed
  try {
    write_file(f, "0x3a 1\nbroken\n");
    take_sequence(f, 0x3A);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(f + ":2"), std::string::npos) << e.what();
  }
}

TEST(GroundSequenceFile, UnwritableDirectoryIsAnIoError) {
  TempDir d;
  EXPECT_THROW(take_sequence(d.file("no/such/dir/seq"), 0x3A), IoError);
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into a read-only directory";
  std::filesystem::permissions(
      d.path(), std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  EXPECT_THROW(take_sequence(d.file("seq"), 0x3A), IoError);
  std::filesystem::permissions(d.path(), std::filesystem::perms::owner_all);
}

// Forked signers race for numbers; every number is handed out exactly once.
TEST(GroundSequenceFile, ConcurrentSignersNeverShareANumber) {
  TempDir d;
  const std::string f = d.file("seq");
  constexpr int kProcs = 6, kEach = 25;
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::vector<pid_t> kids;
  for (int p = 0; p < kProcs; ++p) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      int rc = 0;
      for (int i = 0; i < kEach; ++i) {
        try {
          const uint32_t n = take_sequence(f, 0x3A);
          if (::write(fds[1], &n, sizeof(n)) != sizeof(n)) rc = 3;
        } catch (...) {
          rc = 4;
        }
      }
      ::_exit(rc);
    }
    kids.push_back(pid);
  }
  ::close(fds[1]);
  std::vector<uint32_t> got;
  uint32_t n;
  while (::read(fds[0], &n, sizeof(n)) == sizeof(n)) got.push_back(n);
  ::close(fds[0]);
  for (pid_t k : kids) {
    int st = 0;
    ASSERT_EQ(::waitpid(k, &st, 0), k);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  }
  ASSERT_EQ(got.size(), size_t(kProcs * kEach));
  std::sort(got.begin(), got.end());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], i + 1);  // 1..150, each once
  EXPECT_EQ(read_sequence_file(f).at(0x3A), uint32_t(kProcs * kEach));
}

// The satellite's side, as flown: a CommandAuthenticator over an in-memory store.
struct Satellite {
  swarmsat::test::FakeStorage mem;
  app::SequenceStore seq{mem, 0};
  Key key = test_key();
  comms::CommandAuthenticator auth{key.ref(), seq, 0x3A};
  Satellite() { EXPECT_EQ(seq.load(), Status::no_device); }
};

TEST(GroundSign, FramesTheAuthenticatorAccepts) {
  TempDir d;
  const std::string f = d.file("seq");
  Satellite sat;
  const Key k = test_key();
  for (const auto& w : std::vector<std::vector<std::string>>{{"ping"},
                                                             {"set-param", "beacon_period_s", "60"},
                                                             {"set-mode", "low_power"},
                                                             {"time-sync", "1767225600000"},
                                                             {"telemetry"},
                                                             {"telemetry", "2"},
                                                             {"reboot-arm"},
                                                             {"reboot-confirm"}}) {
    const SignedFrame s = sign_command(0x3A, parse_command_words(w, nullptr), k, f);
    const comms::Verdict v = sat.auth.check(s.bytes.data(), s.bytes.size());
    EXPECT_TRUE(v.accepted) << w[0] << ": " << comms::to_string(v.reason);
    EXPECT_EQ(v.frame.sequence, s.sequence);
    // The same bytes again are a replay.
    EXPECT_EQ(sat.auth.check(s.bytes.data(), s.bytes.size()).reason, comms::Reject::replay);
  }
  EXPECT_EQ(sat.auth.accepted(), 8u);
  EXPECT_EQ(sat.seq.last_accepted(), 8u);
  // Signed for another satellite, or with another key: refused.
  const SignedFrame other = sign_command(0x3B, words({"ping"}), k, f);
  EXPECT_EQ(sat.auth.check(other.bytes.data(), other.bytes.size()).reason,
            comms::Reject::wrong_satellite);
  const SignedFrame wrong = sign_command(0x3A, words({"ping"}), Key(Bytes(32, 1), "wrong"), f);
  EXPECT_EQ(sat.auth.check(wrong.bytes.data(), wrong.bytes.size()).reason, comms::Reject::bad_tag);
}

TEST(GroundSign, TheDocumentedGoldenFrame) {
  TempDir d;
  const SignedFrame s = sign_command(0x3A, words({"set-param", "beacon_period_s", "60"}),
                                     test_key(), d.file("seq"), 0x01020304);
  EXPECT_EQ(to_hex(s.bytes), "3a030102030405010000003c16b797bc306d6750da4a21c10f6b1846");
}

}  // namespace
