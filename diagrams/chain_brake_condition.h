#pragma once
/// @file
/// The controller-brake condition of the N-joint guard
/// (safety::ChainControllerBrakeCondition, docs/method.md section 8, "The
/// controller's brake, kept by the guard") for a chain on a Galil
/// controller that runs its generated brake program
/// (drivers/galil/chain_brake_program.h): the program's constants and
/// timing as the guard's check must assume them.

#include <span>

#include "armguard/drivers/galil/chain_brake_program.h"
#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/systems/safety/chain_controller_brake.h"

namespace armguard::diagrams {

/// The brake program's constants in joint units, each axis's torque at
/// its voltage limit (less its bias), and its timing: a pass of its loop takes at most its
/// WT (loop_wait_ms) plus `line_us` for each of its lines (the loop's and,
/// while braking, the brake's: ChainBrakeProgram::loop_lines and
/// brake_lines, each run at most once a pass). The reaction delay is WDT,
/// a pass that does not brake (the timeout may pass just after it read the
/// heartbeat's age) and a braking pass (the next one, which sees the
/// timeout and brakes in the same pass, its torque out at its end). The
/// command held through it is the last one sent, which the host sends
/// every cycle until the link is lost, so the host's heartbeat interval
/// is not part of it.
safety::ChainControllerBrakeParameters ChainControllerBrakeParametersOf(
    const drivers::ChainBrakeConstants& constants, const drivers::ChainBrakeProgram& program,
    std::span<const drivers::GalilAxisScaling> axes, double line_us);

}  // namespace armguard::diagrams
