#pragma once
/// @file
/// The parts of summary.json that a hardware run adds, for the two-joint
/// (hardware.h) and the N-joint (chain_hardware_command.h) runs alike: the
/// driver's loop statistics, the guard's planner thread, the hardware
/// section as the run used it.

#include <nlohmann/json.hpp>

#include "armguard/cli/scenario.h"
#include "armguard/cli/stop_signals.h"
#include "armguard/diagrams/hardware_diagram.h"
#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/systems/safety/basic_guard_planner.h"

namespace armguard::cli {

/// "loop": cycles, achieved_rate_hz, latency_us {median, p99, max},
/// deadline_misses, max_consecutive_misses, lateness_max_us, wall_s,
/// voltage_clamps, heartbeats, failed_cycles, resynchronizations.
nlohmann::ordered_json LoopJson(const drivers::GalilLoopStatistics& loop);

/// "loop.planner": samples_planned, samples_in_time, late_samples,
/// busy_at_submit, max_consecutive_late, max_planning_ms.
nlohmann::ordered_json PlannerJson(const safety::PlannerStatistics& planner);

/// The "driver" fields of how a hardware run ended, for both runs' results
/// (diagrams::HardwareResult, diagrams::ChainHardwareResult): faulted, end,
/// end_time, end_cause, signal (when interrupted), and fault with
/// motors_off_confirmed after a fault, else shutdown_confirmed.
template <class Result>
void AddRunEnd(const Result& r, nlohmann::ordered_json* driver) {
  (*driver)["faulted"] = r.faulted;
  (*driver)["end"] = diagrams::ToString(r.end);
  (*driver)["end_time"] = r.end_time;
  (*driver)["end_cause"] = r.end_cause;
  if (r.end == diagrams::HardwareEnd::kInterrupted) {
    (*driver)["signal"] = SignalName(StopSignals::first_signal());
  }
  if (r.faulted) {
    (*driver)["fault"] = r.fault;
    (*driver)["motors_off_confirmed"] = r.motors_off_confirmed;
  } else {
    (*driver)["shutdown_confirmed"] = r.shutdown_confirmed;
  }
}

/// "scenario.hardware": the section with the flags folded in (given, its
/// keys, axes, stop, start, and controller_brake when the arm has one).
nlohmann::ordered_json HardwareJson(const HardwareSpec& hardware, ControllerBrakeKeys brake_keys);

}  // namespace armguard::cli
