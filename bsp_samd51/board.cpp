#include "bsp_samd51/board.hpp"

#include "bsp_samd51/cortex_m.hpp"
#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/fault.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/nvic.hpp"
#include "bsp_samd51/regs/qspi.hpp"

// NOLINTBEGIN(bugprone-reserved-identifier): names the linker script defines
extern "C" {
extern uint8_t __nvm_boot_record_start[];
extern uint8_t __nvm_boot_record_end[];
extern uint8_t __nvm_command_store_start[];
extern uint8_t __nvm_command_store_end[];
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
// The EIC handler only clears flags and raises wake-up bits.
constexpr uint32_t kPriorityEic = 7;
// The GPS USART one step above the rest: its deadline is the tightest (a
// character every 1.04 ms at 9600 baud, two in the receive buffer), and its
// handler moves one byte and raises a wake-up bit.
constexpr uint32_t kPriorityGpsUart = 6;

// Two erase units of the store hold the command sequence (app::SequenceStore),
// as two hold the boot record; the linker script places both (and checks the
// sizes, alignment and that neither overlaps the image or the other).
constexpr uint32_t kCommandStoreBlocks = 2;
static_assert(kCommandStoreBlocks * NvmStorage::kEraseSize == 16384,
              "command store: two 8 KiB NVM blocks (linker/samd51j19a.ld)");

// Radio 1 (pycubed::kRadio1Wiring): the UHF SX1276.
static_assert(pycubed::kRadio1Wiring.spi.clock_hz <= 10000000, "SX1276 SPI runs at 10 MHz at most");
static_assert(pycubed::kRadio1Wiring.dio0_extint < regs::eic::kLines);

// Radio 2 (pycubed::kRadio2Wiring): the S-band SX1280 on the same bus. Its own
// EIC line (so its edges never look like DIO0's) and the bit the host board
// raises for its DIO1 (hal/wire/board_map.hpp kEventSbandDio1).
static_assert(pycubed::kRadio2Wiring.spi.clock_hz <= 18000000, "SX1280 SPI runs at 18 MHz at most");
static_assert(pycubed::kRadio2Wiring.dio1_extint < regs::eic::kLines);
static_assert(pycubed::kRadio2Wiring.dio1_extint != pycubed::kRadio1Wiring.dio0_extint);
static_assert(kEventSbandDio1 == (1u << 3), "the host board's S-band DIO1 bit");

// The GPS UART: the SERCOM5_n_Handler names below, and the bit the host
// board raises for its GPS UART (hal/wire/board_map.hpp kEventGpsRx).
static_assert(pycubed::kGpsWiring.sercom.index == 5 && pycubed::kGpsWiring.sercom.irq_first == 66,
              "SERCOM5_0..3_Handler are IRQs 66-69");
static_assert(pycubed::kGpsWiring.baud == 9600, "the S1216 talks 9600 baud after power-on");
static_assert(kEventGpsRx == (1u << 2), "the host board's GPS RX bit");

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

// Flash blocks the linker script keeps free (linker/samd51j19a.ld): read as
// memory, written through the page buffer at the same addresses.
NvmRegion flash_region(const uint8_t* first, const uint8_t* last) {
  const auto start = reinterpret_cast<uintptr_t>(first);
  const auto end = reinterpret_cast<uintptr_t>(last);
  return NvmRegion{reinterpret_cast<const volatile uint8_t*>(start),  // NOLINT(performance-no-int-to-ptr)
                   reinterpret_cast<volatile uint32_t*>(start),        // NOLINT(performance-no-int-to-ptr)
                   static_cast<uint32_t>(start), static_cast<uint32_t>(end - start)};
}
NvmRegion boot_record_region() { return flash_region(__nvm_boot_record_start, __nvm_boot_record_end); }
NvmRegion command_store_region() {
  return flash_region(__nvm_command_store_start, __nvm_command_store_end);
}

EventSink board_events() {
  return EventSink{[](void*, hal::EventMask e) { raise_board_events(e); }, nullptr};
}

}  // namespace

void raise_board_events(hal::EventMask events) {
  if (g_board != nullptr) g_board->raise(events);
}

PyCubedBoard::PyCubedBoard()
    : reset_(reg<regs::Rstc>(regs::kRstcBase), reg<regs::Scb>(regs::kScbBase), &fault_record_slot(), cortex_m::ops()),
      clocks_(bring_up()),
      timebase_(reg<regs::TcCount32>(regs::kTc0Base), clocks_.timebase_hz, cortex_m::ops()),
      sleep_(reg<regs::RtcMode0>(regs::kRtcBase), reg<regs::Pm>(regs::kPmBase), reg<regs::Scb>(regs::kScbBase),
             timebase_, cortex_m::ops()),
      eic_(reg<regs::Eic>(regs::kEic.base), board_events()),
      console_(kEventConsoleRx),
      nvm_(reg<regs::Nvmctrl>(regs::kNvmctrlBase), &reg<regs::Cmcc>(regs::kCmccBase), boot_record_region()),
      command_nvm_(reg<regs::Nvmctrl>(regs::kNvmctrlBase), &reg<regs::Cmcc>(regs::kCmccBase), command_store_region()),
      watchdog_(reg<regs::Wdt>(regs::kWdtBase), reg<regs::Port>(regs::kPort.base).GROUP[pycubed::kWatchdogWdi.group],
                pycubed::kWatchdogWdi.pin),
      adc0_(reg<regs::Adc>(pycubed::kBatteryAdc.base), clocks_.peripheral_hz, AdcConfig{}),
      battery_(adc0_, pycubed::kBatteryAin),
      solar_(adc0_, pycubed::kChargeCurrentAin),
      i2c_(reg<regs::Sercom>(pycubed::kI2cSercom.base), reg<regs::Port>(regs::kPort.base), pycubed::kI2cPins,
           clocks_.peripheral_hz, delay_on(timebase_)),
      dosimeter_{i2c_, pycubed::kDosimeterI2cAddress},
      radio_spi_(reg<regs::Sercom>(pycubed::kSpiSercom.base), reg<regs::Port>(regs::kPort.base), pycubed::kSpiPins,
                 clocks_.peripheral_hz),
      uhf_(radio_spi_, reg<regs::Port>(regs::kPort.base), eic_, pycubed::kRadio1Wiring, kEventUhfDio0,
           delay_on(timebase_)),
      uhf_pins_{uhf_.spi(), uhf_.reset(), uhf_.dio0()},
      sband_(radio_spi_, reg<regs::Port>(regs::kPort.base), eic_, pycubed::kRadio2Wiring, kEventSbandDio1,
             delay_on(timebase_)),
      sband_pins_{sband_.spi(), sband_.reset(), sband_.busy(), sband_.dio1()},
      log_flash_(reg<regs::Qspi>(pycubed::kLogFlashQspi.base), reg<regs::Port>(regs::kPort.base),
                 pycubed::kLogFlashWiring, clocks_.cpu_hz, delay_on(timebase_)),
      gps_enable_(reg<regs::Port>(regs::kPort.base), pycubed::kGpsEnable, delay_on(timebase_), sleep_),
      gps_uart_(reg<regs::Sercom>(pycubed::kGpsWiring.sercom.base), reg<regs::Port>(regs::kPort.base),
                pycubed::kGpsWiring, clocks_.peripheral_hz, board_events(), kEventGpsRx) {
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
  // Solar / charger current: L1PROG on the same converter (AIN7).
  status_.solar = status_.adc == hal::Status::ok
                      ? solar_.init(reg<regs::Port>(regs::kPort.base), pycubed::kChargeCurrent)
                      : status_.adc;

  start_gps_enable();
  start_gps_uart();
  start_radio_bus();
  start_i2c_bus();
  start_log_flash();

  // Command sequence store: refused (no commands, App counts storage_error)
  // unless its region is exactly the two blocks SequenceStore uses.
  status_.command_store = command_nvm_.geometry().size == kCommandStoreBlocks * NvmStorage::kEraseSize
                              ? hal::Status::ok
                              : hal::Status::invalid_argument;

  cortex_m::irq_enable();  // a bootloader may have jumped here with PRIMASK set
}

// The shared SPI bus of both radios and the SD card (SERCOM2, PA12-PA14) and
// the two radios on it. Order: radio power (EN_RF) and its power-up wait, every
// chip select high, then the pads and the SERCOM. The chips themselves are
// brought up by the App's drivers: the SX1276 (reset pulse, RegVersion, DIO0
// as a rising edge) and the SX1280 (reset pulse, BUSY low, version string,
// DIO1 as a rising edge).
void PyCubedBoard::start_radio_bus() {
  regs::Mclk& mclk = reg<regs::Mclk>(regs::kMclkBase);
  regs::Gclk& gclk = reg<regs::Gclk>(regs::kGclkBase);
  regs::Port& port = reg<regs::Port>(regs::kPort.base);

  status_.uhf = uhf_.init();
  status_.sband = sband_.init();  // EN_RF again (already on and waited for), then CS PB09
  const hal::Status parked = park_chip_selects(port, pycubed::kSpiChipSelects, pycubed::kSpiChipSelectCount);

  static_assert(pycubed::kSpiSercom.apb == regs::ApbBus::b, "SERCOM2 is on APB B");
  status_.radio_bus = connect_sercom(mclk, gclk, pycubed::kSpiSercom, kGen48MHz, PollHook{});
  if (status_.radio_bus == hal::Status::ok) status_.radio_bus = radio_spi_.init(pycubed::kRadio1Spi);
  if (status_.radio_bus == hal::Status::ok) status_.radio_bus = parked;

  // DIO0's and DIO1's EIC lines: the drivers enable the lines themselves
  // (configure_line); the NVIC entries are the board's. Pending state from a
  // bootloader is stale.
  regs::Nvic& nvic = reg<regs::Nvic>(regs::kNvicBase);
  if (status_.eic == hal::Status::ok && status_.uhf == hal::Status::ok)
    regs::nvic_enable(nvic, regs::kEic.irq_first + pycubed::kRadio1Wiring.dio0_extint, kPriorityEic);
  if (status_.eic == hal::Status::ok && status_.sband == hal::Status::ok)
    regs::nvic_enable(nvic, regs::kEic.irq_first + pycubed::kRadio2Wiring.dio1_extint, kPriorityEic);
}

// The I2C bus (SERCOM4, PB12 SDA, PB13 SCL) from the 48 MHz generator, at
// 100 kHz. Only the core clock: the driver uses no SCL low time-out, so the
// shared GCLK_SERCOM_SLOW stays off. The devices on it are the App's.
void PyCubedBoard::start_i2c_bus() {
  regs::Mclk& mclk = reg<regs::Mclk>(regs::kMclkBase);
  regs::Gclk& gclk = reg<regs::Gclk>(regs::kGclkBase);

  static_assert(pycubed::kI2cSercom.apb == regs::ApbBus::d, "SERCOM4 is on APB D");
  status_.i2c = connect_sercom(mclk, gclk, pycubed::kI2cSercom, kGen48MHz, PollHook{});
  if (status_.i2c == hal::Status::ok) status_.i2c = i2c_.init(pycubed::kI2cSpeed, pycubed::kI2cRiseNs);
}

// The flight log's W25Q80DV on the QSPI (PA08-PA11, PB10, PB11, mux H), in
// SPI mode from the CPU clock: APBC for the registers, AHB for the
// peripheral's clock (both on after reset, set again in case a bootloader
// gated them). The App gets the flash only if the probe found one.
void PyCubedBoard::start_log_flash() {
  regs::Mclk& mclk = reg<regs::Mclk>(regs::kMclkBase);
  static_assert(pycubed::kLogFlashQspi.apbc_bit == 13 && pycubed::kLogFlashQspi.ahb_bit == 13);
  mclk.APBCMASK = mclk.APBCMASK | regs::mclk::kApbcQspi;
  mclk.AHBMASK = mclk.AHBMASK | regs::mclk::kAhbQspi;
  status_.log_flash = status_.timebase == hal::Status::ok ? log_flash_.start() : status_.timebase;
}

// EN_GPS (PB01, high = GPS powered): low and driven from the first
// microseconds of the boot, so the receiver does not draw its ~25 mA while
// the pin floats; the App sets it per mode.
void PyCubedBoard::start_gps_enable() {
  gps_enable_.write(false);  // the level first: the pin never drives high
  status_.gps_enable = gps_enable_.configure(hal::PinMode::output, hal::Edge::none);
}

// The GPS receiver's UART (SERCOM5, PB02 TX, PB03 RX, mux D) at 9600 baud
// from GCLK1 (48 MHz: BAUD 65326), 8N1, not in standby (GpsPowerSwitch
// keeps the core out of standby while the receiver is powered). The
// receiver is still off here (EN_GPS low, start_gps_enable); its bytes
// raise kEventGpsRx from SERCOM5_2/3_Handler once the App powers it.
void PyCubedBoard::start_gps_uart() {
  static_assert(pycubed::kGpsSercom.apb == regs::ApbBus::d, "SERCOM5 is on APB D");
  status_.gps_uart = gps_uart_.start(GpsUartClocking{reg<regs::Mclk>(regs::kMclkBase), reg<regs::Gclk>(regs::kGclkBase),
                                                     kGen48MHz, reg<regs::Nvic>(regs::kNvicBase), kPriorityGpsUart});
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
      // The radio as soon as its pins exist: a dead bus or chip then shows in
      // the driver's counters and the beacon's telemetry, not as silence.
      .uhf = status_.uhf == hal::Status::ok ? &uhf_pins_ : nullptr,
      .command_store = status_.command_store == hal::Status::ok ? &command_nvm_ : nullptr,
      .command_store_base = 0,
      .solar_adc = status_.solar == hal::Status::ok ? &solar_ : nullptr,
      .solar_ma_per_pin_v_milli = app::kPyCubedSolarMaPerPinVMilli,
      // The dosimeter as soon as its bus runs: a missing or silent chip then
      // shows in the dosimeter task's errors, not as an absent task.
      .dosimeter = status_.i2c == hal::Status::ok ? &dosimeter_ : nullptr,
      // The log flash only when its probe answered: no flash, no flight log
      // (status().log_flash says why).
      .log_flash = status_.log_flash == hal::Status::ok ? log_flash_.device() : nullptr,
      .gps_enable = status_.gps_enable == hal::Status::ok ? &gps_enable_ : nullptr,
      // The GPS UART once SERCOM5 runs with its interrupts: the nav task then
      // reads the receiver's bytes from the ring (none while EN_GPS is low).
      .gps_uart = status_.gps_uart == hal::Status::ok ? &gps_uart_.uart() : nullptr,
      // The S-band radio as soon as its pins exist, as the UHF radio: a dead
      // bus or chip then shows in the S-band task's init failures and the
      // driver's counters (busy_timeouts, bad_status), not as an absent task.
      .sband = status_.sband == hal::Status::ok ? &sband_pins_ : nullptr,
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
// The GPS UART (SERCOM5): DRE transmits, RXC and ERROR receive. SERCOM5_1
// (TXC) is never enabled and keeps the default handler.
extern "C" void SERCOM5_0_Handler() {
  if (swarmsat::bsp::g_board != nullptr) swarmsat::bsp::g_board->on_gps_dre();
}
extern "C" void SERCOM5_2_Handler() {
  if (swarmsat::bsp::g_board != nullptr) swarmsat::bsp::g_board->on_gps_rx();
}
extern "C" void SERCOM5_3_Handler() {
  if (swarmsat::bsp::g_board != nullptr) swarmsat::bsp::g_board->on_gps_rx();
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
