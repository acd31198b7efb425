#pragma once
/// @file
/// `armguard hardware CHAIN.yaml --address HOST:PORT --out DIR` for a chain
/// scenario (chain_scenario.h, a `chain` section): the N-joint guard and
/// computed-torque controller on an arm of N joints behind one Galil
/// controller (diagrams/chain_hardware.h). Outputs as the chain's
/// `simulate` (log.csv streamed, summary.json, scenario.yaml, the angle
/// plots) plus the driver's loop statistics, the controlled stop
/// (summary.json "loop", "driver", "stop") and its log (driver.log,
/// streamed). A first interrupt stops the arm under control (exit 4); a
/// second turns the motors off at once. Exit 0 safe, 1 a measured joint
/// beyond its limit or a torque excess, 2 bad input, 3 a driver fault.
///
/// The arm starts at rest at the scenario's start pose (the reference at
/// t = 0 pulled 0.2 rad inside the limits, as the simulation starts, or
/// initial_state.q with v zero). The scenario's plant and integrator are
/// not used. No controller brake program exists for N joints: a lost link
/// ends with the controller's watchdog turning the motors off
/// (drivers/galil/watchdog_motors_off.dmc, docs/drivers.md "Stops").

#include <cstdint>
#include <ostream>
#include <string>

#include "armguard/cli/chain_scenario.h"
#include "armguard/cli/hardware_scheduling.h"
#include "armguard/diagrams/chain_hardware.h"

namespace armguard::cli {

/// The hardware run options of `scenario` with the driver at host:port
/// (the guard, controller, reference and start pose as the simulation's;
/// the driver's settings, axes and stop from scenario.hardware). Throws
/// std::invalid_argument when the scenario cannot run on hardware (an
/// initial state that is not at rest).
diagrams::ChainHardwareOptions ChainHardwareOptionsOf(const ChainScenario& scenario,
                                                      const std::string& host, std::uint16_t port);

/// Runs `scenario` (validated) on the controller at host:port into `dir`,
/// its threads scheduled as `scheduling` asks (hardware_scheduling.h,
/// reported in summary.json "scheduling"); `source` names the file in the
/// messages. Returns the exit status.
int ChainHardwareToDirectory(const ChainScenario& scenario, const std::string& source,
                             const std::string& host, std::uint16_t port,
                             const SchedulingRequest& scheduling, const std::string& dir,
                             std::ostream& out, std::ostream& err);

}  // namespace armguard::cli
