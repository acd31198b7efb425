#include "armguard/systems/safety/brake_joint_range.h"

#include <algorithm>
#include <limits>

namespace armguard::safety {
namespace {

using multibody::Interval;
using multibody::Lower;
using multibody::Upper;

// The program asks for AMX when the distance is at most this (EA > 0.001).
constexpr double kProgramShortDistance = 0.001;

}  // namespace

double BrakeTravel(const BrakeJointConstants& c, double speed) {
  if (!(c.damping > 0.0)) return std::numeric_limits<double>::infinity();
  const Interval bmn(c.min_deceleration), loop(c.loop_time);
  return Upper(multibody::Square(Interval(speed)) / (Interval(2.0) * bmn) +
               bmn * multibody::Square(loop) + Interval(c.rest_speed) / Interval(c.damping));
}

BrakeJointAnswer BrakeJointRanges(const BrakeJointConstants& c, const Interval& q_start,
                                  const Interval& v_start, BrakeJointRange ranges[2], int* count) {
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
    if (!(distance > kProgramShortDistance)) return BrakeJointAnswer::kLeavesTargets;
    // D0 from the speed raised by a loop of deceleration at D0 (two rounds).
    double deceleration = c.min_deceleration;
    for (int round = 0; round < 2; ++round) {
      const Interval raised = Interval(speed) + loop * Interval(deceleration);
      const double needed = Upper(multibody::Square(raised) / (Interval(2.0) * Interval(distance)));
      deceleration = std::max(c.min_deceleration, needed);
    }
    if (!(deceleration <= c.max_deceleration)) return BrakeJointAnswer::kDecelerationCapped;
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
  return BrakeJointAnswer::kCovered;
}

}  // namespace armguard::safety
