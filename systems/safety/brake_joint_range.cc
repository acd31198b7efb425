#include "armguard/systems/safety/brake_joint_range.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::safety {
namespace {

using multibody::Interval;
using multibody::Lower;
using multibody::Upper;

// The program asks for AMX when the distance is at most this (EA > 0.001).
constexpr double kProgramShortDistance = 0.001;

}  // namespace

void ValidateBrakeJoint(const char* object, const std::string& index, double target_lower,
                        double target_upper, double min_deceleration, double max_deceleration,
                        double torque_limit) {
  if (!(target_lower < target_upper) || !std::isfinite(target_lower) ||
      !std::isfinite(target_upper)) {
    systems::RejectValue(object, "target_lower" + index, target_lower,
                         "finite, below target_upper");
  }
  if (!(min_deceleration > 0.0 && min_deceleration <= max_deceleration &&
        std::isfinite(max_deceleration))) {
    systems::RejectValue(object, "min_deceleration" + index, min_deceleration,
                         "> 0 and <= max_deceleration (finite)");
  }
  if (!(torque_limit > 0.0 && std::isfinite(torque_limit))) {
    systems::RejectValue(object, "torque_limit" + index, torque_limit, "finite and > 0");
  }
}

void ValidateBrakeTiming(const char* object, double rest_speed, double damping,
                         double least_deceleration, double reaction_delay, double loop_time,
                         double timeout, double rest_hold) {
  auto reject = [object](const char* field, double value, const char* accepted) {
    systems::RejectValue(object, field, value, accepted);
  };
  if (!(rest_speed > 0.0 && std::isfinite(rest_speed))) {
    reject("rest_speed", rest_speed, "finite and > 0");
  }
  if (!(damping >= 0.0 && damping * rest_speed <= least_deceleration)) {
    reject("damping", damping, ">= 0, damping x rest_speed <= each min_deceleration");
  }
  if (!(reaction_delay >= 0.0 && std::isfinite(reaction_delay))) {
    reject("reaction_delay", reaction_delay, "finite and >= 0");
  }
  if (!(loop_time > 0.0 && std::isfinite(loop_time)))
    reject("loop_time", loop_time, "finite and > 0");
  if (!(timeout > 0.0 && std::isfinite(timeout))) reject("timeout", timeout, "finite and > 0");
  if (!(rest_hold >= 0.0 && std::isfinite(rest_hold))) {
    reject("rest_hold", rest_hold, "finite and >= 0");
  }
}

double BrakeTravel(const BrakeJointConstants& c, double speed) {
  if (!(c.damping > 0.0)) return std::numeric_limits<double>::infinity();
  const Interval bmn(c.min_deceleration), loop(c.loop_time);
  return Upper(multibody::Square(Interval(speed)) / (Interval(2.0) * bmn) +
               bmn * multibody::Square(loop) + Interval(c.rest_speed) / Interval(c.damping));
}

ControllerBrakeVerdict BrakeJointRanges(const BrakeJointConstants& c, const Interval& q_start,
                                        const Interval& v_start, BrakeJointRange ranges[2],
                                        int* count) {
  *count = 0;
  const Interval loop(c.loop_time);
  const double rest = c.rest_speed;
  const double damped = Upper(Interval(c.damping) * Interval(rest));
  for (const int direction : {+1, -1}) {
    // The fastest start speed towards this direction's target (0 if none).
    const double speed =
        direction > 0 ? std::max(0.0, Upper(v_start)) : std::max(0.0, -Lower(v_start));
    if (!(speed > 0.0)) continue;
    // Distance to the target ahead, shortened by a loop's travel.
    const Interval ahead =
        direction > 0 ? Interval(c.target_upper) - q_start : q_start - Interval(c.target_lower);
    const double distance = Lower(ahead - loop * Interval(speed));
    if (!(distance > kProgramShortDistance)) return ControllerBrakeVerdict::kLeavesTargets;
    // D0 from the speed raised by a loop of deceleration at D0 (two rounds).
    double deceleration = c.min_deceleration;
    for (int round = 0; round < 2; ++round) {
      const Interval raised = Interval(speed) + loop * Interval(deceleration);
      const double needed = Upper(multibody::Square(raised) / (Interval(2.0) * Interval(distance)));
      deceleration = std::max(c.min_deceleration, needed);
    }
    if (!(deceleration <= c.max_deceleration)) return ControllerBrakeVerdict::kDecelerationCapped;
    const double raised_speed = Upper(Interval(speed) + loop * Interval(deceleration));
    BrakeJointRange& range = ranges[(*count)++];
    if (direction > 0) {
      range.q = Interval(Lower(q_start), c.target_upper);
      range.v = Interval(-rest, raised_speed);
      range.a = Interval(-deceleration, damped);
    } else {
      range.q = Interval(c.target_lower, Upper(q_start));
      range.v = Interval(-raised_speed, rest);
      range.a = Interval(-damped, deceleration);
    }
    // Decelerating at least min_deceleration: at rest within speed / BMN.
    range.seconds = Upper(Interval(raised_speed) / Interval(c.min_deceleration));
  }
  if (*count == 0) {  // at rest throughout: damped in place
    ranges[(*count)++] = {q_start, Interval(-rest, rest), Interval(-damped, damped), 0.0};
  }
  return ControllerBrakeVerdict::kCovered;
}

}  // namespace armguard::safety
