#include "armguard/multibody/arm_plant_base.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace armguard::multibody {

ArmPlantBase::ArmPlantBase(const ArmParameters& parameters, const ArmLimits& limits,
                           const ArmPlantOptions& options, const char* name)
    : options_(options) {
  Validate(parameters);
  Validate(limits);
  Validate(options.stop);
  parameters_ = WithSlenderRodDefaults(parameters);
  limits_ = limits;
  set_name(name);

  DeclareContinuousState(4);
  DeclareVectorInputPort("torque", 2);
  DeclareVectorOutputPort(
      "state", 4,
      [](const systems::Context& c, Eigen::VectorXd* y) { *y = c.get_continuous_state(); },
      systems::kNoInputs);
  DeclareVectorOutputPort(
      "position", 2,
      [](const systems::Context& c, Eigen::VectorXd* y) {
        *y = c.get_continuous_state().head<2>();
      },
      systems::kNoInputs);
  DeclareVectorOutputPort(
      "velocity", 2,
      [](const systems::Context& c, Eigen::VectorXd* y) {
        *y = c.get_continuous_state().tail<2>();
      },
      systems::kNoInputs);
  DeclareVectorOutputPort(
      "end_effector", 2,
      [this](const systems::Context& c, Eigen::VectorXd* y) {
        const auto x = c.get_continuous_state();
        const Vec2<double> p = CalcEndEffector({x[0], x[1]});
        (*y)[0] = p[0];
        (*y)[1] = p[1];
      },
      systems::kNoInputs);
  DeclareVectorOutputPort(
      "applied_torque", 2,
      [this](const systems::Context& c, Eigen::VectorXd* y) {
        const Vec2<double> tau = SaturateTorque(ReadTorque(c));
        (*y)[0] = tau[0];
        (*y)[1] = tau[1];
      },
      systems::DependsOn({0}));

  collisions_record_ = DeclareRecord(std::vector<CollisionEvent>{});
  saturation_record_ = DeclareRecord(SaturationRecord{});
  DeclarePerStepPublishEvent([this](const systems::Context& c) { CheckSaturation(c); });

  for (int joint = 0; joint < 2; ++joint) {
    const std::string q = "q" + std::to_string(joint + 1);
    // Signed distance to the limit, positive inside the range.
    DeclareWitnessFunction(
        q + "_lower_limit", systems::WitnessDirection::kPositiveToNonPositive,
        [this, joint](const systems::Context& c) {
          return c.get_continuous_state()[joint] - limits_.position_lower[joint];
        },
        systems::EventHandler::Publish([this, joint](const systems::Context& c) {
          RecordCollision(c, joint, JointLimitSide::kLower);
        }));
    DeclareWitnessFunction(
        q + "_upper_limit", systems::WitnessDirection::kPositiveToNonPositive,
        [this, joint](const systems::Context& c) {
          return limits_.position_upper[joint] - c.get_continuous_state()[joint];
        },
        systems::EventHandler::Publish([this, joint](const systems::Context& c) {
          RecordCollision(c, joint, JointLimitSide::kUpper);
        }));
  }
}

ArmPlantBase::~ArmPlantBase() = default;

const std::vector<CollisionEvent>& ArmPlantBase::GetCollisions(
    const systems::Context& context) const {
  ValidateContext(context);
  return context.get_record<std::vector<CollisionEvent>>(collisions_record_);
}

const SaturationRecord& ArmPlantBase::GetSaturation(const systems::Context& context) const {
  ValidateContext(context);
  return context.get_record<SaturationRecord>(saturation_record_);
}

void ArmPlantBase::SetState(systems::Context* context, const Vec2<double>& q,
                            const Vec2<double>& v) const {
  ValidateContext(*context);
  auto x = context->get_mutable_continuous_state();
  x << q[0], q[1], v[0], v[1];
}

Vec2<double> ArmPlantBase::SaturateTorque(const Vec2<double>& tau) const {
  // std::clamp passes NaN through, which the integrator then reports.
  return {std::clamp(tau[0], -limits_.torque[0], limits_.torque[0]),
          std::clamp(tau[1], -limits_.torque[1], limits_.torque[1])};
}

Vec2<double> ArmPlantBase::CalcStopTorque(const Vec2<double>& q, const Vec2<double>& v) const {
  if (!options_.hard_stops) return {0.0, 0.0};
  return {
      StopTorque(q[0], v[0], limits_.position_lower[0], limits_.position_upper[0], options_.stop),
      StopTorque(q[1], v[1], limits_.position_lower[1], limits_.position_upper[1], options_.stop)};
}

Vec2<double> ArmPlantBase::ReadTorque(const systems::Context& context) const {
  const Eigen::VectorXd& tau = EvalInput(context, 0);
  return {tau[0], tau[1]};
}

void ArmPlantBase::DoCalcTimeDerivatives(const systems::Context& context,
                                         Eigen::Ref<Eigen::VectorXd> derivatives) const {
  const auto x = context.get_continuous_state();
  const Vec2<double> q{x[0], x[1]}, v{x[2], x[3]};
  const Vec2<double> a = CalcAcceleration(q, v, SaturateTorque(ReadTorque(context)));
  derivatives << v[0], v[1], a[0], a[1];
}

void ArmPlantBase::CheckSaturation(const systems::Context& context) const {
  SaturationRecord& record = context.get_mutable_record<SaturationRecord>(saturation_record_);
  const Vec2<double> tau = ReadTorque(context);
  ++record.checks;
  for (int i = 0; i < 2; ++i) {
    const double magnitude = std::abs(tau[i]);
    record.peak_request[i] = std::max(record.peak_request[i], magnitude);
    if (magnitude > limits_.torque[i]) {
      ++record.saturated_checks[i];
      if (std::isnan(record.first_time[i])) record.first_time[i] = context.get_time();
      record.last_time[i] = context.get_time();
    }
  }
}

void ArmPlantBase::RecordCollision(const systems::Context& context, int joint,
                                   JointLimitSide side) const {
  const auto x = context.get_continuous_state();
  context.get_mutable_record<std::vector<CollisionEvent>>(collisions_record_)
      .push_back({joint, side, context.get_time(), std::abs(x[2 + joint]), x[joint]});
}

}  // namespace armguard::multibody
