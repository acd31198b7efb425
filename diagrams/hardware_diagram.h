#pragma once
/// @file
/// The hardware diagram: the simulation diagram (simulation_diagram.h) with
/// the Galil driver in place of the plant. The reference, the controller
/// subdiagram (guard + computed-torque controller, unchanged), the recorder
/// (same columns as the simulation's log) and the run monitor are the same;
/// the Simulator paces the run at realtime rate 1.0.
///
///   +-----------+ stacked (6)   +------------+ torque  +----------------+
///   | reference |-------------->| controller |-------->| GalilArmDriver |--+
///   | (T ahead) |-------------->| (subdiag.) |<--------| (the arm, over |  |
///   +-----------+ preview (6)   +------------+ measured|  Ethernet)     |  |
///        |                          |                  +----------------+  |
///        v                          v                                      v
///   +------------------ log mux -> recorder (CSV), run monitor ------------+
///
/// The arm starts at rest where it is (the driver defines the encoders'
/// positions from the known start pose), and ends at rest: after the run's
/// duration the guard follows its controlled stop, verified like the run,
/// until the arm is at rest, and only then the motors go off (a real arm
/// with its motors off coasts, into a hard stop if it is fast enough). RunHardware() starts the
/// driver first and sets the guard's committed state to the measured state
/// (IntervalGuard::SetCommittedState), so the guard plans from where the
/// arm really is, not from where the scenario says it should be. A
/// DriverFault ends the run: RunHardware() keeps the log and metrics up to
/// it, the loop statistics and the driver's log, and reports the fault.

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armguard/diagrams/simulation_diagram.h"
#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/drivers/galil/realtime_priority.h"

namespace armguard::diagrams {

/// A hardware run: the simulation's options (arm, limits, reference,
/// duration, guard, gains, log; the plant and integrator fields are unused)
/// and the driver's.
struct HardwareOptions {
  /// The run: arm, limits, reference, duration, guard, gains, log.
  SimulationOptions run;
  /// Host, port, scaling, timeouts, ... The driver's start pose
  /// (initial_position) and joint limits are taken from `run` (the start
  /// pose is the reference at t = 0 when run.initial_state_from_reference,
  /// else run.initial_position); the driver's limits are run.limits'
  /// positions and speeds.
  drivers::GalilArmDriverOptions driver;
  /// The stop before the motors go off, after run.duration: the guard's
  /// controlled stop (safety/controlled_stop.h) with this time constant, s
  /// (> 0), verified as the run was...
  double stop_time_constant = 0.1;
  /// ...until every joint's planned speed, and its measured mean speed over
  /// the last 0.1 s, is below this, rad/s (> 0)...
  double stop_speed = 0.01;
  /// ...or for at most this long, s (>= 0; 0 turns the motors off at once).
  double stop_timeout = 2.0;
  /// How the guard plans: on a planner thread by default (the loop never
  /// waits for a sample); the hooks place the thread or inject delays.
  safety::GuardExecution guard_execution{safety::GuardScheduling::kPlannerThread, {}, {}, 0.0};
  /// Polled between guard periods (and during the stop): true ends the run
  /// early with the controlled stop (e.g. after SIGINT). Empty: never.
  std::function<bool()> stop_requested;
  /// SCHED_FIFO priority and CPUs for the guard's planner thread, applied
  /// when it starts (drivers/galil/realtime_priority.h); nothing asked by
  /// default.
  drivers::ThreadScheduling planner_scheduling;
};

/// Why a hardware run stopped (the stop itself is the same controlled stop
/// in every case but kDriverFault).
enum class HardwareEnd {
  kCompleted,      ///< the scenario's duration ran out
  kInterrupted,    ///< stop_requested() (a signal)
  kSurvivedFault,  ///< the driver survived a fault (driver.has_pending_fault())
  kGuardFault,     ///< the guard reported a fault (GuardFault bits)
  kDriverFault,    ///< a DriverFault ended the run at once (faulted)
};

/// "completed", "interrupted", "driver fault (survived)", "guard fault",
/// "driver fault".
const char* ToString(HardwareEnd end);

/// The built diagram and its blocks (pointers into `diagram`).
struct HardwareDiagram {
  std::unique_ptr<systems::Diagram> diagram;  ///< the whole diagram, "hardware"
  /// The controller subdiagram (guard or bypass + computed torque).
  const systems::Diagram* controller = nullptr;
  const drivers::GalilArmDriver* driver = nullptr;       ///< the arm, in the plant's place
  const systems::TrajectorySource* reference = nullptr;  ///< the run's reference
  const systems::Recorder* recorder = nullptr;           ///< the CSV log (LogColumnNames())
  const RunMonitor* monitor = nullptr;                   ///< the run's metrics
  /// The reference the source plays: run.reference, or the paper's when
  /// that is null.
  std::shared_ptr<const systems::Trajectory> reference_trajectory;
};

/// The driver options `options` amount to (start pose and limits from run).
drivers::GalilArmDriverOptions DriverOptionsOf(const HardwareOptions& options);

/// Throws std::invalid_argument naming the field unless the options are
/// usable (the run's, and the stop's fields; the driver validates its own).
void Validate(const HardwareOptions& options);

/// Builds the diagram of the file comment (named "hardware"). Validates.
/// Does not connect: the driver starts up when the run initializes.
HardwareDiagram MakeHardwareDiagram(const HardwareOptions& options);

/// What a hardware run produced.
struct HardwareResult {
  RunMetrics metrics;                      ///< the run monitor's, up to the end or the fault
  systems::SimulatorStatistics simulator;  ///< the Simulator's (steps, events, realtime lag)
  systems::VectorLog log;                  ///< columns LogColumnNames(), up to the end or the fault
  /// Each time the measured position of a joint went outside its limits
  /// (from the log: time of the first sample outside, speed there).
  std::vector<multibody::CollisionEvent> limit_crossings;
  /// The measured state the guard started from (q1 q2 v1 v2), and the
  /// controller's clock then (s).
  std::array<double, 4> start_state{};
  drivers::GalilLoopStatistics loop;    ///< the driver's cycle statistics
  std::vector<std::string> driver_log;  ///< start-up, shutdown, fault
  bool faulted = false;                 ///< a DriverFault ended the run (start-up included)
  /// Why the run ended.
  HardwareEnd end = HardwareEnd::kCompleted;
  /// What caused an early end, for the log and the summary ("" when
  /// completed): the survived fault's or guard fault's message.
  std::string end_cause;
  /// Simulated time the early end was decided (the stop started), s.
  double end_time = 0.0;
  /// The guard's planner thread: late samples, longest planning time.
  safety::PlannerStatistics planner;
  /// What the system granted the planner thread (empty when nothing was
  /// asked, or without a guard).
  std::optional<drivers::ThreadSchedulingGranted> planner_scheduling;
  /// Deadline misses of the driver's cycles during the stop.
  long stop_deadline_misses = 0;
  /// Wall time of the stop, s (simulated time is stop_seconds).
  double stop_wall_seconds = 0.0;
  /// The fault's kind (meaningful only when `faulted`).
  drivers::DriverFaultKind fault_kind = drivers::DriverFaultKind::kTimeout;
  std::string fault;                  ///< the DriverFault's message
  bool motors_off_confirmed = false;  ///< after a fault
  /// Shutdown() acknowledged (zero command and motors off) after a run that
  /// did not fault.
  bool shutdown_confirmed = false;
  /// The stop before the motors went off: how long it took, s (simulated
  /// time after run.duration; 0 without a guard).
  double stop_seconds = 0.0;
  /// Whether the arm came to rest (below stop_speed) before stop_timeout.
  bool stopped_at_rest = false;
  /// Each joint's measured mean speed over the last still window (up to
  /// 0.1 s) when the motors went off, rad/s (without a guard: |q'| of the
  /// last measurement).
  std::array<double, 2> speed_at_motors_off{};
  double simulated_s = 0.0;  ///< time the run reached (the fault's, if any)
};

/// Builds, runs options.run.duration seconds in real time against the
/// controller, stops the arm (the guard's controlled stop, at most
/// stop_timeout more seconds, logged), shuts the driver down, and collects
/// the result. A DriverFault
/// (start-up included) is caught and reported in the result (faulted), with
/// everything recorded until then; other errors (bad options) throw, and any
/// other error during the run shuts the driver down before it propagates.
HardwareResult RunHardware(const HardwareOptions& options);

/// Each entry of a joint's logged position (columns LogColumnNames(): q1 q2
/// v1 v2 first) into the region outside `limits`, in joint then time order;
/// kUpper/kLower says which side, speed is |q_i'| at that sample.
std::vector<multibody::CollisionEvent> LimitCrossings(const systems::VectorLog& log,
                                                      const multibody::ArmLimits& limits);

}  // namespace armguard::diagrams
