#include "armguard/systems/safety/guard_settings.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::safety {
namespace {

[[noreturn]] void Fail(const std::string& field, double value, const std::string& accepted) {
  systems::RejectValue("GuardSettings", field, value, accepted);
}

void RequireFinite(const std::string& field, double value) {
  if (!std::isfinite(value)) Fail(field, value, "a finite number");
}

void RequireCount(const std::string& field, int value, int lowest, int highest) {
  if (value < lowest || value > highest) {
    Fail(field, value,
         "an integer in [" + std::to_string(lowest) + ", " + std::to_string(highest) + "]");
  }
}

}  // namespace

void Validate(const GuardSettings& s) {
  multibody::Validate(s.limits);
  RequireFinite("period", s.period);
  if (!(s.period > 0.0)) Fail("period", s.period, "> 0 s");
  RequireFinite("margin", s.margin);
  if (!(s.margin >= 0.0)) Fail("margin", s.margin, ">= 0 rad");
  for (int i = 0; i < 2; ++i) {
    const double range = s.limits.position_upper[i] - s.limits.position_lower[i];
    if (!(2.0 * s.margin < range)) {
      Fail("margin", s.margin,
           "< " + systems::FormatValue(range / 2.0) + " rad (half of joint " +
               std::to_string(i + 1) + "'s range)");
    }
  }
  RequireFinite("position_slack", s.position_slack);
  const double slack_max = s.margin > 0.0 ? s.margin / 10.0 : 1e-9;
  if (!(s.position_slack >= 0.0 && s.position_slack <= slack_max)) {
    Fail("position_slack", s.position_slack,
         "in [0, " + systems::FormatValue(slack_max) + "] rad (at most margin / 10)");
  }
  RequireFinite("lambda", s.lambda);
  if (!(s.lambda >= 0.0 && s.lambda <= 1.0)) Fail("lambda", s.lambda, "in [0, 1]");
  RequireFinite("epsilon", s.epsilon);
  if (!(s.epsilon > 0.0)) Fail("epsilon", s.epsilon, "> 0 rad/s");
  RequireCount("max_boxes", s.max_boxes, 1, 1000000);
  RequireCount("refinement_boxes", s.refinement_boxes, 0, s.max_boxes);
  RequireCount("max_enclosures", s.max_enclosures, 1, 10000000);
  RequireCount("first_candidate_enclosures", s.first_candidate_enclosures, 1, 10000000);
  RequireCount("max_stop_pieces", s.max_stop_pieces, 1, 4096);
  RequireCount("max_pieces_box", s.max_pieces_box, 1, 4096);
  RequireCount("max_step_pieces", s.max_step_pieces, 1, 4096);
  RequireCount("bisection_stop_pieces", s.bisection_stop_pieces, 1, 4096);
  RequireFinite("payload_lower", s.payload_lower);
  RequireFinite("payload_upper", s.payload_upper);
  if (!(s.payload_lower >= 0.0)) Fail("payload_lower", s.payload_lower, ">= 0 kg");
  if (!(s.payload_upper >= s.payload_lower)) {
    Fail("payload_upper", s.payload_upper,
         ">= payload_lower (" + systems::FormatValue(s.payload_lower) + " kg)");
  }
  RequireFinite("torque_reserve", s.torque_reserve);
  if (!(s.torque_reserve >= 0.0 && s.torque_reserve < 1.0)) {
    Fail("torque_reserve", s.torque_reserve, "a fraction in [0, 1)");
  }
  RequireFinite("feedback_reserve", s.feedback_reserve);
  if (!(s.feedback_reserve >= 0.0 && s.feedback_reserve < 1.0)) {
    Fail("feedback_reserve", s.feedback_reserve, "a fraction in [0, 1)");
  }
  RequireFinite("objective_tolerance", s.objective_tolerance);
  if (!(s.objective_tolerance >= 0.0)) {
    Fail("objective_tolerance", s.objective_tolerance, ">= 0 rad^2");
  }
  RequireCount("max_join_periods", s.max_join_periods, 1, 4096);
  if (s.controller_brake) {
    const ControllerBrakeCondition& c = *s.controller_brake;
    Validate(c.brake);
    // Every stop ends on the margin-limits, so they must lie within the
    // brake's targets (docs/method.md section 7): a state at rest there is
    // one the brake holds.
    for (int i = 0; i < 2; ++i) {
      const double lower_gap = c.brake.target_lower[i] - s.limits.position_lower[i];
      const double upper_gap = s.limits.position_upper[i] - c.brake.target_upper[i];
      const double needed = std::max(lower_gap, upper_gap);
      if (!(s.margin >= needed)) {
        Fail("margin", s.margin,
             "at least " + systems::FormatValue(needed) +
                 " rad with a controller brake whose targets "
                 "lie that far inside joint " +
                 std::to_string(i + 1) + "'s limits");
      }
    }
    RequireFinite("controller_brake.position_allowance", c.position_allowance);
    if (!(c.position_allowance >= 0.0)) {
      Fail("controller_brake.position_allowance", c.position_allowance, ">= 0 rad");
    }
    for (int i = 0; i < 2; ++i) {
      const std::string field = "controller_brake.feedback_torque[" + std::to_string(i) + "]";
      RequireFinite(field, c.feedback_torque[i]);
      if (!(c.feedback_torque[i] >= 0.0)) Fail(field, c.feedback_torque[i], ">= 0 Nm");
    }
    if (c.command_payload) {
      RequireFinite("controller_brake.command_payload", *c.command_payload);
      if (!(*c.command_payload >= 0.0)) {
        Fail("controller_brake.command_payload", *c.command_payload, ">= 0 kg");
      }
    }
    RequireFinite("controller_brake.velocity_allowance", c.velocity_allowance);
    if (!(c.velocity_allowance >= 0.0)) {
      Fail("controller_brake.velocity_allowance", c.velocity_allowance, ">= 0 rad/s");
    }
  }
}

const char* ToString(CheckMethod method) {
  switch (method) {
    case CheckMethod::kPath:
      return "path";
    case CheckMethod::kPaperBox:
      return "paper_box";
  }
  return "unknown";
}

}  // namespace armguard::safety
