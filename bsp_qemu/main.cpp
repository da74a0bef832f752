// The QEMU mps2-an386 image. The semihosting command line (-append "MODE
// ARGS") picks what it does; QEMU's exit status is the result
// (exit_codes.hpp):
//
//   selftest [fault]  power-on self-test alone, verdict on UART0 (default mode)
//   sim <prefix>      join a simulator run over <prefix>.g2s / <prefix>.s2g
//   fault             read an unmapped address: proves the fault handler (91)
//   invariant         break an invariant: proves invariant_failed (92)
//   ekf-bench N       N steps of the orbit EKF (nav::run_ekf_benchmark), for
//                     counting instructions per step (bench/run-ekf-insns)
//
// UART0 is QEMU's stdio. In sim mode the firmware's console goes over the
// wire (port 0) and UART0 carries only this port's own diagnostics.
#include <cstdint>

#include "bsp_qemu/cmdline.hpp"
#include "bsp_qemu/cmsdk_uart.hpp"
#include "bsp_qemu/exit_codes.hpp"
#include "bsp_qemu/mmio.hpp"
#include "bsp_qemu/panic.hpp"
#include "bsp_qemu/semihost_stream.hpp"
#include "bsp_qemu/semihosting.hpp"
#include "bsp_qemu/sim_board.hpp"
#include "bsp_qemu/stack_usage.hpp"
#include "bsp_qemu/systick_clock.hpp"
#include "firmware/app/app.hpp"
#include "firmware/app/config_parse.hpp"
#include "firmware/app/selftest.hpp"
#include "firmware/core/invariant.hpp"
#include "firmware/core/line_writer.hpp"
#include "firmware/nav/ekf_benchmark.hpp"
#include "hal/wire/codec.hpp"
#include "hal/wire/link.hpp"

namespace swarmsat::bsp_qemu {
namespace {

template <size_t N>
void print(hal::Uart& uart, LineWriter<N>& w) {
  w.ch('\n');
  (void)uart.write(w.data(), w.size());
}

void print_stack(hal::Uart& uart) {
  LineWriter<64> w;
  w.str("STACK").kv("used", stack_used_bytes()).kv("reserve", stack_reserve_bytes());
  print(uart, w);
}

int usage(hal::Uart& uart, const Command& cmd) {
  LineWriter<160> w;
  w.str("USAGE unknown command '").str(cmd.mode);
  if (*cmd.args) w.ch(' ').str(cmd.args);
  w.str("'; modes: selftest [fault] | sim <prefix> | fault | invariant | ekf-bench N");
  print(uart, w);
  return kExitUsage;
}

int run_selftest_mode(hal::Uart& uart, bool inject_fault) {
  SysTickClock clock;
  const uint64_t t0 = clock.now_us();
  const app::SelfTestResult res = app::run_selftest(inject_fault);
  const uint64_t took = clock.now_us() - t0;

  LineWriter<160> w;
  w.str("SELFTEST").kv("failed_checks", res.failed);
  w.str(" solve_error=").fixed(static_cast<int64_t>(res.solve_error * 1e9f), 9);
  w.kv("took_us", took);
  print(uart, w);
  w.clear();
  if (res.passed()) {
    w.str("SELFTEST PASS");
  } else {
    w.str("SELFTEST FAIL").kv("checks", res.failed);
  }
  print(uart, w);
  print_stack(uart);
  return res.passed() ? kExitOk : kExitSelftestFailed;
}

// The flight software on the simulator bus. Everything it owns is in
// static-storage objects built here in order (link before HELLO, devices
// after it); none has a destructor to register.
int run_sim_mode(hal::Uart& diag, const char* prefix) {
  LineWriter<256> w;
  w.str("SIM open ").str(prefix).str(".g2s then .s2g");
  print(diag, w);

  static SemihostFifoStream stream;
  if (!stream.open(prefix)) {
    w.clear();
    w.str("SIM FAIL cannot open the FIFOs at ").str(prefix);
    print(diag, w);
    return kExitWireFailed;
  }
  static hal::wire::Link link(stream);
  static hal::wire::HelloAck ack;
  if (!link.hello(hal::wire::NodeKind::qemu, "qemu", ack)) {
    w.clear();
    w.str("SIM FAIL hello").kv("version", ack.version);
    print(diag, w);
    stream.close();
    return kExitWireFailed;
  }
  static SimBoard board(link, ack);
  w.clear();
  w.str("SIM hello").kv("node_index", ack.node_index).kv("name", board.config().name);
  w.kv("reset", hal::to_string(ack.reset_cause)).kv("seed", ack.seed);
  w.kv("config_applied", board.config_parse().applied).kv("config_rejected", board.config_parse().rejected);
  print(diag, w);

  static app::App app(board.board(), board.config());
  const app::RunOutcome outcome = app.run();
  const int code = outcome.exit_code();

  // Tell the simulator why we leave, then let it see end of file.
  uint8_t payload[4];
  hal::wire::Writer bye(payload, sizeof(payload));
  bye.u32(static_cast<uint32_t>(code));
  link.post(hal::wire::Type::bye, bye.data(), bye.size());
  link.flush();
  stream.close();

  w.clear();
  w.str("SIM exit").kv("code", static_cast<uint64_t>(code)).kv("t_us", link.now_us());
  w.kv("requests", link.stats().requests).kv("waits", link.stats().waits);
  w.kv("link_errors", link.stats().errors).kv("bad_crc", link.decoder_stats().bad_crc);
  w.kv("broken", link.broken() ? 1 : 0);
  print(diag, w);
  print_stack(diag);
  return code;
}

[[noreturn]] void run_fault_mode() {
  // Unmapped on the an386 (and reserved on the SAMD51): a precise BusFault.
  const uint32_t v = reg32(0xF0000000u);
  asm volatile("" ::"r"(v));
  panic("FAULT mode: the read did not fault", 1);
}

}  // namespace
}  // namespace swarmsat::bsp_qemu

int main() {
  using namespace swarmsat::bsp_qemu;
  CmsdkUart uart0(CmsdkUart::kUart0Base, kSysClkHz, 115200);

  // Too long or unreadable is an error, not "no mode": falling back to the
  // self-test would turn a simulator's misconfigured launch into exit 0.
  char line[512];
  if (!semihost::get_cmdline(line, sizeof(line))) {
    static constexpr char kMsg[] = "USAGE cannot read the semihosting command line (too long?)\n";
    (void)uart0.write(reinterpret_cast<const uint8_t*>(kMsg), sizeof(kMsg) - 1);
    return kExitUsage;
  }
  const Command cmd = parse_cmdline(line);

  if (!*cmd.mode || equal(cmd.mode, "selftest")) {
    if (!*cmd.args) return run_selftest_mode(uart0, false);
    if (equal(cmd.args, "fault")) return run_selftest_mode(uart0, true);
    return usage(uart0, cmd);
  }
  if (equal(cmd.mode, "sim") && *cmd.args) return run_sim_mode(uart0, cmd.args);
  if (equal(cmd.mode, "fault")) run_fault_mode();
  if (equal(cmd.mode, "ekf-bench")) {
    uint32_t n = 0;
    size_t len = 0;
    while (cmd.args[len] != 0) ++len;
    if (!swarmsat::app::parse_u32(cmd.args, len, n)) return usage(uart0, cmd);
    const double sum = swarmsat::nav::run_ekf_benchmark(n);
    swarmsat::LineWriter<96> w;
    w.str("EKF-BENCH").kv("steps", n).str(" checksum=").fixed(static_cast<int64_t>(sum * 1000.0), 3);
    print(uart0, w);
    return kExitOk;
  }
  if (equal(cmd.mode, "invariant")) {
    const volatile bool holds = false;  // opaque to the compiler
    SWARMSAT_INVARIANT(holds);
    return 1;
  }
  return usage(uart0, cmd);
}
