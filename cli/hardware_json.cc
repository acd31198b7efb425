#include "armguard/cli/hardware_json.h"

#include "armguard/cli/scenario_tables.h"

namespace armguard::cli {

using json = nlohmann::ordered_json;

json LoopJson(const drivers::GalilLoopStatistics& s) {
  return json{
      {"cycles", s.cycles},
      {"achieved_rate_hz", s.achieved_rate_hz},
      {"latency_us",
       {{"median", s.latency_median_us}, {"p99", s.latency_p99_us}, {"max", s.latency_max_us}}},
      {"deadline_misses", s.deadline_misses},
      {"max_consecutive_misses", s.max_consecutive_misses},
      {"lateness_max_us", s.lateness_max_us},
      {"wall_s", s.wall_seconds},
      {"voltage_clamps", s.voltage_clamps},
      {"heartbeats", s.heartbeats},
      {"failed_cycles", s.failed_cycles},
      {"resynchronizations", s.resynchronizations}};
}

json PlannerJson(const safety::PlannerStatistics& p) {
  return json{{"samples_planned", p.samples_planned},
              {"samples_in_time", p.samples_taken},
              {"late_samples", p.late_samples},
              {"busy_at_submit", p.busy_at_submit},
              {"max_consecutive_late", p.max_consecutive_late},
              {"max_planning_ms", p.max_planning_seconds * 1e3}};
}

json HardwareJson(const HardwareSpec& h, ControllerBrakeKeys brake_keys) {
  json hardware{{"given", h.given}};
  hardware.update(FieldsJson(HardwareFields(), h));
  hardware["axes"] = json::array();
  for (const auto& a : h.axes) hardware["axes"].push_back(FieldsJson(AxisFields(), a));
  hardware["stop"] = FieldsJson(StopFields(), h.stop);
  hardware["start"] = FieldsJson(StartFields(), h.start);
  hardware["controller_brake"] = FieldsJson(ControllerBrakeFields(brake_keys), h.controller_brake);
  return hardware;
}

}  // namespace armguard::cli
