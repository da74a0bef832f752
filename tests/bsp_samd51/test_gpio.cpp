// PortGpio and the pin-mux helpers against a RAM PORT.
#include <gtest/gtest.h>

#include "bsp_samd51/drivers/eic.hpp"
#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::DelaySim;
using test::PortSim;
using test::RegBlock;
namespace port = regs::port;

TEST(PortGpio, InputModesSetDirectionPullAndInputBuffer) {
  PortSim sim;
  regs::PortGroup& b = sim.port().GROUP[1];
  PortGpio pin(sim.port(), pb(8), DelayUs{});

  ASSERT_EQ(pin.configure(hal::PinMode::input, hal::Edge::none), hal::Status::ok);
  EXPECT_EQ(b.DIRCLR, 1u << 8);
  EXPECT_EQ(b.PINCFG[8], port::kPincfgInen);

  ASSERT_EQ(pin.configure(hal::PinMode::input_pullup, hal::Edge::none), hal::Status::ok);
  EXPECT_EQ(b.OUTSET, 1u << 8);  // PULLEN + OUT 1 = pull-up
  EXPECT_EQ(b.PINCFG[8], port::kPincfgInen | port::kPincfgPullen);

  b.OUTSET = 0;
  ASSERT_EQ(pin.configure(hal::PinMode::input_pulldown, hal::Edge::none), hal::Status::ok);
  EXPECT_EQ(b.OUTCLR, 1u << 8);
  EXPECT_EQ(b.OUTSET, 0u);
  EXPECT_EQ(b.PINCFG[8], port::kPincfgInen | port::kPincfgPullen);
}

TEST(PortGpio, OutputKeepsItsLevelAndWritesUseSetAndClear) {
  PortSim sim;
  regs::PortGroup& a = sim.port().GROUP[0];
  PortGpio cs(sim.port(), pa(27), DelayUs{});

  cs.write(true);  // level first, so the pin never drives low
  EXPECT_EQ(a.OUTSET, 1u << 27);
  EXPECT_EQ(a.DIRSET, 0u);
  ASSERT_EQ(cs.configure(hal::PinMode::output, hal::Edge::none), hal::Status::ok);
  EXPECT_EQ(a.DIRSET, 1u << 27);
  EXPECT_EQ(a.PINCFG[27], port::kPincfgInen);  // read() sees the real pin
  sim.step();
  EXPECT_TRUE(sim.level(pa(27)));

  cs.write(false);
  EXPECT_EQ(a.OUTCLR, 1u << 27);
  sim.step();
  EXPECT_FALSE(cs.read());
}

TEST(PortGpio, ReadReturnsTheInBit) {
  PortSim sim;
  PortGpio busy(sim.port(), pb(7), DelayUs{});
  sim.set_input(pb(7), true);
  EXPECT_TRUE(busy.read());
  sim.set_input(pb(7), false);
  EXPECT_FALSE(busy.read());
}

TEST(PortGpio, RejectsPinsTheChipDoesNotHaveAndEdgesItCannotSee) {
  PortSim sim;
  PortGpio no_group(sim.port(), PinId{2, 0}, DelayUs{});
  EXPECT_EQ(no_group.configure(hal::PinMode::input, hal::Edge::none), hal::Status::invalid_argument);
  PortGpio no_pin(sim.port(), PinId{0, 32}, DelayUs{});
  EXPECT_EQ(no_pin.configure(hal::PinMode::output, hal::Edge::none), hal::Status::invalid_argument);
  no_pin.write(true);  // ignored, no out-of-range write
  EXPECT_FALSE(no_pin.read());

  PortGpio plain(sim.port(), pb(5), DelayUs{});
  EXPECT_EQ(plain.configure(hal::PinMode::input, hal::Edge::rising), hal::Status::not_supported);
  EXPECT_EQ(plain.edge_event(), 0u);
}

TEST(PortGpio, EdgeRoutesThePinToItsEicLine) {
  PortSim sim;
  RegBlock<regs::Eic> eic_regs;
  Eic eic(eic_regs.get(), EventSink{});
  ASSERT_EQ(eic.init(EicClock::ulp32k), hal::Status::ok);
  regs::PortGroup& b = sim.port().GROUP[1];
  b.PMUX[2] = 0xFF;  // PB04/PB05 pair: the even nibble must survive

  PortGpio dio0(sim.port(), pb(5), DelayUs{}, EdgeLine{&eic, 5, 1u << 3, false});
  EXPECT_EQ(dio0.configure(hal::PinMode::output, hal::Edge::rising), hal::Status::invalid_argument);
  ASSERT_EQ(dio0.configure(hal::PinMode::input, hal::Edge::rising), hal::Status::ok);
  EXPECT_EQ(b.PMUX[2], 0x0F);  // odd pin PB05 -> function A (EIC) in bits 7:4
  EXPECT_EQ(b.PINCFG[5], port::kPincfgPmuxen | port::kPincfgInen);
  EXPECT_EQ(eic_regs.get().CONFIG[0], regs::eic::kSenseRise << 20);
  EXPECT_EQ(eic_regs.get().INTENSET, 1u << 5);
  EXPECT_EQ(dio0.edge_event(), 1u << 3);

  // Back to a plain input: the mux is released and the line disabled.
  ASSERT_EQ(dio0.configure(hal::PinMode::input, hal::Edge::none), hal::Status::ok);
  EXPECT_EQ(b.PINCFG[5], port::kPincfgInen);
  EXPECT_EQ(eic_regs.get().CONFIG[0], 0u);
  EXPECT_EQ(eic_regs.get().INTENCLR, 1u << 5);
}

// EN_GPS as the flight board starts it (board.cpp start_gps_enable: write
// low, then output) and as the App then drives it (app.cpp: configure output,
// write low at boot; high in nominal/downlink): PB01, never high until the
// App asks for it.
TEST(PyCubedGpsEnable, Pb01IsDrivenLowFromBootAndFollowsTheApp) {
  PortSim sim;
  sim.set_input(pycubed::kGpsEnable, true);  // whatever the line floats to before
  EXPECT_EQ(pycubed::kGpsEnable, pb(1));
  PortGpio en(sim.port(), pycubed::kGpsEnable, DelayUs{});
  en.write(false);
  ASSERT_EQ(en.configure(hal::PinMode::output, hal::Edge::none), hal::Status::ok);
  sim.step();
  EXPECT_TRUE(sim.driven_low(pycubed::kGpsEnable));
  EXPECT_EQ(sim.low_pulses(pycubed::kGpsEnable), 1u);
  EXPECT_EQ(sim.port().GROUP[1].PINCFG[1] & port::kPincfgPmuxen, 0);

  // The App's boot: output again, low. Still low, no pulse high in between.
  ASSERT_EQ(en.configure(hal::PinMode::output, hal::Edge::none), hal::Status::ok);
  en.write(false);
  sim.step();
  EXPECT_TRUE(sim.driven_low(pycubed::kGpsEnable));
  EXPECT_EQ(sim.low_pulses(pycubed::kGpsEnable), 1u);
  // Nominal mode: on.
  en.write(true);
  sim.step();
  EXPECT_TRUE(sim.level(pycubed::kGpsEnable));
}

TEST(PortPinMux, SetsTheRightNibbleAndPincfg) {
  PortSim sim;
  regs::PortGroup& a = sim.port().GROUP[0];
  ASSERT_TRUE(port_set_function(sim.port(), pa(12), PortFunction::c, false));
  ASSERT_TRUE(port_set_function(sim.port(), pa(13), PortFunction::c, false));
  ASSERT_TRUE(port_set_function(sim.port(), pa(14), PortFunction::c, true));
  EXPECT_EQ(a.PMUX[6], 0x22);
  EXPECT_EQ(a.PMUX[7], 0x02);
  EXPECT_EQ(a.PINCFG[12], port::kPincfgPmuxen);
  EXPECT_EQ(a.PINCFG[14], port::kPincfgPmuxen | port::kPincfgInen);
  ASSERT_TRUE(port_clear_function(sim.port(), pa(14)));
  EXPECT_EQ(a.PINCFG[14], port::kPincfgInen);
  EXPECT_EQ(a.PMUX[7], 0x02);  // the nibble stays; PMUXEN alone decides
  EXPECT_FALSE(port_set_function(sim.port(), PinId{0, 40}, PortFunction::c, false));
  EXPECT_FALSE(port_clear_function(sim.port(), PinId{3, 0}));
}

struct LevelAfter {
  PortSim* sim;
  PinId pin;
  uint32_t after_calls;
};

TEST(PortGpio, WaitLevelReturnsWhenTheLevelComes) {
  PortSim sim;
  DelaySim delay(&sim);
  LevelAfter rise{&sim, pb(7), 4};
  delay.on_delay = [](void* ctx, uint32_t call) {
    auto* r = static_cast<LevelAfter*>(ctx);
    if (call >= r->after_calls) r->sim->set_input(r->pin, true);
  };
  delay.on_delay_ctx = &rise;
  PortGpio busy(sim.port(), pb(7), delay.hook());
  ASSERT_EQ(busy.configure(hal::PinMode::input, hal::Edge::none), hal::Status::ok);

  EXPECT_EQ(busy.wait_level(true, 1000), hal::Status::ok);
  EXPECT_EQ(delay.calls(), 4u);
  EXPECT_EQ(delay.total_us(), 4 * PortGpio::kLevelPollUs);
}

TEST(PortGpio, WaitLevelTimesOutWithinItsBound) {
  PortSim sim;
  DelaySim delay(&sim, 2000);
  PortGpio busy(sim.port(), pb(7), delay.hook());
  sim.set_input(pb(7), true);

  EXPECT_EQ(busy.wait_level(false, 1003), hal::Status::timeout);
  EXPECT_EQ(delay.total_us(), 1003u);  // exactly the timeout, never more
  EXPECT_LE(delay.calls(), 1003 / PortGpio::kLevelPollUs + 1);

  DelaySim none(&sim);
  PortGpio quick(sim.port(), pb(7), none.hook());
  EXPECT_EQ(quick.wait_level(false, 0), hal::Status::timeout);
  EXPECT_EQ(none.calls(), 0u);
  EXPECT_EQ(quick.wait_level(true, 0), hal::Status::ok);
}

// A clock that moves `step` us each time it is read.
class SteppingClock final : public hal::Clock {
 public:
  explicit SteppingClock(uint64_t step) : step_(step) {}
  uint64_t now_us() override {
    ++reads;
    now_ += step_;
    return now_;
  }
  uint64_t reads = 0;

 private:
  uint64_t step_;
  uint64_t now_ = 0;
};

TEST(DelayOnClock, SpinsUntilTheClockHasMoved) {
  SteppingClock clock(1);
  const DelayUs delay = delay_on(clock);
  delay(50);
  EXPECT_EQ(clock.reads, 51u);  // the start, then one read per microsecond

  SteppingClock stopped(0);  // an unclocked timer: the poll bound ends it
  const DelayUs stuck = delay_on(stopped);
  stuck(10);
  EXPECT_EQ(stopped.reads, 1u + 10u * kPollsPerUs + 1u);
}

}  // namespace
}  // namespace swarmsat::bsp
