#pragma once
/// @file
/// What one joint does under the controller's brake program, as both
/// brake checks (controller_brake.h for two links, chain_controller_brake.h
/// for chains) must assume it: from a box of start states, in each
/// direction it may move, the positions, speeds and accelerations of its
/// brake and the longest the brake takes. docs/method.md section 7, "The
/// controller's brake for a lost link", has the argument: with the exact
/// model each joint decelerates at D = clamp(v^2 / (2 e), BMN, AMX) towards
/// the target e ahead, and v^2 / (2 e) never grows along that, so D stays
/// within [BMN, D0]; the program's speed lags by a loop and its output is
/// held for one, so D0 is taken with the speed raised by D0 x loop and the
/// distance shortened by the speed x loop.

#include <string>

#include "armguard/multibody/interval.h"
#include "armguard/systems/safety/controller_brake.h"

namespace armguard::safety {

/// The program's constants for one joint (joint units).
struct BrakeJointConstants {
  double target_lower = 0.0;      ///< rad: the brake stops the joint above this
  double target_upper = 0.0;      ///< rad: ... and below this
  double min_deceleration = 0.0;  ///< rad/s^2 (BMN)
  double max_deceleration = 0.0;  ///< rad/s^2 (AMX)
  double rest_speed = 0.01;       ///< rad/s (VRS)
  double damping = 20.0;          ///< 1/s (KRS)
  double loop_time = 0.004;       ///< s, one pass of the program's loop
};

/// The states of one joint's brake in one direction of motion.
struct BrakeJointRange {
  multibody::Interval q, v, a;  ///< rad, rad/s, rad/s^2
  double seconds = 0.0;         ///< at rest within this, s (upper bound)
};

/// One joint's constants of either check's parameters
/// (ControllerBrakeParameters, ChainControllerBrakeParameters: the same
/// fields, per joint).
template <typename Parameters>
BrakeJointConstants BrakeJointConstantsOf(const Parameters& p, int joint) {
  return {p.target_lower[joint],
          p.target_upper[joint],
          p.min_deceleration[joint],
          p.max_deceleration[joint],
          p.rest_speed,
          p.damping,
          p.loop_time};
}

/// Throws systems::ConfigurationError (object `object`, fields suffixed
/// with `index`, "[0]", ...) unless the targets are finite and ordered, 0 <
/// min_deceleration <= max_deceleration (finite) and torque_limit is finite
/// and > 0: one joint of either check's parameters.
void ValidateBrakeJoint(const char* object, const std::string& index, double target_lower,
                        double target_upper, double min_deceleration, double max_deceleration,
                        double torque_limit);

/// The same for the program's timing (rest_speed > 0, 0 <= damping with
/// damping x rest_speed <= `least_deceleration`, the least of the joints'
/// min_deceleration; reaction_delay, rest_hold >= 0; loop_time, timeout >
/// 0; all finite).
void ValidateBrakeTiming(const char* object, double rest_speed, double damping,
                         double least_deceleration, double reaction_delay, double loop_time,
                         double timeout, double rest_hold);

/// The most the joint travels under the brake from `speed` (rad/s), rad;
/// +inf when the damping is 0 (it may then creep below VRS until the
/// timeout). The program asks for at least min(BMN, |v| / loop) while
/// |v| >= VRS and for KRS |v| below it, so the speed falls at BMN or more
/// down to BMN x loop (at most speed^2 / (2 BMN) of travel), then at
/// least as fast as exp(-t / loop) (at most BMN loop^2), then below VRS as
/// exp(-KRS t) (at most VRS / KRS). Rounded up.
double BrakeTravel(const BrakeJointConstants& constants, double speed);

/// The joint's brake from any state of (q_start, v_start): up to two
/// ranges, one per direction it may be moving in when the brake starts
/// (`count` of them; one, damped in place, when it is at rest throughout).
/// Each range holds the positions from the start to the target ahead, the
/// speeds from the raised start speed down to rest and then damped (a =
/// -KRS v, |v| below VRS, either sign), and the accelerations of both.
/// Outward rounding throughout. kLeavesTargets when the target ahead is
/// within a loop's travel (or the program's 1 mm), kDecelerationCapped
/// when the deceleration needed is beyond AMX, else kCovered.
ControllerBrakeVerdict BrakeJointRanges(const BrakeJointConstants& constants,
                                        const multibody::Interval& q_start,
                                        const multibody::Interval& v_start,
                                        BrakeJointRange ranges[2], int* count);

}  // namespace armguard::safety
