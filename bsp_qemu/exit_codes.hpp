// Semihosting exit codes of the QEMU image: the test harness (tests/qemu) and
// the simulator read them as QEMU's own exit status, so each outcome gets one
// number and keeps it.
#pragma once

namespace swarmsat::bsp_qemu {

inline constexpr int kExitOk = 0;             // self-test passed / clean shutdown
inline constexpr int kExitUsage = 2;          // unknown mode on the command line
inline constexpr int kExitSelftestFailed = 3; // same as App's RunOutcome
// 4: App ran but shut down unclean (RunOutcome::exit_code()).
inline constexpr int kExitWireFailed = 5;     // FIFOs would not open or HELLO failed
inline constexpr int kExitFault = 91;         // HardFault, MemManage, BusFault, UsageFault
inline constexpr int kExitInvariant = 92;     // broken invariant, heap use, pure virtual call
inline constexpr int kExitUnexpectedIrq = 93; // an exception nobody enabled (NMI, SVC, stray IRQ)

}  // namespace swarmsat::bsp_qemu
