#pragma once
/// @file
/// The controller-brake condition of the guard
/// (safety::ControllerBrakeCondition, docs/method.md section 7) for an arm on a
/// Galil controller that runs drivers/galil/watchdog.dmc: the brake program's
/// constants as the guard must assume them, from the same arm, axes and limits
/// the program's constants are made from (drivers::MakeGalilBrakeConstants).

#include <array>

#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/drivers/galil/galil_brake_program.h"
#include "armguard/systems/safety/controller_brake.h"
#include "armguard/systems/safety/guard_settings.h"

namespace armguard::diagrams {

/// The brake program's constants in joint units for the check
/// (safety::CheckControllerBrake): targets, decelerations, each axis's
/// torque at its voltage limit, and the reaction delay WDT + 2 program
/// loops (`watchdog_s`, `loop_s`, s). held_torque is left at zero: the
/// caller says what the controller may hold.
safety::ControllerBrakeParameters ControllerBrakeParametersOf(
    const drivers::GalilBrakeConstants& constants,
    const std::array<drivers::GalilAxisScaling, 2>& axes, double watchdog_s, double loop_s);

/// What the guard and the start-up check need about the controller's brake.
struct GalilBrakeCondition {
  /// The constants the controller's program must hold (the driver's
  /// start-up compares them, drivers::GalilArmDriverOptions::expected_brake).
  drivers::GalilBrakeConstants constants;
  /// The heartbeat timeout the guard assumes (WDT), ms: the controller's
  /// may be shorter, never longer.
  double watchdog_ms = 100.0;
  /// The guard's condition (safety::GuardSettings::controller_brake).
  safety::ControllerBrakeCondition condition;
};

/// The condition for `arm` (its payload is the program's model) on `axes`
/// with joint limits `lower`, `upper`, the program's target margin
/// `margin`, heartbeat timeout `watchdog_ms` and program loop `loop_ms`,
/// and the tracking allowances (rad, rad/s). Throws std::invalid_argument
/// naming the field.
GalilBrakeCondition MakeGalilBrakeCondition(const multibody::ArmParameters& arm,
                                            const std::array<drivers::GalilAxisScaling, 2>& axes,
                                            const std::array<double, 2>& lower,
                                            const std::array<double, 2>& upper, double margin,
                                            double watchdog_ms, double loop_ms,
                                            double position_allowance, double velocity_allowance);

/// The most a computed-torque controller's feedback M(q) (Kp e + Kv e') adds
/// to its model's torque while the tracking error stays within
/// |e| <= position_allowance, |e'| <= velocity_allowance, Nm per joint, for
/// every posture and every payload in [payload_lower, payload_upper]
/// (interval evaluation of M, outward rounding). The condition's
/// feedback_torque.
std::array<double, 2> FeedbackTorqueBound(const multibody::ArmParameters& arm, double payload_lower,
                                          double payload_upper, const std::array<double, 2>& kp,
                                          const std::array<double, 2>& kv,
                                          double position_allowance, double velocity_allowance);

}  // namespace armguard::diagrams
