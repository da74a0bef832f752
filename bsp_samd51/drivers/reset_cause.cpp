#include "bsp_samd51/drivers/reset_cause.hpp"

namespace swarmsat::bsp {

hal::ResetCause decode_reset_cause(uint8_t rcause, bool fault_recorded) {
  using hal::ResetCause;
  namespace r = regs::rstc;
  if (rcause & r::kPor) return ResetCause::power_on;
  if (rcause & (r::kBodCore | r::kBodVdd)) return ResetCause::brown_out;
  // A fault is the root cause whichever reset ended it (SYSRESETREQ, or a
  // watchdog if the reset request itself hung).
  if (fault_recorded) return ResetCause::lockup;
  if (rcause & r::kWdt) return ResetCause::watchdog;
  if (rcause & r::kExt) return ResetCause::external;
  if (rcause & r::kSyst) return ResetCause::software;
  return ResetCause::unknown;  // NVM (bank swap), BACKUP wake-up, or nothing set
}

bool reset_lost_ram(uint8_t rcause) {
  namespace r = regs::rstc;
  constexpr uint8_t kLost = r::kPor | r::kBodCore | r::kBodVdd | r::kBackup;
  return rcause == 0 || (rcause & kLost) != 0;
}

SupplyInfo read_supply(const regs::Supc& supc) {
  using namespace regs::supc;
  const uint32_t bod = supc.BOD33;
  SupplyInfo s;
  s.bod33_enabled = (bod & kBod33Enable) != 0;
  s.bod33_action = static_cast<uint8_t>((bod & kBod33ActionMask) >> kBod33ActionShift);
  s.bod33_level = static_cast<uint8_t>((bod & kBod33LevelMask) >> kBod33LevelShift);
  s.buck_regulator = (supc.VREG & kVregSelBuck) != 0;
  return s;
}

ResetCauseReader::ResetCauseReader(const regs::Rstc& rstc, regs::Scb& scb, FaultRecord* fault_slot,
                                   const CpuOps& cpu)
    : scb_(scb), cpu_(cpu), rcause_(rstc.RCAUSE), bkupexit_(rstc.BKUPEXIT) {
  // Always consume the record, so it is reported once; believe it only when
  // RAM kept its contents (the CRC also rejects junk).
  FaultRecord r{};
  if (fault_slot != nullptr && take_fault_record(*fault_slot, r) && !ram_lost()) {
    fault_ = r;
    had_fault_ = true;
  }
  cause_ = decode_reset_cause(rcause_, had_fault_);
}

void ResetCauseReader::reset_now() {
  scb_.AIRCR = regs::scb::kAircrResetRequest;
  if (cpu_.after_reset_request) cpu_.after_reset_request();
}

}  // namespace swarmsat::bsp
