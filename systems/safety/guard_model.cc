#include "armguard/systems/safety/guard_model.h"

#include <cmath>

#include <algorithm>
#include <memory>
#include <utility>

namespace armguard::safety {

GuardModel MakeGuardModel(const multibody::ArmParameters& parameters,
                          const GuardSettings& settings) {
  Validate(settings);
  multibody::Validate(parameters);
  GuardModel model;
  model.settings = settings;
  model.parameters = multibody::WithSlenderRodDefaults(parameters);
  model.arm = multibody::MakeArmModel<Interval>(
      model.parameters, Interval(settings.payload_lower, settings.payload_upper));
  // Not with a controller-brake condition: its check (controller_brake.cc)
  // encloses the payload folded, and planning tighter than it certifies
  // traded LIMIT steps for BRAKE samples (guard_model.h).
  if (settings.split_payload && settings.payload_upper > settings.payload_lower &&
      !settings.controller_brake) {
    model.payload_split = multibody::MakePayloadSplitModel<Interval>(
        model.parameters, Interval(settings.payload_lower, settings.payload_upper));
  }
  model.payload_end_arms = {
      multibody::MakeArmModel<double>(model.parameters, settings.payload_lower),
      multibody::MakeArmModel<double>(model.parameters, settings.payload_upper)};
  model.has_gravity = parameters.gravity != 0.0;
  const multibody::ArmLimits& limits = settings.limits;
  // The user's reserve, or at least the one for the feedback on the
  // integrator's and the sampled loop's tracking error (guard_settings.h).
  const double reserve = std::max(settings.torque_reserve, settings.feedback_reserve);
  for (int i = 0; i < 2; ++i) {
    // The margin-limits are whatever doubles these sums round to: every
    // check and every stop uses the same values, so the rounding only moves
    // the margin by an ulp.
    model.stop_lower[i] = limits.position_lower[i] + settings.margin;
    model.stop_upper[i] = limits.position_upper[i] - settings.margin;
    model.check_lower[i] = model.stop_lower[i] - settings.position_slack;
    model.check_upper[i] = model.stop_upper[i] + settings.position_slack;
    model.torque_limit[i] = multibody::NextDown(limits.torque[i] * (1.0 - reserve));
    model.velocity_limit[i] = limits.velocity[i];
  }
  model.command_arm = model.arm;
  for (int k = 0; k < kBrakePayloadPieces; ++k) {
    const double width = settings.payload_upper - settings.payload_lower;
    const double lower = settings.payload_lower + width * k / kBrakePayloadPieces;
    const double upper = k + 1 == kBrakePayloadPieces
                             ? settings.payload_upper
                             : settings.payload_lower + width * (k + 1) / kBrakePayloadPieces;
    model.brake_arms[k] =
        multibody::MakeArmModel<Interval>(model.parameters, Interval(lower, upper));
  }
  if (settings.controller_brake) {
    model.controller_brake = settings.controller_brake->brake;
    if (settings.controller_brake->command_payload) {
      model.command_arm = multibody::MakeArmModel<Interval>(
          model.parameters, Interval(*settings.controller_brake->command_payload));
    }
  }
  const double scale = 2.0 / settings.period;
  model.search_tolerance = settings.objective_tolerance * scale * scale;
  if (model.payload_split) {
    GuardModel folded = model;
    folded.payload_split.reset();
    model.folded = std::make_shared<const GuardModel>(std::move(folded));
  }
  return model;
}

bool WithinCheckLimits(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v) {
  for (int i = 0; i < 2; ++i) {
    if (!(std::isfinite(q[i]) && std::isfinite(v[i]))) return false;
    if (!(q[i] >= model.check_lower[i] && q[i] <= model.check_upper[i])) return false;
    if (!(std::fabs(v[i]) <= model.velocity_limit[i])) return false;
  }
  return true;
}

}  // namespace armguard::safety
