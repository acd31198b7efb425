#include "armguard/drivers/galil/galil_servo_amplifier.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace armguard::drivers {

GalilServoAmplifier::GalilServoAmplifier(std::shared_ptr<SharedGalilController> controller,
                                         std::vector<GalilAxisScaling> axes,
                                         std::vector<double> amplifier_bias,
                                         const std::vector<double>& power_up_angles, double tick,
                                         std::vector<double> holding_brake, double brake_slip_speed)
    : controller_(std::move(controller)),
      joints_(static_cast<int>(axes.size())),
      axes_(std::move(axes)),
      axis_index_(axes_.size()),
      bias_(std::move(amplifier_bias)),
      power_up_counts_(axes_.size()),
      holding_brake_(std::move(holding_brake)),
      brake_slip_speed_(brake_slip_speed),
      tick_(tick) {
  if (!controller_) throw std::invalid_argument("GalilServoAmplifier: controller is null");
  if (joints_ < 1 || joints_ > GalilControllerModel::kMaxAxes || bias_.size() != axes_.size() ||
      power_up_angles.size() != axes_.size() || controller_->arm_state.size() != 2 * axes_.size()) {
    throw std::invalid_argument(
        "GalilServoAmplifier: " + std::to_string(axes_.size()) + " axes, " +
        std::to_string(bias_.size()) + " biases, " + std::to_string(power_up_angles.size()) +
        " power-up angles and an arm state of " + std::to_string(controller_->arm_state.size()) +
        " is not accepted: 1 to 8 joints, one of each per joint (the state 2 per joint)");
  }
  if (holding_brake_.empty()) holding_brake_.assign(axes_.size(), 0.0);
  if (holding_brake_.size() != axes_.size() ||
      !std::all_of(holding_brake_.begin(), holding_brake_.end(),
                   [](double b) { return std::isfinite(b) && b >= 0.0; }) ||
      !(std::isfinite(brake_slip_speed_) && brake_slip_speed_ > 0.0)) {
    throw std::invalid_argument(
        "GalilServoAmplifier: holding brakes of " + std::to_string(holding_brake_.size()) +
        " joints slipping at " + std::to_string(brake_slip_speed_) +
        " rad/s are not accepted: none, or a capacity >= 0 N m per joint, and a slip speed > 0");
  }
  const bool braked =
      std::any_of(holding_brake_.begin(), holding_brake_.end(), [](double b) { return b > 0.0; });
  if (!(tick > 0.0 && std::isfinite(tick))) {
    throw std::invalid_argument("GalilServoAmplifier: tick = " + std::to_string(tick) +
                                " s is not accepted: must be finite and > 0");
  }
  const int model_axes = controller_->model.options().axes;
  for (int j = 0; j < joints_; ++j) {
    const std::string field = "axes[" + std::to_string(j) + "]";
    Validate(axes_[j], field.c_str());
    axis_index_[j] = axes_[j].axis - 'A';
    if (axis_index_[j] >= model_axes) {
      throw std::invalid_argument("GalilServoAmplifier: " + field + ".axis = '" +
                                  std::string(1, axes_[j].axis) +
                                  "' is not an axis of the emulated controller (it has " +
                                  std::to_string(model_axes) + ")");
    }
    power_up_counts_[j] = std::floor(EncoderCounts(axes_[j], power_up_angles[j]));
    for (int i = 0; i < j; ++i) {
      if (axis_index_[i] == axis_index_[j]) {
        throw std::invalid_argument("GalilServoAmplifier: joints " + std::to_string(i + 1) +
                                    " and " + std::to_string(j + 1) + " are both on axis '" +
                                    std::string(1, axes_[j].axis) + "'");
      }
    }
  }
  set_name("galil_servo_amplifier");
  DeclareVectorInputPort("state", 2 * joints_);
  if (braked) {
    DeclareVectorOutputPort("torque", joints_, &GalilServoAmplifier::CalcTorque);
  } else {
    DeclareVectorOutputPort("torque", joints_, &GalilServoAmplifier::CalcTorque,
                            systems::kNoInputs);
  }
  // [volts of each joint's axis, amplifier enabled of each]
  DeclareDiscreteState(Eigen::VectorXd::Zero(2 * Eigen::Index{joints_}));
  DeclarePeriodicDiscreteUpdateEvent(tick_, 0.0, &GalilServoAmplifier::Update);
}

void GalilServoAmplifier::Update(const systems::Context& context,
                                 Eigen::Ref<Eigen::VectorXd> next) const {
  const Eigen::VectorXd& state = EvalInput(context, 0);
  std::array<long long, GalilControllerModel::kMaxAxes> raw{};
  const int n = joints_;
  for (int j = 0; j < n; ++j) {
    raw[axis_index_[j]] =
        static_cast<long long>(std::floor(EncoderCounts(axes_[j], state[j])) - power_up_counts_[j]);
  }
  {
    std::lock_guard<std::mutex> lock(controller_->mutex);
    const auto& volts = controller_->model.ServoTick(context.get_time(), raw);
    for (int j = 0; j < n; ++j) {
      next[j] = volts[axis_index_[j]];
      next[n + j] = controller_->model.motor_off(axis_index_[j]) ? 0.0 : 1.0;
    }
    const auto before = context.get_discrete_state();
    const bool was_on = before.tail(n).any();
    const bool now_off = !next.tail(n).any();
    if (was_on && now_off && controller_->motors_off.size() < 10000) {
      controller_->motors_off.push_back(
          {context.get_time(),
           std::vector<double>(state.data() + n, state.data() + 2 * std::ptrdiff_t{n})});
    }
    for (int i = 0; i < 2 * n; ++i) controller_->arm_state[i] = state[i];
    controller_->time = context.get_time();
  }
  if (stop_ != nullptr && stop_->load()) throw EmulatorStopped();
  if (housekeeping_ && ++ticks_ % housekeeping_every_ == 0) housekeeping_();
}

void GalilServoAmplifier::CalcTorque(const systems::Context& context,
                                     Eigen::VectorXd* torque) const {
  const auto x = context.get_discrete_state();
  for (int j = 0; j < joints_; ++j) {
    if (x[joints_ + j] != 0.0) {
      (*torque)[j] = TorqueFromVolts(axes_[j], x[j] + bias_[j]);
    } else if (holding_brake_[j] > 0.0) {
      // A motor off disables its amplifier and engages its brake.
      const double speed = EvalInput(context, 0)[joints_ + j];
      (*torque)[j] = -holding_brake_[j] * std::clamp(speed / brake_slip_speed_, -1.0, 1.0);
    } else {
      (*torque)[j] = 0.0;  // no torque, bias or not
    }
  }
}

}  // namespace armguard::drivers
