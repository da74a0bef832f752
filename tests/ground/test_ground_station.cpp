// ground/station against a fake simulator: hello/rx/sent/tick/refused/end
// answered with the script's tx lines and done; the frames sent are ones the
// satellite's authenticator accepts; every packet is logged as a JSON line.
// First the session alone, then the whole tool over a Unix socket.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <sstream>
#include <thread>

#include "firmware/app/sequence_store.hpp"
#include "firmware/comms/command_auth.hpp"
#include "ground/error.hpp"
#include "ground/script.hpp"
#include "ground/sequence_file.hpp"
#include "ground/station.hpp"
#include "support.hpp"
#include "tests/unit/support/fake_hal.hpp"

namespace {

using namespace swarmsat;
using namespace swarmsat::ground;
using swarmsat::ground::test::golden_beacons;
using swarmsat::ground::test::TempDir;
using swarmsat::ground::test::test_key;

Json hello(uint64_t t = 0) {
  return Json::parse(
      R"({"type":"hello","station":"stanford","lat_deg":37.4275,"lon_deg":-122.1697,"alt_m":30,)"
      R"("min_elevation_deg":10,"freq_hz":915600000,"sf":7,"bw_hz":500000,"cr":8,)"
      R"("tx_power_dbm":30,"tick_s":60,"t_us":)" +
      std::to_string(t) + "}");
}
Json rx(uint64_t t, const Bytes& b, bool crc_ok = true) {
  Json j;
  j["type"] = "rx";
  j["t_us"] = t;
  j["station"] = "stanford";
  j["rssi_dbm"] = -104.25;
  j["snr_db"] = 6.5;
  j["crc_ok"] = crc_ok;
  j["freq_hz"] = 915600000;
  j["hex"] = to_hex(b);
  j["truth"] = {{"node", "littlefoot"}, {"elevation_deg", 23.4}};
  return j;
}
Json msg(const std::string& type, uint64_t t) { return {{"type", type}, {"t_us", t}}; }

// A beacon from `sat` with packet id `n` (the XOR does not cover the header).
Bytes beacon(uint8_t sat, uint8_t n) {
  Bytes b = golden_beacons().at("Radiation");
  b[1] = sat;
  b[2] = n;
  return b;
}

std::vector<Json> lines_of(const std::string& log) {
  std::vector<Json> v;
  std::istringstream in(log);
  std::string l;
  while (std::getline(in, l)) v.push_back(Json::parse(l));
  return v;
}
std::vector<Json> of_type(const std::vector<Json>& v, const std::string& t) {
  std::vector<Json> o;
  for (const auto& j : v)
    if (j["type"] == t) o.push_back(j);
  return o;
}

struct Satellite {
  swarmsat::test::FakeStorage mem;
  app::SequenceStore seq{mem, 0};
  Key key = test_key();
  comms::CommandAuthenticator auth;
  explicit Satellite(uint8_t id) : auth(key.ref(), seq, id) {
    EXPECT_EQ(seq.load(), Status::no_device);
  }
  comms::Verdict check(const std::string& hex) {
    const Bytes b = parse_hex(hex);
    return auth.check(b.data(), b.size());
  }
};

TEST(GroundStation, SessionAnswersEveryMessageAndFiresTheScript) {
  TempDir d;
  StationConfig cfg;
  cfg.key = test_key();
  cfg.seq_file = d.file("seq");
  cfg.actions = parse_script(
      "on-beacon 0x3a 2 +500 ping\n"
      "on-beacon 0x3a 3 +500 set-param beacon_period_s 60\n"
      "on-beacon 0x3a 4 +500 replay\n"
      "on-beacon 0x3a 5 +15000 ping\n"
      "at 3600 0x3b telemetry\n",
      "script", {true, true});
  std::ostringstream log, err;
  StationSession s(std::move(cfg), log, err);
  Satellite lf(0x3A), petrie(0x3B);

  auto only_done = [](const std::vector<Json>& r) {
    return r.size() == 1 && r[0] == Json{{"type", "done"}};
  };
  EXPECT_TRUE(only_done(s.handle(hello())));
  EXPECT_TRUE(only_done(s.handle(rx(30'000'000, beacon(0x3A, 1)))));  // beacon 1: nothing yet
  EXPECT_TRUE(only_done(s.handle(rx(31'000'000, beacon(0x3B, 1)))));  // another satellite's

  // Beacon 2 of 0x3a: ping, 500 ms later.
  std::vector<Json> r = s.handle(rx(60'000'000, beacon(0x3A, 2)));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0]["type"], "tx");
  EXPECT_EQ(r[0]["delay_ms"], 500);
  EXPECT_EQ(r[0]["id"], 1);
  EXPECT_EQ(r[1]["type"], "done");
  const std::string ping_hex = r[0]["hex"];
  comms::Verdict v = lf.check(ping_hex);
  EXPECT_TRUE(v.accepted);
  EXPECT_EQ(v.frame.command_id, 0x01);
  EXPECT_EQ(v.frame.sequence, 1u);
  EXPECT_EQ(read_sequence_file(d.file("seq")).at(0x3A), 1u);  // persisted when built

  EXPECT_TRUE(only_done(
      s.handle({{"type", "sent"}, {"t_us", 60'500'000}, {"end_us", 60'530'000}, {"id", 1}})));
  // The satellite's ack of the ping.
  uint8_t ack[comms::kAckSize];
  ASSERT_TRUE(comms::encode_ack({0x3A, 0x01, 1, 0}, lf.key.ref(), ack, sizeof(ack)).ok());
  EXPECT_TRUE(only_done(s.handle(rx(60'600'000, Bytes(ack, ack + sizeof(ack))))));

  // A beacon whose LoRa CRC failed, and one failing its XOR, are not counted.
  Bytes broken = beacon(0x3A, 3);
  broken[30] ^= 1;
  EXPECT_TRUE(only_done(s.handle(rx(70'000'000, beacon(0x3A, 3), false))));
  EXPECT_TRUE(only_done(s.handle(rx(75'000'000, broken))));

  r = s.handle(rx(90'000'000, beacon(0x3A, 3)));  // beacon 3: set-param
  ASSERT_EQ(r.size(), 2u);
  const std::string set_hex = r[0]["hex"];
  v = lf.check(set_hex);
  EXPECT_TRUE(v.accepted);
  EXPECT_EQ(v.frame.sequence, 2u);

  r = s.handle(rx(120'000'000, beacon(0x3A, 4)));  // beacon 4: replay, bytes unchanged
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0]["hex"], set_hex);
  EXPECT_EQ(lf.check(r[0]["hex"]).reason, comms::Reject::replay);
  EXPECT_TRUE(s.handle({{"type", "refused"}, {"id", 3}, {"reason", "queue_full"}})
                  .empty());  // not answered

  r = s.handle(rx(150'000'000, beacon(0x3A, 5)));  // beacon 5: +15 s
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0]["delay_ms"], 15000);

  EXPECT_TRUE(only_done(s.handle(msg("tick", 3'540'000'000))));  // before 3600 s
  r = s.handle(msg("tick", 3'600'000'000));
  ASSERT_EQ(r.size(), 2u);
  v = petrie.check(r[0]["hex"]);
  EXPECT_TRUE(v.accepted);
  EXPECT_EQ(v.frame.command_id, 0x05);
  EXPECT_EQ(v.frame.sequence, 1u);                               // per satellite
  EXPECT_TRUE(only_done(s.handle(msg("tick", 3'660'000'000))));  // fired once

  EXPECT_TRUE(s.handle({{"type", "whatever"}, {"t_us", 1}}).empty());  // unknown types: ignored
  EXPECT_FALSE(s.finished());
  EXPECT_TRUE(s.handle(msg("end", 86'400'000'000)).empty());
  EXPECT_TRUE(s.finished());

  const auto lines = lines_of(log.str());
  ASSERT_EQ(of_type(lines, "hello").size(), 1u);
  EXPECT_EQ(of_type(lines, "hello")[0]["lat_deg"], 37.4275);
  const auto rxs = of_type(lines, "rx");
  ASSERT_EQ(rxs.size(), 9u);
  EXPECT_EQ(rxs[0]["kind"], "beacon");
  EXPECT_EQ(rxs[0]["t_us"], 30'000'000);
  EXPECT_DOUBLE_EQ(rxs[0]["t_s"].get<double>(), 30.0);
  EXPECT_EQ(rxs[0]["station"], "stanford");
  EXPECT_EQ(rxs[0]["rssi_dbm"], -104.25);
  EXPECT_EQ(rxs[0]["snr_db"], 6.5);
  EXPECT_EQ(rxs[0]["crc_ok"], true);
  EXPECT_EQ(rxs[0]["satellite_id"], 0x3A);
  EXPECT_EQ(rxs[0]["battery_percent"], 87.0);
  EXPECT_EQ(rxs[0]["beacon_n"], 1);
  EXPECT_EQ(rxs[0]["truth"]["node"], "littlefoot");
  EXPECT_EQ(rxs[0]["hex"], to_hex(beacon(0x3A, 1)));
  EXPECT_EQ(rxs[3]["kind"], "reply");
  EXPECT_EQ(rxs[3]["result_name"], "executed");
  EXPECT_EQ(rxs[3]["in_reply_to"], 1);
  EXPECT_EQ(rxs[4]["crc_ok"], false);
  EXPECT_FALSE(rxs[4].contains("beacon_n"));
  EXPECT_EQ(rxs[5]["check_ok"], false);
  const auto sent = of_type(lines, "sent");
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0]["id"], 1);
  EXPECT_EQ(sent[0]["sequence"], 1);
  EXPECT_EQ(sent[0]["action"], "on-beacon 0x3a 2 +500 ping");
  EXPECT_EQ(sent[0]["where"], "script:1");
  EXPECT_EQ(sent[0]["hex"], ping_hex);
  const auto refused = of_type(lines, "refused");
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(refused[0]["reason"], "queue_full");
  EXPECT_EQ(refused[0]["where"], "script:3");
  EXPECT_EQ(of_type(lines, "tx").size(), 5u);
  EXPECT_EQ(of_type(lines, "end").size(), 1u);

  const std::string sum = s.summary();
  EXPECT_NE(sum.find("heard 9 packets (1 with CRC errors, 0 unknown)"), std::string::npos) << sum;
  EXPECT_NE(sum.find("0x3a: 6 beacons (+1 failing the XOR), 1 replies"), std::string::npos) << sum;
  EXPECT_NE(sum.find("0x3b: 1 beacons"), std::string::npos) << sum;
  EXPECT_NE(sum.find("5 requested, 1 sent, 1 refused"), std::string::npos) << sum;
  EXPECT_NE(sum.find("replies verified: 1"), std::string::npos) << sum;
  EXPECT_NE(err.str().find("script:3: the station refused the frame (queue_full)"),
            std::string::npos)
      << err.str();
}

TEST(GroundStation, ActionErrorsAreLoggedAndTheRunGoesOn) {
  TempDir d;
  StationConfig cfg;
  cfg.key = test_key();
  cfg.seq_file = d.file("seq");
  cfg.actions = parse_script("now 0x3a replay\nnow 0x3a ping --seq 5\nat 1 0x3a ping --seq 5\n",
                             "s", {true, true});
  std::ostringstream log, err;
  StationSession s(std::move(cfg), log, err);
  std::vector<Json> r = s.handle(hello());
  ASSERT_EQ(r.size(), 2u);  // the replay has nothing to send; the ping goes
  EXPECT_EQ(r[0]["type"], "tx");
  r = s.handle(msg("tick", 1'000'000));
  ASSERT_EQ(r.size(), 1u);  // --seq 5 again: not above the stored 5
  EXPECT_EQ(s.action_errors(), 2);
  const auto errors = of_type(lines_of(log.str()), "error");
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0]["where"], "s:1");
  EXPECT_NE(errors[0]["error"].get<std::string>().find("nothing was sent"), std::string::npos);
  EXPECT_EQ(errors[1]["where"], "s:3");
}

TEST(GroundStation, ProtocolViolationsAreErrors) {
  std::ostringstream log, err;
  StationSession s({}, log, err);
  EXPECT_THROW(s.handle(Json::array()), IoError);
  EXPECT_THROW(s.handle({{"t_us", 1}}), IoError);
  EXPECT_THROW(s.handle({{"type", "tick"}}), IoError);
  EXPECT_THROW(s.handle({{"type", "rx"}, {"t_us", -5}}), IoError);
  // A bad hex in an rx is logged, not fatal.
  EXPECT_EQ(s.handle({{"type", "rx"}, {"t_us", 5}, {"hex", "zz"}, {"crc_ok", true}}).size(), 1u);
  EXPECT_EQ(lines_of(log.str())[0]["kind"], "unknown");
}

// ---- over a Unix socket: the fake simulator in a thread.

class FakeSimulator {
 public:
  explicit FakeSimulator(const std::string& path) {
    listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof(a.sun_path) - 1);
    EXPECT_EQ(::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    EXPECT_EQ(::listen(listen_fd_, 1), 0);
  }
  ~FakeSimulator() {
    if (fd_ >= 0) ::close(fd_);
    ::close(listen_fd_);
  }
  void accept() { fd_ = ::accept(listen_fd_, nullptr, nullptr); }
  void send(const Json& j) {
    const std::string s = j.dump() + "\n";
    EXPECT_EQ(::write(fd_, s.data(), s.size()), static_cast<ssize_t>(s.size()));
  }
  // The tool's answer: lines up to and including done (5 s at most).
  std::vector<Json> answer() {
    std::vector<Json> out;
    for (;;) {
      size_t pos;
      while ((pos = buf_.find('\n')) != std::string::npos) {
        out.push_back(Json::parse(buf_.substr(0, pos)));
        buf_.erase(0, pos + 1);
        if (out.back()["type"] == "done") return out;
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 5000) <= 0) return out;
      char b[4096];
      const ssize_t n = ::read(fd_, b, sizeof(b));
      if (n <= 0) return out;
      buf_.append(b, static_cast<size_t>(n));
    }
  }
  void close() {
    ::close(fd_);
    fd_ = -1;
  }

 private:
  int listen_fd_ = -1, fd_ = -1;
  std::string buf_;
};

TEST(GroundStation, WholeToolOverAUnixSocket) {
  TempDir d;
  const std::string sock = d.file("stanford.sock");
  FakeSimulator sim(sock);
  std::vector<std::vector<Json>> answers;
  std::thread t([&] {
    sim.accept();
    sim.send(hello());
    answers.push_back(sim.answer());
    sim.send(rx(30'000'000, beacon(0x3A, 1)));
    answers.push_back(sim.answer());
    sim.send(rx(60'000'000, beacon(0x3A, 2)));
    answers.push_back(sim.answer());
    sim.send({{"type", "sent"}, {"t_us", 60'500'000}, {"end_us", 60'530'000}, {"id", 1}});
    answers.push_back(sim.answer());
    sim.send(msg("tick", 120'000'000));
    answers.push_back(sim.answer());
    sim.send(msg("end", 200'000'000));
    sim.close();
  });
  StationConfig cfg;
  cfg.key = test_key();
  cfg.seq_file = d.file("seq");
  cfg.actions = parse_script("on-beacon 0x3a 2 +500 ping\n", "script", {true, true});
  std::ostringstream log, err;
  StationSession s(std::move(cfg), log, err);
  StationRun run;
  run.socket_path = sock;
  EXPECT_EQ(run_station(run, s, err), 0) << err.str();
  t.join();
  ASSERT_EQ(answers.size(), 5u);
  const Json done = {{"type", "done"}};
  ASSERT_EQ(answers[0].size(), 1u);
  EXPECT_EQ(answers[0][0], done);
  ASSERT_EQ(answers[1].size(), 1u);
  EXPECT_EQ(answers[1][0], done);
  ASSERT_EQ(answers[2].size(), 2u);
  EXPECT_EQ(answers[2][0]["type"], "tx");
  EXPECT_EQ(answers[2][0]["delay_ms"], 500);
  Satellite lf(0x3A);
  EXPECT_TRUE(lf.check(answers[2][0]["hex"]).accepted);
  EXPECT_EQ(answers[3].size(), 1u);
  EXPECT_EQ(answers[4].size(), 1u);
  const auto lines = lines_of(log.str());
  EXPECT_EQ(of_type(lines, "rx").size(), 2u);
  EXPECT_EQ(of_type(lines, "sent").size(), 1u);
  EXPECT_NE(err.str().find("station stanford: heard 2 packets"), std::string::npos) << err.str();
}

TEST(GroundStation, OperatorLinesFromStdinAndAConnectionLostBeforeEnd) {
  TempDir d;
  const std::string sock = d.file("s.sock");
  FakeSimulator sim(sock);
  int in[2];
  ASSERT_EQ(::pipe(in), 0);
  const std::string typed = "now 0x3a ping\nnonsense\n";
  ASSERT_EQ(::write(in[1], typed.data(), typed.size()),
            static_cast<ssize_t>(typed.size()));  // not closed: no EOF
  std::vector<Json> first, second;
  std::thread t([&] {
    sim.accept();
    sim.send(hello());
    first = sim.answer();
    sim.send(msg("tick", 60'000'000));
    second = sim.answer();
    sim.close();  // gone without "end"
  });
  StationConfig cfg;
  cfg.key = test_key();
  cfg.seq_file = d.file("seq");
  std::ostringstream log, err;
  StationSession s(std::move(cfg), log, err);
  StationRun run;
  run.socket_path = sock;
  run.read_stdin = true;
  run.stdin_fd = in[0];
  EXPECT_EQ(run_station(run, s, err), kExitFailure);
  t.join();
  ::close(in[0]);
  ::close(in[1]);
  ASSERT_EQ(first.size(), 2u);  // the typed ping went with the hello's answer
  EXPECT_EQ(first[0]["type"], "tx");
  EXPECT_EQ(second.size(), 1u);
  EXPECT_NE(err.str().find("stdin:2: unknown trigger 'nonsense'"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("closed the connection before 'end'"), std::string::npos) << err.str();
}

TEST(GroundStation, NoSimulatorIsAFailure) {
  TempDir d;
  std::ostringstream log, err;
  StationSession s({}, log, err);
  StationRun run;
  run.socket_path = d.file("nobody.sock");
  run.connect_timeout_s = 0;
  EXPECT_EQ(run_station(run, s, err), kExitFailure);
  EXPECT_NE(err.str().find("cannot connect"), std::string::npos) << err.str();
}

}  // namespace
