#include <cstdio>
#include <cstdlib>
#include <memory>

#include "firmware/app/app.hpp"
#include "firmware/app/config_parse.hpp"
#include "hal/wire/board_map.hpp"
#include "hal/wire/wire_hal.hpp"
#include "port_host/node/fd_stream.hpp"
#include "port_host/node/node_entry.hpp"

namespace swarmsat {
// Host: a broken invariant is a bug; stop loudly.
void invariant_failed(const char* file, int line) {
  std::fprintf(stderr, "swarmsat-node: invariant failed at %s:%d\n", file, line);
  std::abort();
}
}  // namespace swarmsat

namespace swarmsat::host {

namespace {

// The host board: every hal/ object over one wire link, composed for the App.
struct HostBoard {
  explicit HostBoard(int fd) : stream(fd), link(stream) {}
  FdStream stream;
  hal::wire::Link link;
};

}  // namespace

int run_node_on_fd(int fd) {
  auto board = std::make_unique<HostBoard>(fd);
  hal::wire::HelloAck ack;
  if (!board->link.hello(hal::wire::NodeKind::host, "host", ack)) {
    std::fprintf(stderr, "swarmsat-node: handshake with the simulator failed\n");
    return 5;
  }
  hal::wire::Link& link = board->link;
  hal::wire::WireClock clock(link);
  hal::wire::WirePower power(link);
  namespace hb = hal::wire::board;
  hal::wire::WireUart console(link, hb::kConsoleUart, 115200, hb::kEventConsoleRx);
  hal::wire::WireStorage nvm(link, hb::kNvmStorage);
  hal::wire::WireWatchdog watchdog(link);
  hal::wire::WireResetInfo reset(link, ack.reset_cause);
  hal::wire::WireAdcChannel battery(link, hb::kBatteryAdc);
  hal::wire::WireAdcChannel solar(link, hb::kSolarAdc);
  hal::wire::WireI2cBus dosimeter_bus(link, hb::kDosimeterI2cBus);
  const app::I2cDevice dosimeter{dosimeter_bus, hb::kDosimeterI2cAddress};
  hal::wire::WireSpiDevice uhf_spi(link, hb::kRadioSpiBus, hb::kUhfCs);
  hal::wire::WireGpioPin uhf_reset(link, hb::kUhfResetPin, 0);
  hal::wire::WireGpioPin uhf_dio0(link, hb::kUhfDio0Pin, hb::kEventUhfDio0);
  const app::UhfRadioPins uhf{uhf_spi, uhf_reset, uhf_dio0};
  hal::wire::WireSpiDevice log_spi(link, hb::kLogFlashSpiBus, hb::kLogFlashCs);
  hal::wire::WireGpioPin gps_enable(link, hb::kGpsEnablePin, 0);
  hal::wire::WireUart gps_uart(link, hb::kGpsUart, 9600, hb::kEventGpsRx);
  // The second radio slot: answered by the simulator when the scenario gives
  // the node an "sx1280" (no_device otherwise).
  hal::wire::WireSpiDevice sband_spi(link, hb::kRadioSpiBus, hb::kSbandCs);
  hal::wire::WireGpioPin sband_reset(link, hb::kSbandResetPin, 0);
  hal::wire::WireGpioPin sband_busy(link, hb::kSbandBusyPin, 0);
  hal::wire::WireGpioPin sband_dio1(link, hb::kSbandDio1Pin, hb::kEventSbandDio1);
  const app::SbandRadioPins sband{sband_spi, sband_reset, sband_busy, sband_dio1};

  app::AppConfig cfg;
  char name[32] = "host";
  cfg.name = name;
  app::parse_config(ack.config, cfg, name, sizeof(name));

  const app::Board hw{clock,  power,   console, nvm,  hb::kNvmBootRecordBase, watchdog,
                      reset,  battery, 3873,    &uhf, &nvm,                   hb::kNvmCommandStoreBase,
                      &solar, app::kPyCubedSolarMaPerPinVMilli, &dosimeter, &log_spi, &gps_enable,
                      &gps_uart, &sband};
  auto app = std::make_unique<app::App>(hw, cfg);
  const app::RunOutcome outcome = app->run();
  const int code = link.broken() && !outcome.clean_shutdown ? 6 : outcome.exit_code();
  const auto ucode = static_cast<uint32_t>(code);
  const uint8_t bye[4] = {uint8_t(ucode), uint8_t(ucode >> 8), uint8_t(ucode >> 16), uint8_t(ucode >> 24)};
  link.post(hal::wire::Type::bye, bye, sizeof(bye));
  link.flush();
  return code;
}

}  // namespace swarmsat::host
