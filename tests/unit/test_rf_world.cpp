// The simulator's radio world (issue 4, items 2-3): tabulated truth orbits,
// scenario orbits and ground stations, the ground tool's socket in lockstep,
// and who hears whom (elevation masks, Earth blockage, the bench).
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <thread>

#include "port_host/sim/ground_tool_link.hpp"
#include "port_host/sim/orbit/ephemeris.hpp"
#include "port_host/sim/rf_world.hpp"
#include "port_host/sim/scenario.hpp"

namespace orb = swarmsat::sim::orbit;
using swarmsat::sim::GroundToolLink;
using swarmsat::sim::parse_scenario;
using swarmsat::sim::RfWorld;
using swarmsat::sim::Sx1276Model;

namespace {

orb::ClassicalElements sso525() {
  orb::ClassicalElements el;
  el.a_m = orb::kWgs84A + 525e3;
  el.i_rad = 97.5 * orb::kDegToRad;
  el.raan_rad = 30 * orb::kDegToRad;
  return el;
}

std::string temp_dir(const char* name) {
  const std::string d = std::string("/tmp/swarmsat-test-") + name + "-" + std::to_string(::getpid());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(Ephemeris, InterpolatesThePropagatorToWellUnderAMetre) {
  const orb::Ephemeris eph(sso525(), 6000, 10.0);
  orb::TwoBodyJ2Propagator p(sso525(), {5.0, true});
  double worst = 0, worst_v = 0;
  for (double t = 0; t <= 6000; t += 3.7) {  // off the grid
    const orb::StateVector a = eph.state_at(t), b = p.state_at(t);
    worst = std::max(worst, orb::norm(a.r - b.r));
    worst_v = std::max(worst_v, orb::norm(a.v - b.v));
  }
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(worst_v, 0.01);
  // Any order of queries gives the same answer (the RF channel jumps about).
  EXPECT_EQ(orb::norm(eph.position_at(5000.5)), orb::norm(eph.position_at(5000.5)));
}

TEST(Scenario, Iso8601ToJulianDate) {
  EXPECT_DOUBLE_EQ(swarmsat::sim::julian_date_from_iso8601("2027-01-01T00:00:00Z"), 2461406.5);
  EXPECT_DOUBLE_EQ(swarmsat::sim::julian_date_from_iso8601("2000-01-01T12:00:00Z"), 2451545.0);
  EXPECT_NEAR(swarmsat::sim::julian_date_from_iso8601("1992-08-20T12:14:00Z"), 2448855.009722, 1e-6);
  EXPECT_THROW(swarmsat::sim::julian_date_from_iso8601("2027-13-01T00:00:00Z"), std::runtime_error);
  EXPECT_THROW(swarmsat::sim::julian_date_from_iso8601("yesterday"), std::runtime_error);
}

TEST(Scenario, OrbitsAndGroundStationsParseWithDefaults) {
  const auto s = parse_scenario(R"({"epoch_utc":"2027-01-01T06:00:00Z",
    "nodes":[{"name":"a","devices":["sx1276"],"orbit":{"altitude_km":525,"raan_deg":30},
              "uhf":{"external_pa_db":10}}],
    "ground_stations":[{"name":"stanford","lat_deg":37.4275,"lon_deg":-122.1697}]})",
                                "t");
  ASSERT_TRUE(s.nodes[0].orbit.present);
  EXPECT_EQ(s.nodes[0].orbit.inclination_deg, 97.5);
  EXPECT_EQ(s.nodes[0].uhf.external_pa_db, 10);
  EXPECT_DOUBLE_EQ(s.epoch_jd, 2461406.75);
  ASSERT_EQ(s.ground_stations.size(), 1u);
  EXPECT_EQ(s.ground_stations[0].min_elevation_deg, 10);
  EXPECT_EQ(s.ground_stations[0].tool, "optional");
  EXPECT_EQ(s.ground_stations[0].frequency_hz, 915.6e6);
}

TEST(Scenario, BadOrbitsAndStationsAreNamed) {
  auto msg = [](const char* text) {
    try {
      parse_scenario(text, "s.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","orbit":{"altitude_km":50}}]})").find("nodes[0].orbit.altitude_km"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","orbit":{"alt":5}}]})").find("unknown field 'alt'"), std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a"}],"ground_stations":[{"name":"g","lat_deg":95,"lon_deg":0}]})")
                .find("ground_stations[0].lat_deg"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a"}],"ground_stations":[{"name":"a","lat_deg":0,"lon_deg":0}]})")
                .find("repeats"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a"}],"ground_stations":[{"name":"g","lat_deg":0,"lon_deg":0,"tool":"x"}]})")
                .find(".tool"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a"}],"epoch_utc":"noon"})").find("epoch_utc"), std::string::npos);
  // The GPS receiver's settings: only with the device, in range, outages as ordered pairs.
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","gps":{"pos_sigma_m":5}}]})").find("no device \"gps\""),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","devices":["gps"],"gps":{"pos_sigma_m":-1}}]})").find("gps.pos_sigma_m"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","devices":["gps"],"gps":{"outages":[[20,10]]}}]})").find("gps.outages"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","devices":["gps"],"gps":{"cocom_limits":1}}]})").find("cocom_limits"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","devices":["gps"],"gps":{"noise":1}}]})").find("unknown field 'noise'"),
            std::string::npos);
}

TEST(Scenario, GpsSettingsParseWithTheReceiversDefaults) {
  const auto s = parse_scenario(R"({"nodes":[{"name":"a","devices":["gps"]},
    {"name":"b","devices":["gps"],"gps":{"pos_sigma_m":100,"vel_sigma_mps":1,"ttff_s":60,
     "cocom_limits":true,"outages":[[600,1800],[3000,3060]]}}]})",
                                "t");
  EXPECT_EQ(s.nodes[0].gps.pos_sigma_m, 10);
  EXPECT_EQ(s.nodes[0].gps.vel_sigma_mps, 0.3);
  EXPECT_TRUE(s.nodes[0].gps.outages.empty());
  EXPECT_EQ(s.nodes[1].gps.pos_sigma_m, 100);
  EXPECT_EQ(s.nodes[1].gps.ttff_s, 60);
  EXPECT_TRUE(s.nodes[1].gps.cocom_limits);
  ASSERT_EQ(s.nodes[1].gps.outages.size(), 2u);
  EXPECT_EQ(s.nodes[1].gps.outages[1].first, 3000);
}

// Issue 7: the ranging noise override, the RTN target, and a node config
// too long for the handshake (it was cut there, silently losing keys).
TEST(Scenario, RangingNoiseRtnTargetAndConfigLength) {
  auto msg = [](const std::string& text) {
    try {
      parse_scenario(text, "s.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const char* orbit = R"("orbit":{"altitude_km":525})";
  const auto s = parse_scenario(std::string(R"({"nodes":[{"name":"a","devices":["sx1280"],)") + orbit +
                                    R"(,"sband":{"ranging_noise_m":0.5}},{"name":"b","devices":["sx1280"],)" +
                                    orbit + R"(,"rtn_target":"a"}]})",
                                "t");
  EXPECT_TRUE(s.nodes[0].sband.has_ranging_noise);
  EXPECT_EQ(s.nodes[0].sband.ranging_noise_m, 0.5);
  EXPECT_FALSE(s.nodes[1].sband.has_ranging_noise);
  EXPECT_EQ(s.nodes[1].rtn_target, "a");
  const swarmsat::sim::Sx1280Model::Params p = swarmsat::sim::sband_model_params(s.nodes[0].sband, 1);
  EXPECT_EQ(swarmsat::sim::Sx1280Model::ranging_sigma_m(p.noise, 10, 812.5e3, 0, 0), 0.5);  // whatever the link
  const auto q = swarmsat::sim::sband_model_params(s.nodes[1].sband, 1);
  EXPECT_GT(swarmsat::sim::Sx1280Model::ranging_sigma_m(q.noise, 10, 812.5e3, 0, 0), 1.0);  // the law
  EXPECT_NE(msg(std::string(R"({"nodes":[{"name":"a",)") + orbit + R"(,"rtn_target":"c"}]})").find("rtn_target"),
            std::string::npos);
  EXPECT_NE(msg(std::string(R"({"nodes":[{"name":"a",)") + orbit + R"(,"rtn_target":"a"}]})").find("rtn_target"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","devices":["sx1280"],"sband":{"ranging_noise_m":-1}}]})")
                .find("ranging_noise_m"),
            std::string::npos);
  std::string longcfg = R"({"nodes":[{"name":"a","config":{)";
  for (int i = 0; i < 8; ++i) {
    if (i > 0) longcfg += ",";
    longcfg += "\"key_number_";
    longcfg += static_cast<char>('0' + i);
    longcfg += "\":12345";
  }
  longcfg += "}}]}";
  EXPECT_NE(msg(longcfg).find("127"), std::string::npos);
}

// A tool on the other end of the socket: answers every message with what
// `answer` returns (JSON lines ending in done).
class FakeTool {
 public:
  explicit FakeTool(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    ok_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~FakeTool() { ::close(fd_); }
  bool ok() const { return ok_; }
  std::string read_line() {
    std::string line;
    char c;
    while (::read(fd_, &c, 1) == 1 && c != '\n') line.push_back(c);
    return line;
  }
  void write(const std::string& s) { ASSERT_EQ(::write(fd_, s.data(), s.size()), static_cast<ssize_t>(s.size())); }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

TEST(GroundToolLink, ExchangesInLockstepAndRefusesBadHex) {
  const std::string dir = temp_dir("link");
  GroundToolLink link;
  link.listen(dir + "/g.sock");
  EXPECT_FALSE(link.accept(0));
  FakeTool tool(dir + "/g.sock");
  ASSERT_TRUE(tool.ok());
  ASSERT_TRUE(link.accept(1));
  std::thread t([&] {
    EXPECT_NE(tool.read_line().find("\"type\":\"rx\""), std::string::npos);
    tool.write("{\"type\":\"tx\",\"hex\":\"0102ff\",\"delay_ms\":500,\"id\":3}\n"
               "not json\n{\"type\":\"tx\",\"hex\":\"zz\"}\n{\"type\":\"done\"}\n");
  });
  std::vector<GroundToolLink::TxRequest> txs;
  std::string why;
  ASSERT_TRUE(link.exchange({{"type", "rx"}, {"t_us", 5}}, 5.0, txs, why));
  t.join();
  ASSERT_EQ(txs.size(), 2u);
  EXPECT_EQ(txs[0].bytes, (std::vector<uint8_t>{1, 2, 0xFF}));
  EXPECT_EQ(txs[0].delay_ms, 500);
  EXPECT_EQ(txs[0].id, 3);
  EXPECT_TRUE(txs[0].error.empty());
  EXPECT_EQ(txs[1].error, "bad_hex");
}

TEST(GroundToolLink, ASilentToolTimesOutAndIsDropped) {
  const std::string dir = temp_dir("silent");
  GroundToolLink link;
  link.listen(dir + "/g.sock");
  FakeTool tool(dir + "/g.sock");
  ASSERT_TRUE(link.accept(1));
  std::vector<GroundToolLink::TxRequest> txs;
  std::string why;
  EXPECT_FALSE(link.exchange({{"type", "tick"}, {"t_us", 0}}, 0.2, txs, why));
  EXPECT_EQ(why, "timeout");
  EXPECT_FALSE(link.connected());
}

namespace {

Sx1276Model::TxFrame beacon_at(uint64_t t_us) {
  Sx1276Model::TxFrame f;
  f.start_us = t_us;
  f.frequency_hz = 915600000;
  f.air.spreading_factor = 7;
  f.air.bandwidth_hz = 500e3;
  f.air.coding_rate = 4;
  f.air.preamble_symbols = 8;
  f.air.crc_on = true;
  f.power_dbm = 20;
  f.payload.assign(45, 0xA5);
  f.end_us = t_us + swarmsat::sim::rf::lora_time_on_air_us(f.air, 45);
  return f;
}

}  // namespace

// One satellite beacons every 30 s for a day; Stanford (tool none) hears it
// only above its mask, and two radios on the bench hear each other.
// Satellites released together (orbit.dispersion_*): the same elements give
// states 10 m / 0.1 m/s apart per axis, the same for the same seed, and
// they drift apart along track by about a km an hour, as V-R3x's did.
TEST(RfWorld, DeploymentDispersionSpreadsSatellitesReleasedTogether) {
  const char* text = R"({"duration_s":7200,"seed":4,
    "nodes":[{"name":"a","orbit":{"altitude_km":525,"dispersion_pos_m":10,"dispersion_vel_mps":0.1}},
             {"name":"b","orbit":{"altitude_km":525,"dispersion_pos_m":10,"dispersion_vel_mps":0.1}},
             {"name":"c","orbit":{"altitude_km":525}}]})";
  auto s = parse_scenario(text, "t");
  EXPECT_EQ(s.nodes[0].orbit.dispersion_vel_mps, 0.1);
  auto quiet = [](uint64_t, size_t, const std::string&, const std::string&, const std::string&) {};
  RfWorld w(s, 7200000000ull, temp_dir("deploy"), quiet), again(s, 7200000000ull, temp_dir("deploy2"), quiet);
  auto dist = [](const orb::Vec3& p, const orb::Vec3& q) {
    return std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) + (p.z - q.z) * (p.z - q.z));
  };
  const double d0 = dist(w.position_of(0, 0), w.position_of(1, 0));
  EXPECT_GT(d0, 2.0);
  EXPECT_LT(d0, 60.0);  // a few sigma of 10 m per axis, both ways
  EXPECT_LT(dist(w.position_of(2, 0), w.state_of(2, 0).r), 1e-6);  // no dispersion: the elements' state
  EXPECT_EQ(dist(w.position_of(0, 3600000000ull), again.position_of(0, 3600000000ull)), 0.0);  // deterministic
  const double d2h = dist(w.position_of(0, 7200000000ull), w.position_of(1, 7200000000ull));
  EXPECT_GT(d2h, 200.0);    // ~0.1 m/s along track: a drift of order 1 km/h
  EXPECT_LT(d2h, 20000.0);
  std::printf("deployment: %.1f m apart at release, %.2f km after 2 h\n", d0, d2h / 1000);
}

TEST(RfWorld, AStationHearsASatelliteOnlyAboveItsMask) {
  auto s = parse_scenario(R"({"duration_s":86400,
    "nodes":[{"name":"sat","devices":["sx1276"],"orbit":{"altitude_km":525,"raan_deg":30},
              "uhf":{"external_pa_db":10}}],
    "ground_stations":[{"name":"stanford","lat_deg":37.4275,"lon_deg":-122.1697,"alt_m":30,"tool":"none"}]})",
                          "t");
  std::vector<std::string> lines;
  RfWorld w(s, 86400000000ull, temp_dir("world"),
            [&](uint64_t, size_t, const std::string&, const std::string&, const std::string& text) {
              lines.push_back(text);
            });
  w.start();
  orb::GroundStation stanford{"stanford", 37.4275, -122.1697, 30, 10, 12};
  const orb::Ephemeris eph(sso525(), 86400);
  int visible = 0;
  for (uint64_t t = 30000000; t < 86400000000ull; t += 30000000) {
    w.on_tx(0, beacon_at(t));
    w.advance_to(t + 40000);
    visible += stanford.visible(eph.position_at(t * 1e-6), s.epoch_jd + t / 86400e6);
  }
  const auto st = w.station_summaries();
  ASSERT_EQ(st.size(), 1u);
  EXPECT_GT(visible, 20);
  // Every beacon above the mask reaches the station (30 dBm, 12 dBi: ~5 dB of
  // margin at 10 deg); a few near the mask fail their CRC (the PER curve).
  EXPECT_EQ(st[0].heard, static_cast<uint64_t>(visible));
  EXPECT_LE(st[0].crc_errors * 10, st[0].heard);
  for (const std::string& l : lines) {
    const auto p = l.find("el_deg=");
    ASSERT_NE(p, std::string::npos) << l;
    EXPECT_GE(std::stod(l.substr(p + 7)), 10.0) << l;
  }
}

TEST(RfWorld, BenchRadiosHearEachOtherOnlyWhileListening) {
  auto s = parse_scenario(R"({"duration_s":100,
    "nodes":[{"name":"a","devices":["sx1276"]},{"name":"b","devices":["sx1276"]}]})",
                          "t");
  RfWorld w(s, 100000000ull, temp_dir("bench"), [](auto...) {});
  w.start();
  Sx1276Model::RxState rx{true, 915600000, 7, 500e3};
  w.on_tx(0, beacon_at(1000000));  // b deaf
  EXPECT_TRUE(w.advance_to(2000000).empty());
  w.on_rx_state(1, 2500000, rx);
  EXPECT_EQ(w.listening_since(1), 2500000u);
  w.on_tx(0, beacon_at(3000000));
  const auto got = w.advance_to(4000000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].node, 1u);
  EXPECT_EQ(got[0].from, "a");
  EXPECT_TRUE(got[0].crc_ok);
  EXPECT_EQ(got[0].at_us, 3000000 + beacon_at(0).end_us);
}
