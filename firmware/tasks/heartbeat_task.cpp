#include "firmware/tasks/heartbeat_task.hpp"

namespace swarmsat::tasks {

void HeartbeatTask::run(const core::RunContext& ctx) {
  ++beats_;
  LineWriter<160> w;
  w.str("HB").kv("node", node_).kv("n", beats_).kv("t_s", ctx.now_us / 1000000);
  w.kv("mode", app::to_string(modes_.mode())).kv("boot", boot_count_);
  w.ch(' ').str("vbat=").fixed(tlm_.battery_mv, 3);
  w.kv("ovr", tlm_.total_overruns).kv("worst_us", tlm_.worst_run_us);
  w.kv("cpu_pm", tlm_.cpu_permille).kv("wdt", tlm_.watchdog_kicks);
  console_.line(w);
}

}  // namespace swarmsat::tasks
