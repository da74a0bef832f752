// hal::ResetInfo: why the chip last reset, from RSTC.RCAUSE and the fault
// record (fault_record.hpp) — a reset that followed a recorded fault,
// invariant failure or unexpected interrupt reads as `lockup`, a plain
// reset request as `software`. Latched at construction, which consumes the
// record. reset_now() requests a system reset through SCB.AIRCR.
//
// PyCubed's external watchdog resets through the RESET pin, so its resets
// read as `external`.
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/cpu_ops.hpp"
#include "bsp_samd51/drivers/fault_record.hpp"
#include "bsp_samd51/regs/rstc.hpp"
#include "bsp_samd51/regs/scb.hpp"
#include "bsp_samd51/regs/supc.hpp"
#include "hal/reset_info.hpp"

namespace swarmsat::bsp {

// Pure decoding, kept apart from the registers.
hal::ResetCause decode_reset_cause(uint8_t rcause, bool fault_recorded);
// RAM contents are undefined after these causes (the .noinit data is junk).
bool reset_lost_ram(uint8_t rcause);

// How the fuses left the supply supervision (for the boot report).
struct SupplyInfo {
  bool bod33_enabled = false;
  uint8_t bod33_action = 0;  // 0 none, 1 reset, 2 interrupt, 3 backup
  uint8_t bod33_level = 0;
  bool buck_regulator = false;  // false: the LDO (reset value)
};
SupplyInfo read_supply(const regs::Supc& supc);

class ResetCauseReader final : public hal::ResetInfo {
 public:
  // `fault_slot`: the .noinit fault record (may be null: no record).
  ResetCauseReader(const regs::Rstc& rstc, regs::Scb& scb, FaultRecord* fault_slot, const CpuOps& cpu);

  hal::ResetCause cause() override { return cause_; }
  // SYSRESETREQ, then CpuOps::after_reset_request (on the board: no return).
  void reset_now() override;

  uint8_t rcause() const { return rcause_; }
  uint8_t bkupexit() const { return bkupexit_; }
  bool had_fault() const { return had_fault_; }
  const FaultRecord& fault() const { return fault_; }
  bool ram_lost() const { return reset_lost_ram(rcause_); }

 private:
  regs::Scb& scb_;
  CpuOps cpu_;
  uint8_t rcause_;
  uint8_t bkupexit_;
  bool had_fault_ = false;
  FaultRecord fault_{};
  hal::ResetCause cause_;
};

}  // namespace swarmsat::bsp
