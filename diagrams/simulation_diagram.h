#pragma once
/// @file
/// The simulation diagram: reference -> controller subdiagram (guard +
/// computed-torque controller, controller_diagram.h) -> arm plant (Simbody
/// or closed form) -> recorder and run monitor; and RunSimulation(), which
/// builds it, runs it and returns the run's metrics. A library API: nothing
/// here prints.
///
///   +-----------+ stacked (6)   +------------+ torque  +-------+ state (4)
///   | reference |-------------->| controller |-------->| plant |-----+
///   | (T ahead) |-------------->| (subdiag.) |<--------|       |     |
///   +-----------+ preview (6)   +------------+ measured+-------+     |
///        | value (2)              | desired, mode, statistics        |
///        v                        v                                  v
///   +----------------------- log mux -> recorder (CSV) -----------------+
///   +----------------------- run monitor (metrics per step) ------------+
///
/// The recorder's columns (the CLI's log.csv) are
///   t,q1,q2,v1,v2,qd1,qd2,qr1,qr2,vr1,vr2,ar1,ar2,tau1,tau2,mode
/// (plant state; raw reference q; guarded reference q, q', q''; commanded
/// torque; mode 0 TRACK, 1 LIMIT, 2 BRAKE, 3 OFF).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "armguard/diagrams/controller_diagram.h"
#include "armguard/diagrams/run_metrics.h"
#include "armguard/diagrams/run_monitor.h"
#include "armguard/multibody/arm_plant_base.h"
#include "armguard/systems/analysis/integrator.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram.h"
#include "armguard/systems/primitives/recorder.h"
#include "armguard/systems/primitives/trajectory.h"
#include "armguard/systems/primitives/trajectory_source.h"

namespace armguard::diagrams {

/// Which plant integrates the arm.
enum class PlantKind {
  kSimbody,   ///< SimbodyArmPlant: the independent "truth" (about 17 us per derivative)
  kAnalytic,  ///< AnalyticArmPlant: the closed form (about 30 ns per derivative)
};

/// "simbody", "analytic".
const char* ToString(PlantKind kind);
/// Inverse of ToString; throws std::invalid_argument listing the names.
PlantKind PlantKindFromString(const std::string& name);

/// The recorder's column names after "t" (see the file comment).
const std::vector<std::string>& LogColumnNames();
/// How the recorder writes codes in the CSV: the mode column as TRACK,
/// LIMIT, BRAKE, OFF (RecorderSettings::value_names).
const std::vector<std::vector<std::string>>& LogValueNames();

/// Everything a simulated run needs.
struct SimulationOptions {
  /// The arm the plant simulates, with the payload it actually carries
  /// (arm.payload); the controller and guard see the same physical
  /// parameters with their own payload assumptions.
  multibody::ArmParameters arm;
  /// Mechanical limits (plant stops and collision witnesses) and the limits
  /// the guard plans inside.
  multibody::ArmLimits limits;
  /// The raw reference (size 2). Null: the paper's reference (51)-(52).
  std::shared_ptr<const systems::Trajectory> reference;
  /// Simulated time, s (> 0); the run starts at t = 0.
  double duration = 4.0;
  /// Initial plant state. When not set, the plant starts on the reference:
  /// q = qd(0), q' = qd'(0).
  bool initial_state_from_reference = true;
  /// Initial q, rad (finite), used when !initial_state_from_reference.
  std::array<double, 2> initial_position{};
  /// Initial q', rad/s (finite), used when !initial_state_from_reference.
  std::array<double, 2> initial_velocity{};

  /// The guard on (true) or off (the controller tracks the raw reference).
  bool guard_enabled = true;
  /// The guard's settings; its limits are replaced by `limits`.
  safety::GuardSettings guard;
  /// Gains of (4).
  controllers::ComputedTorqueGains gains;
  /// The payload the controller's model assumes, kg.
  double nominal_payload = 0.0;

  /// Which plant integrates the arm.
  PlantKind plant = PlantKind::kSimbody;
  /// The plant's hard stops at the mechanical limits (on by default).
  multibody::ArmPlantOptions plant_options;
  /// The integrator of the continuous state.
  systems::IntegratorKind integrator = systems::IntegratorKind::kCvodeBdf;
  /// rtol 1e-8, atol 1e-10, steps as long as the error control allows.
  systems::IntegratorSettings integrator_settings{1e-8, 1e-10, 0.0, 1000000};
  /// The longest gap between the checks of the run monitor, of the plant's
  /// torque saturation and of its joint-limit witnesses, s
  /// (Simulator::set_check_interval(): between step ends they see the
  /// integrator's interpolant, so that an excursion past a limit longer
  /// than this is recorded however long the steps are). Finite, >= 0 (0:
  /// at step ends only).
  double check_interval = 1e-3;

  /// Recorder: 0 logs at every check (every integrator step end and the
  /// checks between them), > 0 every log_period seconds.
  double log_period = 0.0;
  /// When not empty, the log streams to this CSV file as it is taken.
  std::string csv_path;
  /// Keep the log in memory too (SimulationResult::log). False: only the
  /// CSV file has it, and memory does not grow with the run's length.
  bool keep_log = true;
  /// How the metrics decide that a joint is on the reference.
  MetricsSettings metrics;
};

/// Throws std::invalid_argument naming the field unless the options are
/// usable (the parts each block validates itself are checked when built).
void Validate(const SimulationOptions& options);

/// The controller subdiagram's options as SimulationOptions specify them.
ControllerDiagramOptions ControllerOptionsOf(const SimulationOptions& options);

/// The built diagram and its blocks (pointers into `diagram`).
struct SimulationDiagram {
  std::unique_ptr<systems::Diagram> diagram;             ///< the whole diagram, "simulation"
  const systems::Diagram* controller = nullptr;          ///< the nested subdiagram
  const multibody::ArmPlantBase* plant = nullptr;        ///< the options' plant kind
  const systems::TrajectorySource* reference = nullptr;  ///< the run's reference
  const systems::Recorder* recorder = nullptr;           ///< the log (LogColumnNames())
  const RunMonitor* monitor = nullptr;                   ///< the run's metrics
  /// The reference the source plays: options.reference, or the paper's when
  /// that is null.
  std::shared_ptr<const systems::Trajectory> reference_trajectory;
};

/// Builds the diagram of the file comment (named "simulation"). Validates.
SimulationDiagram MakeSimulationDiagram(const SimulationOptions& options);

/// A Simulator for `diagram` (made from the same `options`) with the
/// options' integrator and the plant's initial state set; the guard's
/// committed state starts at the same state (set when it was built).
std::unique_ptr<systems::Simulator> MakeSimulator(const SimulationDiagram& diagram,
                                                  const SimulationOptions& options);

/// What a run produced.
struct SimulationResult {
  RunMetrics metrics;                                 ///< the run monitor's
  std::vector<multibody::CollisionEvent> collisions;  ///< from the plant's record
  multibody::SaturationRecord saturation;             ///< from the plant's record
  systems::SimulatorStatistics simulator;  ///< the Simulator's (steps, events, wall time)
  /// The recorder's log (columns LogColumnNames()).
  systems::VectorLog log;
};

/// Builds, simulates `options.duration` seconds and collects the result.
/// Throws what the blocks and the integrator throw (std::invalid_argument for
/// bad options, std::runtime_error for an integrator failure).
SimulationResult RunSimulation(const SimulationOptions& options);

}  // namespace armguard::diagrams
