#pragma once
/// @file
/// The paper's scenario as it runs on hardware, and the emulator and
/// hardware options the hardware-diagram tests use with it.

#include "armguard/diagrams/hardware_diagram.h"
#include "armguard/diagrams/paper_scenario.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/drivers/galil/per_joint.h"
#include "armguard/tests/common/log_lines.h"

namespace armguard::test {

// The paper's scenario (docs/method.md section 6) at high capacity,
// T = 0.01 s, lambda = 0.5, guard on, as it runs on hardware: the arm starts
// at rest at the reference's start pose (a real arm is not moving at 2 rad/s
// when the motors come on), and the guard keeps a margin and a torque
// reserve for what the 1 kHz loop adds (one cycle of measurement delay,
// torque held over the cycle, encoder counts, differentiated velocities)
// and for the stalls of a shared machine (a late cycle holds the last
// torque): docs/method.md section 6 asks for a reserve whenever the model
// is not exact. With 0.02 rad and 10 %, runs here met plan errors up to
// 0.018 rad and commanded torque up to 1.17 x the limit after 8-15 ms
// stalls; 0.05 rad and 20 % leave room.
inline diagrams::SimulationOptions HardwareScenario(double duration) {
  diagrams::SimulationOptions run =
      diagrams::PaperScenarioOptions(multibody::Capacity::kHigh, 0.01, 0.5);
  run.duration = duration;
  run.initial_state_from_reference = false;
  run.initial_position = {-0.5, 0.4};
  run.initial_velocity = {0.0, 0.0};
  run.guard.margin = 0.05;
  run.guard.torque_reserve = 0.2;
  run.log_period = 0.001;
  return run;
}

// The emulator for `run`: its arm and start pose, the hard stops at the
// limits (touching one is a collision), a watchdog timeout for a shared
// machine (its threads stall for tens of milliseconds).
inline drivers::GalilEmulatorOptions EmulatorOptionsFor(const diagrams::SimulationOptions& run,
                                                        LogLines* log) {
  drivers::GalilEmulatorOptions options;
  options.initial_position = drivers::PerJoint(run.initial_position);
  options.arm = run.arm;
  options.stop_lower = drivers::PerJoint(run.limits.position_lower);
  options.stop_upper = drivers::PerJoint(run.limits.position_upper);
  options.controller.watchdog_timeout_ms = 300.0;
  options.log = log->Sink();
  return options;
}

// `run` on the emulator at `port`, tolerant of a shared machine's late
// cycles.
inline diagrams::HardwareOptions HardwareOptionsFor(const diagrams::SimulationOptions& run,
                                                    std::uint16_t port, LogLines* log) {
  diagrams::HardwareOptions hardware;
  hardware.run = run;
  hardware.driver.port = port;
  hardware.driver.max_consecutive_deadline_misses = 1000;
  hardware.driver.log = log->Sink();
  return hardware;
}

}  // namespace armguard::test
