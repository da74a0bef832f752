// The project's CRCs live in hal/crc.hpp so the wire protocol (which may not
// include firmware/) and the firmware share one implementation.
#pragma once
#include "hal/crc.hpp"

namespace swarmsat {
using hal::crc16_ccitt;
using hal::crc16_ccitt_update;
using hal::crc32;
using hal::crc32_final;
using hal::crc32_init;
using hal::crc32_update;
}  // namespace swarmsat
