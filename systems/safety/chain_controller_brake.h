#pragma once
/// @file
/// Does the controller's brake for a chain (drivers/galil/chain_brake_program.h)
/// stop the arm short of its limits if the link is lost in a box of
/// states? The N-joint form of controller_brake.h, with the same argument
/// (docs/method.md section 8, "The controller's brake, kept by the guard"):
///
/// 1. Delay: for t in [0, reaction_delay] the held command's torque drives
///    the arm. In steps, a priori accelerations (an interval per joint,
///    found by iteration, Picard style) bound the accelerations A, the
///    solutions of M(q) A = tau - C(q, v) v - G(q) over the step's box, by
///    an interval solve (interval_linear_system.h) in a difference form
///    that keeps the command's own width out of it, the bias's change
///    along the drift by its Jacobians as matrices over a region that the
///    steps share; the state then lies in
///    q + [0, h] v + [0, h^2/2] A, v + [0, h] A. Those positions must stay
///    within the targets.
/// 2. Brake: under the program's computed torque, its model the plant's,
///    the joints decouple and each follows its own law (brake_joint_range.h:
///    positions from its start to the target ahead, speeds falling, its
///    deceleration within [BMN, D0]). The computed torque over the box of
///    every joint's range must fit each axis's torque, checked by
///    interval Newton-Euler evaluation (multibody/chain_dynamics.h) with
///    bisection of the widest position range. Unlike the two-joint check a
///    joint whose start speeds have both signs takes the hull of its two
///    directions (2^N combinations do not fit a period); such a joint is
///    all but at rest, so the hull is narrow.
///
/// Rigorous for the continuous-time brake with the program's model equal
/// to the plant (the payload interval of `model` encloses both); the
/// targets' margin inside the limits is what the program's discrete loop
/// may use, which tests/drivers/chain_brake_program_test.cc checks by
/// dense simulation of the program on the emulated controller.

#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/chain_model.h"
#include "armguard/multibody/interval.h"
#include "armguard/systems/safety/controller_brake.h"

namespace armguard::safety {

/// The chain's brake as the check must assume it (the constants of
/// drivers::ChainBrakeConstants in joint units; entries 0 .. joints - 1).
struct ChainControllerBrakeParameters {
  int joints = 0;                                     ///< N, 1 to kMaxChainJoints
  multibody::JointVector<double> target_lower{};      ///< rad: each joint stops above this
  multibody::JointVector<double> target_upper{};      ///< rad: ... and below this
  multibody::JointVector<double> min_deceleration{};  ///< rad/s^2 (BMN)
  multibody::JointVector<double> max_deceleration{};  ///< rad/s^2 (AMX)
  multibody::JointVector<double> torque_limit{};      ///< N m each axis makes at its voltage limit
  double rest_speed = 0.01;                           ///< rad/s (VRS)
  double damping = 20.0;                              ///< 1/s (KRS)
  /// Longest time from the last heartbeat to the first brake output, s:
  /// the host's heartbeat interval, WDT, the rest of the loop in which the
  /// timeout passes and a braking pass up to its output.
  double reaction_delay = 0.06;
  double loop_time = 0.022;  ///< longest pass of the program's loop while it brakes, s
  double timeout = 3.0;      ///< BTMX, s: the brake must end before it
  double rest_hold = 0.1;    ///< BHLD, s: held at rest before MO
};

/// The controller's brake for a lost link as the N-joint guard keeps it
/// able to stop the arm (ChainGuardSettings::controller_brake;
/// chain_controller_brake_condition.h).
struct ChainControllerBrakeCondition {
  ChainControllerBrakeParameters brake;  ///< the program as the controller runs it
  /// How far the arm may be from the guard's plan, rad (the tracking error
  /// the plant and the servo loop leave): the check covers every state
  /// this far from the committed segment's ...
  double position_allowance = 0.001;
  double velocity_allowance = 0.02;  ///< ... and this far in velocity, rad/s
  /// The computed-torque controller's gains per joint (1/s^2 and 1/s):
  /// the command it may hold is M(q) (q_r'' + Kp e + Kv e') + C v + G on
  /// its model, with e and e' within the allowances.
  multibody::JointVector<double> kp{}, kv{};
  double command_payload = 0.0;  ///< kg: the payload of the controller's model
};

/// The command the controller holds through the delay: the computed
/// torque M_c(q) a + C_c(q, v) v + G_c(q) of its model (payload `payload`)
/// at a measured state (q, v) for an acceleration a (the plan's plus the
/// feedback's), any values in the boxes. The plant starts the delay in
/// that state.
struct HeldChainCommand {
  multibody::JointVector<multibody::Interval> q{}, v{}, a{};  ///< rad, rad/s, rad/s^2
  double payload = 0.0;                                       ///< kg
};

/// Throws systems::ConfigurationError naming the field (joints in 1 to
/// kMaxChainJoints, targets ordered, positive decelerations and torques,
/// delays >= 0, loop_time > 0, ...).
void Validate(const ChainControllerBrakeParameters& parameters);

/// The same for the condition: its brake, and finite allowances, gains and
/// payload >= 0 ("controller_brake.position_allowance", ...).
void Validate(const ChainControllerBrakeCondition& condition);

/// The check of the file comment for every command of `held` and the arm
/// `chain` with a payload in `payload` (kg), which must enclose the
/// plant's and the program's.
/// Adds its work to `evaluations`, in torque enclosures (interval
/// Newton-Euler passes; a pass on Dual<Interval> counts 2, a mass matrix
/// 2, a solve 1), and answers not covered rather than go beyond
/// `evaluation_limit`. Does not allocate.
ControllerBrakeVerdict CheckChainControllerBrake(const multibody::CanonicalChain& chain,
                                                 const multibody::Interval& payload,
                                                 const ChainControllerBrakeParameters& parameters,
                                                 const HeldChainCommand& held,
                                                 long evaluation_limit, long* evaluations);

}  // namespace armguard::safety
