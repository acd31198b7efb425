#pragma once
/// @file
/// RunMonitor: a sink that evaluates RunMetrics along a closed-loop run.
///
///   state (4: q v) ------------->+-------------+
///   reference (6: qd qd' qd'') ->|             |
///   desired (6: q_r q_r' q_r'')->| run monitor |   record: RunMonitorRecord
///   torque (2, commanded) ------>|             |
///   mode (1) ------------------->|             |
///   statistics (n) ------------->+-------------+
///
/// A per-step publish event (after every integrator step, between steps at
/// the simulator's check interval, and at initialization) updates
/// distances, torque ratios, tracking error, departures and total
/// variations. With a guard period T > 0 a periodic publish at t = T/2 + k T
/// reads the guard's statistics (the sample taken at k T) for the timing
/// and the mode counts.
///
/// What "every step" sees: the inputs at step ends and at the checks between
/// them (the integrator's interpolant, as accurate as a step's end).

#include <array>
#include <vector>

#include "armguard/diagrams/run_metrics.h"
#include "armguard/multibody/arm_parameters.h"
#include "armguard/systems/framework/leaf_system.h"

namespace armguard::diagrams {

/// Running values of the monitor (its record).
struct RunMonitorRecord {
  RunMetrics metrics;                     ///< the metrics so far (RMS and timing not yet final)
  bool started = false;                   ///< a finite step has been checked
  double last_time = 0.0;                 ///< time of the last finite step checked, s
  std::array<double, 2> last_velocity{};  ///< q' there, rad/s
  std::array<double, 2> last_desired_velocity{};  ///< q_r' there, rad/s
  std::array<double, 2> last_error_squared{};     ///< (q_i - qd_i)^2 there, rad^2
  std::array<bool, 2> last_inside{};              ///< qd_i was inside its limits there
  /// Trapezoidal integral of (q_i - qd_i)^2 over the time the raw reference
  /// is inside, rad^2 s (its square root over the time is the RMS).
  std::array<double, 2> error_squared_integral{};
  /// Last check at which joint i was off the reference, s; NaN if never.
  std::array<double, 2> last_off_time{RunMetrics::kNaN, RunMetrics::kNaN};
  std::vector<double> guard_microseconds;  ///< one entry per guard sample
};

/// Where the monitor finds the guard's numbers.
struct RunMonitorSettings {
  /// Limits the distances and the torque and speed ratios refer to.
  multibody::ArmLimits limits;
  /// When a joint counts as on the reference.
  MetricsSettings metrics;
  /// The guard's period T (s); 0 reads no statistics.
  double guard_period = 0.0;
  /// Index of the computation time (microseconds) in the statistics vector;
  /// -1 for none.
  int statistics_time_index = -1;
  /// Index of the boxes-evaluated count in the statistics input; -1 when
  /// the statistics have none.
  int statistics_boxes_index = -1;
  /// Index of the fault bits in the statistics input; -1 for none.
  int statistics_fault_index = -1;
  /// Index of the guard's brake_unverified flag (a BRAKE period not
  /// verified to keep the controller-brake condition); -1 for none.
  int statistics_brake_unverified_index = -1;
  /// Samples to reserve room for.
  int reserve_samples = 0;
};

/// The monitor of the file comment; its running values are a Context record.
class RunMonitor final : public systems::LeafSystem {
 public:
  /// Validates the settings (std::invalid_argument naming the field).
  RunMonitor(const RunMonitorSettings& settings, int statistics_size);

  /// The metrics so far (finalized: RMS, timing percentiles).
  RunMetrics GetMetrics(const systems::Context& context) const;
  /// The validated settings it was built with.
  const RunMonitorSettings& settings() const { return settings_; }

 private:
  void CheckStep(const systems::Context& context) const;
  void ReadStatistics(const systems::Context& context) const;

  RunMonitorSettings settings_;
  int record_ = -1;
};

}  // namespace armguard::diagrams
