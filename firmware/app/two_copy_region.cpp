#include "firmware/app/two_copy_region.hpp"

namespace swarmsat::app {

uint32_t TwoCopyRegion::slot_addr(int slot) const {
  return base_ + static_cast<uint32_t>(slot) * storage_.geometry().erase_size;
}

Status TwoCopyRegion::read(int slot, uint8_t* out, size_t len) {
  return storage_.read(slot_addr(slot), out, len);
}

Status TwoCopyRegion::write_over_older(int newest, const uint8_t* record, size_t len,
                                       int* written) {
  const hal::StorageGeometry g = storage_.geometry();
  if (g.erase_size == 0 || 2 * g.erase_size > g.size || base_ % g.erase_size != 0 ||
      base_ + 2 * g.erase_size > g.size || len > g.page_size || len > kMaxRecord)
    return Status::invalid_argument;
  const int target = newest == 0 ? 1 : 0;
  Status s = storage_.erase(slot_addr(target));
  if (s == Status::ok) s = storage_.program(slot_addr(target), record, len);
  uint8_t check[kMaxRecord];
  if (s == Status::ok) s = storage_.read(slot_addr(target), check, len);
  for (size_t i = 0; s == Status::ok && i < len; ++i)
    if (check[i] != record[i]) s = Status::io_error;
  if (s != Status::ok) {
    ++write_failures_;
    return s;
  }
  if (written) *written = target;
  return Status::ok;
}

}  // namespace swarmsat::app
