#pragma once
/// @file
/// One run of a chain scenario (chain_scenario.h) and what it says, shared
/// by `armguard simulate` (chain_simulate.h) and the chain campaign
/// (chain_campaign.h): the plant's collision record, per-joint limit
/// distances and torque ratios, the guard's modes and work, gathered
/// sample by sample in bounded memory.

#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "armguard/cli/chain_scenario.h"
#include "armguard/cli/run_scenario.h"

namespace armguard::cli {

/// What a chain run says.
struct ChainRunSummary {
  RunStatus status = RunStatus::kFailed;   ///< collision > torque excess > interrupted > safe
  diagrams::ChainSimulationResult result;  ///< the collisions, peaks, samples (vectors empty)
  /// Per joint, the smallest distance of the plant to either limit at the
  /// samples, rad (negative: beyond; the collision record is the authority).
  multibody::JointVector<double> min_limit_distance{};
  multibody::JointVector<double> max_torque_ratio{};  ///< per joint, largest |tau| asked / tau_max
  double rms_tracking_error = 0.0;  ///< RMS of plant minus plan over the samples, joints pooled
  long track = 0, limit = 0, brake = 0;  ///< guard samples per mode (0 unguarded)
  long enclosures_median = 0, enclosures_p99 = 0, enclosures_max = 0;  ///< per guard sample
  long budget_cut_samples = 0;  ///< samples the work bound cut
  double wall_s = 0.0;          ///< the run's wall time, s
};

/// Gathers a ChainRunSummary sample by sample, in bounded memory: the
/// simulation's samples (RunChainScenario) or a hardware run's
/// (chain_hardware_command.h).
class ChainRunAccumulator {
 public:
  explicit ChainRunAccumulator(const ChainScenario& scenario);
  /// One sample, in time order.
  void Add(const diagrams::ChainSample& sample);
  /// The summary of the samples added, with `result` (collisions, peaks,
  /// samples, simulated time, interrupted) and the run's wall time.
  ChainRunSummary Finish(diagrams::ChainSimulationResult result, double wall_s) const;

 private:
  const ChainScenario& scenario_;
  multibody::JointVector<double> min_limit_distance_{};
  double squared_error_ = 0.0;
  long samples_ = 0;
  long track_ = 0, limit_ = 0, brake_ = 0, budget_cut_samples_ = 0;
  // Per-sample enclosure counts, value -> samples: at most max_enclosures
  // + 1 entries however long the run.
  std::map<long, long> enclosures_;
};

/// Runs `scenario`, calling `on_sample` (may be empty) at every sample and
/// ending early when `stop_requested` (may be empty) says so.
ChainRunSummary RunChainScenario(const ChainScenario& scenario,
                                 const std::function<void(const diagrams::ChainSample&)>& on_sample,
                                 const std::function<bool()>& stop_requested);

/// summary.json of a chain run: status, collisions (joint from 1, limit
/// side, time, speed), min_limit_distance, max_torque_ratio,
/// rms_tracking_error, guard {enabled, samples, track, limit, brake,
/// enclosures_median, enclosures_p99, enclosures_max, budget_cut_samples},
/// simulation {samples, simulated_s, duration_s, wall_s, realtime_factor}.
nlohmann::ordered_json ChainSummaryJson(const ChainScenario& scenario,
                                        const ChainRunSummary& summary);

}  // namespace armguard::cli
