#include "armguard/cli/chain_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "armguard/cli/version.h"
#include "armguard/systems/safety/guard_statistics.h"

namespace armguard::cli {
namespace {

using json = nlohmann::ordered_json;

json Number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json PerJoint(int n, const multibody::JointVector<double>& x) {
  json list = json::array();
  for (int i = 0; i < n; ++i) list.push_back(Number(x[i]));
  return list;
}

// The nearest-rank percentile of counts kept as value -> samples.
long Percentile(const std::map<long, long>& counts, double fraction) {
  long total = 0;
  for (const auto& [value, count] : counts) total += count;
  const long rank = std::max(1L, static_cast<long>(std::ceil(fraction * total)));
  long seen = 0;
  for (const auto& [value, count] : counts) {
    seen += count;
    if (seen >= rank) return value;
  }
  return 0;
}

}  // namespace

ChainRunAccumulator::ChainRunAccumulator(const ChainScenario& scenario) : scenario_(scenario) {
  min_limit_distance_.fill(INFINITY);
}

void ChainRunAccumulator::Add(const diagrams::ChainSample& s) {
  for (int i = 0; i < scenario_.chain.size(); ++i) {
    const multibody::ChainJointLimits& l = scenario_.chain.limits[i];
    min_limit_distance_[i] = std::min(
        min_limit_distance_[i], std::min(s.q[i] - l.position_lower, l.position_upper - s.q[i]));
    squared_error_ += (s.q[i] - s.plan_q[i]) * (s.q[i] - s.plan_q[i]);
  }
  ++samples_;
  if (scenario_.guarded) {
    track_ += s.mode == static_cast<int>(safety::GuardMode::kTrack);
    limit_ += s.mode == static_cast<int>(safety::GuardMode::kLimit);
    brake_ += s.mode == static_cast<int>(safety::GuardMode::kBrake);
    ++enclosures_[s.torque_enclosures];
    budget_cut_samples_ += s.budget_cut;
  }
}

ChainRunSummary ChainRunAccumulator::Finish(diagrams::ChainSimulationResult result,
                                            double wall_s) const {
  const int n = scenario_.chain.size();
  ChainRunSummary summary;
  summary.result = std::move(result);
  summary.wall_s = wall_s;
  summary.min_limit_distance = min_limit_distance_;
  summary.track = track_;
  summary.limit = limit_;
  summary.brake = brake_;
  summary.budget_cut_samples = budget_cut_samples_;
  const diagrams::ChainSimulationResult& r = summary.result;
  for (int i = 0; i < n; ++i) {
    summary.max_torque_ratio[i] = r.peak_torque[i] / scenario_.chain.limits[i].torque;
  }
  summary.rms_tracking_error = samples_ > 0 ? std::sqrt(squared_error_ / (samples_ * n)) : 0.0;
  summary.enclosures_median = Percentile(enclosures_, 0.5);
  summary.enclosures_p99 = Percentile(enclosures_, 0.99);
  summary.enclosures_max = enclosures_.empty() ? 0 : enclosures_.rbegin()->first;
  summary.status = !r.collisions.empty()       ? RunStatus::kCollision
                   : r.peak_torque_ratio > 1.0 ? RunStatus::kTorqueExceeded
                   : r.interrupted             ? RunStatus::kInterrupted
                                               : RunStatus::kSafe;
  return summary;
}

ChainRunSummary RunChainScenario(const ChainScenario& scenario,
                                 const std::function<void(const diagrams::ChainSample&)>& on_sample,
                                 const std::function<bool()>& stop_requested) {
  ChainRunAccumulator accumulator(scenario);
  diagrams::ChainSimulationOptions options = ChainSimulationOptionsOf(scenario);
  options.keep_samples = false;
  options.stop_requested = stop_requested;
  options.on_sample = [&](const diagrams::ChainSample& s) {
    accumulator.Add(s);
    if (on_sample) on_sample(s);
  };
  const auto start = std::chrono::steady_clock::now();
  diagrams::ChainSimulationResult result = diagrams::RunChainSimulation(options);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return accumulator.Finish(std::move(result), wall_s);
}

json ChainSummaryJson(const ChainScenario& scenario, const ChainRunSummary& s) {
  const int n = scenario.chain.size();
  const diagrams::ChainSimulationResult& r = s.result;
  json summary;
  summary["armguard_version"] = ArmguardVersion();
  summary["chain"] = scenario.chain.name;
  summary["joints"] = n;
  summary["status"] = ToString(s.status);
  summary["collisions"] = json::array();
  for (const multibody::CollisionEvent& c : r.collisions) {
    summary["collisions"].push_back(
        {{"joint", c.joint + 1},
         {"limit", c.limit == multibody::JointLimitSide::kLower ? "lower" : "upper"},
         {"time", c.time},
         {"speed", c.speed}});
  }
  summary["min_limit_distance"] = PerJoint(n, s.min_limit_distance);
  summary["max_torque_ratio"] = PerJoint(n, s.max_torque_ratio);
  summary["rms_tracking_error"] = Number(s.rms_tracking_error);
  summary["guard"] = {{"enabled", scenario.guarded},
                      {"samples", s.track + s.limit + s.brake},
                      {"track", s.track},
                      {"limit", s.limit},
                      {"brake", s.brake},
                      {"enclosures_median", s.enclosures_median},
                      {"enclosures_p99", s.enclosures_p99},
                      {"enclosures_max", s.enclosures_max},
                      {"budget_cut_samples", s.budget_cut_samples}};
  summary["simulation"] = {{"samples", r.samples},
                           {"simulated_s", r.simulated},
                           {"duration_s", scenario.duration},
                           {"wall_s", s.wall_s},
                           {"realtime_factor", Number(r.simulated / s.wall_s)}};
  return summary;
}

}  // namespace armguard::cli
