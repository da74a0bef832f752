// The simulator's S1216 GPS receiver model (port_host/sim/devices/
// gps_receiver_model): power and time to first fix, NMEA and binary output
// (checksums, fields against the truth within the noise), the command
// answers, outages and the COCOM limits.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "port_host/sim/devices/gps_receiver_model.hpp"
#include "port_host/sim/orbit/frames.hpp"

namespace {

using swarmsat::sim::GpsReceiverConfig;
using swarmsat::sim::GpsReceiverModel;
using swarmsat::sim::GpsTruth;
namespace orbit = swarmsat::sim::orbit;
using Bytes = std::vector<uint8_t>;

constexpr uint64_t kS = 1000000;

// A satellite at 525 km over (10 N, 20 E), moving east at 7.6 km/s.
GpsTruth truth(uint64_t t_us) {
  const orbit::Vec3 r = orbit::geodetic_to_ecef({10 * M_PI / 180, 20 * M_PI / 180, 525e3});
  const orbit::Vec3 east{-std::sin(20 * M_PI / 180), std::cos(20 * M_PI / 180), 0};
  return {r, east * 7600.0, 2461406.5 + static_cast<double>(t_us) / 86400e6};
}

struct Rig {
  explicit Rig(GpsReceiverConfig c = {}) : gps(c, truth, [this](uint64_t t, const Bytes& b) { out.push_back({t, b}); }) {}
  void run_to(uint64_t t) { gps.advance_to(t); }
  std::string text() const {
    std::string s;
    for (const auto& [t, b] : out) s.append(b.begin(), b.end());
    return s;
  }
  std::vector<std::pair<uint64_t, Bytes>> out;
  GpsReceiverModel gps;
};

// The A8 payloads in the output (frames checked).
std::vector<Bytes> a8_frames(const std::vector<std::pair<uint64_t, Bytes>>& out) {
  std::vector<Bytes> v;
  for (const auto& [t, b] : out) {
    if (b.size() < 7 || b[0] != 0xA0 || b[1] != 0xA1) continue;
    const size_t pl = (b[2] << 8) | b[3];
    EXPECT_EQ(b.size(), pl + 7);
    uint8_t cs = 0;
    for (size_t i = 0; i < pl; ++i) cs ^= b[4 + i];
    EXPECT_EQ(b[4 + pl], cs);
    EXPECT_EQ(b[5 + pl], 0x0D);
    if (b[4] == 0xA8) v.emplace_back(b.begin() + 4, b.begin() + 4 + static_cast<long>(pl));
  }
  return v;
}

int32_t be32(const Bytes& p, size_t o) {
  return static_cast<int32_t>((uint32_t(p[o]) << 24) | (uint32_t(p[o + 1]) << 16) | (uint32_t(p[o + 2]) << 8) | p[o + 3]);
}

TEST(GpsModel, SilentWhenOffThenNmeaAtOneHertzWithAFixAfterTtff) {
  Rig r;
  r.run_to(10 * kS);
  EXPECT_TRUE(r.out.empty());
  r.gps.set_power(10 * kS, true);
  r.run_to(60 * kS);
  // 1 Hz from the first whole second >= 1 s after power-on: 11 .. 59 s.
  const std::string t = r.text();
  size_t gga = 0, fixed = 0;
  for (size_t p = t.find("$GPGGA"); p != std::string::npos; p = t.find("$GPGGA", p + 1)) {
    ++gga;
    const size_t end = t.find('\n', p);
    const std::string line = t.substr(p, end - p);
    // checksum: XOR between $ and *
    const size_t star = line.find('*');
    uint8_t cs = 0;
    for (size_t i = 1; i < star; ++i) cs ^= static_cast<uint8_t>(line[i]);
    EXPECT_EQ(std::stoi(line.substr(star + 1, 2), nullptr, 16), cs) << line;
    if (line.find(",1,09,") != std::string::npos) ++fixed;
  }
  EXPECT_EQ(gga, 49u);
  // A fix from 29 s after power-on: epochs 39 .. 59.
  EXPECT_EQ(fixed, 21u);
  EXPECT_NE(t.find("$GPRMC"), std::string::npos);
  EXPECT_NE(t.find("$GPGSA"), std::string::npos);
  // Each epoch arrives after the latency plus its time on the wire at 9600 baud.
  EXPECT_GT(r.out.front().first, 11 * kS + 100000);
  r.gps.set_power(60 * kS, false);
  const size_t n = r.out.size();
  r.run_to(100 * kS);
  EXPECT_EQ(r.out.size(), n);
}

TEST(GpsModel, BinaryAfterTheCommandWithAckAndFieldsWithinTheNoise) {
  GpsReceiverConfig c;
  c.ttff_s = 2;
  Rig r(c);
  r.gps.set_power(0, true);
  // Configure message type: binary (0x09, type 2, RAM).
  const Bytes cmd = GpsReceiverModel::binary_frame({0x09, 0x02, 0x00});
  r.gps.receive(500000, cmd.data(), cmd.size());
  r.run_to(600000);
  ASSERT_EQ(r.out.size(), 1u);
  EXPECT_EQ(r.out[0].second, GpsReceiverModel::binary_frame({0x83, 0x09}));
  r.run_to(200 * kS);
  const auto frames = a8_frames(r.out);
  ASSERT_GT(frames.size(), 190u);
  double sum2 = 0;
  int n = 0;
  for (const Bytes& p : frames) {
    ASSERT_EQ(p.size(), 59u);
    if (p[1] != 2) continue;  // 3D fixes
    const GpsTruth tr = truth(0);
    const double dx = be32(p, 35) / 100.0 - tr.r_ecef.x, dy = be32(p, 39) / 100.0 - tr.r_ecef.y,
                 dz = be32(p, 43) / 100.0 - tr.r_ecef.z;
    sum2 += dx * dx + dy * dy + dz * dz;
    ++n;
    EXPECT_NEAR(be32(p, 47) / 100.0, tr.v_ecef.x, 2.0);
  }
  ASSERT_GT(n, 190);
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * n)), 10.0, 1.5);  // per-axis sigma
  // A bad command gets a NACK; a bad checksum nothing.
  const size_t before = r.out.size();
  const Bytes bad = GpsReceiverModel::binary_frame({0x77, 0x01});
  r.gps.receive(200 * kS + 10, bad.data(), bad.size());
  Bytes corrupt = cmd;
  corrupt[6] ^= 1;
  r.gps.receive(200 * kS + 20, corrupt.data(), corrupt.size());
  r.run_to(200 * kS + 500000);
  EXPECT_EQ(r.gps.stats().nacks, 1u);
  EXPECT_EQ(r.gps.stats().commands, 2u);
  EXPECT_GT(r.out.size(), before);
}

TEST(GpsModel, CocomLimitsAndOutagesGiveEpochsWithoutAFix) {
  GpsReceiverConfig c;
  c.ttff_s = 1;
  c.cocom_limits = true;
  Rig locked(c);
  locked.gps.set_power(0, true);
  locked.run_to(30 * kS);
  EXPECT_EQ(locked.gps.stats().fixes, 0u);
  EXPECT_GT(locked.gps.stats().no_fix, 25u);
  c.cocom_limits = false;
  c.outages = {{10, 20}};
  Rig outage(c);
  outage.gps.set_power(0, true);
  outage.run_to(30 * kS);
  EXPECT_EQ(outage.gps.stats().no_fix, 10u);  // epochs 10 .. 19
  EXPECT_EQ(outage.gps.stats().fixes, outage.gps.stats().epochs - 10);
}

// The fix listener reports each fix's own error: its statistics follow the
// configured noise (3-D RMS = sqrt(3) sigma) and outages report nothing.
TEST(GpsModel, FixListenerReportsTheNoiseOfEveryFix) {
  GpsReceiverConfig c;
  c.ttff_s = 1;
  c.pos_sigma_m = 20;
  c.vel_sigma_mps = 1;
  c.outages = {{100, 200}};
  Rig rig(c);
  std::vector<GpsReceiverModel::FixError> seen;
  rig.gps.set_fix_listener([&](const GpsReceiverModel::FixError& e) { seen.push_back(e); });
  rig.gps.set_power(0, true);
  rig.run_to(1000 * kS);
  ASSERT_EQ(seen.size(), rig.gps.stats().fixes);
  double sp = 0, sv = 0;
  for (const auto& e : seen) {
    sp += e.pos_err_m * e.pos_err_m;
    sv += e.vel_err_mps * e.vel_err_mps;
  }
  EXPECT_NEAR(std::sqrt(sp / seen.size()), 20 * std::sqrt(3.0), 2.0);
  EXPECT_NEAR(std::sqrt(sv / seen.size()), std::sqrt(3.0), 0.1);
  // GPS seconds a second apart (to the Julian date's ~40 us), the outage's 100 missing.
  size_t gaps = 0;
  for (size_t k = 1; k < seen.size(); ++k) {
    const double step = seen[k].gps_s - seen[k - 1].gps_s;
    const bool gap = std::fabs(step - 101.0) < 1e-3;
    EXPECT_TRUE(std::fabs(step - 1.0) < 1e-3 || gap) << step;
    gaps += gap;
  }
  EXPECT_EQ(gaps, 1u);
}

}  // namespace
