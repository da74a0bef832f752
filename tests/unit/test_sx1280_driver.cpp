// The real SX1280 driver (firmware/drivers/sx1280) against two instances of
// the simulator's SPI-command model (port_host/sim/devices/sx1280_model),
// linked by a tiny in-test channel: LoRa frames from one chip reach the
// other at the end of their airtime plus the propagation delay, a master's
// ranging request reaches the slave, and the slave's response is answered
// to the master with the true distance. The HAL adapters follow
// tests/unit/support/sx1276_bench.hpp: an hal::SpiDevice that calls the
// model at the fake clock's time, and GpioPins for NRESET (drives the
// model's reset line), BUSY and DIO1 (follow the model) whose bounded
// wait_level() advances the fake clock to the next event or to the bound.
// Every wait is logged with its bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "firmware/drivers/sx1280/sx1280.hpp"
#include "firmware/drivers/sx1280/sx1280_regs.hpp"
#include "hal/gpio.hpp"
#include "hal/spi.hpp"
#include "port_host/sim/devices/sx1280_model.hpp"
#include "support/fake_hal.hpp"
#include "support/sx1276_bench.hpp"  // WaitLog
#include "support/sx1280_bench.hpp"

namespace {

using hal::Status;
using swarmsat::drivers::Sx1280;
using swarmsat::drivers::Sx1280Bandwidth;
using swarmsat::drivers::Sx1280LoraConfig;
using swarmsat::drivers::Sx1280RangingConfig;
using swarmsat::drivers::Sx1280State;
using swarmsat::sim::Sx1280Model;
using swarmsat::test::FakeClock;
using swarmsat::test::WaitLog;
namespace reg = swarmsat::drivers::sx1280_reg;

constexpr hal::EventMask kDio1Event = swarmsat::test::kSx1280Dio1Event;
constexpr uint32_t kMaxAllowedWaitUs = 3'000'000;

// The channel between the two chips.
struct Link {
  double distance_m = 10000.0;
  double snr_db = 10.0;
  double rssi_dbm = -90.0;
  double freq_error_hz = 0.0;
  bool deliver_packets = true;
  bool answer_ranging = true;
};

class World {
 public:
  World(const Sx1280Model::Params& pa, const Sx1280Model::Params& pb) : a(pa), b(pb) {
    wire(a, b);
    wire(b, a);
  }
  uint64_t next_event_us() const {
    uint64_t t = std::min(a.next_event_us(), b.next_event_us());
    for (const Ev& e : pending_) t = std::min(t, e.at);
    return t;
  }
  void advance_to(uint64_t t) {
    for (int guard = 0; guard < 10000; ++guard) {
      auto it = std::min_element(pending_.begin(), pending_.end(),
                                 [](const Ev& x, const Ev& y) { return x.at < y.at; });
      const uint64_t models = std::min(a.next_event_us(), b.next_event_us());
      const uint64_t ev = it == pending_.end() ? Sx1280Model::kNoEvent : it->at;
      const uint64_t next = std::min(models, ev);
      if (next > t) break;
      a.advance_to(next);
      b.advance_to(next);
      if (ev == next) {
        const Ev e = *it;
        pending_.erase(it);
        handle(e);
      }
    }
    a.advance_to(t);
    b.advance_to(t);
  }
  uint64_t tau_us() const { return static_cast<uint64_t>(std::llround(link.distance_m / 299792458.0 * 1e6)); }

  Sx1280Model a, b;
  Link link;
  uint32_t delivered = 0;

 private:
  enum class Kind { packet, request, answer };
  struct Ev {
    uint64_t at;
    Kind kind;
    Sx1280Model* to;
    Sx1280Model* from;
    Sx1280Model::TxFrame frame;
    Sx1280Model::RangingRequest request;
  };
  void wire(Sx1280Model& from, Sx1280Model& to) {
    from.set_tx_listener([this, &from, &to](const Sx1280Model::TxFrame& f) {
      pending_.push_back({f.end_us + tau_us(), Kind::packet, &to, &from, f, {}});
    });
    from.set_ranging_request_listener([this, &from, &to](const Sx1280Model::RangingRequest& r) {
      pending_.push_back({r.end_us + tau_us(), Kind::request, &to, &from, {}, r});
    });
  }
  void handle(const Ev& e) {
    switch (e.kind) {
      case Kind::packet: {
        const Sx1280Model::RxState s = e.to->rx_state();
        const bool same = s.listening && s.packet_type == Sx1280Model::PacketType::lora &&
                          s.spreading_factor == e.frame.air.spreading_factor &&
                          s.bandwidth_hz == e.frame.air.bandwidth_hz &&
                          s.frequency_hz == e.frame.frequency_hz;
        if (same && link.deliver_packets &&
            e.to->deliver(e.at, e.frame.payload, link.rssi_dbm, link.snr_db, true, link.freq_error_hz))
          ++delivered;
        break;
      }
      case Kind::request:
        if (e.to->ranging_request_arrived(e.at, e.request, link.snr_db, link.rssi_dbm) ==
                Sx1280Model::SlaveOutcome::answered &&
            link.answer_ranging)
          pending_.push_back(
              {e.to->last_response_end_us() + tau_us(), Kind::answer, e.from, e.to, {}, e.request});
        break;
      case Kind::answer:
        e.to->ranging_answer(e.at,
                             {link.distance_m, link.snr_db, link.snr_db, link.rssi_dbm, link.freq_error_hz});
        break;
    }
  }
  std::vector<Ev> pending_;
};

using ModelSpi = swarmsat::test::Sx1280ModelSpi<World>;
using ModelPin = swarmsat::test::Sx1280ModelPin<World>;

// One satellite's radio: the driver with its SPI and three pins.
struct Radio {
  Radio(World& w, Sx1280Model& m, FakeClock& c, WaitLog& log)
      : model(m),
        spi(w, m, c),
        reset(ModelPin::Role::reset, w, m, c, log),
        busy(ModelPin::Role::busy, w, m, c, log),
        dio1(ModelPin::Role::dio1, w, m, c, log),
        drv(spi, reset, busy, dio1, c) {}
  Sx1280Model& model;
  ModelSpi spi;
  ModelPin reset, busy, dio1;
  Sx1280 drv;
};

Sx1280Model::Params unit(uint64_t seed, double scale = 1.0, double offset = 0.0) {
  Sx1280Model::Params p;
  p.seed = seed;
  p.range_scale = scale;
  p.range_offset_m = offset;
  return p;
}

class Sx1280DriverTest : public ::testing::Test {
 protected:
  Sx1280DriverTest() { clock.advance(1000); }
  ~Sx1280DriverTest() override {
    for (const WaitLog::Wait& w : log.waits) EXPECT_LE(w.timeout_us, kMaxAllowedWaitUs);
    // The driver waited for BUSY before every command.
    EXPECT_EQ(world.a.busy_violations(), 0u);
    EXPECT_EQ(world.b.busy_violations(), 0u);
    // It never read a filtered result or one without the freeze bit.
    EXPECT_EQ(world.a.nonraw_result_reads() + world.b.nonraw_result_reads(), 0u);
    EXPECT_EQ(world.a.unfrozen_result_reads() + world.b.unfrozen_result_reads(), 0u);
    EXPECT_EQ(world.a.sf_register_mismatches() + world.b.sf_register_mismatches(), 0u);
  }
  void init_both(const Sx1280LoraConfig& cfg = swarmsat::drivers::sx1280_crosslink_config()) {
    ASSERT_EQ(a.drv.init(cfg), Status::ok);
    ASSERT_EQ(b.drv.init(cfg), Status::ok);
  }
  static std::vector<uint8_t> payload(size_t n, uint8_t seed = 1) {
    std::vector<uint8_t> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>(seed + 13 * i);
    return v;
  }
  // What a task does: wait for DIO1 (bounded by the deadline).
  static void wait_dio1(Radio& r, uint64_t deadline, FakeClock& c) {
    const uint64_t now = c.now_us();
    (void)r.dio1.wait_level(true, deadline > now ? static_cast<uint32_t>(deadline - now) : 1);
  }
  // A ranging exchange: b is the slave at `addr`, a the master asking for `ask`.
  swarmsat::Result<swarmsat::drivers::Sx1280RangingResult> range(uint32_t addr, uint32_t ask) {
    Sx1280RangingConfig slave = swarmsat::drivers::sx1280_ranging_config(addr);
    Sx1280RangingConfig master = swarmsat::drivers::sx1280_ranging_config(ask);
    EXPECT_EQ(b.drv.start_ranging_slave(slave, 500000), Status::ok);
    EXPECT_EQ(a.drv.start_ranging_master(master), Status::ok);
    swarmsat::Result<swarmsat::drivers::Sx1280RangingResult> r = Status::busy;
    for (int i = 0; i < 4 && r.status() == Status::busy; ++i) {
      wait_dio1(a, a.drv.ranging_deadline_us(), clock);
      r = a.drv.finish_ranging();
    }
    return r;
  }

  FakeClock clock;
  World world{unit(11), unit(22)};
  WaitLog log;
  Radio a{world, world.a, clock, log};
  Radio b{world, world.b, clock, log};
};

// --- init / configuration ----------------------------------------------------

TEST_F(Sx1280DriverTest, InitResetsWaitsForBusyChecksTheChipAndConfiguresLora) {
  const uint64_t t0 = clock.now_us();
  ASSERT_EQ(a.drv.init(swarmsat::drivers::sx1280_crosslink_config()), Status::ok);
  EXPECT_EQ(a.drv.state(), Sx1280State::standby);
  // NRESET low >= 1 ms, then released; the first command after BUSY fell.
  ASSERT_GE(a.reset.writes.size(), 2u);
  EXPECT_FALSE(a.reset.writes[0].second);
  EXPECT_GE(a.reset.writes[1].first - a.reset.writes[0].first, Sx1280::kResetLowUs);
  EXPECT_GE(clock.now_us() - t0, Sx1280::kResetLowUs + Sx1280Model::Timing{}.boot_us);
  EXPECT_EQ(a.dio1.edge, hal::Edge::rising);
  EXPECT_EQ(world.a.packet_type(), Sx1280Model::PacketType::lora);
  EXPECT_EQ(world.a.modulation_param(0), 0x50);  // SF5
  EXPECT_EQ(world.a.modulation_param(1), 0x0A);  // 1625 kHz
  EXPECT_EQ(world.a.modulation_param(2), 0x01);  // CR 4/5
  EXPECT_EQ(world.a.packet_param(0), 0x16);      // preamble 12 = 6 * 2^1 (exponent 1..15)
  EXPECT_EQ(world.a.packet_param(3), 0x20);      // CRC on
  EXPECT_EQ(world.a.packet_param(4), 0x40);      // standard IQ
  EXPECT_EQ(world.a.reg(0x0925), 0x1E);
  EXPECT_EQ(world.a.reg(0x093C) & 0x01, 0x01);
  EXPECT_EQ(world.a.regulator_mode(), 1);  // DC-DC
  EXPECT_DOUBLE_EQ(world.a.tx_power_dbm(), 13.0);
  EXPECT_NEAR(world.a.frequency_hz(), 2400e6, 199);
  EXPECT_EQ(a.drv.counters().command_errors, 0u);
  EXPECT_EQ(a.drv.counters().busy_timeouts, 0u);
}

TEST_F(Sx1280DriverTest, NoChipIsNoDevice) {
  a.spi.no_chip = true;
  EXPECT_EQ(a.drv.init(swarmsat::drivers::sx1280_crosslink_config()), Status::no_device);
  EXPECT_EQ(a.drv.state(), Sx1280State::off);
  EXPECT_GE(a.drv.counters().bad_status, 1u);
  EXPECT_EQ(a.drv.standby(), Status::no_device);
  EXPECT_EQ(a.drv.counters().not_ready, 1u);
}

TEST_F(Sx1280DriverTest, ConfigurationsAreCheckedAndDefaultsAreTheChosenOnes) {
  const Sx1280LoraConfig x = swarmsat::drivers::sx1280_crosslink_config();
  EXPECT_EQ(x.spreading_factor, 5);
  EXPECT_EQ(x.bandwidth, Sx1280Bandwidth::bw1625);
  EXPECT_EQ(x.coding_rate, 1);
  const Sx1280RangingConfig r = swarmsat::drivers::sx1280_ranging_config(7);
  EXPECT_EQ(r.frequency_hz, 2400000000u);
  EXPECT_EQ(r.spreading_factor, 10);
  EXPECT_EQ(r.bandwidth, Sx1280Bandwidth::bw812);
  EXPECT_EQ(r.address, 7u);
  EXPECT_TRUE(Sx1280::ranging_config_valid(r));
  Sx1280RangingConfig bad = r;
  bad.bandwidth = Sx1280Bandwidth::bw203;  // no ranging at 203 kHz
  EXPECT_FALSE(Sx1280::ranging_config_valid(bad));
  bad = r;
  bad.spreading_factor = 11;  // ranging SF5..SF10
  EXPECT_FALSE(Sx1280::ranging_config_valid(bad));
  bad = r;
  bad.address_bits = 12;
  EXPECT_FALSE(Sx1280::ranging_config_valid(bad));
  Sx1280LoraConfig c = x;
  c.power_dbm = 14;
  EXPECT_FALSE(Sx1280::config_valid(c));
  c = x;
  c.preamble_symbols = 17;  // not mant * 2^exp with mant <= 15
  EXPECT_FALSE(Sx1280::config_valid(c));
  c.preamble_symbols = 16;
  EXPECT_TRUE(Sx1280::config_valid(c));
  c = x;
  c.frequency_hz = 915000000;
  EXPECT_FALSE(Sx1280::config_valid(c));
  init_both();
  EXPECT_EQ(a.drv.configure(c), Status::invalid_argument);
  EXPECT_EQ(a.drv.counters().config_rejected, 1u);
}

// --- BUSY -----------------------------------------------------------------------

TEST_F(Sx1280DriverTest, StuckBusyIsATimeoutCountedAndBoundedNeverAHang) {
  init_both();
  world.a.set_busy_stuck(true);
  const uint64_t t0 = clock.now_us();
  const uint8_t d[4] = {1, 2, 3, 4};
  const auto r = a.drv.start_tx(d, 4);
  EXPECT_EQ(r.status(), Status::timeout);
  EXPECT_GE(a.drv.counters().busy_timeouts, 1u);
  // Each failed command waited at most its bound; only a few were tried.
  EXPECT_LE(clock.now_us() - t0, 4u * Sx1280::kBusyTimeoutUs);
  EXPECT_TRUE(world.a.transmissions().empty());
  EXPECT_EQ(a.drv.start_rx(0), Status::timeout);
  // A chip that never leaves BUSY after reset fails init the same way.
  Sx1280Model::Params p;
  p.timing.boot_us = 200000;  // longer than the boot bound
  World w2{p, p};
  Radio c{w2, w2.a, clock, log};
  EXPECT_EQ(c.drv.init(swarmsat::drivers::sx1280_crosslink_config()), Status::timeout);
  EXPECT_EQ(c.drv.counters().busy_timeouts, 1u);
  EXPECT_EQ(c.drv.state(), Sx1280State::off);
  w2.advance_to(clock.now_us() + 300000);  // (the second world's chips are not checked)
}

// The fixed sequences go out as batches (one request each on the simulator
// bus); a read whose value the next write needs ends one.
TEST_F(Sx1280DriverTest, FixedSequencesAreBatchesSplitOnlyByReadModifyWrites) {
  init_both();
  a.spi.sequence_sizes.clear();
  ASSERT_EQ(a.drv.configure(swarmsat::drivers::sx1280_crosslink_config()), Status::ok);
  EXPECT_EQ(a.spi.sequence_sizes, (std::vector<size_t>{9, 2}));  // modem + FEC read | FEC write + type
  a.spi.sequence_sizes.clear();
  const uint8_t d[4] = {1, 2, 3, 4};
  ASSERT_TRUE(a.drv.start_tx(d, 4).ok());
  EXPECT_EQ(a.spi.sequence_sizes, (std::vector<size_t>{6}));
  ASSERT_EQ(b.drv.start_rx(100000), Status::ok);
  EXPECT_EQ(b.spi.sequence_sizes.back(), 5u);
  ASSERT_EQ(b.drv.standby(), Status::ok);
  ASSERT_EQ(a.drv.standby(), Status::ok);
  a.spi.sequence_sizes.clear();
  b.spi.sequence_sizes.clear();
  const auto r = range(0x12345678, 0x12345678);
  ASSERT_TRUE(r.ok()) << hal::to_string(r.status());
  ASSERT_GE(a.spi.sequence_sizes.size(), 1u);
  EXPECT_EQ(a.spi.sequence_sizes[0], 15u);  // the master's start: one batch
  ASSERT_GE(b.spi.sequence_sizes.size(), 2u);
  EXPECT_EQ(b.spi.sequence_sizes[0], 11u);  // the slave's: split at its address-width read
  EXPECT_EQ(b.spi.sequence_sizes[1], 6u);
  EXPECT_EQ(a.drv.counters().command_errors + b.drv.counters().command_errors, 0u);
}

// A BUSY that never falls stops a batch at its first transaction: counted
// once, nothing clocked.
TEST_F(Sx1280DriverTest, AStuckBusyStopsABatchAndCountsOnce) {
  init_both();
  const uint32_t before = a.spi.transactions;
  const uint32_t timeouts = a.drv.counters().busy_timeouts;
  world.a.set_busy_stuck(true);
  const uint8_t d[4] = {1, 2, 3, 4};
  EXPECT_EQ(a.drv.start_tx(d, 4).status(), Status::timeout);
  // The batch and the single SetStandby of the failure path.
  EXPECT_EQ(a.drv.counters().busy_timeouts - timeouts, 2u);
  EXPECT_EQ(a.spi.transactions, before);
  world.a.set_busy_stuck(false);
}

TEST_F(Sx1280DriverTest, SleepIsWokenByTheNextCommandWithBusyWaited) {
  init_both();
  ASSERT_EQ(a.drv.sleep(), Status::ok);
  EXPECT_TRUE(world.a.sleeping());
  EXPECT_EQ(a.drv.state(), Sx1280State::sleep);
  clock.advance(1000000);
  const auto p = payload(8);
  ASSERT_TRUE(a.drv.start_tx(p.data(), p.size()).ok());
  EXPECT_EQ(world.a.wakeups(), 1u);
  EXPECT_EQ(a.drv.counters().wakeups, 1u);
  ASSERT_EQ(world.a.transmissions().size(), 1u);
  EXPECT_EQ(world.a.transmissions()[0].payload, p);  // configuration retained
}

// --- LoRa TX / RX ------------------------------------------------------------------

TEST_F(Sx1280DriverTest, TxTakesTheModelsTimeOnAirAndReachesTheOtherChip) {
  init_both();
  world.link.snr_db = -3.25;
  world.link.rssi_dbm = -101.5;
  world.link.freq_error_hz = -2500;
  ASSERT_EQ(b.drv.start_rx(0), Status::ok);
  EXPECT_EQ(b.drv.state(), Sx1280State::rx_continuous);
  const auto p = payload(200, 5);
  const auto toa = a.drv.start_tx(p.data(), p.size());
  ASSERT_TRUE(toa.ok());
  ASSERT_EQ(world.a.transmissions().size(), 1u);
  const auto& f = world.a.transmissions()[0];
  EXPECT_NEAR(static_cast<double>(f.end_us - f.start_us), toa.value(), 1.0);
  EXPECT_EQ(a.drv.finish_tx(), Status::busy);  // woken before TxDone
  EXPECT_EQ(a.drv.counters().tx_early_wakes, 1u);
  wait_dio1(a, a.drv.tx_deadline_us(), clock);
  EXPECT_EQ(clock.now_us(), f.end_us);
  EXPECT_EQ(a.drv.finish_tx(), Status::ok);
  EXPECT_EQ(a.drv.state(), Sx1280State::standby);
  EXPECT_EQ(a.drv.counters().tx_done, 1u);
  // b heard it after the propagation delay.
  wait_dio1(b, clock.now_us() + 1000, clock);
  uint8_t buf[255] = {};
  const auto pk = b.drv.read_packet(buf, sizeof buf);
  ASSERT_TRUE(pk.ok()) << hal::to_string(pk.status());
  EXPECT_EQ(pk.value().length, 200u);
  EXPECT_TRUE(std::equal(p.begin(), p.end(), buf));
  EXPECT_FLOAT_EQ(pk.value().rssi_dbm, -101.5f);
  EXPECT_FLOAT_EQ(pk.value().snr_db, -3.25f);
  EXPECT_NEAR(pk.value().freq_error_hz, -2500, 2);       // one FEI step is ~1.6 Hz at 1625 kHz
  EXPECT_EQ(b.drv.state(), Sx1280State::rx_continuous);  // still listening
  EXPECT_EQ(b.drv.read_packet(buf, sizeof buf).status(), Status::busy);
}

TEST_F(Sx1280DriverTest, AStuckTransmitterTimesOutAtItsDeadline) {
  init_both();
  world.a.set_tx_stuck(true);
  const auto p = payload(32);
  ASSERT_TRUE(a.drv.start_tx(p.data(), p.size()).ok());
  wait_dio1(a, a.drv.tx_deadline_us(), clock);
  EXPECT_EQ(clock.now_us(), a.drv.tx_deadline_us());
  EXPECT_EQ(a.drv.finish_tx(), Status::timeout);
  EXPECT_EQ(a.drv.counters().tx_timeouts, 1u);
  EXPECT_EQ(a.drv.state(), Sx1280State::standby);
  EXPECT_EQ(world.a.mode(), Sx1280Model::Mode::stdby_rc);
}

TEST_F(Sx1280DriverTest, SingleReceptionTimesOutOnTheChipsTimer) {
  init_both();
  const uint64_t t0 = clock.now_us();
  ASSERT_EQ(b.drv.start_rx(20000), Status::ok);
  wait_dio1(b, b.drv.rx_deadline_us(), clock);
  EXPECT_NEAR(static_cast<double>(clock.now_us() - t0), 20000 + Sx1280Model::Timing{}.rx_us, 50);
  uint8_t buf[16];
  EXPECT_EQ(b.drv.read_packet(buf, sizeof buf).status(), Status::timeout);
  EXPECT_EQ(b.drv.counters().rx_timeouts, 1u);
  EXPECT_EQ(b.drv.state(), Sx1280State::standby);
}

TEST_F(Sx1280DriverTest, APacketLongerThanTheBufferIsDroppedAndCounted) {
  init_both();
  ASSERT_EQ(b.drv.start_rx(1000000), Status::ok);
  const auto p = payload(40);
  ASSERT_TRUE(a.drv.start_tx(p.data(), p.size()).ok());
  wait_dio1(b, b.drv.rx_deadline_us(), clock);
  uint8_t small[16];
  EXPECT_EQ(b.drv.read_packet(small, sizeof small).status(), Status::overflow);
  EXPECT_EQ(b.drv.counters().rx_overflows, 1u);
}

TEST_F(Sx1280DriverTest, DriverTimeOnAirMatchesTheModelEverywhere) {
  swarmsat::sim::rf::LoraAirParams air;
  for (uint8_t sf = 5; sf <= 12; ++sf)
    for (Sx1280Bandwidth bw :
         {Sx1280Bandwidth::bw203, Sx1280Bandwidth::bw406, Sx1280Bandwidth::bw812, Sx1280Bandwidth::bw1625})
      for (uint8_t cr = 1; cr <= 4; ++cr)
        for (size_t pl : {size_t{1}, size_t{10}, size_t{64}, size_t{255}}) {
          air.spreading_factor = sf;
          air.bandwidth_hz = swarmsat::drivers::sx1280_bandwidth_hz(bw);
          air.coding_rate = cr;
          air.preamble_symbols = 12;
          air.crc_on = true;
          EXPECT_NEAR(Sx1280::time_on_air_us(sf, bw, cr, 12, true, pl),
                      Sx1280Model::time_on_air_s(air, pl) * 1e6, 0.51)
              << "SF" << int(sf) << " bw " << air.bandwidth_hz << " cr " << int(cr) << " pl " << pl;
        }
  // hardware-facts §2 vectors.
  EXPECT_EQ(Sx1280::time_on_air_us(10, Sx1280Bandwidth::bw1625, 1, 12, true, 16), 27884u);
  EXPECT_EQ(Sx1280::time_on_air_us(7, Sx1280Bandwidth::bw812, 1, 12, true, 64), 18786u);
  EXPECT_EQ(Sx1280::time_on_air_us(5, Sx1280Bandwidth::bw1625, 1, 12, true, 10), 1009u);
}

// --- ranging ----------------------------------------------------------------------

TEST_F(Sx1280DriverTest, MasterAndSlaveRangeAndBothRestoreTheirLoraConfiguration) {
  init_both();
  world.link.distance_m = 12345.0;
  world.link.freq_error_hz = 800;
  const Sx1280RangingConfig slave = swarmsat::drivers::sx1280_ranging_config(0xC0FFEE01);
  ASSERT_EQ(b.drv.start_ranging_slave(slave, 500000), Status::ok);
  EXPECT_EQ(world.b.packet_type(), Sx1280Model::PacketType::ranging);
  EXPECT_FALSE(world.b.ranging_master());
  EXPECT_EQ(world.b.slave_address(), 0xC0FFEE01u);
  EXPECT_EQ(world.b.address_width_bits(), 32);
  EXPECT_EQ(world.b.ranging_calibration(), 11401);  // AN1200.29, SF10 / 812.5 kHz
  ASSERT_EQ(a.drv.start_ranging_master(swarmsat::drivers::sx1280_ranging_config(0xC0FFEE01)), Status::ok);
  EXPECT_TRUE(world.a.ranging_master());
  EXPECT_EQ(world.a.request_address(), 0xC0FFEE01u);
  EXPECT_EQ(world.a.ranging_calibration(), 11401);
  EXPECT_EQ(world.a.modulation_param(0), 0xA0);
  EXPECT_EQ(world.a.modulation_param(1), 0x18);
  EXPECT_EQ(world.a.reg(0x0925), 0x32);                      // the SF10 tweak while ranging
  EXPECT_EQ(a.drv.finish_ranging().status(), Status::busy);  // nothing yet
  wait_dio1(a, a.drv.ranging_deadline_us(), clock);
  const auto r = a.drv.finish_ranging();
  ASSERT_TRUE(r.ok()) << hal::to_string(r.status());
  EXPECT_EQ(r.value().raw, world.a.last_raw_result());
  EXPECT_EQ(r.value().distance_mm, Sx1280::raw_to_mm(r.value().raw, Sx1280Bandwidth::bw812));
  const double sigma = Sx1280Model::ranging_sigma_m({}, 10, 812500, 10, 10);
  EXPECT_NEAR(r.value().distance_mm / 1000.0, 12345.0, 6 * sigma);
  EXPECT_FLOAT_EQ(r.value().rssi_dbm, -90.0f);
  EXPECT_NEAR(r.value().freq_error_hz, 800, 2);
  EXPECT_EQ(r.value().calibration, 11401);
  EXPECT_EQ(a.drv.counters().ranging_results, 1u);
  // The slave responded (its DIO1 came up before the master's result).
  EXPECT_TRUE(world.b.dio1());
  const auto rs = b.drv.finish_ranging();
  ASSERT_TRUE(rs.ok()) << hal::to_string(rs.status());
  EXPECT_EQ(b.drv.counters().slave_responses, 1u);
  // Both are back on the crosslink configuration, and it works.
  for (Radio* x : {&a, &b}) {
    EXPECT_EQ(x->drv.state(), Sx1280State::standby);
    EXPECT_EQ(x->model.packet_type(), Sx1280Model::PacketType::lora);
    EXPECT_EQ(x->model.modulation_param(0), 0x50);
    EXPECT_EQ(x->model.modulation_param(1), 0x0A);
    EXPECT_EQ(x->model.packet_param(2), 255);
    EXPECT_EQ(x->model.reg(0x0925), 0x1E);
    EXPECT_EQ(x->drv.counters().restore_errors, 0u);
  }
  ASSERT_EQ(b.drv.start_rx(0), Status::ok);
  const auto p = payload(50);
  ASSERT_TRUE(a.drv.start_tx(p.data(), p.size()).ok());
  EXPECT_EQ(world.a.transmissions().back().air.spreading_factor, 5);
  wait_dio1(a, a.drv.tx_deadline_us(), clock);
  ASSERT_EQ(a.drv.finish_tx(), Status::ok);
  wait_dio1(b, clock.now_us() + 1000, clock);
  uint8_t buf[255];
  ASSERT_TRUE(b.drv.read_packet(buf, sizeof buf).ok());
}

TEST_F(Sx1280DriverTest, ASlaveDiscardsAnotherAddressAndTheMasterTimesOut) {
  init_both();
  const auto r = range(0x00000002, 0x00000003);
  EXPECT_EQ(r.status(), Status::timeout);
  EXPECT_EQ(a.drv.counters().ranging_timeouts, 1u);  // RangingMasterTimeout from the chip
  EXPECT_EQ(a.drv.counters().ranging_deadline_misses, 0u);
  EXPECT_EQ(world.b.slave_discards(), 1u);
  // The slave was woken by the discard and keeps listening.
  EXPECT_EQ(b.drv.finish_ranging().status(), Status::busy);
  EXPECT_EQ(b.drv.counters().slave_discards, 1u);
  EXPECT_EQ(b.drv.state(), Sx1280State::ranging_slave);
  // Until its window ends.
  wait_dio1(b, b.drv.ranging_deadline_us(), clock);
  EXPECT_EQ(b.drv.finish_ranging().status(), Status::timeout);
  EXPECT_EQ(b.drv.counters().ranging_timeouts, 1u);
  for (Radio* x : {&a, &b}) {
    EXPECT_EQ(x->model.packet_type(), Sx1280Model::PacketType::lora);
    EXPECT_EQ(x->drv.state(), Sx1280State::standby);
  }
}

TEST_F(Sx1280DriverTest, ANarrowAddressCheckMatchesOnlyTheLowBits) {
  init_both();
  Sx1280RangingConfig slave = swarmsat::drivers::sx1280_ranging_config(0xAB000042);
  slave.address_bits = 8;
  ASSERT_EQ(b.drv.start_ranging_slave(slave, 500000), Status::ok);
  EXPECT_EQ(world.b.address_width_bits(), 8);
  ASSERT_EQ(a.drv.start_ranging_master(swarmsat::drivers::sx1280_ranging_config(0x00000042)), Status::ok);
  wait_dio1(a, a.drv.ranging_deadline_us(), clock);
  EXPECT_TRUE(a.drv.finish_ranging().ok());
}

TEST_F(Sx1280DriverTest, NoSlaveAtAllIsATimeoutAndALostAnswerToo) {
  init_both();
  ASSERT_EQ(a.drv.start_ranging_master(swarmsat::drivers::sx1280_ranging_config(5)), Status::ok);
  wait_dio1(a, a.drv.ranging_deadline_us(), clock);
  EXPECT_EQ(a.drv.finish_ranging().status(), Status::timeout);
  world.link.answer_ranging = false;
  EXPECT_EQ(range(5, 5).status(), Status::timeout);
  EXPECT_EQ(a.drv.counters().ranging_timeouts, 2u);
  EXPECT_EQ(world.a.packet_type(), Sx1280Model::PacketType::lora);
}

TEST_F(Sx1280DriverTest, AbortRestoresLora) {
  init_both();
  ASSERT_EQ(b.drv.start_ranging_slave(swarmsat::drivers::sx1280_ranging_config(1), 500000), Status::ok);
  EXPECT_EQ(b.drv.start_rx(0), Status::busy);  // not while ranging
  EXPECT_EQ(b.drv.abort_ranging(), Status::ok);
  EXPECT_EQ(world.b.packet_type(), Sx1280Model::PacketType::lora);
  EXPECT_EQ(b.drv.state(), Sx1280State::standby);
  EXPECT_EQ(b.drv.abort_ranging(), Status::invalid_argument);
}

TEST_F(Sx1280DriverTest, CalibrationTableWithPerUnitOverrides) {
  EXPECT_EQ(Sx1280::an1200_29_calibration(5, Sx1280Bandwidth::bw406), 10299);
  EXPECT_EQ(Sx1280::an1200_29_calibration(10, Sx1280Bandwidth::bw406), 10246);
  EXPECT_EQ(Sx1280::an1200_29_calibration(8, Sx1280Bandwidth::bw812), 11426);
  EXPECT_EQ(Sx1280::an1200_29_calibration(10, Sx1280Bandwidth::bw1625), 13376);  // MH's "BW1600/SF10"
  EXPECT_EQ(Sx1280::an1200_29_calibration(6, Sx1280Bandwidth::bw1625), 13493);
  EXPECT_EQ(Sx1280::an1200_29_calibration(11, Sx1280Bandwidth::bw1625), 0);
  EXPECT_EQ(Sx1280::an1200_29_calibration(7, Sx1280Bandwidth::bw203), 0);
  init_both();
  EXPECT_EQ(a.drv.calibration(10, Sx1280Bandwidth::bw812), 11401);
  ASSERT_EQ(a.drv.set_calibration_override(10, Sx1280Bandwidth::bw812, 11388), Status::ok);
  EXPECT_EQ(a.drv.calibration(10, Sx1280Bandwidth::bw812), 11388);
  EXPECT_EQ(a.drv.calibration(9, Sx1280Bandwidth::bw812), 11417);  // others unchanged
  EXPECT_EQ(a.drv.set_calibration_override(11, Sx1280Bandwidth::bw812, 1), Status::invalid_argument);
  ASSERT_EQ(a.drv.start_ranging_master(swarmsat::drivers::sx1280_ranging_config(9)), Status::ok);
  EXPECT_EQ(world.a.ranging_calibration(), 11388);  // the override reaches the chip
  EXPECT_EQ(a.drv.abort_ranging(), Status::ok);
  a.drv.clear_calibration_overrides();
  EXPECT_EQ(a.drv.calibration(10, Sx1280Bandwidth::bw812), 11401);
}

TEST_F(Sx1280DriverTest, RawResultConversions) {
  EXPECT_EQ(Sx1280::sign_extend24(0x000001), 1);
  EXPECT_EQ(Sx1280::sign_extend24(0xFFFFFF), -1);
  EXPECT_EQ(Sx1280::sign_extend24(0x800000), -8388608);
  EXPECT_EQ(Sx1280::sign_extend24(0x7FFFFF), 8388607);
  // Metres per LSB (hardware-facts §1.7): 0.022536 / 0.045072 / 0.090144.
  EXPECT_EQ(Sx1280::raw_to_mm(1000, Sx1280Bandwidth::bw1625), 22536);
  EXPECT_EQ(Sx1280::raw_to_mm(1000, Sx1280Bandwidth::bw812), 45072);
  EXPECT_EQ(Sx1280::raw_to_mm(1000, Sx1280Bandwidth::bw406), 90144);
  EXPECT_EQ(Sx1280::raw_to_mm(-1000, Sx1280Bandwidth::bw812), -45072);
  // The largest raw value at 406 kHz is ~756 km, within int32 millimetres.
  EXPECT_EQ(Sx1280::raw_to_mm(8388607, Sx1280Bandwidth::bw406), 756184525);
  // FEI: 1.55 * v / (1600 / BW[kHz]).
  EXPECT_EQ(Sx1280::freq_error_hz(1000, Sx1280Bandwidth::bw1625), 1574);
  EXPECT_EQ(Sx1280::freq_error_hz(0xFFFFF, Sx1280Bandwidth::bw812), -1);
  EXPECT_EQ(Sx1280::rf_from_hz(2400000000u), 0xB89D8Au);
  EXPECT_EQ(Sx1280::rf_from_hz(2450000000u), 0xBC7627u);
}

TEST_F(Sx1280DriverTest, ManyExchangesAtOneDistanceAverageToTheUnitsAffineModel) {
  // A master with 0.15 % scale error and a 42 m offset, ranging 20 km.
  World w{unit(5, 1.0015, 42.0), unit(6)};
  WaitLog l;
  Radio m{w, w.a, clock, l}, s{w, w.b, clock, l};
  ASSERT_EQ(m.drv.init(swarmsat::drivers::sx1280_crosslink_config()), Status::ok);
  ASSERT_EQ(s.drv.init(swarmsat::drivers::sx1280_crosslink_config()), Status::ok);
  w.link.distance_m = 20000.0;
  w.link.snr_db = 5.0;
  const int n = 300;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(s.drv.start_ranging_slave(swarmsat::drivers::sx1280_ranging_config(77), 500000), Status::ok);
    ASSERT_EQ(m.drv.start_ranging_master(swarmsat::drivers::sx1280_ranging_config(77)), Status::ok);
    wait_dio1(m, m.drv.ranging_deadline_us(), clock);
    const auto r = m.drv.finish_ranging();
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(s.drv.finish_ranging().ok());
    sum += r.value().distance_mm / 1000.0;
  }
  const double sigma = Sx1280Model::ranging_sigma_m({}, 10, 812500, 5, 5);
  EXPECT_NEAR(sum / n, 1.0015 * 20000.0 + 42.0, 4 * sigma / std::sqrt(n) + 0.001);
  EXPECT_EQ(w.a.busy_violations() + w.b.busy_violations(), 0u);
  EXPECT_EQ(w.a.nonraw_result_reads() + w.a.unfrozen_result_reads(), 0u);
}

// Review findings, kept as regressions: stopping an exchange by standby or
// sleep goes back to the LoRa setting (else the next TX would go out as a
// ranging request), and a timeout near 2^32 us does not wrap to "none".
TEST_F(Sx1280DriverTest, StandbyOrSleepDuringAnExchangeRestoresLora) {
  init_both();
  ASSERT_EQ(a.drv.start_ranging_master(swarmsat::drivers::sx1280_ranging_config(7)), Status::ok);
  ASSERT_EQ(a.drv.standby(), Status::ok);
  EXPECT_EQ(a.drv.state(), Sx1280State::standby);
  EXPECT_EQ(world.a.packet_type(), Sx1280Model::PacketType::lora);
  ASSERT_EQ(b.drv.start_ranging_slave(swarmsat::drivers::sx1280_ranging_config(7), 100000), Status::ok);
  ASSERT_EQ(b.drv.sleep(), Status::ok);
  ASSERT_EQ(b.drv.start_rx(0), Status::ok);
  EXPECT_EQ(world.b.packet_type(), Sx1280Model::PacketType::lora);
}

TEST_F(Sx1280DriverTest, AnHourLongRxTimeoutStaysBounded) {
  init_both();
  ASSERT_EQ(a.drv.start_rx(4294967000u), Status::ok);
  clock.advance(1000);
  world.advance_to(clock.now_us());
  EXPECT_NE(world.a.next_event_us(), Sx1280Model::kNoEvent);
}

}  // namespace
