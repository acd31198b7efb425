#include "armguard/diagrams/still_window.h"

#include <algorithm>
#include <cmath>

namespace armguard::diagrams {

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
