// Reset cause: RCAUSE decoding, the fault record meaning lockup (and being
// consumed once), RAM-loss causes, the reset request written to AIRCR, and
// the supply report from SUPC.
#include <gtest/gtest.h>

#include "bsp_samd51/drivers/reset_cause.hpp"

namespace swarmsat::bsp {
namespace {

using hal::ResetCause;

int g_after_reset_calls = 0;
CpuOps reset_cpu() {
  CpuOps ops;
  ops.after_reset_request = [] { ++g_after_reset_calls; };
  return ops;
}

FaultRecord sealed_fault(uint32_t pc) {
  FaultRecord r{};
  r.kind = FaultKind::hard_fault;
  r.pc = pc;
  seal_fault_record(r);
  return r;
}

TEST(ResetCause, DecodesEachRcauseBit) {
  EXPECT_EQ(decode_reset_cause(0x01, false), ResetCause::power_on);
  EXPECT_EQ(decode_reset_cause(0x02, false), ResetCause::brown_out);  // BODCORE
  EXPECT_EQ(decode_reset_cause(0x04, false), ResetCause::brown_out);  // BODVDD
  EXPECT_EQ(decode_reset_cause(0x08, false), ResetCause::unknown);    // NVM (bank swap)
  EXPECT_EQ(decode_reset_cause(0x10, false), ResetCause::external);   // RESET pin, PyCubed's ext. watchdog
  EXPECT_EQ(decode_reset_cause(0x20, false), ResetCause::watchdog);
  EXPECT_EQ(decode_reset_cause(0x40, false), ResetCause::software);   // SYSRESETREQ
  EXPECT_EQ(decode_reset_cause(0x80, false), ResetCause::unknown);    // BACKUP wake-up
  EXPECT_EQ(decode_reset_cause(0x00, false), ResetCause::unknown);
}

TEST(ResetCause, RecordedFaultIsLockupWhateverResetEndedIt) {
  EXPECT_EQ(decode_reset_cause(0x40, true), ResetCause::lockup);
  EXPECT_EQ(decode_reset_cause(0x20, true), ResetCause::lockup);
  EXPECT_EQ(decode_reset_cause(0x10, true), ResetCause::lockup);
  // Power loss trumps a (junk) record.
  EXPECT_EQ(decode_reset_cause(0x01, true), ResetCause::power_on);
  EXPECT_EQ(decode_reset_cause(0x04, true), ResetCause::brown_out);
}

TEST(ResetCause, RamIsLostOnPowerBrownOutAndBackup) {
  EXPECT_TRUE(reset_lost_ram(0x01));
  EXPECT_TRUE(reset_lost_ram(0x02));
  EXPECT_TRUE(reset_lost_ram(0x04));
  EXPECT_TRUE(reset_lost_ram(0x80));
  EXPECT_TRUE(reset_lost_ram(0x00));
  EXPECT_FALSE(reset_lost_ram(0x10));
  EXPECT_FALSE(reset_lost_ram(0x20));
  EXPECT_FALSE(reset_lost_ram(0x40));
}

TEST(ResetCause, FaultRecordAfterASystemResetReadsAsLockupOnce) {
  regs::Rstc rstc{};
  regs::Scb scb{};
  rstc.RCAUSE = 0x40;
  FaultRecord slot = sealed_fault(0x1234);
  ResetCauseReader first(rstc, scb, &slot, reset_cpu());
  EXPECT_EQ(first.cause(), ResetCause::lockup);
  EXPECT_TRUE(first.had_fault());
  EXPECT_EQ(first.fault().pc, 0x1234u);
  EXPECT_EQ(first.fault().kind, FaultKind::hard_fault);
  EXPECT_FALSE(fault_record_valid(slot));  // consumed
  ResetCauseReader second(rstc, scb, &slot, reset_cpu());
  EXPECT_EQ(second.cause(), ResetCause::software);
  EXPECT_FALSE(second.had_fault());
}

TEST(ResetCause, RecordIsNotBelievedAfterPowerLossButStillConsumed) {
  regs::Rstc rstc{};
  regs::Scb scb{};
  rstc.RCAUSE = 0x01;
  FaultRecord slot = sealed_fault(0x42);
  ResetCauseReader r(rstc, scb, &slot, reset_cpu());
  EXPECT_EQ(r.cause(), ResetCause::power_on);
  EXPECT_FALSE(r.had_fault());
  EXPECT_TRUE(r.ram_lost());
  EXPECT_FALSE(fault_record_valid(slot));
}

TEST(ResetCause, CorruptRecordIsIgnored) {
  regs::Rstc rstc{};
  regs::Scb scb{};
  rstc.RCAUSE = 0x20;
  FaultRecord slot = sealed_fault(0x42);
  slot.pc ^= 1;  // CRC no longer matches
  ResetCauseReader r(rstc, scb, &slot, reset_cpu());
  EXPECT_EQ(r.cause(), ResetCause::watchdog);
  ResetCauseReader none(rstc, scb, nullptr, reset_cpu());
  EXPECT_EQ(none.cause(), ResetCause::watchdog);
}

TEST(ResetCause, ResetNowWritesSysResetReqWithTheKey) {
  regs::Rstc rstc{};
  regs::Scb scb{};
  rstc.RCAUSE = 0x40;
  rstc.BKUPEXIT = 0x02;
  ResetCauseReader r(rstc, scb, nullptr, reset_cpu());
  EXPECT_EQ(r.rcause(), 0x40);
  EXPECT_EQ(r.bkupexit(), 0x02);
  g_after_reset_calls = 0;
  r.reset_now();
  EXPECT_EQ(scb.AIRCR, 0x05FA0004u);  // VECTKEY | SYSRESETREQ
  EXPECT_EQ(g_after_reset_calls, 1);
}

TEST(ResetCause, SupplyReportDecodesBod33AndTheRegulator) {
  regs::Supc supc{};
  supc.BOD33 = (0x19u << 16) | (1u << 2) | (1u << 1);  // level 0x19, action reset, enabled
  supc.VREG = 0x02;                                     // LDO (reset value)
  SupplyInfo s = read_supply(supc);
  EXPECT_TRUE(s.bod33_enabled);
  EXPECT_EQ(s.bod33_action, 1);
  EXPECT_EQ(s.bod33_level, 0x19);
  EXPECT_FALSE(s.buck_regulator);
  supc.VREG = 0x06;
  EXPECT_TRUE(read_supply(supc).buck_regulator);
}

}  // namespace
}  // namespace swarmsat::bsp
