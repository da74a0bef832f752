#include "firmware/drivers/gps/skytraq.hpp"

namespace swarmsat::drivers::skytraq {

namespace {

// The commands of one setting byte and an attribute: ID, value, attribute.
size_t setting(uint8_t id, uint8_t value, uint8_t max, Attribute attr, uint8_t* out) {
  if (value > max || static_cast<uint8_t>(attr) > 1) return 0;
  out[0] = id;
  out[1] = value;
  out[2] = static_cast<uint8_t>(attr);
  return 3;
}

}  // namespace

size_t encode_frame(const uint8_t* payload, size_t len, uint8_t* out, size_t cap) {
  if (len == 0 || len > 0xFFFF || cap < len + kOverhead) return 0;
  out[0] = kSync1;
  out[1] = kSync2;
  out[2] = static_cast<uint8_t>(len >> 8);
  out[3] = static_cast<uint8_t>(len);
  for (size_t i = 0; i < len; ++i) out[4 + i] = payload[i];
  out[4 + len] = checksum(payload, len);
  out[5 + len] = kEnd1;
  out[6 + len] = kEnd2;
  return len + kOverhead;
}

size_t query_version(uint8_t* out) {
  out[0] = kQueryVersion;
  out[1] = 1;  // system code
  return 2;
}

size_t configure_message_type(MessageType type, Attribute attr, uint8_t* out) {
  return setting(kConfigureMessageType, static_cast<uint8_t>(type), 2, attr, out);
}

size_t configure_update_rate(uint8_t hz, Attribute attr, uint8_t* out) {
  switch (hz) {
    case 1:
    case 2:
    case 4:
    case 5:
    case 8:
    case 10:
    case 20: break;
    default: return 0;
  }
  return setting(kConfigureUpdateRate, hz, 20, attr, out);
}

size_t configure_power_mode(PowerMode mode, Attribute attr, uint8_t* out) {
  return setting(kConfigurePowerMode, static_cast<uint8_t>(mode), 1, attr, out);
}

size_t configure_nmea(const NmeaIntervals& iv, Attribute attr, uint8_t* out) {
  if (static_cast<uint8_t>(attr) > 1) return 0;
  out[0] = kConfigureNmea;
  out[1] = iv.gga;
  out[2] = iv.gsa;
  out[3] = iv.gsv;
  out[4] = iv.gll;
  out[5] = iv.rmc;
  out[6] = iv.vtg;
  out[7] = iv.zda;
  out[8] = static_cast<uint8_t>(attr);
  return 9;
}

}  // namespace swarmsat::drivers::skytraq
