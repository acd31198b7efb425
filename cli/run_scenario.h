#pragma once
/// @file
/// One run of a scenario and what the command reports about it. The
/// mapping of a Scenario onto the diagrams' run options lives in one file
/// (run_options.cc); everything else in the command works on these structs.

#include <functional>
#include <string>
#include <vector>

#include "armguard/cli/scenario.h"

namespace armguard::cli {

/// The verdict of a run (summary.json "status").
enum class RunStatus {
  kSafe,            ///< no collision, commanded torque within the limits
  kCollision,       ///< the plant crossed a joint limit
  kTorqueExceeded,  ///< |tau_i| > tau_max_i was commanded
  kFailed,          ///< the run did not complete (integrator, guard, I/O)
  /// A run ended early on request (SIGINT, SIGTERM): a simulation at the
  /// step the request came in, a hardware run with the arm brought to
  /// rest. Safe as far as it went.
  kInterrupted,
};

/// "safe", "collision", "torque_exceeded", "failed", "interrupted".
const char* ToString(RunStatus status);

/// One crossing of a joint limit by the plant.
struct CollisionRecord {
  int joint = 0;       ///< 1 or 2 (as in q1, q2)
  double time = 0.0;   ///< s
  double speed = 0.0;  ///< |q_i'| at the crossing, rad/s
};

/// The guard's per-sample statistics over the run.
struct GuardRunStatistics {
  long samples = 0;             ///< samples timed (0 with the guard off)
  long track = 0;               ///< samples in TRACK
  long limit = 0;               ///< samples in LIMIT
  long brake = 0;               ///< samples in BRAKE
  long faults = -1;             ///< samples with a fault; -1: not measured
  double time_us_median = 0.0;  ///< median time per sample, us (NaN: none timed)
  double time_us_p99 = 0.0;     ///< 99th percentile, us (NaN: none timed)
  double time_us_max = 0.0;     ///< longest sample, us (NaN: none timed)
  long boxes_max = -1;          ///< most boxes evaluated in a sample; -1: not measured
  /// BRAKE samples not verified to keep the controller-brake condition
  /// (hardware runs with hardware.controller_brake.guard_keeps); -1: not measured
  long brake_unverified = -1;
  double time_us_total = 0.0;  ///< sum over the samples, us (0: none timed)
};

/// The simulator's counters.
struct SimulationRunStatistics {
  long steps = 0;                   ///< integrator steps (or discrete time advances)
  long derivative_evaluations = 0;  ///< from the integrator
  double wall_s = 0.0;              ///< wall time inside the simulator, s
  double realtime_factor = 0.0;     ///< simulated seconds per wall second
};

/// Everything summary.json reports about a run.
struct RunResult {
  RunStatus status = RunStatus::kFailed;  ///< the verdict (Classify())
  std::string error;                      ///< why the run failed (status kFailed)
  /// The run was ended early on request (status kInterrupted unless worse).
  bool interrupted = false;
  std::vector<CollisionRecord> collisions;  ///< the plant's (or arm's) limit crossings
  /// Per joint, the smallest distance of the plant to either limit, rad
  /// (negative: crossed).
  JointPair min_limit_distance{};
  /// Per joint, max |tau_i| / tau_max_i commanded (before saturation).
  JointPair max_torque_ratio{};
  /// RMS over the run of |q - qd| while the raw reference is inside the
  /// allowed region, both joints together (each weighted by its time
  /// inside), rad; 0 if it never is.
  double rms_tracking_error = 0.0;
  /// Per joint, max |q_i - q_r,i|: how far the plant strayed from the
  /// guarded reference it tracks (what the margin must absorb), rad.
  JointPair max_plan_error{};
  GuardRunStatistics guard;            ///< the guard's samples
  SimulationRunStatistics simulation;  ///< the simulator's counters
  double simulated_s = 0.0;            ///< time reached
};

/// The verdict from the metrics: a collision dominates a torque excess,
/// which dominates a failure, which dominates an interruption (what a run
/// did before it failed counts; the error stays in `error`).
RunStatus Classify(const RunResult& result);

/// What a run writes besides its result.
struct RunOutputs {
  /// log.csv, streamed (flushed every 0.1 s of wall time and when the run
  /// ends, systems::RecorderSettings::flush_interval); empty: no log.
  std::string log_csv;
  /// Asked after every integrator step; true ends the run at that step
  /// (a SIGINT during `armguard simulate`): RunResult::interrupted, status
  /// kInterrupted unless worse, log.csv complete up to there. Empty: never.
  std::function<bool()> stop_requested;
};

/// Throws std::invalid_argument (the library's message) when the libraries
/// reject a setting of `scenario` that the scenario rules accept, so that
/// every bad input is found before anything is written.
void ValidateForRun(const Scenario& scenario);

/// Builds the diagram of `scenario`, simulates it and returns the metrics
/// with the status classified. Never throws: a failure during the run is
/// status kFailed with the message in `error`, and whatever was measured
/// until then. Each call builds its own diagram and simulator, so calls may
/// run in parallel threads.
RunResult RunScenario(const Scenario& scenario, const RunOutputs& outputs);

}  // namespace armguard::cli
