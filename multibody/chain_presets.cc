#include "armguard/multibody/chain_presets.h"

#include <cmath>

#include "armguard/multibody/arm_parameters.h"
#include "armguard/systems/framework/configuration_error.h"

namespace armguard::multibody {
namespace {

constexpr double kDegree = M_PI / 180.0;

ChainLink Link(double mass, const Eigen::Vector3d& com, double ixx, double iyy, double izz) {
  ChainLink link;
  link.mass = mass;
  link.com = com;
  link.inertia = Eigen::Vector3d(ixx, iyy, izz).asDiagonal();
  return link;
}

ChainJointLimits Limits(double range, double speed, double torque) {
  return {-range, range, speed, torque};
}

}  // namespace

SerialChain PaperChain(Capacity capacity) {
  const ArmParameters p = WithSlenderRodDefaults(PaperArmParameters());
  const ArmLimits l = PaperArmLimits(capacity);
  std::vector<PlanarLink> links;
  for (const LinkParameters& link : p.links) {
    links.push_back({link.mass, link.length, link.com, link.inertia});
  }
  SerialChain chain = PlanarChain(links, p.gravity);
  chain.name = "paper";
  for (int i = 0; i < 2; ++i) {
    chain.limits.push_back({l.position_lower[i], l.position_upper[i], l.velocity[i], l.torque[i]});
  }
  return chain;
}

SerialChain Planar3Chain() {
  SerialChain chain = PlanarChain(
      {{3.0, 0.40, -1.0, -1.0}, {2.0, 0.30, -1.0, -1.0}, {1.0, 0.15, -1.0, -1.0}}, 9.81);
  chain.name = "planar3";
  chain.limits = {Limits(1.5, 2.5, 50.0), Limits(2.0, 3.0, 15.0), Limits(2.0, 4.0, 2.5)};
  return chain;
}

SerialChain Puma560Chain() {
  // Armstrong, Khatib and Burdick (1986) as in Corke's mdl_puma560akb
  // (chain_presets.h has the table and the one change, link 1's inertia).
  const std::vector<DhRow> rows = {
      {0.0, 0.0, 0.0, 0.0},        {0.0, -M_PI / 2, 0.2435, 0.0},
      {0.4318, 0.0, -0.0934, 0.0}, {-0.0203, M_PI / 2, 0.4331, 0.0},
      {0.0, -M_PI / 2, 0.0, 0.0},  {0.0, M_PI / 2, 0.0, 0.0},
  };
  const std::vector<ChainLink> links = {
      Link(0.0, {0.0, 0.0, 0.0}, 0.175, 0.175, 0.35),
      Link(17.4, {0.068, 0.006, -0.016}, 0.13, 0.524, 0.539),
      Link(4.8, {0.0, -0.070, 0.014}, 0.066, 0.0125, 0.066),
      Link(0.82, {0.0, 0.0, -0.019}, 1.8e-3, 1.8e-3, 1.3e-3),
      Link(0.34, {0.0, 0.0, 0.0}, 0.3e-3, 0.3e-3, 0.4e-3),
      Link(0.09, {0.0, 0.0, 0.032}, 0.15e-3, 0.15e-3, 0.04e-3),
  };
  SerialChain chain = FromModifiedDh(rows, links);
  // The motors' armature J_m G^2 (chain_presets.h).
  const double motor_inertia[] = {291e-6, 409e-6, 299e-6, 35e-6, 35e-6, 35e-6};
  const double gear_ratio[] = {-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686};
  for (int i = 0; i < 6; ++i) {
    chain.joints[i].armature = motor_inertia[i] * gear_ratio[i] * gear_ratio[i];
  }
  chain.name = "puma560";
  chain.gravity = {0.0, 0.0, -9.81};
  chain.limits = {Limits(160 * kDegree, 2.0, 100.0), Limits(110 * kDegree, 2.0, 190.0),
                  Limits(135 * kDegree, 2.0, 90.0),  Limits(266 * kDegree, 4.0, 25.0),
                  Limits(100 * kDegree, 4.0, 20.0),  Limits(266 * kDegree, 4.0, 20.0)};
  return chain;
}

std::vector<std::string> ChainPresetNames() { return {"paper", "planar3", "puma560"}; }

SerialChain ChainPreset(const std::string& name) {
  if (name == "paper") return PaperChain(Capacity::kHigh);
  if (name == "planar3") return Planar3Chain();
  if (name == "puma560") return Puma560Chain();
  throw systems::ConfigurationError("ChainPreset", "name", name, "paper, planar3 or puma560");
}

}  // namespace armguard::multibody
