#include "bsp_samd51/drivers/eic.hpp"

namespace swarmsat::bsp {
namespace {

uint32_t sense_of(hal::Edge edge) {
  switch (edge) {
    case hal::Edge::rising: return regs::eic::kSenseRise;
    case hal::Edge::falling: return regs::eic::kSenseFall;
    case hal::Edge::both: return regs::eic::kSenseBoth;
    case hal::Edge::none: break;
  }
  return regs::eic::kSenseNone;
}

}  // namespace

hal::Status Eic::init(EicClock clock) {
  initialized_ = false;
  regs_.CTRLA = regs::eic::kCtrlaSwrst;
  if (!wait_until([&] { return (regs_.SYNCBUSY & regs::eic::kSyncbusySwrst) == 0; }, kIoSyncPolls,
                  hook_))
    return hal::Status::timeout;
  clock_bits_ = clock == EicClock::ulp32k ? regs::eic::kCtrlaCkselUlp32k : 0;
  regs_.CTRLA = clock_bits_;  // CKSEL is enable-protected: set it while disabled
  enabled_lines_ = 0;
  const hal::Status s = set_enabled(true);
  initialized_ = s == hal::Status::ok;
  return s;
}

hal::Status Eic::set_enabled(bool enabled) {
  regs_.CTRLA = static_cast<uint8_t>(clock_bits_ | (enabled ? regs::eic::kCtrlaEnable : 0));
  const bool synced = wait_until(
      [&] { return (regs_.SYNCBUSY & regs::eic::kSyncbusyEnable) == 0; }, kIoSyncPolls, hook_);
  return synced ? hal::Status::ok : hal::Status::timeout;
}

hal::Status Eic::configure_line(uint8_t line, hal::Edge edge, bool filter, hal::EventMask event) {
  if (line >= kLines) return hal::Status::invalid_argument;
  if (!initialized_) return hal::Status::io_error;  // the clock is not chosen yet
  const uint32_t bit = 1u << line;
  regs_.INTENCLR = bit;
  enabled_lines_ = enabled_lines_ & ~bit;
  events_[line] = 0;

  if (const hal::Status s = set_enabled(false); s != hal::Status::ok) return s;
  const uint32_t shift = (line % regs::eic::kLinesPerConfig) * regs::eic::kConfigBitsPerLine;
  uint32_t nibble = sense_of(edge);
  if (filter && edge != hal::Edge::none) nibble |= regs::eic::kFilten;
  volatile uint32_t& config = regs_.CONFIG[line / regs::eic::kLinesPerConfig];
  config = (config & ~(0xFu << shift)) | (nibble << shift);
  if (const hal::Status s = set_enabled(true); s != hal::Status::ok) return s;

  regs_.INTFLAG = bit;  // an edge latched before now is stale
  if (edge == hal::Edge::none) return hal::Status::ok;
  events_[line] = event;
  enabled_lines_ = enabled_lines_ | bit;
  regs_.INTENSET = bit;
  return hal::Status::ok;
}

void Eic::on_interrupt() {
  const uint32_t handled = regs_.INTFLAG & enabled_lines_;
  if (handled == 0) {
    ++spurious_;
    return;
  }
  regs_.INTFLAG = handled;  // write-1-to-clear exactly what is handled here
  hal::EventMask raised = 0;
  for (uint8_t line = 0; line < kLines; ++line) {
    if ((handled & (1u << line)) != 0) {
      raised |= events_[line];
      ++edges_;
    }
  }
  sink_(raised);
}

}  // namespace swarmsat::bsp
