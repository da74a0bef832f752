#include "firmware/drivers/ads122c04/ads122c04.hpp"

namespace swarmsat::drivers {

using namespace ads122c04;

Ads122c04Setup Ads122c04Setup::single_ended(Mux mux, Vref vref, Idac idac, IdacPin idac1,
                                            IdacPin idac2) {
  Ads122c04Setup s;
  s.reg[0] = static_cast<uint8_t>(static_cast<uint8_t>(mux) << kMuxShift | kPgaBypass);  // gain 1
  s.reg[1] = static_cast<uint8_t>(static_cast<uint8_t>(vref) << kVrefShift);  // 20 SPS, normal, single shot
  s.reg[2] = static_cast<uint8_t>(idac);
  s.reg[3] = static_cast<uint8_t>(static_cast<uint8_t>(idac1) << kI1muxShift |
                                  static_cast<uint8_t>(idac2) << kI2muxShift);
  return s;
}

Ads122c04Setup Ads122c04Setup::temperature() {
  Ads122c04Setup s;
  s.reg[1] = kTemperatureSensor;
  return s;
}

uint32_t Ads122c04Setup::conversion_time_us() const {
  const uint32_t dr = (reg[1] >> kDrShift) & 7u;
  const uint32_t turbo = (reg[1] & kModeTurbo) ? 1 : 0;
  const uint32_t clocks = kSingleShotClocks[turbo][dr < 7 ? dr : 6];
  return static_cast<uint32_t>((uint64_t{clocks} * 1000000 + kClockHz - 1) / kClockHz);
}

int32_t ads122c04_code(const uint8_t b[3]) {
  const uint32_t u = uint32_t{b[0]} << 16 | uint32_t{b[1]} << 8 | b[2];
  return (u & 0x800000u) ? static_cast<int32_t>(u) - 0x1000000 : static_cast<int32_t>(u);
}

double ads122c04_volts(int32_t code, double vref_v, uint32_t gain) {
  return static_cast<double>(code) * 2.0 * vref_v / (static_cast<double>(gain) * 16777216.0);
}

double ads122c04_temperature_c(int32_t code) {
  // The top 14 of 24 bits: an arithmetic shift keeps the sign.
  const int32_t t14 = code >= 0 ? code / 1024 : -((-code + 1023) / 1024);
  return t14 * kTemperatureLsbC;
}

Status Ads122c04::xfer(const uint8_t* w, size_t wlen, uint8_t* r, size_t rlen) {
  ++stats_.transfers;
  const Status s = bus_.transfer(address_, w, wlen, r, rlen);
  switch (s) {
    case Status::ok: break;
    case Status::nack:
    case Status::no_device: ++stats_.nacks; break;
    case Status::bus_error:
    case Status::timeout: ++stats_.bus_errors; break;
    default: ++stats_.other_errors; break;
  }
  return s;
}

Status Ads122c04::reset() {
  converting_ = false;
  const uint8_t cmd = kCmdReset;
  const Status s = xfer(&cmd, 1, nullptr, 0);
  if (s == Status::ok) ++stats_.resets;
  return s;
}

Status Ads122c04::power_down() {
  converting_ = false;
  const uint8_t cmd = kCmdPowerDown;
  return xfer(&cmd, 1, nullptr, 0);
}

Status Ads122c04::start(const Ads122c04Setup& setup, uint64_t now_us) {
  converting_ = false;
  // Four WREGs in one frame (§8.5.3.6: no STOP needed between them).
  const uint8_t w[8] = {wreg(0), setup.reg[0], wreg(1), setup.reg[1],
                        wreg(2), static_cast<uint8_t>(setup.reg[2] & ~kDrdy), wreg(3),
                        setup.reg[3]};
  Status s = xfer(w, sizeof(w), nullptr, 0);
  if (s != Status::ok) return s;
  for (uint8_t r = 0; r < kRegCount; ++r) {
    const uint8_t cmd = rreg(r);
    uint8_t v = 0;
    s = xfer(&cmd, 1, &v, 1);
    if (s != Status::ok) return s;
    const uint8_t mask = r == 2 ? static_cast<uint8_t>(~kDrdy) : r == 3 ? uint8_t{0xFC} : uint8_t{0xFF};
    if ((v & mask) != (setup.reg[r] & mask)) {
      ++stats_.verify_failures;
      return Status::io_error;
    }
  }
  const uint8_t cmd = kCmdStartSync;
  s = xfer(&cmd, 1, nullptr, 0);
  if (s != Status::ok) return s;
  setup_ = setup;
  converting_ = true;
  // The internal oscillator is good to 2 %; allow that and 100 µs.
  const uint32_t t = setup.conversion_time_us();
  ready_at_us_ = now_us + t + t / 50 + 100;
  deadline_us_ = now_us + 2ull * t + 1000;
  return Status::ok;
}

uint32_t Ads122c04::retry_us() const {
  const uint32_t t = setup_.conversion_time_us() / 10;
  return t < 1000 ? 1000 : t;
}

Result<int32_t> Ads122c04::collect(uint64_t now_us) {
  if (!converting_) return Status::invalid_argument;
  if (now_us < ready_at_us_) return Status::busy;
  const uint8_t cmd = rreg(2);
  uint8_t r2 = 0;
  Status s = xfer(&cmd, 1, &r2, 1);
  if (s != Status::ok) {
    converting_ = false;
    return s;
  }
  if ((r2 & kDrdy) == 0) {
    if (now_us < deadline_us_) return Status::busy;
    converting_ = false;
    ++stats_.timeouts;
    return Status::timeout;
  }
  const uint8_t rd = kCmdRdata;
  uint8_t data[3] = {};
  s = xfer(&rd, 1, data, 3);
  converting_ = false;
  if (s != Status::ok) return s;
  ++stats_.conversions;
  return ads122c04_code(data);
}

}  // namespace swarmsat::drivers
