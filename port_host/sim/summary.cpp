#include "port_host/sim/summary.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace swarmsat::sim {

double RunningStats::rms() const { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0; }

std::string format_summary(const SimSummary& s) {
  std::ostringstream o;
  char buf[256];
  const double speed = s.wall_s > 0 ? s.simulated_s / s.wall_s : 0;
  std::snprintf(buf, sizeof(buf),
                "scenario %s (seed %llu): %zu nodes, %.0f s simulated in %.2f s wall (%.0fx real "
                "time)\n",
                s.scenario.c_str(), static_cast<unsigned long long>(s.seed), s.nodes.size(),
                s.simulated_s, s.wall_s, speed);
  o << buf;
  std::snprintf(buf, sizeof(buf), "%-12s %-5s %5s %10s %7s %5s %-10s %4s %4s %5s  %s\n", "node",
                "kind", "boots", "heartbeats", "uhf_tx", "modes", "last_mode", "wdt", "exit",
                "clean", "tasks: runs/overruns/worst_us");
  o << buf;
  for (const NodeSummary& n : s.nodes) {
    std::string tasks;
    for (const auto& [name, t] : n.tasks) {
      if (!tasks.empty()) tasks += ", ";
      tasks += name + " " + std::to_string(t.runs) + "/" + std::to_string(t.overruns) + "/" +
               std::to_string(t.worst_us);
    }
    // The task list apart: it outgrows any fixed buffer as tasks are added.
    std::snprintf(buf, sizeof(buf), "%-12s %-5s %5u %10u %7u %5u %-10s %4u %4d %5s  ",
                  n.name.c_str(), n.kind.c_str(), n.boots, n.heartbeats, n.radio_tx, n.mode_changes,
                  n.last_mode.c_str(), n.watchdog_resets + n.runaways, n.exit_code,
                  n.clean_shutdown ? "yes" : "NO");
    o << buf << tasks << "\n";
  }
  if (s.rf.transmissions) {
    std::snprintf(buf, sizeof(buf),
                  "rf: %llu transmissions, %llu receptions (%llu with CRC errors), %llu lost to "
                  "collisions, %llu to half duplex\n",
                  static_cast<unsigned long long>(s.rf.transmissions),
                  static_cast<unsigned long long>(s.rf.receptions_ok + s.rf.receptions_crc_error),
                  static_cast<unsigned long long>(s.rf.receptions_crc_error),
                  static_cast<unsigned long long>(s.rf.lost_collision),
                  static_cast<unsigned long long>(s.rf.lost_half_duplex));
    o << buf;
    if (s.rf.lost_injected) o << "rf: " << s.rf.lost_injected << " receptions dropped by injected loss\n";
  }
  for (const NodeSummary& n : s.nodes)
    if (n.radio_rx || n.radio_missed || n.radio_not_listening) {
      std::snprintf(buf, sizeof(buf), "%-12s uhf_rx %u (crc errors %u), in reach while not listening %u\n",
                    n.name.c_str(), n.radio_rx, n.radio_rx_crc_errors, n.radio_not_listening + n.radio_missed);
      o << buf;
    }
  for (const NodeSummary& n : s.nodes)
    if (n.has_sband) {
      std::snprintf(buf, sizeof(buf),
                    "%-12s sband_tx %u, sband_rx %u (crc errors %u), in reach while not listening %u, "
                    "ranging %u requests, %u answered\n",
                    n.name.c_str(), n.sband_tx, n.sband_rx, n.sband_rx_crc_errors,
                    n.sband_not_listening + n.sband_missed, n.ranging_requests, n.ranging_answered);
      o << buf;
    }
  for (const NodeSummary& n : s.nodes)
    if (n.has_power) {
      std::snprintf(buf, sizeof(buf),
                    "%-12s battery %.2f V at the end (min %.2f V), charge %.0f%%, low-power entries %u, "
                    "brown-outs %u\n",
                    n.name.c_str(), n.battery_v_end, n.battery_v_min, 100.0 * n.soc_end, n.low_power_entries,
                    n.brown_outs);
      o << buf;
    }
  for (const NodeSummary& n : s.nodes)
    if (n.nav_reports) {
      std::snprintf(buf, sizeof(buf),
                    "%-12s nav %llu estimates: position error %.1f m RMS (max %.1f), velocity %.1f cm/s RMS; "
                    "after %.0f min warm-up %.1f m, %.1f cm/s RMS",
                    n.name.c_str(), static_cast<unsigned long long>(n.nav_reports), n.nav_pos_err_m.rms(),
                    n.nav_pos_err_m.max, 100.0 * n.nav_vel_err_mps.rms(), n.nav_warmup_s / 60.0,
                    n.nav_conv_pos_err_m.rms(), 100.0 * n.nav_conv_vel_err_mps.rms());
      o << buf;
      if (n.gps_pos_err_m.n) {
        std::snprintf(buf, sizeof(buf), "; raw fixes %.1f m, %.1f cm/s RMS", n.gps_pos_err_m.rms(),
                      100.0 * n.gps_vel_err_mps.rms());
        o << buf;
      }
      if (n.nav_compared) {
        std::snprintf(buf, sizeof(buf), "; beats its fix %.1f%%",
                      100.0 * static_cast<double>(n.nav_beats_fix) / static_cast<double>(n.nav_compared));
        o << buf;
      }
      o << "\n";
    }
  for (const NodeSummary& n : s.nodes)
    if (n.has_rtn) {
      std::snprintf(buf, sizeof(buf),
                    "%-12s relative nav in its target's RTN frame from t = %.0f s (%llu estimates): R %.1f, "
                    "T %.1f, N %.1f m RMS, 3-D %.1f m RMS (max %.1f); below 10 m for good %.0f s after the start\n",
                    n.name.c_str(), n.nav_rtn_conv_from_s, static_cast<unsigned long long>(n.nav_rtn_3d_m.n),
                    n.nav_rtn_r_m.rms(), n.nav_rtn_t_m.rms(), n.nav_rtn_n_m.rms(), n.nav_rtn_3d_m.rms(),
                    n.nav_rtn_3d_m.max, n.nav_rtn_below_10m_after_s);
      o << buf;
    }
  for (const NodeSummary& n : s.nodes)
    if (n.ranges) {
      std::snprintf(buf, sizeof(buf),
                    "%-12s ranging %llu exchanges against the truth: uncalibrated %.1f m RMS, calibrated %.1f m RMS "
                    "(%.1f m after an hour)\n",
                    n.name.c_str(), static_cast<unsigned long long>(n.ranges), n.range_raw_err_m.rms(),
                    n.range_cal_err_m.rms(), n.range_cal_conv_err_m.rms());
      o << buf;
    }
  for (const NodeSummary& n : s.nodes) {
    if (n.bulk_sessions) {
      std::snprintf(buf, sizeof(buf),
                    "%-12s bulk link test: %llu sessions, %llu complete, goodput %.1f kb/s mean (%.1f within 10 km, "
                    "%llu sessions), %.0f%% of the raw LoRa rate\n",
                    n.name.c_str(), static_cast<unsigned long long>(n.bulk_sessions),
                    static_cast<unsigned long long>(n.bulk_complete), n.bulk_goodput_bps.mean() / 1000.0,
                    n.bulk_goodput_10km_bps.mean() / 1000.0, static_cast<unsigned long long>(n.bulk_goodput_10km_bps.n),
                    100.0 * n.bulk_raw_fraction.mean());
      o << buf;
    }
    if (n.team_predictions || n.state_broadcasts) {
      const double k = n.team_contact ? 100.0 / static_cast<double>(n.team_contact) : 0.0;
      std::snprintf(buf, sizeof(buf),
                    "%-12s team knowledge: %llu state broadcasts, one every %.0f s; its predictions of teammates in "
                    "contact %.1f m RMS, %.1f%% within the tolerance, %.1f%% within twice it (%llu of %llu in contact)\n",
                    n.name.c_str(), static_cast<unsigned long long>(n.state_broadcasts), n.state_broadcast_interval_s,
                    n.team_contact_err_m.rms(), k * static_cast<double>(n.team_contact_within_tol),
                    k * static_cast<double>(n.team_contact_within_2tol), static_cast<unsigned long long>(n.team_contact),
                    static_cast<unsigned long long>(n.team_predictions));
      o << buf;
    }
  }
  for (const StationSummary& st : s.stations) {
    std::string from;
    for (const auto& [name, count] : st.heard_from)
      if (count) from += " " + name + "=" + std::to_string(count);
    std::snprintf(buf, sizeof(buf), "station %-10s heard %llu (crc errors %llu), sent %llu, tool %s;",
                  st.name.c_str(), static_cast<unsigned long long>(st.heard),
                  static_cast<unsigned long long>(st.crc_errors), static_cast<unsigned long long>(st.sent),
                  st.tool_connected ? "connected" : "none");
    o << buf << from << "\n";
  }
  o << "overruns: " << s.total_overruns() << "\n";
  o << "result: " << (s.ok() ? "OK" : "FAILED") << "\n";
  return o.str();
}

std::string summary_json(const SimSummary& s) {
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["seed"] = s.seed;
  j["simulated_s"] = s.simulated_s;
  j["wall_s"] = s.wall_s;
  j["speed_x"] = s.wall_s > 0 ? s.simulated_s / s.wall_s : 0;
  j["overruns"] = s.total_overruns();
  j["ok"] = s.ok();
  for (const NodeSummary& n : s.nodes) {
    nlohmann::ordered_json jn;
    jn["name"] = n.name;
    jn["kind"] = n.kind;
    jn["boots"] = n.boots;
    jn["heartbeats"] = n.heartbeats;
    jn["mode_changes"] = n.mode_changes;
    jn["last_mode"] = n.last_mode;
    jn["console_lines"] = n.console_lines;
    jn["watchdog_resets"] = n.watchdog_resets;
    jn["runaways"] = n.runaways;
    jn["restarts"] = n.restarts;
    jn["radio_tx"] = n.radio_tx;
    jn["radio_rx"] = n.radio_rx;
    jn["radio_rx_crc_errors"] = n.radio_rx_crc_errors;
    jn["radio_missed"] = n.radio_missed;
    jn["radio_not_listening"] = n.radio_not_listening;
    jn["i2c_stuck"] = n.i2c_stuck;
    jn["i2c_recovery_attempts"] = n.i2c_recovery_attempts;
    jn["i2c_recoveries"] = n.i2c_recoveries;
    if (n.has_sband) {
      jn["sband_tx"] = n.sband_tx;
      jn["sband_rx"] = n.sband_rx;
      jn["sband_rx_crc_errors"] = n.sband_rx_crc_errors;
      jn["sband_missed"] = n.sband_missed;
      jn["sband_not_listening"] = n.sband_not_listening;
      jn["ranging_requests"] = n.ranging_requests;
      jn["ranging_answered"] = n.ranging_answered;
    }
    if (n.has_gps) {
      jn["gps_epochs"] = n.gps_epochs;
      jn["gps_fixes"] = n.gps_fixes;
      jn["gps_commands"] = n.gps_commands;
    }
    if (n.gps_pos_err_m.n) {
      jn["gps_fix_err_rms_m"] = n.gps_pos_err_m.rms();
      jn["gps_fix_vel_err_rms_mps"] = n.gps_vel_err_mps.rms();
    }
    if (n.nav_reports) {
      jn["nav_reports"] = n.nav_reports;
      jn["nav_err_mean_m"] = n.nav_pos_err_m.mean();
      jn["nav_err_rms_m"] = n.nav_pos_err_m.rms();
      jn["nav_err_max_m"] = n.nav_pos_err_m.max;
      jn["nav_vel_err_mean_mps"] = n.nav_vel_err_mps.mean();
      jn["nav_vel_err_rms_mps"] = n.nav_vel_err_mps.rms();
      jn["nav_vel_err_max_mps"] = n.nav_vel_err_mps.max;
      jn["nav_warmup_s"] = n.nav_warmup_s;
      jn["nav_conv_reports"] = n.nav_conv_pos_err_m.n;
      jn["nav_conv_err_mean_m"] = n.nav_conv_pos_err_m.mean();
      jn["nav_conv_err_rms_m"] = n.nav_conv_pos_err_m.rms();
      jn["nav_conv_err_max_m"] = n.nav_conv_pos_err_m.max;
      jn["nav_conv_vel_err_rms_mps"] = n.nav_conv_vel_err_mps.rms();
      jn["nav_conv_vel_err_max_mps"] = n.nav_conv_vel_err_mps.max;
      if (n.nav_compared)
        jn["nav_beats_fix_pct"] = 100.0 * static_cast<double>(n.nav_beats_fix) / static_cast<double>(n.nav_compared);
    }
    if (n.has_rtn) {
      jn["nav_rtn_reports"] = n.nav_rtn_3d_m.n;
      jn["nav_rtn_conv_from_s"] = n.nav_rtn_conv_from_s;
      jn["nav_rtn_r_rms_m"] = n.nav_rtn_r_m.rms();
      jn["nav_rtn_t_rms_m"] = n.nav_rtn_t_m.rms();
      jn["nav_rtn_n_rms_m"] = n.nav_rtn_n_m.rms();
      jn["nav_rtn_rms_m"] = n.nav_rtn_3d_m.rms();
      jn["nav_rtn_max_m"] = n.nav_rtn_3d_m.max;
      jn["nav_rtn_below_10m_after_s"] = n.nav_rtn_below_10m_after_s;
    }
    if (n.ranges) {
      jn["ranges"] = n.ranges;
      jn["range_err_rms_m"] = n.range_raw_err_m.rms();
      jn["range_cal_err_rms_m"] = n.range_cal_err_m.rms();
      jn["range_cal_conv_err_rms_m"] = n.range_cal_conv_err_m.rms();
      jn["range_cal_conv_err_max_m"] = n.range_cal_conv_err_m.max;
    }
    if (n.ranges || n.range_failures) {
      jn["range_failures"] = n.range_failures;
      jn["range_success_pct"] = 100.0 * static_cast<double>(n.ranges) / static_cast<double>(n.ranges + n.range_failures);
    }
    if (n.bulk_sessions) {
      jn["bulk_sessions"] = n.bulk_sessions;
      jn["bulk_complete"] = n.bulk_complete;
      jn["bulk_goodput_mean_bps"] = n.bulk_goodput_bps.mean();
      jn["bulk_goodput_min_bps"] = n.bulk_goodput_bps.n ? n.bulk_goodput_bps.min : 0.0;
      jn["bulk_goodput_10km_sessions"] = n.bulk_goodput_10km_bps.n;
      jn["bulk_goodput_10km_min_bps"] = n.bulk_goodput_10km_bps.n ? n.bulk_goodput_10km_bps.min : 0.0;
      jn["bulk_raw_fraction_mean"] = n.bulk_raw_fraction.mean();
    }
    if (n.bulk_received) {
      jn["bulk_received"] = n.bulk_received;
      jn["bulk_data_errors"] = n.bulk_data_errors;
    }
    if (n.team_predictions) {
      jn["team_predictions"] = n.team_predictions;
      jn["team_pred_err_rms_m"] = n.team_pred_err_m.rms();
      jn["team_pred_err_max_m"] = n.team_pred_err_m.max;
      jn["team_within_tol_pct"] = 100.0 * static_cast<double>(n.team_within_tol) / static_cast<double>(n.team_predictions);
      jn["team_within_2tol_pct"] =
          100.0 * static_cast<double>(n.team_within_2tol) / static_cast<double>(n.team_predictions);
      jn["team_contact_predictions"] = n.team_contact;
      if (n.team_contact) {
        const double k = 100.0 / static_cast<double>(n.team_contact);
        jn["team_contact_err_rms_m"] = n.team_contact_err_m.rms();
        jn["team_contact_within_tol_pct"] = k * static_cast<double>(n.team_contact_within_tol);
        jn["team_contact_within_2tol_pct"] = k * static_cast<double>(n.team_contact_within_2tol);
      }
    }
    if (n.state_broadcasts) {
      jn["state_broadcasts"] = n.state_broadcasts;
      jn["state_broadcast_interval_s"] = n.state_broadcast_interval_s;
    }
    if (n.has_power) {
      jn["battery_v_end"] = n.battery_v_end;
      jn["battery_v_min"] = n.battery_v_min;
      jn["soc_end"] = n.soc_end;
      jn["low_power_entries"] = n.low_power_entries;
      jn["brown_outs"] = n.brown_outs;
    }
    jn["exit_code"] = n.exit_code;
    jn["clean_shutdown"] = n.clean_shutdown;
    jn["requests"] = n.requests;
    jn["waits"] = n.waits;
    jn["wire_errors"] = n.wire_errors;
    for (const auto& [name, t] : n.tasks)
      jn["tasks"][name] = {{"runs", t.runs}, {"overruns", t.overruns}, {"worst_us", t.worst_us}};
    j["nodes"].push_back(jn);
  }
  for (const StationSummary& st : s.stations) {
    nlohmann::ordered_json js;
    js["name"] = st.name;
    js["heard"] = st.heard;
    js["crc_errors"] = st.crc_errors;
    js["sent"] = st.sent;
    js["refused"] = st.refused;
    for (const auto& [name, count] : st.heard_from) js["heard_from"][name] = count;
    j["stations"].push_back(js);
  }
  if (s.rf.transmissions)
    j["rf"] = {{"transmissions", s.rf.transmissions},     {"receptions_ok", s.rf.receptions_ok},
               {"receptions_crc_error", s.rf.receptions_crc_error}, {"lost_collision", s.rf.lost_collision},
               {"lost_half_duplex", s.rf.lost_half_duplex}, {"lost_injected", s.rf.lost_injected}};
  return j.dump(2) + "\n";
}

}  // namespace swarmsat::sim
