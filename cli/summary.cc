#include "armguard/cli/summary.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "armguard/cli/scenario_tables.h"

namespace armguard::cli {
namespace {

using json = nlohmann::ordered_json;

json Pair(const JointPair& p) { return json::array({p[0], p[1]}); }

// JSON has no NaN or infinity: write them as null rather than invalid text.
json Number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json PairOrNull(const JointPair& p) { return json::array({Number(p[0]), Number(p[1])}); }

// A count the run could not measure (< 0) is null.
json Count(long n) { return n >= 0 ? json(n) : json(nullptr); }

}  // namespace

json ScenarioJson(const Scenario& s) {
  json arm;
  if (s.preset != ArmPreset::kNone) arm["preset"] = ToString(s.preset);
  arm["links"] = json::array();
  for (const auto& link : s.arm.links) {
    arm["links"].push_back({{"mass", link.mass},
                            {"length", link.length},
                            {"com", link.com},
                            {"inertia", link.inertia}});
  }
  arm["gravity"] = s.arm.gravity;
  arm["payload"] = s.arm.payload;

  json limits;
  limits["position"] =
      json::array({Pair({s.limits.position_lower[0], s.limits.position_upper[0]}),
                   Pair({s.limits.position_lower[1], s.limits.position_upper[1]})});
  limits["velocity"] = Pair(s.limits.velocity);
  limits["torque"] = Pair(s.limits.torque);

  json reference;
  reference["type"] = ToString(s.reference.type);
  if (s.reference.type == ReferenceType::kKnots) {
    reference["knots"] = json::array();
    for (const Knot& k : s.reference.knots) {
      reference["knots"].push_back(json::array({k.t, k.q[0], k.q[1]}));
    }
  }
  if (s.reference.type == ReferenceType::kCsv) {
    reference["file"] = s.reference.file;
    reference["rows"] = s.reference.knots.size();
    reference["velocities"] = !s.reference.velocities.empty();
  }
  if (s.reference.type == ReferenceType::kSinusoid) {
    reference["offset"] = Pair(s.reference.offset);
    reference["amplitude"] = Pair(s.reference.amplitude);
    reference["frequency"] = Pair(s.reference.frequency);
    reference["phase"] = Pair(s.reference.phase);
  }

  const json guard = FieldsJson(GuardFields(), s.guard);
  const json controller = FieldsJson(ControllerFields(), s.controller);
  const json simulation = FieldsJson(SimulationFields(), s.simulation);
  json initial_state = s.initial_state.on_reference
                           ? json("reference")
                           : json{{"q", Pair(s.initial_state.q)}, {"v", Pair(s.initial_state.v)}};
  return {{"arm", arm},
          {"limits", limits},
          {"reference", reference},
          {"guard", guard},
          {"controller", controller},
          {"simulation", simulation},
          {"initial_state", initial_state}};
}

json SummaryJson(const Scenario& scenario, const RunResult& r) {
  json summary;
  summary["status"] = ToString(r.status);
  if (!r.error.empty()) summary["error"] = r.error;
  summary["collisions"] = json::array();
  for (const CollisionRecord& c : r.collisions) {
    summary["collisions"].push_back(
        {{"joint", c.joint}, {"time", Number(c.time)}, {"speed", Number(c.speed)}});
  }
  summary["min_limit_distance"] = PairOrNull(r.min_limit_distance);
  summary["max_torque_ratio"] = PairOrNull(r.max_torque_ratio);
  summary["rms_tracking_error"] = Number(r.rms_tracking_error);
  summary["max_plan_error"] = PairOrNull(r.max_plan_error);
  const GuardRunStatistics& g = r.guard;
  summary["guard"] = {{"samples", g.samples},
                      {"track", g.track},
                      {"limit", g.limit},
                      {"brake", g.brake},
                      {"faults", Count(g.faults)},
                      {"brake_unverified", Count(g.brake_unverified)},
                      {"time_us",
                       {{"median", Number(g.time_us_median)},
                        {"p99", Number(g.time_us_p99)},
                        {"max", Number(g.time_us_max)}}},
                      {"boxes_max", Count(g.boxes_max)}};
  const SimulationRunStatistics& sim = r.simulation;
  summary["simulation"] = {{"steps", sim.steps},
                           {"derivative_evaluations", sim.derivative_evaluations},
                           {"wall_s", Number(sim.wall_s)},
                           {"realtime_factor", Number(sim.realtime_factor)},
                           {"simulated_s", Number(r.simulated_s)}};
  summary["scenario"] = ScenarioJson(scenario);
  return summary;
}

void WriteJsonFile(const std::string& path, const json& value) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary);
    out << value.dump(2) << "\n";
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + temporary);
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error)
    throw std::runtime_error("cannot rename " + temporary + " to " + path + ": " + error.message());
}

}  // namespace armguard::cli
