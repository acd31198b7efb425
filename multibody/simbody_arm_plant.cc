#include "armguard/multibody/simbody_arm_plant.h"

namespace armguard::multibody {
namespace {

SimbodyArm MakeSimbodyArm(const ArmParameters& parameters, const ArmLimits& limits,
                          const ArmPlantOptions& options) {
  if (options.hard_stops) return SimbodyArm(parameters, limits, options.stop);
  return SimbodyArm(parameters);
}

}  // namespace

SimbodyArmPlant::SimbodyArmPlant(const ArmParameters& parameters, const ArmLimits& limits,
                                 const ArmPlantOptions& options)
    : ArmPlantBase(parameters, limits, options, "simbody_arm_plant"),
      arm_(MakeSimbodyArm(parameters, limits, options)) {}

Vec2<double> SimbodyArmPlant::CalcAcceleration(const Vec2<double>& q, const Vec2<double>& v,
                                               const Vec2<double>& tau) const {
  // Simbody applies its own stop forces (MobilityLinearStop).
  return arm_.CalcForwardDynamics(q, v, tau);
}

Vec2<double> SimbodyArmPlant::CalcEndEffector(const Vec2<double>& q) const {
  return arm_.CalcEndEffectorPosition(q);
}

}  // namespace armguard::multibody
