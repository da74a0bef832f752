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
      board_{clock_,    power_, console_,  nvm_, kBootRecordBase,
             watchdog_, reset_, battery_, kBatteryDividerMilli},
      config_{},
      parsed_(app::parse_config(ack.config, config_, name_, sizeof(name_))) {}

}  // namespace swarmsat::bsp_qemu
