#pragma once
/// @file
/// Does the controller's own brake stop the arm short of its limits if the
/// link is lost now? The brake is the program on the Galil controller
/// (drivers/galil/watchdog.dmc, drivers/galil/galil_brake_program.h): after
/// a reaction delay with the last command still applied, it decelerates
/// each joint against its velocity at
///   D_i = clamp(v_i^2 / (2 e_i), min_deceleration_i, max_deceleration_i)
/// (e_i: distance to the brake target ahead) by computed torque, and turns
/// the motors off at rest. docs/method.md, "The controller's brake for a lost
/// link", has the argument this check implements:
///
/// 1. Delay: for t in [0, reaction_delay] the held torque (an interval per
///    joint) drives the arm; an a priori box of the velocities (found by
///    iteration, Picard style) bounds the accelerations A, and the state at
///    any t lies in q + [0, d] v + [0, d^2/2] A, v + [0, d] A. Those
///    positions must stay within the targets.
/// 2. Brake, from any state of that box: along the brake with the exact
///    model v_i^2 / (2 e_i) never grows, so each joint's deceleration stays
///    within [min_deceleration_i, D0_i] with D0_i from the brake's start, it
///    stops before its target, and its speed only falls. The program's
///    speed is a difference over its last loop (it lags, overestimating a
///    falling speed, which brakes harder) and its output is held for a loop:
///    D0 is taken with the speed raised by D0 x loop_time and the distance
///    shortened by the speed x loop_time. The computed torque over the box
///    {q between the start and the target, |v| up to that speed, |a| up to
///    D0} must fit each axis's torque, checked by interval evaluation with
///    bisection of the positions (multibody/interval.h, outward rounding).
///
/// Everything is rigorous for the continuous-time brake with the program's
/// model equal to the plant (point or interval payload in `model` encloses
/// the plant's; the program's model must be the plant's); the program's
/// margin between target and joint limit (0.02 rad by default) is what the
/// loop's discretisation is allowed to use, which the test checks by dense
/// simulation of the discrete program (tests/safety/controller_brake_test.cc).

#include <array>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/interval.h"

namespace armguard::safety {

/// The controller's brake as the check must assume it (the constants of
/// drivers::GalilBrakeConstants in joint units).
struct ControllerBrakeParameters {
  std::array<double, 2> target_lower{};      ///< rad: the brake stops each joint above this
  std::array<double, 2> target_upper{};      ///< rad: ... and below this
  std::array<double, 2> min_deceleration{};  ///< rad/s^2 (BMN)
  std::array<double, 2> max_deceleration{};  ///< rad/s^2 (AMX)
  /// Nm each axis makes at its voltage limit (TL x Nm per volt).
  std::array<double, 2> torque_limit{};
  double rest_speed = 0.01;  ///< rad/s (VRS)
  double damping = 20.0;     ///< 1/s (KRS)
  /// Longest time from the last heartbeat the controller saw (or the link
  /// loss) to the first brake output, s: WDT plus two program loops (one to
  /// notice, one to act). (WDTS + 2 loops is shorter only for states near
  /// a limit throughout the delay; WDT + 2 loops is always valid.)
  double reaction_delay = 0.1;
  double loop_time = 0.004;  ///< one pass of the program's loop, s
  double timeout = 3.0;      ///< the program's BTMX, s: the brake must end before it
  double rest_hold = 0.1;    ///< the program's BHLD, s: held at rest before MO
  /// The torque held during the delay, Nm, per joint (the last command the
  /// controller got; any command within the limits: +-torque_limit).
  std::array<multibody::Interval, 2> held_torque{};
};

/// The check's answer; kCovered only when every step of the argument holds.
enum class ControllerBrakeVerdict {
  kCovered,             ///< the brake stops the arm short of the targets
  kDelayUnbounded,      ///< no a priori velocity box for the delay was found
  kLeavesTargets,       ///< the arm may reach a target during the delay or before braking
  kDecelerationCapped,  ///< the deceleration needed is beyond max_deceleration
  kTorqueExceeded,      ///< the computed torque may exceed an axis's torque
  kTooSlow              ///< the brake may not end before the program's timeout
};

/// Name of a verdict ("covered", "delay_unbounded", ...).
const char* ToString(ControllerBrakeVerdict verdict);

/// Throws std::invalid_argument naming the field (targets ordered, positive
/// decelerations and torques, delays >= 0, loop_time > 0, ...).
void Validate(const ControllerBrakeParameters& parameters);

/// The check of the file comment for the state (q, v). `model` is the arm
/// the brake program's constants describe (multibody::MakeArmModel with an
/// Interval payload). Cheap: a few dozen interval evaluations of the
/// dynamics. Does not allocate.
ControllerBrakeVerdict CheckControllerBrake(const multibody::ArmModel<multibody::Interval>& model,
                                            const ControllerBrakeParameters& parameters,
                                            const std::array<double, 2>& q,
                                            const std::array<double, 2>& v);

/// The same check for every state of a box (q, v): the delay's enclosure
/// starts from the box instead of a point (the guard's use: the committed
/// state widened by the tracking error the arm may have from it). Adds the
/// dynamics evaluations it made (accelerations and torques) to
/// `evaluations`.
ControllerBrakeVerdict CheckControllerBrake(const multibody::ArmModel<multibody::Interval>& model,
                                            const ControllerBrakeParameters& parameters,
                                            const multibody::Vec2<multibody::Interval>& q,
                                            const multibody::Vec2<multibody::Interval>& v,
                                            long* evaluations);

/// CheckControllerBrake(...) == kCovered.
inline bool ControllerBrakeCovers(const multibody::ArmModel<multibody::Interval>& model,
                                  const ControllerBrakeParameters& parameters,
                                  const std::array<double, 2>& q, const std::array<double, 2>& v) {
  return CheckControllerBrake(model, parameters, q, v) == ControllerBrakeVerdict::kCovered;
}

}  // namespace armguard::safety
