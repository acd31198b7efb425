#include "armguard/drivers/galil/galil_servo_amplifier.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armguard::drivers {

GalilServoAmplifier::GalilServoAmplifier(std::shared_ptr<SharedGalilController> controller,
                                         const std::array<GalilAxisScaling, 2>& axes,
                                         const std::array<double, 2>& amplifier_bias,
                                         const std::array<double, 2>& power_up_angles, double tick)
    : controller_(std::move(controller)), axes_(axes), bias_(amplifier_bias), tick_(tick) {
  if (!controller_) throw std::invalid_argument("GalilServoAmplifier: controller is null");
  if (!(tick > 0.0 && std::isfinite(tick))) {
    throw std::invalid_argument("GalilServoAmplifier: tick = " + std::to_string(tick) +
                                " s is not accepted: must be finite and > 0");
  }
  const int model_axes = controller_->model.options().axes;
  for (int j = 0; j < 2; ++j) {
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
  }
  if (axis_index_[0] == axis_index_[1]) {
    throw std::invalid_argument("GalilServoAmplifier: both joints are on axis '" +
                                std::string(1, axes_[0].axis) + "'");
  }
  set_name("galil_servo_amplifier");
  DeclareVectorInputPort("state", 4);
  DeclareVectorOutputPort("torque", 2, &GalilServoAmplifier::CalcTorque, systems::kNoInputs);
  // [volts A, volts B, amplifier enabled A, enabled B]
  DeclareDiscreteState(Eigen::VectorXd::Zero(4));
  DeclarePeriodicDiscreteUpdateEvent(tick_, 0.0, &GalilServoAmplifier::Update);
}

void GalilServoAmplifier::Update(const systems::Context& context,
                                 Eigen::Ref<Eigen::VectorXd> next) const {
  const Eigen::VectorXd& state = EvalInput(context, 0);
  std::array<long long, GalilControllerModel::kMaxAxes> raw{};
  for (int j = 0; j < 2; ++j) {
    raw[axis_index_[j]] =
        static_cast<long long>(std::floor(EncoderCounts(axes_[j], state[j])) - power_up_counts_[j]);
  }
  {
    std::lock_guard<std::mutex> lock(controller_->mutex);
    const auto& volts = controller_->model.ServoTick(context.get_time(), raw);
    for (int j = 0; j < 2; ++j) {
      next[j] = volts[axis_index_[j]];
      next[2 + j] = controller_->model.motor_off(axis_index_[j]) ? 0.0 : 1.0;
    }
    const auto before = context.get_discrete_state();
    const bool was_on = before[2] != 0.0 || before[3] != 0.0;
    if (was_on && next[2] == 0.0 && next[3] == 0.0 && controller_->motors_off.size() < 10000) {
      controller_->motors_off.push_back({context.get_time(), {state[2], state[3]}});
    }
    for (int i = 0; i < 4; ++i) controller_->arm_state[i] = state[i];
    controller_->time = context.get_time();
  }
  if (stop_ != nullptr && stop_->load()) throw EmulatorStopped();
  if (housekeeping_ && ++ticks_ % housekeeping_every_ == 0) housekeeping_();
}

void GalilServoAmplifier::CalcTorque(const systems::Context& context,
                                     Eigen::VectorXd* torque) const {
  const auto x = context.get_discrete_state();
  for (int j = 0; j < 2; ++j) {
    // A motor off disables its amplifier: no torque, bias or not.
    (*torque)[j] = x[2 + j] != 0.0 ? TorqueFromVolts(axes_[j], x[j] + bias_[j]) : 0.0;
  }
}

}  // namespace armguard::drivers
