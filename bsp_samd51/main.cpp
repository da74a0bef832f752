// Flight image entry: compose the PyCubed board (its constructor brings the
// clocks up to 120 MHz first, then starts the drivers), hand it to the App,
// run.
#include "bsp_samd51/board.hpp"
#include "firmware/app/app.hpp"

int main() {
  using namespace swarmsat;
  // Static, not on the stack: they live in .bss where the size report and
  // the RAM budget see them, and the 16 KiB stack stays for the work.
  static bsp::PyCubedBoard pycubed;
  app::AppConfig cfg;
  cfg.name = "pycubed";
  static app::App app(pycubed.board(), cfg);
  app.run();  // returns only when the platform signals shutdown
  pycubed.reset_info().reset_now();
  return 0;
}
