#include "bsp_samd51/drivers/fault_record.hpp"

#include <cstddef>

#include "hal/crc.hpp"

namespace swarmsat::bsp {
namespace {

constexpr uint32_t kFaultMagic = 0x544C4146u;  // "FALT"
constexpr size_t kCrcSpan = offsetof(FaultRecord, crc);

uint32_t record_crc(const FaultRecord& r) {
  return hal::crc32(reinterpret_cast<const uint8_t*>(&r), kCrcSpan);
}

}  // namespace

void seal_fault_record(FaultRecord& r) {
  r.magic = kFaultMagic;
  r.crc = record_crc(r);
}

bool fault_record_valid(const FaultRecord& r) {
  return r.magic == kFaultMagic && r.crc == record_crc(r);
}

bool take_fault_record(FaultRecord& slot, FaultRecord& out) {
  const FaultRecord r = slot;
  slot.magic = 0;
  if (!fault_record_valid(r)) return false;
  out = r;
  return true;
}

}  // namespace swarmsat::bsp
