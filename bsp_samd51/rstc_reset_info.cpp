#include "bsp_samd51/rstc_reset_info.hpp"

#include "bsp_samd51/regs.hpp"

namespace swarmsat::bsp {

hal::ResetCause decode_reset_cause(uint8_t rcause, bool fault_recorded) {
  using hal::ResetCause;
  if (rcause & reg::kRcausePor) return ResetCause::power_on;
  if (rcause & (reg::kRcauseBodCore | reg::kRcauseBodVdd)) return ResetCause::brown_out;
  // A fault is the root cause whichever reset ended it (SYSRESETREQ, or a
  // watchdog if the reset request itself hung).
  if (fault_recorded) return ResetCause::lockup;
  if (rcause & reg::kRcauseWdt) return ResetCause::watchdog;
  if (rcause & reg::kRcauseExt) return ResetCause::external;  // also PyCubed's external watchdog
  if (rcause & reg::kRcauseSyst) return ResetCause::software;
  return ResetCause::unknown;  // NVM, BACKUP wake-up, or nothing set
}

RstcResetInfo::RstcResetInfo()
    : rcause_(reg::r8(reg::kRstcRcause)), had_fault_(false), cause_(hal::ResetCause::unknown) {
  // Always consume the record, so it is reported once; believe it only when
  // RAM kept its contents (the CRC also rejects junk).
  FaultRecord r{};
  const bool present = take_fault_record(r);
  if (present && !ram_lost()) {
    fault_ = r;
    had_fault_ = true;
  }
  cause_ = decode_reset_cause(rcause_, had_fault_);
}

bool RstcResetInfo::ram_lost() const {
  constexpr uint8_t kLost =
      reg::kRcausePor | reg::kRcauseBodCore | reg::kRcauseBodVdd | reg::kRcauseBackup;
  return rcause_ == 0 || (rcause_ & kLost) != 0;
}

void RstcResetInfo::reset_now() { system_reset(); }

}  // namespace swarmsat::bsp
