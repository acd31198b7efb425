// Swapping in the hardware: the controller subdiagram of guarded_arm.cc,
// unchanged, drives a Galil DMC controller over TCP instead of the
// simulated plant. Here the controller is the in-process GalilEmulator on
// 127.0.0.1 (a free port), with the Simbody arm behind it and its hard
// stops exactly at the joint limits, so touching one is a collision.
//
//   +-----------+ stacked (6) +------------+ torque (2) +----------------+   TCP   +----------+
//   | reference |------------>| controller |----------->| GalilArmDriver |<------->| emulator |
//   | (51)-(52) |------------>| subdiagram |<-----------| (1 kHz cycle)  |         | (DMC+arm)|
//   +-----------+ preview (6) +------------+ state (4)  +----------------+         +----------+
//
// What changes against the simulation: the Simulator is paced to the wall
// clock; the driver starts the arm first and the guard plans from the
// measured state; the run ends with a controlled stop (the guard, still
// verifying, brings the arm to rest) before the motors go off, because an
// arm whose motors go off while it moves coasts on. RunHardware()
// (diagrams/hardware_diagram.h) packages all of this with a log and metrics.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "armguard/diagrams/controller_diagram.h"
#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/drivers/galil/per_joint.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/primitives/trajectory_source.h"

namespace ag = armguard;

int main() {
  const auto arm = ag::multibody::PaperArmParameters();
  const auto limits = ag::multibody::PaperArmLimits(ag::multibody::Capacity::kHigh);
  const std::array<double, 2> start{-0.5, 0.4};  // a real arm starts at rest
  const auto quiet = [](const std::string&) {};  // the emulator's and driver's logs

  ag::drivers::GalilEmulatorOptions emulated;
  emulated.arm = arm;
  emulated.initial_position = ag::drivers::PerJoint(start);
  emulated.stop_lower = ag::drivers::PerJoint(limits.position_lower);
  emulated.stop_upper = ag::drivers::PerJoint(limits.position_upper);
  emulated.controller.watchdog_timeout_ms = 300.0;  // a shared test machine stalls
  emulated.log = quiet;
  ag::drivers::GalilEmulator emulator(emulated);
  emulator.Start();

  // The controller subdiagram as in guarded_arm.cc, with room for what the
  // 1 kHz loop adds to the tracking error (a cycle of delay, held torque,
  // encoder counts): a wider margin, and 20 % of the torque kept for feedback.
  ag::diagrams::ControllerDiagramOptions control;
  control.arm = arm;
  control.limits = limits;
  control.guard.period = 0.01;
  control.guard.lambda = 0.5;
  control.guard.margin = 0.05;
  control.guard.torque_reserve = 0.2;
  control.initial_position = start;

  ag::drivers::GalilArmDriverOptions link;
  link.port = emulator.port();
  link.initial_position = ag::drivers::PerJoint(start);  // DP: the encoders count from this pose
  link.position_lower = ag::drivers::PerJoint(limits.position_lower);  // measured beyond: a fault
  link.position_upper = ag::drivers::PerJoint(limits.position_upper);
  // A shared test machine stalls threads for tens of ms; on hardware keep
  // the defaults (10 ms per reply, 10 late cycles in a row).
  link.cycle_timeout = std::chrono::milliseconds(50);
  link.max_consecutive_deadline_misses = 1000;
  link.log = quiet;

  auto reference =
      std::make_shared<ag::systems::PiecewisePolynomial>(ag::systems::MakePaperReference());
  ag::systems::DiagramBuilder builder;
  auto* source = builder.AddNamedSystem<ag::systems::TrajectorySource>("reference", reference,
                                                                       control.guard.period);
  auto* controller = builder.AddSystem(ag::diagrams::MakeControllerDiagram(control));
  auto* driver = builder.AddNamedSystem<ag::drivers::GalilArmDriver>("driver", link);
  builder.Connect(source->get_stacked_output(), controller->GetInputPort("reference"));
  builder.Connect(source->get_preview_output(), controller->GetInputPort("reference_preview"));
  builder.Connect(driver->get_state_output_port(), controller->GetInputPort("measured"));
  builder.Connect(controller->GetOutputPort("torque"), driver->get_torque_input_port());
  auto diagram = builder.Build("galil_swap");

  ag::systems::Simulator simulator(*diagram);
  simulator.set_target_realtime_rate(1.0);
  const ag::safety::IntervalGuard& guard = *ag::diagrams::GetGuard(*controller);
  auto& guard_context =
      diagram->GetMutableSubsystemContext(guard, &simulator.get_mutable_context());
  bool shut_down = false;
  try {
    driver->StartUp();  // connect, torque mode, motors on, watchdog armed
    const auto x = driver->last_measurement();
    guard.SetCommittedState(&guard_context, {x[0], x[1]}, {x[2], x[3]});
    // 2 s: the reference leaves the allowed region at 1.2 s (joint 2).
    simulator.AdvanceTo(2.0);
    guard.RequestStop(&guard_context, /*time_constant=*/0.1);
    ag::safety::GuardState plan;
    ag::safety::GuardStatistics statistics;
    for (int k = 0; k < 100; ++k) {  // at most 1 s, in guard periods
      guard.GetGuardState(guard_context, &plan, &statistics);
      if (std::abs(plan.v[0]) < 1e-3 && std::abs(plan.v[1]) < 1e-3) break;  // planned at rest
      simulator.AdvanceTo(simulator.get_context().get_time() + guard.period());
    }
    // The arm follows the plan within the tracking error: let it settle.
    simulator.AdvanceTo(simulator.get_context().get_time() + 0.1);
    shut_down = driver->Shutdown();  // zero torque, motors off, close
  } catch (const ag::drivers::DriverFault& fault) {
    // The driver has already commanded zero torque and motors off.
    std::printf("FAILED: driver fault: %s\n", fault.what());
    return 1;  // ~GalilEmulator() stops the emulator
  } catch (...) {
    driver->Shutdown();  // any other error: never leave the arm on its last torque
    throw;
  }
  const auto x = emulator.arm_state();
  const auto contacts = emulator.collisions();
  std::printf(
      "motors off at t = %.3f s, q = (%.3f, %.3f) rad, q' = (%.3f, %.3f) rad/s; "
      "%zu hard-stop contacts\n",
      simulator.get_context().get_time(), x[0], x[1], x[2], x[3], contacts.size());
  std::printf("loop: %s\n", driver->statistics().Summary().c_str());
  const bool ok = contacts.empty() && shut_down && emulator.motor_off(0) && emulator.motor_off(1) &&
                  !emulator.failed();
  emulator.Stop();  // closes the connections, stops its simulation
  if (!ok) std::printf("FAILED: a hard-stop contact, or the arm was not shut down cleanly\n");
  return ok ? 0 : 1;
}
