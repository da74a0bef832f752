// The simulator's SX1280 model (port_host/sim/devices/sx1280_model) driven
// by raw SPI transactions, as a driver would: status byte, BUSY timing,
// registers, the buffer, TX time on air, RX timeout, IRQ masks and DIO1, and
// two-way ranging between two model instances, including the statistics of
// the raw result against the model's affine error and noise law.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "port_host/sim/devices/sx1280_model.hpp"

namespace {

using swarmsat::sim::Sx1280Model;
using Bytes = std::vector<uint8_t>;

constexpr uint16_t kIrqTxDone = 0x0001, kIrqRxDone = 0x0002, kIrqHeaderValid = 0x0010;
constexpr uint16_t kIrqCrcError = 0x0040, kIrqSlaveResponseDone = 0x0080, kIrqSlaveDiscard = 0x0100;
constexpr uint16_t kIrqMasterResultValid = 0x0200, kIrqMasterTimeout = 0x0400;
constexpr uint16_t kIrqSlaveRequestValid = 0x0800, kIrqRxTxTimeout = 0x4000;

// A driver's-eye view of one model: its own clock, BUSY waited for (in
// simulated time) before every command.
struct Chip {
  explicit Chip(const Sx1280Model::Params &p = {}) : m(p) {}
  void wait_ready() {
    for (int i = 0; i < 100 && m.busy(); ++i) {
      const uint64_t n = m.next_event_us();
      ASSERT_NE(n, Sx1280Model::kNoEvent) << "BUSY never falls";
      t = std::max(t, n);
      m.advance_to(t);
    }
  }
  Bytes cmd(std::initializer_list<uint8_t> tx) { return cmd(Bytes(tx)); }
  Bytes cmd(const Bytes &tx) {
    wait_ready();
    Bytes rx(tx.size(), 0xEE);
    m.transfer(t, tx.data(), rx.data(), tx.size());
    return rx;
  }
  void advance(uint64_t dt) {
    t += dt;
    m.advance_to(t);
  }
  void run_to(uint64_t at) {
    t = std::max(t, at);
    m.advance_to(t);
  }
  void write_reg(uint16_t addr, std::initializer_list<uint8_t> data) {
    Bytes tx{0x18, static_cast<uint8_t>(addr >> 8), static_cast<uint8_t>(addr)};
    tx.insert(tx.end(), data.begin(), data.end());
    cmd(tx);
  }
  Bytes read_reg(uint16_t addr, size_t n) {
    Bytes tx{0x19, static_cast<uint8_t>(addr >> 8), static_cast<uint8_t>(addr), 0};
    tx.resize(4 + n, 0);
    const Bytes rx = cmd(tx);
    return Bytes(rx.begin() + 4, rx.end());
  }
  uint16_t irq() {
    const Bytes rx = cmd({0x15, 0, 0, 0});
    return static_cast<uint16_t>((rx[2] << 8) | rx[3]);
  }
  void clear_irq() { cmd({0x97, 0xFF, 0xFF}); }
  void irq_params(uint16_t mask, uint16_t dio1) {
    cmd({0x8D, static_cast<uint8_t>(mask >> 8), static_cast<uint8_t>(mask), static_cast<uint8_t>(dio1 >> 8),
         static_cast<uint8_t>(dio1), 0, 0, 0, 0});
  }
  uint8_t status() { return cmd({0xC0})[0]; }
  // LoRa (or ranging) with SF/BW/CR, preamble 12, explicit header, CRC on,
  // standard IQ.
  void lora(uint8_t type, uint8_t sf, uint8_t bw_code, uint8_t cr, uint8_t payload_len) {
    cmd({0x80, 0x00});
    cmd({0x8A, type});
    cmd({0x86, 0xB8, 0x9D, 0x8A});  // 2400 MHz
    cmd({0x8F, 0x00, 0x00});
    cmd({0x8B, static_cast<uint8_t>(sf << 4), bw_code, cr});
    write_reg(0x0925, {static_cast<uint8_t>(sf <= 6 ? 0x1E : sf <= 8 ? 0x37 : 0x32)});
    cmd({0x8C, 0x0C, 0x00, payload_len, 0x20, 0x40, 0, 0});
    cmd({0x8E, 0x1F, 0xE0});  // +13 dBm, 20 us ramp
  }
  Sx1280Model m;
  uint64_t t = 1000;
};

uint8_t mode_of(uint8_t status) { return status >> 5; }
uint8_t cmd_of(uint8_t status) { return (status >> 2) & 0x07; }

// --- status, BUSY, reset, sleep
// ---------------------------------------------------

TEST(Sx1280Model, ResetBootsWithBusyHighThenStandbyRc) {
  Chip c;
  std::vector<std::pair<uint64_t, bool>> edges;
  c.m.set_busy_listener([&](uint64_t at, bool level) { edges.emplace_back(at, level); });
  c.m.set_reset_line(c.t, false);
  EXPECT_TRUE(c.m.busy());
  Bytes rx(1);
  const uint8_t nop = 0xC0;
  c.m.transfer(c.t, &nop, rx.data(), 1);  // in reset: ignored
  EXPECT_EQ(c.m.ignored_accesses(), 1u);
  c.advance(1000);
  c.m.set_reset_line(c.t, true);
  const uint64_t released = c.t;
  EXPECT_TRUE(c.m.busy());
  c.m.transfer(c.t + 10, &nop, rx.data(),
               1);  // booting: BUSY high, ignored and counted
  EXPECT_EQ(c.m.busy_violations(), 1u);
  const uint8_t st = c.status();  // waits for BUSY
  EXPECT_EQ(c.t, released + Sx1280Model::Timing{}.boot_us);
  EXPECT_EQ(mode_of(st), 2);  // STDBY_RC
  EXPECT_EQ(cmd_of(st), 0);
  EXPECT_EQ(st & 0x01, 1);
  ASSERT_GE(edges.size(), 2u);
  EXPECT_EQ(edges.back(), std::make_pair(released + Sx1280Model::Timing{}.boot_us, false));
}

TEST(Sx1280Model, EveryCommandHoldsBusyForItsProcessingTime) {
  Chip c;
  const Sx1280Model::Timing tm{};
  c.cmd({0x8A, 0x01});  // SetPacketType: a configuration command
  EXPECT_TRUE(c.m.busy());
  EXPECT_EQ(c.m.next_event_us(), c.t + tm.command_us);
  c.wait_ready();
  c.cmd({0x80, 0x01});  // SetStandby(XOSC)
  EXPECT_EQ(c.m.next_event_us(), c.t + tm.standby_us);
  // A command while BUSY is high is ignored and counted, and reads as zeros.
  const uint8_t tx[2] = {0x8A, 0x02};
  uint8_t rx[2] = {0xEE, 0xEE};
  c.m.transfer(c.t + 1, tx, rx, 2);
  EXPECT_EQ(c.m.busy_violations(), 1u);
  EXPECT_EQ(c.m.packet_type(), Sx1280Model::PacketType::lora);
  EXPECT_EQ(rx[0], 0);
  c.wait_ready();
  const uint8_t st = c.status();
  EXPECT_EQ(mode_of(st), 3);        // STDBY_XOSC
  EXPECT_EQ(cmd_of(st), 1);         // processed
  c.cmd({0x82, 0x00, 0x00, 0x00});  // SetRx
  EXPECT_EQ(c.m.next_event_us(), c.t + tm.rx_us);
  EXPECT_EQ(mode_of(c.status()), 5);
}

TEST(Sx1280Model, BadOpcodeAndBadParamsReportProcessingErrorAndWrongStateFailure) {
  Chip c;
  c.cmd({0x42});
  EXPECT_EQ(cmd_of(c.status()), 4);
  c.cmd({0x8A, 0x01});
  c.cmd({0x8B, 0x55, 0x0A, 0x01});  // SF code 0x55 is not one
  EXPECT_EQ(cmd_of(c.status()), 4);
  c.cmd({0x8B, 0xA0, 0x0A});  // too short
  EXPECT_EQ(cmd_of(c.status()), 4);
  EXPECT_EQ(c.m.bad_commands(), 3u);
  c.cmd({0x82, 0x00, 0xFF, 0xFF});  // RX continuous
  c.cmd({0x8A, 0x02});              // packet type only in standby
  EXPECT_EQ(cmd_of(c.status()), 5);
  EXPECT_EQ(c.m.packet_type(), Sx1280Model::PacketType::lora);
}

TEST(Sx1280Model, SleepHoldsBusyAndATransactionWakesIt) {
  Chip c;
  c.lora(0x01, 7, 0x18, 1, 10);
  c.cmd({0x1A, 0x00, 0xAB});
  c.cmd({0x84, 0x00});  // sleep without retention
  EXPECT_TRUE(c.m.sleeping());
  EXPECT_TRUE(c.m.busy());
  c.advance(100000);
  EXPECT_TRUE(c.m.busy());
  const uint8_t nop = 0xC0;
  uint8_t rx = 0xEE;
  c.m.transfer(c.t, &nop, &rx, 1);  // wake-up: the byte is not a command
  EXPECT_EQ(c.m.wakeups(), 1u);
  EXPECT_FALSE(c.m.sleeping());
  EXPECT_EQ(c.m.next_event_us(), c.t + Sx1280Model::Timing{}.wake_cold_us);
  EXPECT_EQ(c.m.packet_type(),
            Sx1280Model::PacketType::gfsk);  // configuration lost
  EXPECT_EQ(c.m.buffer()[0], 0);
  // With retention (data RAM + buffer) the configuration survives.
  c.lora(0x01, 7, 0x18, 1, 10);
  c.cmd({0x1A, 0x00, 0xAB});
  c.cmd({0x84, 0x03});
  c.advance(5000);
  c.m.transfer(c.t, &nop, &rx, 1);
  EXPECT_EQ(c.m.next_event_us(), c.t + Sx1280Model::Timing{}.wake_retention_us);
  EXPECT_EQ(c.m.packet_type(), Sx1280Model::PacketType::lora);
  EXPECT_EQ(c.m.buffer()[0], 0xAB);
  EXPECT_EQ(mode_of(c.status()), 2);
}

TEST(Sx1280Model, StuckBusyNeverFalls) {
  Chip c;
  c.m.set_busy_stuck(true);
  EXPECT_TRUE(c.m.busy());
  EXPECT_EQ(c.m.next_event_us(), Sx1280Model::kNoEvent);
  c.m.set_reset_line(c.t, false);  // a reset clears it
  c.m.set_reset_line(c.t + 1000, true);
  c.run_to(c.t + 1000 + 2000);
  EXPECT_FALSE(c.m.busy());
}

// --- registers and buffer
// --------------------------------------------------------

TEST(Sx1280Model, RegistersAutoIncrementAndVersionString) {
  Chip c;
  const Bytes v = c.read_reg(0x01F0, 6);
  EXPECT_EQ(std::string(v.begin(), v.end()), "SX1280");
  // The status byte on the opcode, address and NOP bytes.
  const Bytes rx = c.cmd({0x19, 0x01, 0xF0, 0x00, 0x00});
  EXPECT_EQ(rx[0], rx[1]);
  EXPECT_EQ(rx[2], rx[3]);
  EXPECT_EQ(rx[4], 'S');
  c.write_reg(0x0912, {0x01, 0x02, 0x03, 0x04});
  EXPECT_EQ(c.read_reg(0x0912, 4), (Bytes{1, 2, 3, 4}));
  EXPECT_EQ(c.m.request_address(), 0x01020304u);
  c.write_reg(0x01F0, {'X'});  // read-only
  EXPECT_EQ(c.read_reg(0x01F0, 1)[0], 'S');
}

TEST(Sx1280Model, BufferWritesAndReadsAtAnOffsetWrapping) {
  Chip c;
  c.cmd({0x1A, 0xFE, 1, 2, 3, 4});
  EXPECT_EQ(c.m.buffer()[0xFF], 2);
  EXPECT_EQ(c.m.buffer()[0x01], 4);
  const Bytes rx = c.cmd({0x1B, 0xFE, 0x00, 0, 0, 0, 0});
  EXPECT_EQ(Bytes(rx.begin() + 3, rx.end()), (Bytes{1, 2, 3, 4}));
}

// --- LoRa TX / RX
// -----------------------------------------------------------------

TEST(Sx1280Model, TxTakesTheTimeOnAirAndRaisesTxDoneOnDio1) {
  Chip c;
  std::vector<Sx1280Model::TxFrame> frames;
  c.m.set_tx_listener([&](const Sx1280Model::TxFrame &f) { frames.push_back(f); });
  c.lora(0x01, 10, 0x0A, 1,
         16);  // hardware-facts §2: SF10 BW1625 CR4/5 pre 12 PL16 = 27.884 ms
  c.irq_params(0xFFFF, kIrqTxDone);
  Bytes w{0x1A, 0x00};
  for (int i = 0; i < 16; ++i) w.push_back(static_cast<uint8_t>(i));
  c.cmd(w);
  c.cmd({0x83, 0x00, 0x00, 0x00});  // SetTx, no timeout
  const uint64_t t0 = c.t;
  ASSERT_EQ(frames.size(), 1u);
  const auto &f = frames[0];
  EXPECT_EQ(f.start_us, t0 + Sx1280Model::Timing{}.tx_us);
  EXPECT_NEAR(static_cast<double>(f.end_us - f.start_us), 27884, 1);
  EXPECT_NEAR(f.frequency_hz, 2400000000.0, 199);  // one 198.36 Hz step
  EXPECT_EQ(f.air.spreading_factor, 10);
  EXPECT_DOUBLE_EQ(f.air.bandwidth_hz, 1625e3);
  EXPECT_EQ(f.air.coding_rate, 1);
  EXPECT_EQ(f.air.preamble_symbols, 12);
  EXPECT_DOUBLE_EQ(f.power_dbm, 13.0);
  EXPECT_EQ(f.payload.size(), 16u);
  EXPECT_EQ(f.payload[15], 15);
  EXPECT_EQ(mode_of(c.status()), 6);
  c.run_to(f.end_us - 1);
  EXPECT_FALSE(c.m.dio1());
  c.run_to(f.end_us);
  EXPECT_TRUE(c.m.dio1());
  EXPECT_EQ(c.irq(), kIrqTxDone);
  const uint8_t st = c.status();
  EXPECT_EQ(mode_of(st), 2);
  c.clear_irq();
  EXPECT_FALSE(c.m.dio1());
  EXPECT_EQ(c.m.sf_register_mismatches(), 0u);
}

TEST(Sx1280Model, TimeOnAirMatchesTheHardwareFactsVectors) {
  swarmsat::sim::rf::LoraAirParams p;
  p.preamble_symbols = 12;
  p.coding_rate = 1;
  p.spreading_factor = 7;
  p.bandwidth_hz = 812500;
  EXPECT_NEAR(Sx1280Model::time_on_air_s(p, 64) * 1e3, 18.786, 0.001);
  p.spreading_factor = 5;
  p.bandwidth_hz = 1625000;
  EXPECT_NEAR(Sx1280Model::time_on_air_s(p, 10) * 1e3, 1.009,
              0.001);  // 51.25 symbols
}

TEST(Sx1280Model, SingleRxTimesOutAfterBaseTimesCount) {
  Chip c;
  c.lora(0x01, 7, 0x18, 1, 32);
  c.irq_params(0xFFFF, kIrqRxDone | kIrqRxTxTimeout);
  c.cmd({0x82, 0x02, 0x00, 0x0A});  // 1 ms x 10
  const uint64_t t0 = c.t;
  EXPECT_TRUE(c.m.rx_state().listening);
  EXPECT_EQ(c.m.next_event_us(), t0 + Sx1280Model::Timing{}.rx_us);  // BUSY first
  c.run_to(t0 + Sx1280Model::Timing{}.rx_us + 10000 - 1);
  EXPECT_FALSE(c.m.dio1());
  c.run_to(t0 + Sx1280Model::Timing{}.rx_us + 10000);
  EXPECT_TRUE(c.m.dio1());
  EXPECT_EQ(c.irq(), kIrqRxTxTimeout);
  EXPECT_EQ(mode_of(c.status()), 2);
  EXPECT_FALSE(c.m.deliver(c.t, Bytes{1, 2}, -80, 5));  // no longer listening
  EXPECT_EQ(c.m.missed(), 1u);
}

TEST(Sx1280Model, ThePreambleStopsTheRxTimeout) {
  Chip c;
  c.lora(0x01, 7, 0x18, 1, 32);
  c.irq_params(0xFFFF, kIrqRxDone);
  c.cmd({0x82, 0x02, 0x00, 0x02});  // 2 ms
  c.advance(1500);
  c.m.notify_preamble(c.t);
  c.advance(5000);
  EXPECT_TRUE(c.m.deliver(c.t, Bytes{9}, -90, 3));
  EXPECT_EQ(c.irq() & kIrqRxTxTimeout, 0);
}

TEST(Sx1280Model, DeliveredPacketFillsBufferStatusAndFrequencyError) {
  Chip c;
  c.lora(0x01, 7, 0x18, 1, 255);
  c.cmd({0x8F, 0x00, 0x80});  // RX base 0x80
  c.irq_params(0xFFFF, kIrqRxDone);
  c.cmd({0x82, 0x00, 0xFF, 0xFF});  // continuous
  c.wait_ready();
  ASSERT_TRUE(c.m.deliver(c.t, Bytes{0xDE, 0xAD, 0xBE, 0xEF}, -97.5, -6.25, true, 1200.0));
  EXPECT_TRUE(c.m.dio1());
  EXPECT_EQ(cmd_of(c.status()), 2);  // data available
  EXPECT_EQ(c.irq(), kIrqRxDone | kIrqHeaderValid);
  const Bytes bs = c.cmd({0x17, 0, 0, 0});
  EXPECT_EQ(bs[2], 4);
  EXPECT_EQ(bs[3], 0x80);
  const Bytes data = c.cmd({0x1B, 0x80, 0x00, 0, 0, 0, 0});
  EXPECT_EQ(Bytes(data.begin() + 3, data.end()), (Bytes{0xDE, 0xAD, 0xBE, 0xEF}));
  const Bytes ps = c.cmd({0x1D, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(ps[2], 195);                       // -rssi * 2
  EXPECT_EQ(static_cast<int8_t>(ps[3]), -25);  // snr * 4
  // FEI: 1.55 * v / (1600 / 812.5) = 1200 Hz -> v = 1524.6 -> 1525 (20-bit
  // two's complement).
  const Bytes fei = c.read_reg(0x0954, 3);
  int32_t v = ((fei[0] & 0x0F) << 16) | (fei[1] << 8) | fei[2];
  if (v & 0x80000) v -= 0x100000;
  EXPECT_EQ(v, 1525);
  EXPECT_EQ(mode_of(c.status()), 5);  // continuous: still in RX
  c.clear_irq();
  EXPECT_TRUE(c.m.deliver(c.t, Bytes{1}, -60, 8, false));
  EXPECT_EQ(c.irq(), kIrqRxDone | kIrqHeaderValid | kIrqCrcError);
}

TEST(Sx1280Model, IrqMaskGatesLatchingAndDio1MaskGatesTheLine) {
  Chip c;
  c.lora(0x01, 7, 0x18, 1, 4);
  std::vector<std::pair<uint64_t, bool>> edges;
  c.m.set_dio1_listener([&](uint64_t at, bool level) { edges.emplace_back(at, level); });
  c.irq_params(kIrqRxDone, kIrqRxDone);  // TxDone not in the IRQ mask
  c.cmd({0x83, 0x00, 0x00, 0x00});
  c.run_to(c.m.transmissions().back().end_us);
  EXPECT_EQ(c.irq(), 0);
  EXPECT_FALSE(c.m.dio1());
  c.irq_params(0xFFFF, kIrqRxDone);  // latched but not on DIO1
  c.cmd({0x83, 0x00, 0x00, 0x00});
  c.run_to(c.m.transmissions().back().end_us);
  EXPECT_EQ(c.irq(), kIrqTxDone);
  EXPECT_FALSE(c.m.dio1());
  EXPECT_TRUE(edges.empty());
  c.irq_params(0xFFFF, kIrqTxDone);  // remapping raises the line at once
  EXPECT_TRUE(c.m.dio1());
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_TRUE(edges[0].second);
  c.clear_irq();
  EXPECT_FALSE(c.m.dio1());
}

TEST(Sx1280Model, TxTimeoutShorterThanTheToaAbortsWithRxTxTimeout) {
  Chip c;
  c.lora(0x01, 10, 0x18, 1, 64);
  c.irq_params(0xFFFF, 0xFFFF);
  c.cmd({0x83, 0x02, 0x00, 0x05});  // 5 ms, ToA ~ 60 ms
  c.run_to(c.t + 10000);
  EXPECT_EQ(c.irq(), kIrqRxTxTimeout);
  EXPECT_EQ(mode_of(c.status()), 2);
}

// --- ranging
// ----------------------------------------------------------------------

// Two chips and the true distance between them: the minimal RF world of a
// ranging exchange (propagation delay included).
struct RangingPair {
  explicit RangingPair(const Sx1280Model::Params &mp = {}, uint32_t slave_addr = 0x12345678)
      : master(mp), slave(Sx1280Model::Params{.seed = 99}) {
    master.m.set_ranging_request_listener(
        [this](const Sx1280Model::RangingRequest &r) { requests.push_back(r); });
    for (Chip *c : {&master, &slave}) {
      c->lora(0x02, 10, 0x18, 1, 0);
      c->write_reg(0x092C, {0x2C, 0x89});  // 11401: AN1200.29 SF10 / 812.5 kHz
    }
    slave.write_reg(0x0916, {static_cast<uint8_t>(slave_addr >> 24), static_cast<uint8_t>(slave_addr >> 16),
                             static_cast<uint8_t>(slave_addr >> 8), static_cast<uint8_t>(slave_addr)});
    slave.write_reg(0x0931, {0xC0});  // 32-bit address check
    slave.irq_params(0xFFFF, kIrqSlaveResponseDone | kIrqSlaveDiscard);
    slave.cmd({0xA3, 0x00});
    slave.cmd({0x82, 0x00, 0xFF, 0xFF});  // continuous: answers every request
    master.irq_params(0xFFFF, kIrqMasterResultValid | kIrqMasterTimeout);
    master.cmd({0xA3, 0x01});
    master.write_reg(0x097F, {0x02});
  }
  void set_request_address(uint32_t a) {
    master.write_reg(0x0912, {static_cast<uint8_t>(a >> 24), static_cast<uint8_t>(a >> 16),
                              static_cast<uint8_t>(a >> 8), static_cast<uint8_t>(a)});
  }
  // One exchange; returns the slave's outcome (master answered if it answered).
  Sx1280Model::SlaveOutcome exchange(double d_m, double snr_db = 10, bool answer = true) {
    master.clear_irq();
    slave.clear_irq();
    master.cmd({0x83, 0x00, 0x00, 0x00});
    const Sx1280Model::RangingRequest r = requests.back();
    const uint64_t tau = static_cast<uint64_t>(std::llround(d_m / 299792458.0 * 1e6));
    slave.run_to(std::max(slave.t, r.end_us + tau));
    const auto out = slave.m.ranging_request_arrived(slave.t, r, snr_db);
    if (out == Sx1280Model::SlaveOutcome::answered && answer) {
      master.run_to(slave.m.last_response_end_us() + tau);
      EXPECT_TRUE(master.m.ranging_answer(master.t, {d_m, snr_db, snr_db, -85, 0}));
    }
    master.run_to(r.response_deadline_us);
    slave.run_to(master.t);
    return out;
  }
  int32_t read_raw() {
    const Bytes b = master.read_reg(0x0961, 3);
    int32_t v = (b[0] << 16) | (b[1] << 8) | b[2];
    if (v & 0x800000) v -= 0x1000000;
    return v;
  }
  Chip master;
  Chip slave;
  std::vector<Sx1280Model::RangingRequest> requests;
};

TEST(Sx1280Model, RangingMasterGetsAResultFromAMatchingSlave) {
  RangingPair p;
  p.set_request_address(0x12345678);
  ASSERT_EQ(p.exchange(1000.0), Sx1280Model::SlaveOutcome::answered);
  EXPECT_EQ(p.master.irq(), kIrqMasterResultValid);
  EXPECT_TRUE(p.master.m.dio1());
  EXPECT_EQ(p.slave.irq(), kIrqSlaveRequestValid | kIrqSlaveResponseDone);
  EXPECT_TRUE(p.slave.m.dio1());
  EXPECT_EQ(mode_of(p.slave.status()), 5);  // continuous: back in RX
  EXPECT_EQ(mode_of(p.master.status()), 2);
  const auto &r = p.requests.back();
  EXPECT_EQ(r.address, 0x12345678u);
  EXPECT_EQ(r.air.spreading_factor, 10);
  EXPECT_DOUBLE_EQ(r.air.bandwidth_hz, 812500.0);
  // The raw result: 24-bit, metres = raw * 150 / (2^12 * 0.8125).
  const int32_t raw = p.read_raw();
  EXPECT_EQ(raw, p.master.m.last_raw_result());
  const double m = raw * Sx1280Model::ranging_lsb_m(812500);
  EXPECT_NEAR(m, 1000.0, 6 * Sx1280Model::ranging_sigma_m({}, 10, 812500, 10, 10));
  EXPECT_EQ(p.master.m.unfrozen_result_reads(), 0u);
  EXPECT_EQ(p.master.m.nonraw_result_reads(), 0u);
}

TEST(Sx1280Model, TheResultReadsOnlyWhenFrozenAndOnTheRawMux) {
  RangingPair p;
  p.set_request_address(0x12345678);
  p.exchange(5000.0);
  p.master.write_reg(0x097F, {0x00});
  EXPECT_EQ(p.read_raw(), 0);
  EXPECT_EQ(p.master.m.unfrozen_result_reads(), 1u);
  p.master.write_reg(0x097F, {0x02});
  p.master.write_reg(0x0924, {0x30});  // filtered: not modelled, counted
  EXPECT_NE(p.read_raw(), p.master.m.last_raw_result());
  EXPECT_EQ(p.master.m.nonraw_result_reads(), 1u);
  p.master.write_reg(0x0924, {0x00});
  EXPECT_EQ(p.read_raw(), p.master.m.last_raw_result());
}

TEST(Sx1280Model, TheSlaveChecksTheAddressInTheProgrammedWidth) {
  RangingPair p;
  p.set_request_address(0xAA345678);  // differs in the top byte only
  EXPECT_EQ(p.exchange(100.0), Sx1280Model::SlaveOutcome::discarded);
  EXPECT_EQ(p.slave.irq(), kIrqSlaveDiscard);
  EXPECT_EQ(p.master.irq(), kIrqMasterTimeout);
  EXPECT_EQ(p.master.m.ranging_timeouts(), 1u);
  p.slave.write_reg(0x0931, {0x80});  // 24-bit check: the top byte is not compared
  EXPECT_EQ(p.exchange(100.0), Sx1280Model::SlaveOutcome::answered);
  EXPECT_EQ(p.master.irq(), kIrqMasterResultValid);
  p.slave.write_reg(0x0931, {0x00});  // 8 bits
  p.set_request_address(0x00000078);
  EXPECT_EQ(p.exchange(100.0), Sx1280Model::SlaveOutcome::answered);
}

TEST(Sx1280Model, NoAnswerOrALateAnswerIsAMasterTimeout) {
  RangingPair p;
  p.set_request_address(0x12345678);
  EXPECT_EQ(p.exchange(100.0, 10, false), Sx1280Model::SlaveOutcome::answered);
  EXPECT_EQ(p.master.irq(), kIrqMasterTimeout);
  EXPECT_FALSE(p.master.m.ranging_answer(p.master.t + 1, {100, 10, 10, -80, 0}));
  EXPECT_EQ(p.master.m.ranging_results(), 0u);
  // A slave that is not in ranging RX does not answer.
  p.slave.cmd({0x80, 0x00});
  EXPECT_EQ(p.exchange(100.0), Sx1280Model::SlaveOutcome::not_listening);
  EXPECT_EQ(p.master.irq(), kIrqMasterTimeout);
}

TEST(Sx1280Model, TheNoiseLawFallsWithSnrBandwidthAndSpreadingFactor) {
  const Sx1280Model::RangingNoise n{};
  EXPECT_GT(Sx1280Model::ranging_sigma_m(n, 10, 1625e3, 0, 0),
            Sx1280Model::ranging_sigma_m(n, 10, 1625e3, 10, 10));
  EXPECT_GT(Sx1280Model::ranging_sigma_m(n, 10, 812.5e3, 10, 10),
            Sx1280Model::ranging_sigma_m(n, 10, 1625e3, 10, 10));
  EXPECT_GT(Sx1280Model::ranging_sigma_m(n, 6, 1625e3, 0, 0),
            Sx1280Model::ranging_sigma_m(n, 10, 1625e3, 0, 0));
  // At high SNR it tends to the floor, which scales as 1/BW.
  EXPECT_NEAR(Sx1280Model::ranging_sigma_m(n, 10, 1625e3, 60, 60), 1.0, 1e-3);
  EXPECT_NEAR(Sx1280Model::ranging_sigma_m(n, 10, 406.25e3, 60, 60), 4.0, 1e-3);
  // The documented point: SF10, 1625 kHz, 10 dB on both legs.
  EXPECT_NEAR(Sx1280Model::ranging_sigma_m(n, 10, 1625e3, 10, 10), 1.81, 0.01);
}

TEST(Sx1280Model, ManyExchangesMatchTheAffineErrorAndTheNoiseLaw) {
  Sx1280Model::Params mp;
  mp.seed = 2024;
  mp.range_scale = 1.002;
  mp.range_offset_m = 31.5;
  RangingPair p(mp);
  p.set_request_address(0x12345678);
  const double d = 20000.0, snr = 0.0;
  const int n = 1500;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(p.exchange(d, snr), Sx1280Model::SlaveOutcome::answered);
    const double m = p.read_raw() * Sx1280Model::ranging_lsb_m(812500);
    sum += m;
    sum2 += m * m;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  const double sigma = Sx1280Model::ranging_sigma_m(mp.noise, 10, 812500, snr, snr);
  const double expect = mp.range_scale * d + mp.range_offset_m;
  EXPECT_NEAR(mean, expect, 4 * sigma / std::sqrt(n));  // 4 standard errors
  EXPECT_NEAR(sd / sigma, 1.0, 0.08);                   // ~4 standard errors of a sample sigma
  EXPECT_EQ(p.master.m.ranging_results(), static_cast<uint32_t>(n));
  EXPECT_EQ(p.slave.m.slave_responses(), static_cast<uint32_t>(n));
}

TEST(Sx1280Model, TheSameSeedGivesTheSameResults) {
  std::vector<int32_t> a, b;
  for (auto *out : {&a, &b}) {
    RangingPair p(Sx1280Model::Params{.seed = 7});
    p.set_request_address(0x12345678);
    for (int i = 0; i < 20; ++i) {
      p.exchange(3000.0, 5);
      out->push_back(p.read_raw());
    }
  }
  EXPECT_EQ(a, b);
}

}  // namespace
