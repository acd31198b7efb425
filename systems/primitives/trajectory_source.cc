#include "armguard/systems/primitives/trajectory_source.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace armguard::systems {

TrajectorySource::TrajectorySource(std::shared_ptr<const Trajectory> trajectory,
                                   double preview_horizon)
    : trajectory_(std::move(trajectory)), preview_horizon_(preview_horizon) {
  if (!trajectory_) throw std::invalid_argument("TrajectorySource: null trajectory");
  if (!(std::isfinite(preview_horizon) && preview_horizon >= 0.0)) {
    std::ostringstream message;
    message << "TrajectorySource: preview_horizon " << preview_horizon
            << " must be finite and >= 0";
    throw std::invalid_argument(message.str());
  }
  const int n = trajectory_->size();
  for (int order = 0; order < 3; ++order) {
    static const char* const kNames[] = {"value", "first_derivative", "second_derivative"};
    DeclareVectorOutputPort(
        kNames[order], n,
        [this, order](const Context& context, Eigen::VectorXd* y) {
          trajectory_->Eval(context.get_time(), order, *y);
        },
        kNoInputs);
  }
  DeclareVectorOutputPort(
      "stacked", 3 * n,
      [this](const Context& context, Eigen::VectorXd* y) { CalcStacked(context.get_time(), y); },
      kNoInputs);
  DeclareVectorOutputPort(
      "preview", 3 * n,
      [this](const Context& context, Eigen::VectorXd* y) {
        CalcStacked(context.get_time() + preview_horizon_, y);
      },
      kNoInputs);
  DeclareVectorOutputPort(
      "far_preview", 3 * n,
      [this](const Context& context, Eigen::VectorXd* y) {
        CalcStacked(context.get_time() + 2.0 * preview_horizon_, y);
      },
      kNoInputs);
}

void TrajectorySource::CalcStacked(double t, Eigen::VectorXd* y) const {
  const int n = trajectory_->size();
  for (int order = 0; order < 3; ++order)
    trajectory_->Eval(t, order, y->segment(static_cast<Eigen::Index>(order) * n, n));
}

}  // namespace armguard::systems
