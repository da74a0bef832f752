#include "bsp_qemu/sim_board.hpp"

namespace swarmsat::bsp_qemu {

SimBoard::SimBoard(hal::wire::Link& link, const hal::wire::HelloAck& ack)
    : clock_(link),
      power_(link),
      console_(link, kConsolePort, kConsoleBaud, kConsoleRxEvent),
      nvm_(link, kNvmDevice),
      watchdog_(link),
      reset_(link, ack.reset_cause),
      battery_(link, kBatteryAdcChannel),
      solar_(link, kSolarAdcChannel),
      dosimeter_bus_(link, hal::wire::board::kDosimeterI2cBus),
      dosimeter_{dosimeter_bus_, hal::wire::board::kDosimeterI2cAddress},
      uhf_spi_(link, hal::wire::board::kRadioSpiBus, hal::wire::board::kUhfCs),
      uhf_reset_(link, hal::wire::board::kUhfResetPin, 0),
      uhf_dio0_(link, hal::wire::board::kUhfDio0Pin, hal::wire::board::kEventUhfDio0),
      uhf_{uhf_spi_, uhf_reset_, uhf_dio0_},
      log_spi_(link, hal::wire::board::kLogFlashSpiBus, hal::wire::board::kLogFlashCs),
      gps_enable_(link, hal::wire::board::kGpsEnablePin, 0),
      gps_uart_(link, hal::wire::board::kGpsUart, 9600, hal::wire::board::kEventGpsRx),
      sband_spi_(link, hal::wire::board::kRadioSpiBus, hal::wire::board::kSbandCs),
      sband_reset_(link, hal::wire::board::kSbandResetPin, 0),
      sband_busy_(link, hal::wire::board::kSbandBusyPin, 0),
      sband_dio1_(link, hal::wire::board::kSbandDio1Pin, hal::wire::board::kEventSbandDio1),
      sband_{sband_spi_, sband_reset_, sband_busy_, sband_dio1_},
      board_{clock_,    power_, console_,  nvm_, kBootRecordBase,
             watchdog_, reset_, battery_, kBatteryDividerMilli, &uhf_,
             &nvm_,     hal::wire::board::kNvmCommandStoreBase, &solar_,
             app::kPyCubedSolarMaPerPinVMilli, &dosimeter_, &log_spi_, &gps_enable_, &gps_uart_, &sband_},
      config_{},
      parsed_(app::parse_config(ack.config, config_, name_, sizeof(name_))) {}

}  // namespace swarmsat::bsp_qemu
