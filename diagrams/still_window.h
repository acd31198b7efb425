#pragma once
/// @file
/// StillWindow: when an arm stopped by its controlled stop counts as at
/// rest, so that the motors go off on an arm that is not moving (a real arm
/// with its motors off coasts). The hardware runs of two joints
/// (hardware_diagram.h) and of N joints (chain_hardware.h) watch their
/// measured positions with it once per guard period.
///
/// At rest: the plan at rest, and every joint's measured mean speed over
/// the last `window` s (0.1 s by default) below `stop_speed`. Positions
/// differentiated over one 1 ms cycle resolve only one encoder count per
/// cycle (0.04 rad/s at 160000 counts per turn), so a single cycle's "0"
/// says little; 0.1 s resolves 0.0004 rad/s.

#include <vector>

#include <Eigen/Core>

namespace armguard::diagrams {

/// Throws systems::ConfigurationError (object `object`) unless the
/// controlled stop's settings of a hardware run are usable: time_constant
/// finite and > 0 (s), speed finite and > 0 (rad/s), timeout in [0, 60] (s).
void ValidateStopSettings(const char* object, double time_constant, double speed, double timeout);

/// The rest test of the file comment over a sliding window.
class StillWindow {
 public:
  /// `joints` joints, measured states q1..qN v1..vN; `stop_speed` rad/s.
  StillWindow(int joints, double stop_speed, double window = 0.1);

  /// Starts watching at time `t` from the measured state `x` (the mean
  /// speeds are then |q'| of x, until a window has passed).
  void Start(double t, const Eigen::VectorXd& x);

  /// The measured state `x` at time `t` (after the last call's), and
  /// whether the plan is at rest: true once the arm has stood still for a
  /// whole window. A joint that moved starts a new window.
  bool Update(double t, const Eigen::VectorXd& x, bool plan_at_rest);

  /// Each joint's mean |q'| since the window started (rad/s).
  const std::vector<double>& mean_speed() const { return mean_speed_; }
  /// When the current window started, s.
  double window_start() const { return window_time_; }

 private:
  int joints_;
  double stop_speed_;
  double window_;
  double window_time_ = 0.0;
  Eigen::VectorXd window_state_;
  std::vector<double> mean_speed_;
};

}  // namespace armguard::diagrams
