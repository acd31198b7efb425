#pragma once
/// @file
/// The constants of the controller-resident brake (drivers/galil/watchdog.dmc,
/// docs/method.md "The controller's brake for a lost link"): what the
/// program on the controller knows about the arm and its axes. A deployment
/// writes them into the program's #AUTO section (BrakeConstantsAsDmc()
/// prints that section); the emulator computes them from the arm and the
/// axes it emulates, so that its controller runs the same program.
///
/// The brake, each program loop, per joint i with measured q_i, v_i (v from
/// _TP differentiated over TIME):
///   at rest (|v_i| < rest_speed once):  a_i = -damping v_i
///   else  e_i = distance to the brake target in the direction of v_i,
///         D_i = clamp(v_i^2 / (2 e_i), min_deceleration_i, max_deceleration_i)
///               (max_deceleration_i when e_i <= 1 mrad), and at most
///               |v_i| / (the loop's time): not through zero in one loop,
///         a_i = -sign(v_i) D_i
/// and the computed torque tau = M(q) a + C(q, v) v + G(q) of the nominal
/// two-link model (docs/method.md section 1) as volts OF = tau / (Nm per V),
/// clamped to +-9.998 V. MO once both joints are at rest and have held within
/// a count for hold_ms. The heartbeat timeout is WDT, or WDTS
/// (GalilControllerModelOptions::near_limit_timeout_ms) while a joint needs
/// more than its least deceleration to stop before its target.

#include <array>
#include <string>

#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/multibody/arm_parameters.h"

namespace armguard::drivers {

/// The brake program's constants (the variable names of watchdog.dmc in
/// brackets). Joint j is on axis `axes[j]`.
struct GalilBrakeConstants {
  std::array<char, 2> axes{'A', 'B'};  ///< controller axis of each joint
  /// direction x counts per radian [CPR1, CPR2]: q = QZ + TP / CPR.
  std::array<double, 2> counts_per_radian{25464.790894703256, 25464.790894703256};
  std::array<double, 2> angle_at_zero{0.0, 0.0};  ///< rad at TP = 0 [QZ1, QZ2]
  /// direction x Nm of joint torque per volt [NMV1, NMV2]: OF = tau / NMV.
  std::array<double, 2> torque_per_volt{0.275, 0.11};
  /// Where each joint must stop, rad [QLO1, QLO2, QHI1, QHI2]: the joint
  /// limits pulled in by the program's own margin.
  std::array<double, 2> target_lower{-2.0744, -2.0744};
  std::array<double, 2> target_upper{2.0744, 2.0744};  ///< see target_lower
  /// Least deceleration, rad/s^2 [BMN1, BMN2] (fits the torque limits at
  /// low speed over the whole workspace).
  std::array<double, 2> min_deceleration{3.0, 6.0};
  /// Most deceleration asked for, rad/s^2 [AMX1, AMX2].
  std::array<double, 2> max_deceleration{100.0, 200.0};
  double rest_speed = 0.01;  ///< rad/s [VRS]: at rest below this
  double damping = 20.0;     ///< 1/s [KRS]: a = -KRS v once at rest
  /// The nominal model (multibody::ArmModel<double>): alpha, beta, delta
  /// [MAL, MBE, MDE], kg m^2, and the gravity terms [MG1, MG2], Nm.
  double alpha = 0.0, beta = 0.0, delta = 0.0, gravity1 = 0.0, gravity2 = 0.0;
  double loop_wait_ms = 2.0;   ///< WT of the program loop [BLW], ms
  double timeout_ms = 3000.0;  ///< MO regardless after braking this long [BTMX], ms
  /// Both joints at rest: held (damped) until neither encoder moved by more
  /// than a count over this long [BHLD], ms, then MO.
  double hold_ms = 100.0;
};

/// The constants for `arm` (its payload is the one the program's model
/// assumes) on `axes`, with the joint limits `lower`, `upper` (rad) pulled in
/// by `margin` (rad). The least decelerations are the largest b = k (1, 2)
/// whose computed torque at rest, over every q2 (cos q2 in [-1, 1]), needs
/// at most half of each axis's torque at 9.998 V; the rest of the torque is
/// left for the Coriolis terms and for the need-driven deceleration.
/// Throws std::invalid_argument naming the field.
GalilBrakeConstants MakeGalilBrakeConstants(const multibody::ArmParameters& arm,
                                            const std::array<GalilAxisScaling, 2>& axes,
                                            const std::array<double, 2>& lower,
                                            const std::array<double, 2>& upper,
                                            double margin = 0.02);

/// MakeGalilBrakeConstants() for the paper's arm (multibody::PaperArmParameters)
/// on DefaultGalilAxes() with the limits +-2 pi / 3: the emulated controller's
/// power-up program.
GalilBrakeConstants DefaultGalilBrakeConstants();

/// Throws std::invalid_argument naming the field.
void Validate(const GalilBrakeConstants& constants);

/// One joint's constants, as both brake programs have them (this one and
/// the N-joint one of chain_brake_program.h), for their Validate().
struct BrakeJointConstants {
  char axis = 'A';
  double counts_per_radian = 0.0, angle_at_zero = 0.0, torque_per_volt = 0.0;
  double target_lower = 0.0, target_upper = 0.0;
  double min_deceleration = 0.0, max_deceleration = 0.0;
};

/// Throws std::invalid_argument naming `owner`'s field of joint `joint`
/// (e.g. "min_deceleration[1]"); `deceleration_bound` is the largest
/// max_deceleration the program's numbers carry, rad/s^2.
void ValidateBrakeJoint(const char* owner, int joint, const BrakeJointConstants& constants,
                        double deceleration_bound);

/// The timing both programs share: at rest below rest_speed (0 to 1 rad/s),
/// damped by damping (>= 0, damping x rest_speed <= least_deceleration),
/// the loop's wait (1 to 100 ms), the timeout (up to 60 s) and the hold
/// before MO (below the timeout). Throws std::invalid_argument naming
/// `owner`'s field.
void ValidateBrakeTiming(const char* owner, double rest_speed, double damping,
                         double least_deceleration, double loop_wait_ms, double timeout_ms,
                         double hold_ms);

/// The constants as the DMC assignments of watchdog.dmc's #AUTO section,
/// one per line ("CPR1=260760.5855"), with 4 decimals as a program's
/// literals have them. The program works in mNm: NMV (mNm/V), MAL, MBE,
/// MDE (g m^2) and MG1, MG2 (mNm) are 1000 times the fields, so that 4
/// decimals and Galil's 1/65536 keep 5 significant digits or more.
std::string BrakeConstantsAsDmc(const GalilBrakeConstants& constants);

}  // namespace armguard::drivers
