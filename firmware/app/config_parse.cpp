#include "firmware/app/config_parse.hpp"

#include <cstdint>

namespace swarmsat::app {
namespace {

bool same(const char* a, size_t alen, const char* b) {
  size_t i = 0;
  for (; i < alen; ++i)
    if (b[i] != a[i]) return false;
  return b[i] == 0;
}

}  // namespace

bool parse_u32(const char* s, size_t len, uint32_t& out) {
  if (len == 0 || len > 10) return false;
  uint64_t v = 0;
  for (size_t i = 0; i < len; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    v = v * 10 + static_cast<uint64_t>(s[i] - '0');
  }
  if (v > 0xFFFFFFFFu) return false;
  out = static_cast<uint32_t>(v);
  return true;
}

namespace {

// Task periods are 32-bit microseconds in the scheduler.
constexpr uint32_t kMaxPeriodS = 4294;
// Low-power thresholds: a battery of up to 20 V; holds of up to a day.
// (Whether exit is above enter is the App's check: the keys come one by one.)
constexpr uint32_t kMaxBatteryMv = 20000;
constexpr uint32_t kMaxHoldS = 86400;

}  // namespace

ConfigParseResult parse_config(const char* text, AppConfig& cfg, char* name_buf, size_t name_cap) {
  ConfigParseResult res;
  const char* p = text;
  while (p && *p) {
    while (*p == ' ') ++p;
    if (!*p) break;
    const char* key = p;
    while (*p && *p != '=' && *p != ' ') ++p;
    const size_t klen = static_cast<size_t>(p - key);
    if (*p != '=') {
      ++res.rejected;
      continue;
    }
    const char* val = ++p;
    while (*p && *p != ' ') ++p;
    const size_t vlen = static_cast<size_t>(p - val);

    uint32_t n = 0;
    bool ok = true;
    if (same(key, klen, "name")) {
      ok = name_buf && vlen > 0 && vlen < name_cap;
      if (ok) {
        for (size_t i = 0; i < vlen; ++i) name_buf[i] = val[i];
        name_buf[vlen] = 0;
        cfg.name = name_buf;
      }
    } else if (same(key, klen, "deploy_wait_s")) {
      ok = parse_u32(val, vlen, n);
      if (ok) cfg.deploy_wait_s = n;
    } else if (same(key, klen, "safe_dwell_s")) {
      ok = parse_u32(val, vlen, n);
      if (ok) cfg.safe_dwell_s = n;
    } else if (same(key, klen, "heartbeat_period_s")) {
      ok = parse_u32(val, vlen, n) && n > 0 && n <= kMaxPeriodS;
      if (ok) cfg.heartbeat_period_s = n;
    } else if (same(key, klen, "health_period_ms")) {
      ok = parse_u32(val, vlen, n) && n > 0 && n <= kMaxPeriodS * 1000;
      if (ok) cfg.health_period_ms = n;
    } else if (same(key, klen, "battery_sample_s")) {
      ok = parse_u32(val, vlen, n) && n > 0;
      if (ok) cfg.battery_sample_s = n;
    } else if (same(key, klen, "watchdog_timeout_ms")) {
      ok = parse_u32(val, vlen, n) && n > 0;
      if (ok) cfg.watchdog_timeout_ms = n;
    } else if (same(key, klen, "satellite_id")) {
      ok = parse_u32(val, vlen, n) && n <= 0xFF;
      if (ok) cfg.satellite_id = static_cast<uint8_t>(n);
    } else if (same(key, klen, "beacon_period_s")) {
      ok = parse_u32(val, vlen, n) && n >= 5 && n <= kMaxPeriodS;
      if (ok) cfg.beacon_period_s = n;
    } else if (same(key, klen, "beacon_offset_s")) {
      ok = parse_u32(val, vlen, n) && n <= kMaxPeriodS;
      if (ok) cfg.beacon_offset_s = n;
    } else if (same(key, klen, "command_window_s")) {
      ok = parse_u32(val, vlen, n) && n <= 60;
      if (ok) cfg.command_window_s = n;
    } else if (same(key, klen, "low_power_enter_mv")) {
      ok = parse_u32(val, vlen, n) && n > 0 && n <= kMaxBatteryMv;
      if (ok) cfg.low_power_enter_mv = n;
    } else if (same(key, klen, "low_power_enter_s")) {
      ok = parse_u32(val, vlen, n) && n <= kMaxHoldS;
      if (ok) cfg.low_power_enter_s = n;
    } else if (same(key, klen, "low_power_exit_mv")) {
      ok = parse_u32(val, vlen, n) && n > 0 && n <= kMaxBatteryMv;
      if (ok) cfg.low_power_exit_mv = n;
    } else if (same(key, klen, "low_power_exit_s")) {
      ok = parse_u32(val, vlen, n) && n <= kMaxHoldS;
      if (ok) cfg.low_power_exit_s = n;
    } else if (same(key, klen, "log_period_s")) {
      ok = parse_u32(val, vlen, n) && n >= 1 && n <= kMaxPeriodS;
      if (ok) cfg.log_period_s = n;
    } else if (same(key, klen, "dosimeter_period_s")) {
      ok = parse_u32(val, vlen, n) && n > 0 && n <= kMaxPeriodS;
      if (ok) cfg.dosimeter_period_s = n;
    } else if (same(key, klen, "sband_leader")) {
      ok = parse_u32(val, vlen, n) && n <= 0xFF;
      if (ok) cfg.sband_leader = static_cast<uint8_t>(n);
    } else if (same(key, klen, "range_sigma_cm")) {
      ok = parse_u32(val, vlen, n) && n >= 1 && n <= 100000;
      if (ok) cfg.range_sigma_cm = n;
    } else if (same(key, klen, "share_tolerance_cm")) {
      ok = parse_u32(val, vlen, n) && n >= 1 && n <= 1000000;
      if (ok) cfg.share_tolerance_cm = n;
    } else if (same(key, klen, "gps_sigma_cm")) {
      ok = parse_u32(val, vlen, n) && n >= 1 && n <= 1000000;
      if (ok) cfg.gps_sigma_cm = n;
    } else if (same(key, klen, "chaser_after_s")) {
      ok = parse_u32(val, vlen, n) && n <= 30 * kMaxHoldS;
      if (ok) cfg.chaser_after_s = n;
    } else if (same(key, klen, "sband_share_fixes")) {
      ok = parse_u32(val, vlen, n) && n <= 1;
      if (ok) cfg.sband_share_fixes = n == 1;
    } else if (same(key, klen, "sband_bulk_peer")) {
      ok = parse_u32(val, vlen, n) && n <= 0xFF;
      if (ok) cfg.sband_bulk_peer = static_cast<uint8_t>(n);
    } else if (same(key, klen, "sband_bulk_bytes")) {
      ok = parse_u32(val, vlen, n) && n >= 1 && n <= 109056;
      if (ok) cfg.sband_bulk_bytes = n;
    } else if (same(key, klen, "sband_bulk_period_s")) {
      ok = parse_u32(val, vlen, n) && n >= 10 && n <= kMaxPeriodS;
      if (ok) cfg.sband_bulk_period_s = n;
    } else if (same(key, klen, "inject_selftest_fault")) {
      ok = parse_u32(val, vlen, n) && n <= 1;
      if (ok) cfg.inject_selftest_fault = n == 1;
    } else {
      ok = false;
    }
    if (ok) {
      ++res.applied;
    } else {
      ++res.rejected;
    }
  }
  return res;
}

}  // namespace swarmsat::app
