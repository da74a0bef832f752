// The real SX1276 driver (firmware/drivers/sx1276) against the simulator's
// register/FIFO model (port_host/sim/devices/sx1276_model) through a small
// test-only bridge: an hal::SpiDevice that calls the model's transfer() at
// the fake clock's time, and GpioPins whose DIO0 follows the model and whose
// wait_level() advances the fake clock to the model's next event or to the
// wait's bound. Every wait is logged with its bound, so a test can show that
// no driver call waits without one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "firmware/comms/lora_airtime.hpp"
#include "firmware/drivers/sx1276/sx1276.hpp"
#include "firmware/drivers/sx1276/sx1276_regs.hpp"
#include "port_host/sim/devices/sx1276_model.hpp"
#include "support/fake_hal.hpp"
#include "support/sx1276_bench.hpp"

namespace {

using swarmsat::comms::LoraBandwidth;
using swarmsat::drivers::Sx1276;
using swarmsat::drivers::Sx1276Config;
using swarmsat::drivers::Sx1276PaOutput;
using swarmsat::drivers::Sx1276State;
using swarmsat::sim::Sx1276Model;
using swarmsat::test::FakeClock;
using hal::Status;
namespace reg = swarmsat::drivers::sx1276_reg;

// No driver wait may be longer than this (the longest here is a beacon's
// ToA + margin, ~44 ms, or the reset's 5 ms).
constexpr uint32_t kMaxAllowedWaitUs = 2'000'000;
constexpr hal::EventMask kDio0Event = 1u << 3;

using swarmsat::test::ModelPin;
using swarmsat::test::ModelSpi;
using swarmsat::test::WaitLog;

class Sx1276Test : public ::testing::Test {
 protected:
  Sx1276Test() {
    clock.advance(1000);  // not at zero, so times are visibly relative
    model.set_dio0_listener([this](uint64_t t, bool level) { dio0_edges.emplace_back(t, level); });
  }
  ~Sx1276Test() override {
    // Every wait of every test had a bound, and a reasonable one.
    for (const WaitLog::Wait& w : log.waits) EXPECT_LE(w.timeout_us, kMaxAllowedWaitUs);
  }
  void init_beacon() { ASSERT_EQ(radio.init(swarmsat::drivers::sx1276_beacon_config()), Status::ok); }
  static std::vector<uint8_t> payload(size_t n, uint8_t seed = 1) {
    std::vector<uint8_t> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>(seed + 7 * i);
    return v;
  }

  FakeClock clock;
  Sx1276Model model;
  WaitLog log;
  ModelSpi spi{model, clock};
  ModelPin reset{ModelPin::Role::reset, model, clock, kDio0Event, &log};
  ModelPin dio0{ModelPin::Role::dio0, model, clock, kDio0Event, &log};
  Sx1276 radio{spi, reset, dio0, clock};
  std::vector<std::pair<uint64_t, bool>> dio0_edges;
};

// --- init ----------------------------------------------------------------------

TEST_F(Sx1276Test, InitResetsChecksVersionAndEntersLoRaStandby) {
  const uint64_t t0 = clock.now_us();
  init_beacon();
  EXPECT_EQ(radio.state(), Sx1276State::standby);
  EXPECT_TRUE(model.lora());
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::standby);
  EXPECT_EQ(model.reg(reg::kOpMode), 0x81);  // LoRa, HF band, standby
  // Reset pulse: low >= 100 us, then >= 5 ms before the first SPI access (the
  // model ignores accesses during its boot; none were ignored).
  EXPECT_EQ(model.resets(), 1u);
  ASSERT_EQ(reset.writes.size(), 2u);
  EXPECT_FALSE(reset.writes[0].second);
  EXPECT_TRUE(reset.writes[1].second);
  EXPECT_GE(reset.writes[1].first - reset.writes[0].first, 100u);
  EXPECT_EQ(model.ignored_accesses(), 0u);
  EXPECT_GE(clock.now_us() - t0, 5100u);
  EXPECT_EQ(reset.mode, hal::PinMode::output);
  EXPECT_EQ(dio0.mode, hal::PinMode::input);
  EXPECT_EQ(dio0.edge, hal::Edge::rising);
  EXPECT_EQ(radio.dio0_event(), kDio0Event);
  // Two bounded delays, both on the RESET line, both hit their bound.
  ASSERT_EQ(log.waits.size(), 2u);
  EXPECT_EQ(log.waits[0].timeout_us, 100u);
  EXPECT_EQ(log.waits[1].timeout_us, 5000u);
  EXPECT_LT(spi.transactions, 40u);
  EXPECT_EQ(radio.counters().spi_errors, 0u);
}

TEST_F(Sx1276Test, VersionMismatchIsNoDevice) {
  model.set_version(0x22);
  EXPECT_EQ(radio.init(swarmsat::drivers::sx1276_beacon_config()), Status::no_device);
  EXPECT_EQ(radio.counters().version_mismatches, 1u);
  EXPECT_EQ(radio.state(), Sx1276State::off);
  EXPECT_FALSE(model.lora());  // nothing was configured
  // Every later call refuses, counted, without touching the bus.
  const uint32_t before = spi.transactions;
  const uint8_t b[1] = {1};
  EXPECT_EQ(radio.start_tx(b, 1).status(), Status::no_device);
  EXPECT_EQ(radio.start_rx_continuous(), Status::no_device);
  EXPECT_EQ(radio.counters().not_ready, 2u);
  EXPECT_EQ(spi.transactions, before);
}

TEST_F(Sx1276Test, SilentBusIsNoDeviceAndBrokenBusIsAnError) {
  // A failing transport: the first access (RegVersion) reports it.
  spi.fail = true;
  EXPECT_EQ(radio.init(swarmsat::drivers::sx1276_beacon_config()), Status::io_error);
  EXPECT_EQ(radio.counters().spi_errors, 1u);
  EXPECT_EQ(radio.state(), Sx1276State::off);
  // A silent chip select (MISO stuck low) reads RegVersion 0: no device.
  spi.fail = false;
  model.set_version(0x00);
  EXPECT_EQ(radio.init(swarmsat::drivers::sx1276_beacon_config()), Status::no_device);
  EXPECT_EQ(radio.counters().version_mismatches, 1u);
}

TEST_F(Sx1276Test, InvalidConfigurationsAreRejectedWithoutBusTraffic) {
  Sx1276Config c = swarmsat::drivers::sx1276_beacon_config();
  c.spreading_factor = 6;  // needs implicit header
  EXPECT_EQ(radio.init(c), Status::invalid_argument);
  c = swarmsat::drivers::sx1276_beacon_config();
  c.power_dbm = 21;
  EXPECT_EQ(radio.init(c), Status::invalid_argument);
  c = swarmsat::drivers::sx1276_beacon_config();
  c.pa_output = Sx1276PaOutput::rfo;
  c.power_dbm = 16;
  EXPECT_EQ(radio.init(c), Status::invalid_argument);
  c = swarmsat::drivers::sx1276_beacon_config();
  c.frequency_hz = 100000000;
  EXPECT_EQ(radio.init(c), Status::invalid_argument);
  EXPECT_EQ(radio.counters().config_rejected, 4u);
  EXPECT_EQ(spi.transactions, 0u);
  // After a good init, a bad reconfiguration changes nothing.
  init_beacon();
  const uint8_t mc1 = model.reg(reg::kModemConfig1);
  c = swarmsat::drivers::sx1276_beacon_config();
  c.coding_rate = 5;
  EXPECT_EQ(radio.configure(c), Status::invalid_argument);
  EXPECT_EQ(model.reg(reg::kModemConfig1), mc1);
  EXPECT_EQ(radio.counters().config_rejected, 5u);
}

// --- register values ---------------------------------------------------------

TEST_F(Sx1276Test, BeaconConfigurationRegisters) {
  init_beacon();
  // 915.6 MHz: Frf = 915.6e6 * 2^19 / 32e6 = 15001190.4 -> 0xE4E666.
  EXPECT_EQ(model.reg(reg::kFrfMsb), 0xE4);
  EXPECT_EQ(model.reg(reg::kFrfMid), 0xE6);
  EXPECT_EQ(model.reg(reg::kFrfLsb), 0x66);
  EXPECT_NEAR(model.frequency_hz(), 915.6e6, 61.0);
  // +20 dBm on PA_BOOST: PaSelect, MaxPower 7, OutputPower 15, RegPaDac 0x87, OCP 140 mA.
  EXPECT_EQ(model.reg(reg::kPaConfig), 0xFF);
  EXPECT_EQ(model.reg(reg::kPaDac), 0x87);
  EXPECT_EQ(model.reg(reg::kOcp), 0x31);
  EXPECT_DOUBLE_EQ(model.tx_power_dbm(), 20.0);
  // BW 500 (9) in 7:4, CR 4/8 (4) in 3:1, explicit header.
  EXPECT_EQ(model.reg(reg::kModemConfig1), 0x98);
  // SF7, RxPayloadCrcOn.
  EXPECT_EQ(model.reg(reg::kModemConfig2) & 0xFC, 0x74);
  // Tsym = 256 us: no LDRO; AGC on.
  EXPECT_EQ(model.reg(reg::kModemConfig3), 0x04);
  EXPECT_FALSE(radio.low_data_rate_optimize());
  EXPECT_EQ(model.reg(reg::kPreambleMsb), 0x00);
  EXPECT_EQ(model.reg(reg::kPreambleLsb), 0x08);
  EXPECT_EQ(model.reg(reg::kSyncWord), 0x12);
  EXPECT_EQ(model.reg(reg::kFifoTxBaseAddr), 0x00);
  EXPECT_EQ(model.reg(reg::kFifoRxBaseAddr), 0x00);
  EXPECT_EQ(model.reg(reg::kDetectOptimize) & 0x07, 0x03);
  EXPECT_EQ(model.reg(reg::kDetectionThreshold), 0x0A);
  // Errata 2.1 for BW 500 kHz above 862 MHz.
  EXPECT_EQ(model.reg(reg::kHighBwOptimize1), 0x02);
  EXPECT_EQ(model.reg(reg::kHighBwOptimize2), 0x64);
  // The model's view of the modem matches the driver's.
  const auto air = model.air_params();
  EXPECT_EQ(air.spreading_factor, 7);
  EXPECT_DOUBLE_EQ(air.bandwidth_hz, 500e3);
  EXPECT_EQ(air.coding_rate, 4);
  EXPECT_EQ(air.preamble_symbols, 8);
  EXPECT_TRUE(air.crc_on);
  EXPECT_FALSE(air.implicit_header);
  EXPECT_EQ(radio.reported_tx_power_dbm(), 20);
}

TEST_F(Sx1276Test, LdroAutomaticAndPaVariants) {
  Sx1276Config c = swarmsat::drivers::sx1276_beacon_config();
  c.spreading_factor = 12;
  c.bandwidth = LoraBandwidth::bw125;  // Tsym 32.8 ms > 16 ms
  c.pa_output = Sx1276PaOutput::rfo;
  c.power_dbm = 14;
  ASSERT_EQ(radio.init(c), Status::ok);
  EXPECT_TRUE(radio.low_data_rate_optimize());
  EXPECT_EQ(model.reg(reg::kModemConfig3), 0x0C);
  EXPECT_EQ(model.reg(reg::kPaConfig), 0x7E);  // RFO, MaxPower 7, OutputPower 14
  EXPECT_EQ(model.reg(reg::kPaDac), 0x84);
  EXPECT_NEAR(model.tx_power_dbm(), 14.0, 1e-9);
  EXPECT_EQ(model.reg(reg::kHighBwOptimize1), 0x03);

  c.spreading_factor = 10;  // Tsym 8.2 ms
  c.pa_output = Sx1276PaOutput::pa_boost;
  c.power_dbm = 17;
  c.external_pa_gain_db = 13;  // a 1 W stage after the chip
  ASSERT_EQ(radio.configure(c), Status::ok);
  EXPECT_FALSE(radio.low_data_rate_optimize());
  EXPECT_EQ(model.reg(reg::kModemConfig3), 0x04);
  EXPECT_EQ(model.reg(reg::kPaConfig), 0xFF);  // 2 + 15
  EXPECT_EQ(model.reg(reg::kPaDac), 0x84);
  EXPECT_EQ(model.reg(reg::kOcp), 0x2B);
  EXPECT_DOUBLE_EQ(model.tx_power_dbm(), 17.0);  // the chip output is what it is
  EXPECT_EQ(radio.reported_tx_power_dbm(), 30);  // radiated with the external PA

  c.ldro = swarmsat::drivers::Sx1276Ldro::on;  // forced (PY4 used it at SF7/62.5 kHz)
  ASSERT_EQ(radio.configure(c), Status::ok);
  EXPECT_EQ(model.reg(reg::kModemConfig3), 0x0C);
}

TEST_F(Sx1276Test, LowBandUsesLowFrequencyMode) {
  Sx1276Config c = swarmsat::drivers::sx1276_beacon_config();
  c.frequency_hz = 433000000;
  c.bandwidth = LoraBandwidth::bw125;
  ASSERT_EQ(radio.init(c), Status::ok);
  EXPECT_EQ(model.reg(reg::kOpMode), 0x89);  // LoRa, LowFrequencyModeOn, standby
  EXPECT_EQ(model.frequency_hz(), 433000000u);
  EXPECT_EQ(Sx1276::frf_from_hz(433000000), 0x6C4000u);
  EXPECT_EQ(Sx1276::frf_from_hz(915000000), 0xE4C000u);
}

// --- TX ------------------------------------------------------------------------

TEST_F(Sx1276Test, TxDoneAfterExactlyTimeOnAir) {
  init_beacon();
  const auto data = payload(45);
  const uint64_t t0 = clock.now_us();
  const auto toa = radio.start_tx(data.data(), data.size());
  ASSERT_TRUE(toa.ok());
  EXPECT_EQ(toa.value(), 33856u);  // V-R3x beacon, see test_lora_airtime.cpp
  EXPECT_EQ(radio.state(), Sx1276State::tx);
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::tx);
  EXPECT_EQ(model.reg(reg::kDioMapping1) >> 6, reg::kDio0TxDone);
  EXPECT_EQ(model.reg(reg::kPayloadLength), 45);
  ASSERT_EQ(model.transmissions().size(), 1u);
  const auto& f = model.transmissions()[0];
  EXPECT_EQ(f.payload, data);
  EXPECT_EQ(f.start_us, t0);
  EXPECT_EQ(f.end_us, t0 + toa.value());
  EXPECT_DOUBLE_EQ(f.power_dbm, 20.0);
  EXPECT_EQ(model.next_event_us(), t0 + toa.value());
  EXPECT_EQ(radio.tx_timeout_us(), toa.value() + 10000u);

  // The task wakes early (another event): not done yet, wait again.
  clock.advance(1000);
  EXPECT_FALSE(dio0.read());
  EXPECT_EQ(radio.finish_tx(), Status::busy);
  EXPECT_EQ(radio.counters().tx_early_wakes, 1u);

  // The task's wait on DIO0, bounded by ToA + margin, ends at exactly ToA.
  ASSERT_EQ(dio0.wait_level(true, static_cast<uint32_t>(radio.tx_deadline_us() - clock.now_us())),
            Status::ok);
  EXPECT_EQ(clock.now_us(), t0 + toa.value());
  ASSERT_FALSE(dio0_edges.empty());
  EXPECT_EQ(dio0_edges.back(), std::make_pair(t0 + toa.value(), true));
  EXPECT_EQ(model.reg(reg::kIrqFlags) & reg::kIrqTxDone, reg::kIrqTxDone);

  EXPECT_EQ(radio.finish_tx(), Status::ok);
  EXPECT_EQ(radio.state(), Sx1276State::standby);
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::standby);
  EXPECT_EQ(model.reg(reg::kIrqFlags), 0);
  EXPECT_FALSE(model.dio0());
  EXPECT_EQ(dio0_edges.back(), std::make_pair(t0 + toa.value(), false));
  EXPECT_EQ(radio.counters().tx_started, 1u);
  EXPECT_EQ(radio.counters().tx_done, 1u);
  EXPECT_EQ(radio.counters().tx_timeouts, 0u);
}

TEST_F(Sx1276Test, PollTxDoneAndBackToBackPackets) {
  init_beacon();
  for (uint8_t n : {1, 45, 255}) {
    const auto data = payload(n, n);
    const uint64_t t0 = clock.now_us();
    const auto toa = radio.start_tx(data.data(), data.size());
    ASSERT_TRUE(toa.ok());
    EXPECT_EQ(toa.value(), swarmsat::comms::lora_time_on_air_us(radio.airtime_params(), n));
    // A second start while in flight is refused.
    EXPECT_EQ(radio.start_tx(data.data(), data.size()).status(), Status::busy);
    EXPECT_EQ(radio.poll_tx_done(), Status::ok);
    EXPECT_EQ(clock.now_us(), t0 + toa.value());
    EXPECT_EQ(model.transmissions().back().payload, data);
  }
  EXPECT_EQ(radio.counters().tx_done, 3u);
  EXPECT_EQ(radio.counters().tx_busy, 3u);
  // Lengths the chip cannot send.
  const uint8_t b[256] = {};
  EXPECT_EQ(radio.start_tx(b, 0).status(), Status::invalid_argument);
  EXPECT_EQ(radio.start_tx(b, 256).status(), Status::invalid_argument);
  EXPECT_EQ(radio.start_tx(nullptr, 4).status(), Status::invalid_argument);
  EXPECT_EQ(radio.counters().bad_length, 3u);
}

TEST_F(Sx1276Test, TxTimeoutWhenDio0NeverRises) {
  init_beacon();
  model.set_tx_stuck(true);
  const auto data = payload(45);
  const uint64_t t0 = clock.now_us();
  const auto toa = radio.start_tx(data.data(), data.size());
  ASSERT_TRUE(toa.ok());
  EXPECT_EQ(model.next_event_us(), Sx1276Model::kNoEvent);
  // The task's wait hits its bound: ToA + margin.
  EXPECT_EQ(dio0.wait_level(true, radio.tx_timeout_us()), Status::timeout);
  EXPECT_EQ(clock.now_us(), t0 + toa.value() + 10000u);
  EXPECT_EQ(radio.finish_tx(), Status::timeout);
  EXPECT_EQ(radio.counters().tx_timeouts, 1u);
  EXPECT_EQ(radio.state(), Sx1276State::standby);
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::standby);
  EXPECT_TRUE(dio0_edges.empty());

  // The self-test helper hits the same bound and stops there.
  const uint64_t t1 = clock.now_us();
  ASSERT_TRUE(radio.start_tx(data.data(), data.size()).ok());
  const size_t waits_before = log.waits.size();
  EXPECT_EQ(radio.poll_tx_done(), Status::timeout);
  EXPECT_EQ(clock.now_us(), t1 + radio.tx_timeout_us());
  EXPECT_LE(log.waits.size() - waits_before, 3u);
  EXPECT_EQ(radio.counters().tx_timeouts, 2u);
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::standby);

  // The radio works again once the fault clears.
  model.set_tx_stuck(false);
  ASSERT_TRUE(radio.start_tx(data.data(), data.size()).ok());
  EXPECT_EQ(radio.poll_tx_done(), Status::ok);
}

TEST_F(Sx1276Test, LongToAGetsProportionalMargin) {
  Sx1276Config c = swarmsat::drivers::sx1276_beacon_config();
  c.spreading_factor = 12;
  c.bandwidth = LoraBandwidth::bw125;
  c.coding_rate = 1;
  ASSERT_EQ(radio.init(c), Status::ok);
  const auto data = payload(13);
  const auto toa = radio.start_tx(data.data(), data.size());
  ASSERT_TRUE(toa.ok());
  EXPECT_EQ(toa.value(), 1155072u);  // SF12 BW125 CR4/5 LDRO CRC, PL 13 (test_lora_airtime)
  EXPECT_EQ(radio.tx_timeout_us(), toa.value() + toa.value() / 8);
  EXPECT_EQ(radio.poll_tx_done(), Status::ok);
}

// --- RX ------------------------------------------------------------------------

TEST_F(Sx1276Test, ReceivesInjectedPacketsWithRssiSnrAndFrequencyError) {
  init_beacon();
  ASSERT_EQ(radio.start_rx_continuous(), Status::ok);
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::rx_continuous);
  EXPECT_EQ(model.reg(reg::kDioMapping1) >> 6, reg::kDio0RxDone);

  uint8_t buf[255] = {};
  EXPECT_EQ(radio.read_packet(buf, sizeof buf).status(), Status::busy);  // nothing yet
  EXPECT_EQ(radio.counters().rx_not_ready, 1u);

  const auto first = payload(45, 3);
  clock.advance(5000);
  ASSERT_TRUE(model.deliver(clock.now_us(), first, -97.0, 7.25, true, 1234.0));
  EXPECT_TRUE(dio0.read());
  auto p = radio.read_packet(buf, sizeof buf);
  ASSERT_TRUE(p.ok()) << hal::to_string(p.status());
  EXPECT_EQ(p.value().length, 45u);
  EXPECT_EQ(std::vector<uint8_t>(buf, buf + 45), first);
  EXPECT_FLOAT_EQ(p.value().snr_db, 7.25f);
  EXPECT_FLOAT_EQ(p.value().rssi_dbm, -97.0f);  // -157 + 60
  EXPECT_EQ(p.value().raw_rssi, 60);
  EXPECT_EQ(p.value().raw_snr, 29);
  EXPECT_NEAR(p.value().freq_error_hz, 1234, 1);  // 0.52 Hz per LSB at 500 kHz
  EXPECT_FALSE(model.dio0());
  EXPECT_EQ(radio.state(), Sx1276State::rx_continuous);  // still listening
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::rx_continuous);

  // A weak packet below the noise floor: the SNR enters the packet strength.
  const auto second = payload(20, 9);
  clock.advance(40000);
  ASSERT_TRUE(model.deliver(clock.now_us(), second, -125.25, -8.25, true, -20000.0));
  EXPECT_EQ(model.reg(reg::kFifoRxCurrentAddr), 45);  // after the first one in the FIFO
  p = radio.read_packet(buf, sizeof buf);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(std::vector<uint8_t>(buf, buf + 20), second);
  EXPECT_FLOAT_EQ(p.value().snr_db, -8.25f);
  EXPECT_FLOAT_EQ(p.value().rssi_dbm, -125.25f);  // -157 + 40 - 8.25
  EXPECT_NEAR(p.value().freq_error_hz, -20000, 1);
  EXPECT_EQ(radio.counters().rx_packets, 2u);
  EXPECT_EQ(radio.counters().crc_errors, 0u);
}

TEST_F(Sx1276Test, CrcErrorPathIsCountedAndReceptionContinues) {
  init_beacon();
  ASSERT_EQ(radio.start_rx_continuous(), Status::ok);
  uint8_t buf[64] = {};
  ASSERT_TRUE(model.deliver(clock.now_us(), payload(30), -100.0, 5.0, false));
  EXPECT_TRUE(dio0.read());
  EXPECT_EQ(radio.read_packet(buf, sizeof buf).status(), Status::crc_error);
  EXPECT_EQ(radio.counters().crc_errors, 1u);
  EXPECT_EQ(radio.counters().rx_packets, 0u);
  EXPECT_EQ(model.reg(reg::kIrqFlags), 0);
  EXPECT_FALSE(model.dio0());
  // The next good packet is read normally.
  const auto good = payload(12, 77);
  ASSERT_TRUE(model.deliver(clock.now_us() + 100, good, -100.0, 5.0, true));
  auto p = radio.read_packet(buf, sizeof buf);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(std::vector<uint8_t>(buf, buf + 12), good);
  EXPECT_EQ(radio.counters().rx_packets, 1u);
}

TEST_F(Sx1276Test, PacketLongerThanTheBufferIsDroppedAndCounted) {
  init_beacon();
  ASSERT_EQ(radio.start_rx_continuous(), Status::ok);
  uint8_t buf[16] = {};
  ASSERT_TRUE(model.deliver(clock.now_us(), payload(45), -90.0, 9.0, true));
  EXPECT_EQ(radio.read_packet(buf, sizeof buf).status(), Status::overflow);
  EXPECT_EQ(radio.counters().rx_overflows, 1u);
  EXPECT_FALSE(model.dio0());
}

TEST_F(Sx1276Test, SingleReceptionTimesOutWithinItsWindow) {
  init_beacon();
  const uint64_t t0 = clock.now_us();
  ASSERT_EQ(radio.start_rx_single(16), Status::ok);
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::rx_single);
  EXPECT_EQ(model.next_event_us(), t0 + 16 * 256u);  // 16 symbols of 256 us
  // RxTimeout is not on DIO0: the task's wait runs to its bound...
  EXPECT_EQ(dio0.wait_level(true, radio.rx_single_window_us()), Status::timeout);
  EXPECT_EQ(clock.now_us(), t0 + radio.rx_single_window_us());
  // ...and read_packet reports the chip's RxTimeout.
  uint8_t buf[8];
  EXPECT_EQ(radio.read_packet(buf, sizeof buf).status(), Status::timeout);
  EXPECT_EQ(radio.counters().rx_timeouts, 1u);
  EXPECT_EQ(radio.state(), Sx1276State::standby);
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::standby);
  EXPECT_EQ(radio.start_rx_single(2), Status::invalid_argument);

  // A packet inside the window ends the single reception in standby.
  ASSERT_EQ(radio.start_rx_single(100), Status::ok);
  ASSERT_TRUE(model.deliver(clock.now_us() + 1000, payload(5), -80.0, 10.0, true));
  auto p = radio.read_packet(buf, sizeof buf);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(radio.state(), Sx1276State::standby);
  EXPECT_EQ(model.mode(), Sx1276Model::Mode::standby);
}

TEST_F(Sx1276Test, TransmitInterruptsReceptionAndPacketsAreMissedOutsideRx) {
  init_beacon();
  EXPECT_FALSE(model.deliver(clock.now_us(), payload(5), -80.0, 10.0, true));  // standby
  ASSERT_EQ(radio.start_rx_continuous(), Status::ok);
  const auto data = payload(45);
  ASSERT_TRUE(radio.start_tx(data.data(), data.size()).ok());
  EXPECT_FALSE(model.deliver(clock.now_us() + 10, payload(5), -80.0, 10.0, true));  // half duplex
  EXPECT_EQ(model.missed(), 2u);
  EXPECT_EQ(radio.start_rx_continuous(), Status::busy);  // TX in flight
  EXPECT_EQ(radio.poll_tx_done(), Status::ok);
  EXPECT_EQ(radio.start_rx_continuous(), Status::ok);
}

// --- bounds and error paths -----------------------------------------------------

TEST_F(Sx1276Test, EveryCallIsBoundedWhenTheBusDies) {
  init_beacon();
  const auto data = payload(45);
  ASSERT_TRUE(radio.start_tx(data.data(), data.size()).ok());
  spi.fail = true;
  const uint32_t before = spi.transactions;
  const uint64_t t0 = clock.now_us();
  EXPECT_EQ(radio.poll_tx_done(), Status::io_error);
  EXPECT_EQ(radio.state(), Sx1276State::standby);
  EXPECT_LE(clock.now_us() - t0, radio.tx_timeout_us());
  uint8_t buf[8];
  EXPECT_EQ(radio.start_tx(data.data(), data.size()).status(), Status::io_error);
  EXPECT_EQ(radio.start_rx_continuous(), Status::io_error);
  EXPECT_EQ(radio.read_packet(buf, sizeof buf).status(), Status::invalid_argument);  // not receiving
  EXPECT_EQ(radio.configure(swarmsat::drivers::sx1276_beacon_config()), Status::io_error);
  EXPECT_LT(spi.transactions - before, 20u);
  EXPECT_GE(radio.counters().spi_errors, 4u);
  spi.fail = false;
  EXPECT_EQ(radio.init(swarmsat::drivers::sx1276_beacon_config()), Status::ok);  // recovers
}

TEST_F(Sx1276Test, ReadPacketOutsideReceptionAndFinishWithoutTxAreCounted) {
  init_beacon();
  uint8_t buf[8];
  EXPECT_EQ(radio.read_packet(buf, sizeof buf).status(), Status::invalid_argument);
  EXPECT_EQ(radio.finish_tx(), Status::invalid_argument);
  EXPECT_EQ(radio.poll_tx_done(), Status::invalid_argument);
  EXPECT_EQ(radio.counters().not_ready, 3u);
}

// --- conversions ------------------------------------------------------------

TEST(Sx1276Conversions, FrequencyErrorAndRssi) {
  // FreqError * 2^24 / 32 MHz * BW / 500 kHz.
  EXPECT_EQ(Sx1276::freq_error_hz(0, LoraBandwidth::bw125), 0);
  EXPECT_EQ(Sx1276::freq_error_hz(100000, LoraBandwidth::bw500), 52429);  // 100000 * 0.524288
  EXPECT_EQ(Sx1276::freq_error_hz(100000, LoraBandwidth::bw125), 13107);  // / 4
  EXPECT_EQ(Sx1276::freq_error_hz(0xFFFFF, LoraBandwidth::bw500), -1);    // -1 LSB -> -0.52 Hz
  EXPECT_EQ(Sx1276::freq_error_hz(0x80000, LoraBandwidth::bw500), -274878);  // most negative
  // HF port -157, LF port -164; SNR added below zero.
  EXPECT_FLOAT_EQ(Sx1276::packet_rssi_dbm(60, 20, 915600000), -97.0f);
  EXPECT_FLOAT_EQ(Sx1276::packet_rssi_dbm(60, -20, 915600000), -102.0f);
  EXPECT_FLOAT_EQ(Sx1276::packet_rssi_dbm(60, 20, 433000000), -104.0f);
}

}  // namespace
