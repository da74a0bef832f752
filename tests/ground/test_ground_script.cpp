// ground/script: the station's script grammar, good lines and bad ones
// (each error names its line), checked before the tool connects.
#include <gtest/gtest.h>

#include "ground/error.hpp"
#include "ground/script.hpp"
#include "support.hpp"

namespace {

using namespace swarmsat::ground;

const ScriptContext kFull{true, true};

TEST(GroundScript, TheExampleOfTheIssue) {
  const std::string wrong_key = swarmsat::ground::test::test_key_path();
  const std::string text =
      "# after the Nth beacon heard from a satellite, wait D ms, then send:\n"
      "on-beacon 0x3a 2 +500 ping\n"
      "on-beacon 0x3a 3 +500 set-param beacon_period_s 60\n"
      "on-beacon 0x3a 4 +500 replay          # re-send the last frame sent, bytes unchanged\n"
      "on-beacon 0x3a 5 +500 ping --key " +
      wrong_key +
      "\n"
      "on-beacon 0x3a 6 +15000 ping          # 15 s later: outside the 10 s window\n"
      "at 3600 0x3b telemetry                # at a simulated time\n"
      "\n"
      "on-beacon 58 7 +1.5s set-mode safe --seq 100\n"
      "now 0x3c raw 3a 01 00\n"
      "at 0.25 0x3c reboot-arm\n";
  const auto a = parse_script(text, "s.txt", kFull);
  ASSERT_EQ(a.size(), 9u);
  EXPECT_EQ(a[0].trigger, Trigger::on_beacon);
  EXPECT_EQ(a[0].satellite_id, 0x3A);
  EXPECT_EQ(a[0].beacon_n, 2u);
  EXPECT_DOUBLE_EQ(a[0].delay_ms, 500);
  EXPECT_EQ(a[0].kind, ActionKind::command);
  EXPECT_EQ(a[0].command.command_id, 0x01);
  EXPECT_EQ(a[0].where, "s.txt:2");
  EXPECT_EQ(a[1].command.args, (Bytes{1, 0, 0, 0, 60}));
  EXPECT_EQ(a[2].kind, ActionKind::replay);
  EXPECT_EQ(a[2].text, "on-beacon 0x3a 4 +500 replay");  // the comment is not part of it
  ASSERT_TRUE(a[3].key.has_value());
  EXPECT_EQ(a[3].key->size(), 32u);
  EXPECT_DOUBLE_EQ(a[4].delay_ms, 15000);
  EXPECT_EQ(a[5].trigger, Trigger::at);
  EXPECT_EQ(a[5].at_us, 3600000000ull);
  EXPECT_EQ(a[5].satellite_id, 0x3B);
  EXPECT_EQ(a[5].command.command_id, 0x05);
  EXPECT_EQ(a[6].where, "s.txt:9");
  EXPECT_EQ(a[6].satellite_id, 0x3A);
  EXPECT_DOUBLE_EQ(a[6].delay_ms, 1500);
  EXPECT_EQ(a[6].seq, 100u);
  EXPECT_EQ(a[7].trigger, Trigger::now);
  EXPECT_EQ(a[7].kind, ActionKind::raw);
  EXPECT_EQ(a[7].raw, (Bytes{0x3A, 0x01, 0x00}));
  EXPECT_EQ(a[8].at_us, 250000u);
}

TEST(GroundScript, BadLinesAreErrorsWithTheirLineNumbers) {
  const std::vector<std::string> bad = {
      "ping",                                               // no trigger
      "on-beacon 0x3a 2 500 ping",                          // delay without +
      "on-beacon 0x3a 0 +500 ping",                         // beacons count from 1
      "on-beacon 0x3a +500 ping",                           // missing N
      "on-beacon 0x1ff 2 +500 ping",                        // not a satellite id
      "on-beacon 0x3a 2 +500",                              // no action
      "on-beacon 0x3a 2 +5h ping",                          // unit
      "on-beacon 0x3a 2 +-5 ping",                          // negative
      "on-beacon 0x3a 2 +999999999 ping",                   // more than a day
      "on-beacon 0x3a 2 +500 set-param beacon_period_s 5",  // out of bounds
      "on-beacon 0x3a 2 +500 set-mode deploy",
      "on-beacon 0x3a 2 +500 launch",
      "on-beacon 0x3a 2 +500 ping --key /nonexistent.key",
      "on-beacon 0x3a 2 +500 ping --seq 0",
      "on-beacon 0x3a 2 +500 ping --frobnicate",
      "on-beacon 0x3a 2 +500 replay now",
      "on-beacon 0x3a 2 +500 replay --seq 4",
      "on-beacon 0x3a 2 +500 raw",
      "on-beacon 0x3a 2 +500 raw 3g",
      "at x 0x3a ping",
      "at 10",
      "at 10 0x3a time-sync now",  // simulated time has no date
      "every 10 0x3a ping",
      "now ping",
  };
  for (const auto& line : bad) {
    try {
      parse_script("# header\n" + line + "\n", "bad.txt", kFull);
      ADD_FAILURE() << "accepted: " << line;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("bad.txt:2: ", 0), 0u) << line << " -> " << e.what();
    }
  }
  // All bad lines are reported, not only the first.
  try {
    parse_script("ping\nnow 0x3a ping\nat 1 0x3a launch\n", "s", kFull);
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("s:1: "), std::string::npos) << m;
    EXPECT_EQ(m.find("s:2: "), std::string::npos) << m;
    EXPECT_NE(m.find("s:3: "), std::string::npos) << m;
  }
}

TEST(GroundScript, CommandsNeedTheKeyAndTheSequenceFile) {
  EXPECT_THROW(parse_script("now 0x3a ping\n", "s", {true, false}), InputError);
  EXPECT_THROW(parse_script("now 0x3a ping\n", "s", {false, true}), InputError);
  EXPECT_EQ(parse_script("now 0x3a ping --key " + swarmsat::ground::test::test_key_path() + "\n",
                         "s", {false, true})
                .size(),
            1u);
  // replay and raw send bytes as they are: no key needed.
  EXPECT_EQ(parse_script("now 0x3a replay\nnow 0x3a raw 00\n", "s", {false, false}).size(), 2u);
  EXPECT_THROW(load_script_file("/nonexistent/script", kFull), InputError);
}

}  // namespace
