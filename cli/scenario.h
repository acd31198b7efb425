#pragma once
/// @file
/// Scenario: everything one run of the `armguard` command needs, as read
/// from a scenario file (scenario_parser.h) with every default filled in.
/// Plain data; the file format's sections map one to one onto the structs
/// below (issue 5 is the contract for the names).
///
///   arm:            links [{mass, length, com, inertia}] x2 | preset, gravity, payload
///   limits:         position [[lo, hi]] x2, velocity x2, torque x2
///   reference:      type paper | knots | sinusoid | csv, knots [[t, q1, q2], ...],
///                   file (csv: t,q1,q2[,v1,v2]), offset, amplitude, frequency,
///                   phase (x2 each)
///   guard:          enabled, period, margin, lambda, epsilon, max_boxes,
///                   check path | paper, payload [lo, hi], torque_reserve
///   controller:     kv x2, kp x2, payload
///   simulation:     duration, plant simbody | analytic,
///                   integrator cvode_bdf | cvode_adams | arkode_dp5,
///                   rtol, atol, log_period
///   initial_state:  reference | {q x2, v x2}
///   hardware:       address, period, cycle_timeout_ms, setup_timeout_ms,
///                   connect_timeout_ms, max_late_cycles, max_lateness_ms,
///                   velocity_source differentiated | tv, define_positions,
///                   require_watchdog, heartbeat_every,
///                   axes [{axis, counts_per_radian, amplifier_gain,
///                   torque_constant, direction, position_offset,
///                   voltage_offset, voltage_limit}] x2,
///                   stop {time_constant, speed, timeout}
///                   (used by `armguard hardware` only)

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "armguard/diagrams/simulation_diagram.h"
#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/multibody/arm_parameters.h"
#include "armguard/systems/analysis/integrator.h"
#include "armguard/systems/safety/guard_settings.h"

namespace armguard::cli {

/// Two values, one per joint.
using JointPair = std::array<double, 2>;

/// The arm presets a scenario may name instead of giving links.
enum class ArmPreset {
  kNone,      ///< links given explicitly
  kPaper,     ///< the paper's horizontal arm (docs/method.md section 6)
  kVertical,  ///< the experimental arm's two axes in a vertical plane
};

/// The shape of the reference trajectory.
enum class ReferenceType {
  kPaper,     ///< "paper": the paper's reference (51)-(52)
  kKnots,     ///< "knots": piecewise linear through `knots`
  kSinusoid,  ///< "sinusoid": one sinusoid per joint
  kCsv        ///< "csv": a recorded reference in `file` (reference_csv.h)
};

/// One knot of a piecewise-linear reference: time (s) and both angles (rad).
struct Knot {
  double t = 0.0;  ///< s, >= 0
  JointPair q{};   ///< rad
};

/// The raw reference the guard filters. Only the fields of `type` are used.
struct ReferenceSpec {
  ReferenceType type = ReferenceType::kPaper;  ///< which shape (and fields)
  /// kKnots and kCsv: at least two, times strictly increasing from t >= 0;
  /// the reference holds the first knot before it and the last knot after
  /// it.
  std::vector<Knot> knots;
  /// kCsv: the file (an absolute path once read) ...
  std::string file;
  /// ... and the velocity at each knot when the file gives them (then the
  /// reference is a cubic through each knot's position and velocity); empty:
  /// straight segments, as for kKnots.
  std::vector<JointPair> velocities;
  /// kSinusoid: q_i(t) = offset_i + amplitude_i sin(2 pi frequency_i t + phase_i).
  JointPair offset{0.0, 0.0};       ///< rad
  JointPair amplitude{2.5, 2.5};    ///< rad, >= 0
  JointPair frequency{0.15, 0.15};  ///< Hz
  JointPair phase{0.0, 0.0};        ///< rad
};

/// The interval guard as the scenario gives it: the library's settings
/// (the file sets period, margin, lambda, epsilon, max_boxes, check_method
/// as "check", payload_lower/upper as "payload", torque_reserve; the rest
/// keep their defaults) and whether the guard runs at all. `limits` and
/// `controller_brake` are not the scenario's: GuardSettingsOf
/// (run_options.h) fills them from Scenario::limits and the hardware run.
/// The payload interval defaults to the arm's payload, [payload, payload].
struct GuardSpec : safety::GuardSettings {
  bool enabled = true;  ///< false: the controller tracks the raw reference
};

/// The computed-torque controller (4): gains and its model's payload.
struct ControllerSpec {
  JointPair kv{20.0, 20.0};    ///< 1/s, > 0
  JointPair kp{100.0, 100.0};  ///< 1/s^2, > 0; default kv^2 / 4 (7)
  double payload = 0.0;        ///< kg the controller's model assumes; default arm.payload
};

/// The simulation: length, plant, integrator and logging.
struct SimulationSpec {
  double duration = 4.0;                                                    ///< s, > 0
  diagrams::PlantKind plant = diagrams::PlantKind::kSimbody;                ///< which plant
  systems::IntegratorKind integrator = systems::IntegratorKind::kCvodeBdf;  ///< which integrator
  double rtol = 1e-8;                                                       ///< in (0, 1)
  double atol = 1e-10;                                                      ///< > 0
  double log_period = 0.01;                                                 ///< s, in (0, duration]
};

/// The state at t = 0: on the reference with its velocity, or given.
struct InitialStateSpec {
  bool on_reference = true;  ///< start on the reference at t = 0 (q, v unused)
  JointPair q{0.0, 0.0};     ///< rad (only when !on_reference)
  JointPair v{0.0, 0.0};     ///< rad/s (only when !on_reference)
};

/// The stop before the motors go off (diagrams::HardwareOptions stop_*).
struct HardwareStopSpec {
  double time_constant = 0.1;  ///< s, > 0: the controlled stop's time constant
  double speed = 0.01;         ///< rad/s, > 0: at rest below this
  double timeout = 2.0;        ///< s, in [0, 60]: longest stop
};

/// What start-up refuses (drivers::GalilArmDriverOptions start_*,
/// require_sole_client).
struct HardwareStartSpec {
  double speed = 0.02;  ///< rad/s, > 0: the arm must be slower than this at start-up
  /// s, in (0, 1]: between the speed check's two position reads (key "interval")
  double speed_interval = 0.05;
  /// When the encoders are compared with the start pose (file names "auto",
  /// "required", "off").
  drivers::GalilStartPoseCheck pose_check = drivers::GalilStartPoseCheck::kAuto;
  double pose_tolerance = 0.01;  ///< rad, > 0: largest |q - start pose| accepted
  bool sole_client = true;       ///< refuse when another client is on the controller (TH)
};

/// Which keys hardware.controller_brake takes: the two-link arm's (its
/// brake program, drivers/galil/watchdog.dmc, has the timing the keys set)
/// or a chain's (its generated program, drivers/galil/chain_brake_program.h,
/// fixes its own timing: guard_keeps and the allowances only).
enum class ControllerBrakeKeys { kTwoLink, kChain };

/// The controller's own brake for a lost link (drivers/galil/watchdog.dmc)
/// and the condition the guard keeps for it (docs/method.md section 7):
/// hardware.controller_brake. The controller's program must hold the
/// constants these give (start-up compares them).
struct HardwareControllerBrakeSpec {
  /// The guard commits only segments from which the controller's brake
  /// stops the arm short of the limits if the link is lost on them.
  bool guard_keeps = true;
  double watchdog_ms = 30.0;  ///< the program's heartbeat timeout WDT, ms, in (0, 10000]
  double loop_ms = 4.0;       ///< one pass of the program's loop, ms, in (0, 1000]
  double margin = 0.02;       ///< rad, in [0, 0.5): the brake's targets inside the limits
  /// How far the arm may be from the guard's plan (tracking error): rad,
  /// >= 0 ...
  double position_allowance = 0.001;
  double velocity_allowance = 0.02;  ///< ... and rad/s, >= 0
  /// The most the controller's feedback adds to the plan's torque, Nm per
  /// joint (>= 0); unset (empty): from the allowances and the controller's
  /// gains (diagrams::FeedbackTorqueBound).
  std::optional<JointPair> feedback_torque;
};

/// The arm's Galil controller as `armguard hardware` drives it
/// (drivers::GalilArmDriverOptions, diagrams::HardwareOptions). `armguard
/// simulate` validates it and ignores it. The defaults are the driver's and
/// the hardware diagram's (tests/cli/scenario_parser_test.cc checks that).
struct HardwareSpec {
  /// True when the file has a hardware section. Only then does the
  /// scenario claim to describe hardware: the checks that tie the section
  /// to the rest of the scenario (torque coverage, an initial state at
  /// rest, ...) apply, and ScenarioToYaml writes the section as keys (else
  /// as a comment showing the defaults `armguard hardware` would use).
  bool given = false;
  std::string address;                 ///< "HOST:PORT"; empty: the --address flag must give it
  double period = 0.001;               ///< s, servo loop period, in (0, 1]
  double cycle_timeout_ms = 10.0;      ///< each command of a cycle, (0, 10000]
  double setup_timeout_ms = 500.0;     ///< start-up / shutdown commands, (0, 60000]
  double connect_timeout_ms = 2000.0;  ///< TCP connect, (0, 60000]
  int max_late_cycles = 10;            ///< late cycles in a row that are a fault, [1, 10^6]
  /// A cycle this far behind its schedule is a fault, however many late
  /// cycles in a row are allowed; (0, 60000]
  double max_lateness_ms = 100.0;
  /// Where the joint velocities come from.
  /// Where the joint velocities come from (file names "differentiated", "tv").
  drivers::GalilVelocitySource velocity_source =
      drivers::GalilVelocitySource::kDifferentiatedPositions;
  bool define_positions = true;  ///< DP at start-up from the start pose
  bool require_watchdog = true;  ///< start-up fails without the watchdog program
  int heartbeat_every = 10;      ///< cycles between heartbeats, [1, 10^6]
  /// Joint j on axes[j], one per joint (drivers::GalilAxisScaling;
  /// DefaultGalilAxes() for two joints, drivers::GalilAxesForTorques() for
  /// a chain's).
  std::vector<drivers::GalilAxisScaling> axes = {drivers::DefaultGalilAxes()[0],
                                                 drivers::DefaultGalilAxes()[1]};
  HardwareStopSpec stop;                         ///< the stop before the motors go off
  HardwareStartSpec start;                       ///< what start-up refuses
  HardwareControllerBrakeSpec controller_brake;  ///< the controller's brake
};

/// One fully resolved scenario: no field is left to a later default.
struct Scenario {
  /// The preset the arm and the default limits came from (informational;
  /// `arm` and `limits` always hold the resolved values).
  ArmPreset preset = ArmPreset::kPaper;
  multibody::ArmParameters arm;    ///< com / inertia resolved (never < 0)
  multibody::ArmLimits limits;     ///< positions, speeds, torques
  ReferenceSpec reference;         ///< the raw reference
  GuardSpec guard;                 ///< the interval guard
  ControllerSpec controller;       ///< the computed-torque controller
  SimulationSpec simulation;       ///< length, plant, integrator, log
  InitialStateSpec initial_state;  ///< the state at t = 0
  HardwareSpec hardware;           ///< the Galil controller (hardware runs)
};

/// Position and velocity of both joints at one instant.
struct JointState {
  JointPair q{};  ///< rad
  JointPair v{};  ///< rad/s
};

/// The reference's position and velocity at time t (closed forms of the
/// three reference types; the paper's is (51)-(52)).
JointState EvaluateReference(const ReferenceSpec& reference, double t);

/// The state the run starts from: the reference's at t = 0, or the given one.
JointState InitialState(const Scenario& scenario);

/// The paper's scenario with every default: the paper arm with high
/// capacity, reference (51)-(52), the guard on at T = 0.01 s.
Scenario DefaultScenario();

/// Stable names used in scenario files and summaries: "none", "paper",
/// "vertical".
const char* ToString(ArmPreset preset);
/// "paper", "knots", "sinusoid".
const char* ToString(ReferenceType type);

}  // namespace armguard::cli
