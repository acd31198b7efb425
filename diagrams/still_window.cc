#include "armguard/diagrams/still_window.h"

#include <algorithm>
#include <cmath>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::diagrams {

void ValidateStopSettings(const char* object, double time_constant, double speed, double timeout) {
  if (!(std::isfinite(time_constant) && time_constant > 0.0)) {
    systems::RejectValue(object, "stop_time_constant", time_constant, "finite and > 0 (s)");
  }
  if (!(std::isfinite(speed) && speed > 0.0)) {
    systems::RejectValue(object, "stop_speed", speed, "finite and > 0 (rad/s)");
  }
  if (!(std::isfinite(timeout) && timeout >= 0.0 && timeout <= 60.0)) {
    systems::RejectValue(object, "stop_timeout", timeout, "in [0, 60] (s)");
  }
}

StillWindow::StillWindow(int joints, double stop_speed, double window)
    : joints_(joints),
      stop_speed_(stop_speed),
      window_(window),
      window_state_(Eigen::VectorXd::Zero(2 * Eigen::Index{joints})),
      mean_speed_(joints, 0.0) {}

void StillWindow::Start(double t, const Eigen::VectorXd& x) {
  window_time_ = t;
  window_state_ = x;
  for (int j = 0; j < joints_; ++j) mean_speed_[j] = std::abs(x[joints_ + j]);
}

bool StillWindow::Update(double t, const Eigen::VectorXd& x, bool plan_at_rest) {
  bool still = plan_at_rest;
  for (int j = 0; j < joints_; ++j) {
    const double travelled = std::abs(x[j] - window_state_[j]);
    still = still && travelled < stop_speed_ * std::max(t - window_time_, window_);
    mean_speed_[j] = t > window_time_ ? travelled / (t - window_time_) : std::abs(x[joints_ + j]);
  }
  if (!still) {
    window_time_ = t;
    window_state_ = x;
    return false;
  }
  // The tolerance: a window of guard periods sums to 0.1 s only to rounding.
  return t - window_time_ >= window_ - 1e-9;
}

}  // namespace armguard::diagrams
