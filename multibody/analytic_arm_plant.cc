#include "armguard/multibody/analytic_arm_plant.h"

namespace armguard::multibody {

AnalyticArmPlant::AnalyticArmPlant(const ArmParameters& parameters, const ArmLimits& limits,
                                   const ArmPlantOptions& options)
    : ArmPlantBase(parameters, limits, options, "analytic_arm_plant"),
      model_(MakeArmModel<double>(parameters, parameters.payload)) {}

Vec2<double> AnalyticArmPlant::CalcAcceleration(const Vec2<double>& q, const Vec2<double>& v,
                                                const Vec2<double>& tau) const {
  // The stops act on the joints like actuator torques: (1) with tau + tau_stop.
  const Vec2<double> stop = CalcStopTorque(q, v);
  return ForwardDynamics(model_, q, v, Vec2<double>{tau[0] + stop[0], tau[1] + stop[1]});
}

Vec2<double> AnalyticArmPlant::CalcEndEffector(const Vec2<double>& q) const {
  return EndEffectorPosition(model_, q);
}

}  // namespace armguard::multibody
