#include "bsp_samd51/board.hpp"

#include "bsp_samd51/cortex_m.hpp"
#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/fault.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/nvic.hpp"

// NOLINTBEGIN(bugprone-reserved-identifier): names the linker script defines
extern "C" {
extern uint8_t __nvm_boot_record_start[];
extern uint8_t __nvm_boot_record_end[];
// NOLINTEND(bugprone-reserved-identifier)
}

namespace swarmsat::bsp {
namespace {

// Mutable global, needed by the interrupt handlers below: they reach the
// board's drivers through it. Set once by the constructor.
PyCubedBoard* g_board = nullptr;

// Interrupt priorities (0 highest .. 7 lowest): the time base's readers cope
// with a pending overflow, and the RTC only ends a sleep.
constexpr uint32_t kPriorityTimebase = 7;
constexpr uint32_t kPriorityRtc = 7;

template <typename T>
T& reg(uintptr_t base) {
  return block_at<T>(base);
}

ClockResult bring_up() {
  const ClockRegs r{reg<regs::Nvmctrl>(regs::kNvmctrlBase), reg<regs::Mclk>(regs::kMclkBase),
                    reg<regs::Osc32kctrl>(regs::kOsc32kctrlBase), reg<regs::Oscctrl>(regs::kOscctrlBase),
                    reg<regs::Gclk>(regs::kGclkBase), reg<regs::Cmcc>(regs::kCmccBase)};
  return bring_up_clocks(r, PollHook{});
}

// The boot-record blocks the linker script keeps free (linker/samd51j19a.ld):
// read as memory, written through the page buffer at the same addresses.
NvmRegion boot_record_region() {
  const auto start = reinterpret_cast<uintptr_t>(__nvm_boot_record_start);
  const auto end = reinterpret_cast<uintptr_t>(__nvm_boot_record_end);
  return NvmRegion{reinterpret_cast<const volatile uint8_t*>(start),  // NOLINT(performance-no-int-to-ptr)
                   reinterpret_cast<volatile uint32_t*>(start),        // NOLINT(performance-no-int-to-ptr)
                   static_cast<uint32_t>(start), static_cast<uint32_t>(end - start)};
}

EventSink board_events() {
  return EventSink{[](void*, hal::EventMask e) { raise_board_events(e); }, nullptr};
}

}  // namespace

void raise_board_events(hal::EventMask events) {
  if (g_board != nullptr) g_board->raise(events);
}

PyCubedBoard::PyCubedBoard()
    : reset_(reg<regs::Rstc>(regs::kRstcBase), reg<regs::Scb>(regs::kScbBase), &fault_record_slot(),
             cortex_m::ops()),
      clocks_(bring_up()),
      timebase_(reg<regs::TcCount32>(regs::kTc0Base), clocks_.timebase_hz, cortex_m::ops()),
      sleep_(reg<regs::RtcMode0>(regs::kRtcBase), reg<regs::Pm>(regs::kPmBase), reg<regs::Scb>(regs::kScbBase),
             timebase_, cortex_m::ops()),
      eic_(reg<regs::Eic>(regs::kEic.base), board_events()),
      console_(kEventConsoleRx),
      nvm_(reg<regs::Nvmctrl>(regs::kNvmctrlBase), &reg<regs::Cmcc>(regs::kCmccBase), boot_record_region()),
      watchdog_(reg<regs::Wdt>(regs::kWdtBase), reg<regs::Port>(regs::kPort.base).GROUP[pycubed::kWatchdogWdi.group],
                pycubed::kWatchdogWdi.pin),
      adc0_(reg<regs::Adc>(pycubed::kBatteryAdc.base), clocks_.peripheral_hz, AdcConfig{}),
      battery_(adc0_, pycubed::kBatteryAin) {
  g_board = this;
  start_drivers();
}

void PyCubedBoard::start_drivers() {
  status_.clocks = clocks_;
  status_.supply = read_supply(reg<regs::Supc>(regs::kSupcBase));
  regs::Mclk& mclk = reg<regs::Mclk>(regs::kMclkBase);
  regs::Gclk& gclk = reg<regs::Gclk>(regs::kGclkBase);
  regs::Nvic& nvic = reg<regs::Nvic>(regs::kNvicBase);

  // Time base: TC0 with TC1 as its 32-bit slave, both on the APB, from GCLK2.
  mclk.APBAMASK = mclk.APBAMASK | regs::mclk::kApbaTc0 | regs::mclk::kApbaTc1;
  status_.timebase = connect_channel(gclk, regs::gclk::kChannelTc0Tc1, kGenTimebase, PollHook{});
  if (status_.timebase == hal::Status::ok) status_.timebase = timebase_.start();
  if (status_.timebase == hal::Status::ok) regs::nvic_enable(nvic, regs::nvic::kIrqTc0, kPriorityTimebase);

  // RTC: counts the clock source clock bring-up chose (crystal or ULP32K).
  mclk.APBAMASK = mclk.APBAMASK | regs::mclk::kApbaRtc;
  status_.sleep = sleep_.start();
  if (status_.sleep == hal::Status::ok) regs::nvic_enable(nvic, regs::nvic::kIrqRtc, kPriorityRtc);

  // EIC on the ULP 32 kHz clock, so edges wake the core from standby. Lines
  // (and their NVIC entries) are set up by whoever uses a pin's edges.
  status_.eic = eic_.init(EicClock::ulp32k);

  // Battery: ADC0 from the 48 MHz generator, factory calibration from SW0.
  mclk.APBDMASK = mclk.APBDMASK | (1u << pycubed::kBatteryAdc.apbd_bit);
  status_.adc = connect_channel(gclk, pycubed::kBatteryAdc.gclk_channel, kGen48MHz, PollHook{});
  if (status_.adc == hal::Status::ok) {
    const uint32_t sw0 = *reinterpret_cast<const volatile uint32_t*>(regs::kNvmSw0Address);  // NOLINT(performance-no-int-to-ptr)
    status_.adc = adc0_.init(adc_calib_from_sw0(sw0, pycubed::kBatteryAdc.index));
  }
  if (status_.adc == hal::Status::ok)
    status_.adc = battery_.init(reg<regs::Port>(regs::kPort.base), pycubed::kBattery);

  cortex_m::irq_enable();  // a bootloader may have jumped here with PRIMASK set
}

app::Board PyCubedBoard::board() {
  return app::Board{
      .clock = timebase_,
      .power = sleep_,
      .console = console_,
      .nvm = nvm_,
      .boot_record_base = 0,
      .watchdog = watchdog_,
      .reset = reset_,
      .battery_adc = battery_,
      .battery_divider_milli = kBatteryDividerMilli,
  };
}

}  // namespace swarmsat::bsp

// Vectors this board handles (weak defaults in startup.cpp).
extern "C" void TC0_Handler() {
  if (swarmsat::bsp::g_board != nullptr) swarmsat::bsp::g_board->on_tc0();
}
extern "C" void RTC_Handler() {
  if (swarmsat::bsp::g_board != nullptr) swarmsat::bsp::g_board->on_rtc();
}
#define SWARMSAT_EIC_HANDLER(n)                                                  \
  extern "C" void EIC_##n##_Handler() {                                          \
    if (swarmsat::bsp::g_board != nullptr) swarmsat::bsp::g_board->on_eic();     \
  }
SWARMSAT_EIC_HANDLER(0)
SWARMSAT_EIC_HANDLER(1)
SWARMSAT_EIC_HANDLER(2)
SWARMSAT_EIC_HANDLER(3)
SWARMSAT_EIC_HANDLER(4)
SWARMSAT_EIC_HANDLER(5)
SWARMSAT_EIC_HANDLER(6)
SWARMSAT_EIC_HANDLER(7)
SWARMSAT_EIC_HANDLER(8)
SWARMSAT_EIC_HANDLER(9)
SWARMSAT_EIC_HANDLER(10)
SWARMSAT_EIC_HANDLER(11)
SWARMSAT_EIC_HANDLER(12)
SWARMSAT_EIC_HANDLER(13)
SWARMSAT_EIC_HANDLER(14)
SWARMSAT_EIC_HANDLER(15)
