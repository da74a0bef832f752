// hal::ResetInfo from RSTC.RCAUSE (hardware-facts §6.7) and the fault record
// (fault.hpp): a reset that followed a recorded fault, invariant failure or
// unexpected interrupt is `lockup`; a plain system reset request is
// `software`. Latched once at construction, which consumes the record.
#pragma once
#include <cstdint>

#include "bsp_samd51/fault.hpp"
#include "hal/reset_info.hpp"

namespace swarmsat::bsp {

// Pure decoding, kept apart from the registers so host tests can check it.
hal::ResetCause decode_reset_cause(uint8_t rcause, bool fault_recorded);

class RstcResetInfo final : public hal::ResetInfo {
 public:
  RstcResetInfo();

  hal::ResetCause cause() override { return cause_; }
  void reset_now() override;  // SYSRESETREQ; does not return

  uint8_t rcause() const { return rcause_; }
  bool had_fault() const { return had_fault_; }
  const FaultRecord& fault() const { return fault_; }
  // RAM contents are undefined after these causes (the .noinit data is junk).
  bool ram_lost() const;

 private:
  uint8_t rcause_;
  bool had_fault_;
  FaultRecord fault_{};
  hal::ResetCause cause_;
};

}  // namespace swarmsat::bsp
