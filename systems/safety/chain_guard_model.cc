#include "armguard/systems/safety/chain_guard_model.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::safety {
namespace {

[[noreturn]] void Reject(const std::string& field, double value, const std::string& accepted) {
  systems::RejectValue("ChainGuardSettings", field, value, accepted);
}

void RequireFinite(const std::string& field, double value) {
  if (!std::isfinite(value)) Reject(field, value, "a finite number");
}

}  // namespace

void Validate(const ChainGuardSettings& s) {
  RequireFinite("period", s.period);
  if (!(s.period > 0.0)) Reject("period", s.period, "> 0 (s)");
  RequireFinite("margin", s.margin);
  if (!(s.margin >= 0.0)) Reject("margin", s.margin, ">= 0 (rad)");
  RequireFinite("position_slack", s.position_slack);
  if (!(s.position_slack >= 0.0)) Reject("position_slack", s.position_slack, ">= 0 (rad)");
  RequireFinite("torque_reserve", s.torque_reserve);
  if (!(s.torque_reserve >= 0.0 && s.torque_reserve < 1.0)) {
    Reject("torque_reserve", s.torque_reserve, "in [0, 1) (a fraction of tau_max)");
  }
  RequireFinite("payload_lower", s.payload_lower);
  RequireFinite("payload_upper", s.payload_upper);
  if (!(s.payload_lower >= 0.0)) Reject("payload_lower", s.payload_lower, ">= 0 (kg)");
  if (!(s.payload_upper >= s.payload_lower)) {
    Reject("payload_upper", s.payload_upper,
           ">= payload_lower = " + systems::FormatValue(s.payload_lower) + " (kg)");
  }
  RequireFinite("lambda", s.lambda);
  if (!(s.lambda >= 0.0 && s.lambda <= 1.0)) Reject("lambda", s.lambda, "in [0, 1]");
  if (s.max_stop_pieces < 1) Reject("max_stop_pieces", s.max_stop_pieces, ">= 1");
  if (s.max_step_pieces < 1) Reject("max_step_pieces", s.max_step_pieces, ">= 1");
  if (s.max_enclosures < 1) Reject("max_enclosures", static_cast<double>(s.max_enclosures), ">= 1");
  if (s.family_bisections < 1) Reject("family_bisections", s.family_bisections, ">= 1");
  if (s.joint_bisections < 0) Reject("joint_bisections", s.joint_bisections, ">= 0");
  if (!(s.search_headroom >= 0.0 && s.search_headroom < 1.0)) {
    Reject("search_headroom", s.search_headroom, "in [0, 1) (a fraction of tau_max)");
  }
  if (!(s.stop_horizon > 0.0)) Reject("stop_horizon", s.stop_horizon, "> 0 (s), or +inf");
  const bool power_of_two = s.max_join_periods >= 1 && s.max_join_periods <= 1024 &&
                            (s.max_join_periods & (s.max_join_periods - 1)) == 0;
  if (!power_of_two) Reject("max_join_periods", s.max_join_periods, "a power of two, 1 to 1024");
  if (s.controller_brake) Validate(*s.controller_brake);
}

ChainGuardModel MakeChainGuardModel(const multibody::SerialChain& chain,
                                    const ChainGuardSettings& settings) {
  Validate(settings);
  ChainGuardModel model;
  model.settings = settings;
  model.canonical = multibody::MakeCanonicalChain(chain);
  model.joints = chain.size();
  model.arm = multibody::MakeChainSplitModel<Interval>(
      model.canonical, Interval(settings.payload_lower, settings.payload_upper));
  model.payload_end_arms = {
      multibody::MakeChainModel<double>(model.canonical, settings.payload_lower),
      multibody::MakeChainModel<double>(model.canonical, settings.payload_upper)};
  if (settings.controller_brake) {
    const ChainControllerBrakeCondition& brake = *settings.controller_brake;
    if (brake.brake.joints != model.joints) {
      Reject("controller_brake.brake.joints", brake.brake.joints,
             "the chain's joints, " + std::to_string(model.joints));
    }
    model.brake_payload = Interval(std::min(settings.payload_lower, brake.command_payload),
                                   std::max(settings.payload_upper, brake.command_payload));
  }
  for (int i = 0; i < model.joints; ++i) {
    const multibody::ChainJointLimits& limits = chain.limits[i];
    if (!(2.0 * settings.margin < limits.position_upper - limits.position_lower)) {
      Reject("margin", settings.margin,
             "less than half of every joint's range (joint " + std::to_string(i + 1) + ": " +
                 systems::FormatValue(limits.position_upper - limits.position_lower) + " rad)");
    }
    model.stop_lower[i] = limits.position_lower + settings.margin;
    model.stop_upper[i] = limits.position_upper - settings.margin;
    model.check_lower[i] = model.stop_lower[i] - settings.position_slack;
    model.check_upper[i] = model.stop_upper[i] + settings.position_slack;
    // Rounded down, so the plan never asks for more than the reserve leaves.
    model.torque_limit[i] = multibody::NextDown((1.0 - settings.torque_reserve) * limits.torque);
    model.velocity_limit[i] = limits.velocity;
  }
  return model;
}

}  // namespace armguard::safety
