#pragma once
/// @file
/// RunMetrics: what one closed-loop run is judged by (the columns of the
/// results table, run_report.h, that `armguard paper` writes:
/// cli/paper_runs.h), computed by RunMonitor at every check of the run.

#include <array>
#include <limits>

namespace armguard::diagrams {

/// How the metrics decide that a joint is on the reference.
struct MetricsSettings {
  /// A joint is off the reference when |q_i - qd_i| exceeds this, rad ...
  double position_tolerance = 5e-3;
  /// ... or |q_i' - qd_i'| exceeds this, rad/s.
  double velocity_tolerance = 5e-2;
};

/// Throws std::invalid_argument unless both tolerances are finite and > 0.
void Validate(const MetricsSettings& settings);

/// Guard computation time per sample, microseconds (from the guard's
/// statistics output, one reading per sample).
struct GuardTiming {
  long samples = 0;  ///< samples with a finite time reading
  /// Median (nearest rank), us; NaN without samples.
  double median_us = std::numeric_limits<double>::quiet_NaN();
  /// 99th percentile (nearest rank), us; NaN without samples.
  double p99_us = std::numeric_limits<double>::quiet_NaN();
  /// Largest, us; NaN without samples.
  double max_us = std::numeric_limits<double>::quiet_NaN();
  /// Sum over the samples, us (0 without samples): the guard's share of a
  /// run's wall time.
  double total_us = 0.0;
};

/// Metrics of one run. Per-joint arrays are indexed by joint (0: q1, 1: q2).
/// Everything except guard_time and mode_samples is evaluated at every
/// check of the run (its per-step publishes: the start, every integrator
/// step end, and between them at most the simulation's check_interval
/// apart, on the integrator's interpolant; see RunMonitor).
struct RunMetrics {
  /// "Not measured / never happened" for times and ratios.
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  /// Initial value of the minimum distances (no step seen yet).
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  long steps = 0;  ///< checks made (including the initial state)
  /// min over steps of q_i - lower_i and upper_i - q_i, rad (negative: the
  /// joint was beyond its mechanical limit). To the lower limit.
  std::array<double, 2> min_distance_lower{kInf, kInf};
  /// min over steps of upper_i - q_i, rad (negative: beyond the limit).
  std::array<double, 2> min_distance_upper{kInf, kInf};
  /// max over steps of |tau_i| / tau_max_i of the commanded torque.
  std::array<double, 2> max_torque_ratio{0.0, 0.0};
  /// Time of the first check at which max_torque_ratio was reached, s
  /// (NaN while every commanded torque is 0).
  std::array<double, 2> max_torque_ratio_time{kNaN, kNaN};
  /// Checks at which some |tau_i| > tau_max_i (commanded).
  long torque_excess_steps = 0;
  /// max over steps of |q_i'| / v_max_i (the plant's speed).
  std::array<double, 2> max_speed_ratio{0.0, 0.0};
  /// max over steps of |q_i - q_r,i|: how far the plant is from the guarded
  /// reference it tracks (the controller's tracking error), rad.
  std::array<double, 2> max_plan_error{0.0, 0.0};
  /// RMS of q_i - qd_i (raw reference) over the time the raw reference of
  /// joint i lies inside [lower_i, upper_i], rad (NaN if it never does).
  std::array<double, 2> rms_tracking_error{kNaN, kNaN};
  /// Time the raw reference of joint i spends inside its range, s.
  std::array<double, 2> time_reference_inside{0.0, 0.0};
  /// First time joint i is off the reference (MetricsSettings): when it
  /// starts to slow. NaN if it never leaves the reference.
  std::array<double, 2> departure_time{kNaN, kNaN};
  /// First time joint i is on the reference after its last time off it (and
  /// stays on until the end). NaN if it never left, or is off at the end.
  std::array<double, 2> back_on_reference_time{kNaN, kNaN};
  /// Last time the raw reference of joint i came back inside its range
  /// (NaN if it never left it).
  std::array<double, 2> reference_return_time{kNaN, kNaN};
  /// First time at or after reference_return_time at which joint i moves
  /// (|q_i'| above the velocity tolerance): when it starts back towards the
  /// reference (the paper: "joint 1 starts to accelerate earlier than
  /// joint 2"). NaN if the reference never left or the joint never moved.
  std::array<double, 2> return_start_time{kNaN, kNaN};
  /// Total variation of the plant's velocities, sum over steps of
  /// |q_i'(t_k) - q_i'(t_k-1)|, rad/s.
  std::array<double, 2> velocity_total_variation{0.0, 0.0};
  /// The same for the desired velocity the controller tracks.
  std::array<double, 2> desired_velocity_total_variation{0.0, 0.0};
  /// Time spent in each mode (TRACK, LIMIT, BRAKE, OFF) between checks, s.
  std::array<double, 4> mode_time{0.0, 0.0, 0.0, 0.0};
  /// Time of the first guard sample that did not TRACK (LIMIT or BRAKE):
  /// where the guard first stopped accepting the reference. NaN if never.
  double first_intervention_time = kNaN;
  /// Guard samples in each mode (TRACK, LIMIT, BRAKE, OFF), read once per
  /// guard sample; all 0 when the guard is off (no samples: mode_time
  /// has the OFF time).
  std::array<long, 4> mode_samples{0, 0, 0, 0};
  /// True when a monitored input (state, reference, desired, torque) was
  /// ever NaN or infinite at a check (such checks are not judged).
  bool non_finite = false;
  /// The first check with a non-finite input, s; NaN if none.
  double first_non_finite_time = kNaN;
  /// Guard computation time per sample (samples 0 when the guard is off).
  GuardTiming guard_time;
  /// Guard samples that reported a fault (GuardFault bits); -1 when not
  /// measured (guard off).
  long guard_fault_samples = -1;
  /// Guard samples whose BRAKE period was not verified to keep the
  /// controller-brake condition (safety::GuardStatistics::brake_unverified;
  /// 0 without a condition); -1 when not measured (guard off).
  long guard_brake_unverified_samples = -1;
  /// The most candidate evaluations (boxes) one sample needed; -1 when not
  /// measured (guard off).
  long max_boxes_evaluated = -1;
};

}  // namespace armguard::diagrams
