#pragma once
/// @file
/// The hardware run for serial chains of N joints (issue 13): the chain
/// simulation's diagram (chain_simulation.h) with the Galil driver in place
/// of the plant, its N joints on N axes of one controller.
///
///   +-----------+ reference (3N)  +-------+ desired +----------+ torque +----------------+
///   | reference |---------------->| chain |-------->| computed |------->| GalilArmDriver |--+
///   | (T, 2T    |---------------->| guard |         | torque   |<-------| (N axes, over  |  |
///   |  ahead)   |---------------->|       |         +----------+measured|  Ethernet)     |  |
///   +-----------+ previews        +-------+                             +----------------+  |
///                                                                              state (2N) <-+
///
/// As the two-joint hardware run (hardware_diagram.h): the driver starts up
/// first and the guard's committed state is set to the measured state, so
/// the guard plans from where the arm is; the guard plans on a planner
/// thread by default (a late plan is replaced by the committed state's
/// verified stop, and counted); the run ends after its duration, on a stop
/// request (an interrupt), on a fault the driver survived or on a guard
/// fault, and every such end is the guard's controlled stop
/// (ChainIntervalGuard::RequestStop) until the arm is at rest
/// (still_window.h), then motors off. A DriverFault ends the run at once
/// (the link is gone or the controller took over); everything recorded
/// until then is kept.
///
/// The controller behind an N-joint arm runs the brake program generated
/// for it (ChainBrakeProgramOf, drivers/galil/chain_brake_program.h): a
/// lost link ends with the controller braking the arm to rest short of its
/// limits, then the motors off (docs/drivers.md, "Stops"). Start-up
/// refuses a controller that runs another program, or none
/// (require_brake_program).

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armguard/diagrams/chain_simulation.h"
#include "armguard/diagrams/hardware_diagram.h"
#include "armguard/drivers/galil/chain_brake_program.h"
#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/drivers/galil/realtime_priority.h"
#include "armguard/systems/safety/basic_guard_planner.h"
#include "armguard/systems/safety/chain_guard_model.h"

namespace armguard::diagrams {

/// What to run on the hardware.
struct ChainHardwareOptions {
  /// The arm: its joint limits are the guard's, and its payload the one the
  /// computed-torque controller assumes.
  multibody::SerialChain chain;
  safety::ChainGuardSettings guard;  ///< the guard's settings (period: the sample rate)
  bool guarded = true;               ///< false: the controller tracks the reference
  std::vector<double> kv;            ///< controller gains per joint, 1/s (kp = kv^2 / 4)
  std::shared_ptr<const systems::Trajectory> reference;  ///< N positions and their derivatives
  double duration = 8.0;                                 ///< s
  /// The start pose, rad (the driver defines the encoders from it). Empty:
  /// the reference at t = 0, each joint pulled 0.2 rad inside its limits,
  /// as the chain simulation starts.
  std::vector<double> initial_position;
  /// Host, port, axes (one per joint), timeouts, ... The driver's start
  /// pose and joint limits are set from the fields above (ChainDriverOptionsOf).
  drivers::GalilArmDriverOptions driver;
  /// True: the driver faults on a measured state a little beyond the
  /// chain's limits (ChainDriverOptionsOf). False: on driver's own
  /// position_lower, position_upper and max_speed as given (one per joint).
  bool driver_limits_from_chain = true;
  /// Start-up refuses a controller that does not run ChainBrakeProgramOf()
  /// (BRKID). False: any program, or none (a lost link is then the
  /// watchdog's motors off, category 0).
  bool require_brake_program = true;
  /// The guard keeps the controller's brake able to stop the arm short of
  /// its limits if the link is lost on any segment it commits
  /// (ChainGuardSettingsOf(): the condition for ChainBrakeProgramOf() with
  /// the allowances below). Only with require_brake_program and a guard.
  /// False: a lost link is braked from wherever the arm is, unverified.
  bool guard_keeps_brake = true;
  /// The tracking error the condition covers: rad ...
  double brake_position_allowance = 0.001;
  double brake_velocity_allowance = 0.02;  ///< ... and rad/s
  /// Controller time per line of the brake program, us (the emulator's
  /// assumption, GalilControllerModelOptions::program_line_us).
  double brake_line_us = 40.0;
  /// The controlled stop before the motors go off: its time constant, s
  /// (> 0)...
  double stop_time_constant = 0.1;
  /// ...until the plan and the arm are at rest below this, rad/s (> 0)...
  double stop_speed = 0.01;
  /// ...or for at most this long, s (>= 0).
  double stop_timeout = 2.0;
  /// How the guard plans: on a planner thread by default.
  safety::GuardExecution guard_execution{safety::GuardScheduling::kPlannerThread, {}, {}, 0.0};
  /// SCHED_FIFO priority and CPUs for the planner thread, applied when it
  /// starts (planner_thread_scheduling.h); nothing asked by default.
  drivers::ThreadScheduling planner_scheduling;
  /// Polled once per guard period: true ends the run with the controlled stop.
  std::function<bool()> stop_requested;
  /// Called at every sample, in order (the CLI streams its log from here).
  std::function<void(const ChainSample&)> on_sample;
  /// false: the result's `samples` stays empty (a long run in bounded
  /// memory; on_sample sees every sample).
  bool keep_samples = true;
};

/// What a run produced.
struct ChainHardwareResult {
  /// One entry per guard sample (measured q, v; plan; torque; mode), the
  /// stop's samples included (when keep_samples).
  std::vector<ChainSample> samples;
  long sample_count = 0;  ///< samples taken, the stop's included
  /// Each time a measured joint position went outside its limit (from the
  /// samples: the first sample outside, its speed there), in time order.
  std::vector<multibody::CollisionEvent> limit_crossings;
  std::vector<double> start_state;      ///< measured at start-up (q1..qN v1..vN)
  drivers::GalilLoopStatistics loop;    ///< the driver's cycle statistics
  std::vector<std::string> driver_log;  ///< start-up, shutdown, fault
  safety::PlannerStatistics planner;    ///< late samples, longest planning time
  /// What the system granted the planner thread (empty when nothing was
  /// asked, or without a guard).
  std::optional<drivers::ThreadSchedulingGranted> planner_scheduling;
  HardwareEnd end = HardwareEnd::kCompleted;  ///< why the run ended (hardware_diagram.h)
  std::string end_cause;                      ///< "" when completed
  double end_time = 0.0;                      ///< s, when an early end was decided
  bool faulted = false;                       ///< a DriverFault ended the run
  std::string fault;                          ///< its message
  bool motors_off_confirmed = false;          ///< after a fault
  bool shutdown_confirmed = false;            ///< zero command and MO acknowledged after the stop
  double stop_seconds = 0.0;                  ///< the controlled stop's duration, s
  bool stopped_at_rest = false;               ///< at rest before stop_timeout
  std::vector<double> speed_at_motors_off;    ///< each joint's mean |q'| over the last window
  /// Largest |tau_i| / tau_max_i the controller commanded, and per joint
  /// the largest |tau_i|, N m.
  double peak_torque_ratio = 0.0;
  multibody::JointVector<double> peak_torque{};
  double simulated_s = 0.0;  ///< time the run reached
};

/// The driver options `options` amount to: the start pose, and (with
/// driver_limits_from_chain) the limits a little beyond the guard's (2 % of
/// each range, 1.5 x the speeds).
drivers::GalilArmDriverOptions ChainDriverOptionsOf(const ChainHardwareOptions& options);

/// The controller's brake program for `run`: for its chain (the payload
/// its controller assumes, its joint limits as the hard stops), on its
/// driver's axes, aiming 0.02 rad inside the limits, with the 30 ms
/// heartbeat timeout of the hardware scenarios (a deployment may set its
/// own WDT: the identity leaves it out).
drivers::ChainBrakeProgram ChainBrakeProgramOf(const ChainHardwareOptions& run);

/// The guard's settings for `run`: run.guard, with the controller-brake
/// condition (safety::ChainGuardSettings::controller_brake) when
/// guard_keeps_brake and require_brake_program are set and run.guard has
/// none: the program's parameters (ChainControllerBrakeParametersOf()),
/// the allowances, the controller's gains and its payload (the chain's).
safety::ChainGuardSettings ChainGuardSettingsOf(const ChainHardwareOptions& run);

/// The emulated hardware for `run` (armguard-galil-sim and the tests): the
/// chain with its payload behind a DMC-40x0 with as many axes as the
/// highest axis letter needs, on run.driver's axes (the true scaling the
/// driver believes), hard stops at the chain's limits (touching one is a
/// contact), at rest at the run's start pose; for an arm under gravity
/// holding brakes of twice each joint's torque limit that slip at
/// 0.01 rad/s, with the implicit integrator their stiffness needs
/// (galil_servo_amplifier.h); its controller runs ChainBrakeProgramOf(run)
/// (the emulator generates it from the same chain, payload, axes and stops).
drivers::GalilEmulatorOptions ChainEmulatorOptionsOf(const ChainHardwareOptions& run);

/// Builds and runs the diagram of the file comment in real time, stops the
/// arm, shuts the driver down. Bad options throw (std::invalid_argument);
/// a DriverFault is caught and reported in the result.
ChainHardwareResult RunChainHardware(const ChainHardwareOptions& options);

}  // namespace armguard::diagrams
