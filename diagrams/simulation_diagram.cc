#include "armguard/diagrams/simulation_diagram.h"

#include <cmath>
#include <stdexcept>

#include "armguard/diagrams/run_instruments.h"
#include "armguard/multibody/analytic_arm_plant.h"
#include "armguard/multibody/simbody_arm_plant.h"
#include "armguard/systems/framework/configuration_error.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/reference_trajectories.h"

namespace armguard::diagrams {
namespace {

[[noreturn]] void Reject(const std::string& field, double value, const std::string& accepted) {
  systems::RejectValue("SimulationOptions", field, value, accepted);
}

std::shared_ptr<const systems::Trajectory> ReferenceOf(const SimulationOptions& options) {
  if (options.reference) return options.reference;
  return std::make_shared<systems::PiecewisePolynomial>(systems::MakePaperReference());
}

/// The run's initial plant (and committed guard) state.
void InitialState(const SimulationOptions& options, const systems::Trajectory& reference,
                  std::array<double, 2>* q, std::array<double, 2>* v) {
  *q = options.initial_position;
  *v = options.initial_velocity;
  if (!options.initial_state_from_reference) return;
  Eigen::VectorXd value(2);
  reference.Eval(0.0, 0, value);
  *q = {value[0], value[1]};
  reference.Eval(0.0, 1, value);
  *v = {value[0], value[1]};
}

}  // namespace

const char* ToString(PlantKind kind) {
  return kind == PlantKind::kSimbody ? "simbody" : "analytic";
}

PlantKind PlantKindFromString(const std::string& name) {
  if (name == "simbody") return PlantKind::kSimbody;
  if (name == "analytic") return PlantKind::kAnalytic;
  throw std::invalid_argument("plant kind '" + name + "' is not accepted: 'simbody' or 'analytic'");
}

const std::vector<std::vector<std::string>>& LogValueNames() {
  static const std::vector<std::vector<std::string>> names = [] {
    std::vector<std::vector<std::string>> by_column(LogColumnNames().size());
    by_column.back() = {"TRACK", "LIMIT", "BRAKE", "OFF"};  // the mode, last column
    return by_column;
  }();
  return names;
}

const std::vector<std::string>& LogColumnNames() {
  static const std::vector<std::string> names = {"q1",  "q2",  "v1",   "v2",   "qd1",
                                                 "qd2", "qr1", "qr2",  "vr1",  "vr2",
                                                 "ar1", "ar2", "tau1", "tau2", "mode"};
  return names;
}

void Validate(const SimulationOptions& options) {
  if (!(std::isfinite(options.duration) && options.duration > 0.0)) {
    Reject("duration", options.duration, "finite and > 0 (s)");
  }
  if (!(std::isfinite(options.check_interval) && options.check_interval >= 0.0)) {
    Reject("check_interval", options.check_interval, "finite and >= 0 (0 = at step ends only)");
  }
  if (!(std::isfinite(options.log_period) && options.log_period >= 0.0)) {
    Reject("log_period", options.log_period, "finite and >= 0 (0 = at every check)");
  }
  if (options.reference && options.reference->size() != 2) {
    Reject("reference size", options.reference->size(), "2 (one per joint)");
  }
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(options.initial_position[i])) {
      Reject("initial_position[" + std::to_string(i) + "]", options.initial_position[i],
             "finite (rad)");
    }
    if (!std::isfinite(options.initial_velocity[i])) {
      Reject("initial_velocity[" + std::to_string(i) + "]", options.initial_velocity[i],
             "finite (rad/s)");
    }
  }
  if (!(std::isfinite(options.nominal_payload) && options.nominal_payload >= 0.0)) {
    Reject("nominal_payload", options.nominal_payload, "finite and >= 0 (kg)");
  }
  multibody::Validate(options.arm);
  multibody::Validate(options.limits);
  controllers::Validate(options.gains);
  systems::ValidateIntegratorSettings(options.integrator_settings);
  Validate(options.metrics);
}

ControllerDiagramOptions ControllerOptionsOf(const SimulationOptions& options) {
  ControllerDiagramOptions controller;
  controller.arm = options.arm;
  controller.limits = options.limits;
  controller.guard_enabled = options.guard_enabled;
  controller.guard = options.guard;
  controller.gains = options.gains;
  controller.nominal_payload = options.nominal_payload;
  // The hardware's schedule (each sample planned one period ahead), in the
  // loop: a simulation commits the plans a punctual hardware run commits.
  controller.guard_execution.scheduling = safety::GuardScheduling::kOneAhead;
  return controller;
}

SimulationDiagram MakeSimulationDiagram(const SimulationOptions& options) {
  Validate(options);
  SimulationDiagram result;
  result.reference_trajectory = ReferenceOf(options);
  systems::DiagramBuilder builder;

  const double preview = options.guard.period;
  auto* reference = builder.AddSystem(
      std::make_unique<systems::TrajectorySource>(result.reference_trajectory, preview));
  reference->set_name("reference");
  ControllerDiagramOptions controller_options = ControllerOptionsOf(options);
  InitialState(options, *result.reference_trajectory, &controller_options.initial_position,
               &controller_options.initial_velocity);
  auto* controller = builder.AddSystem(MakeControllerDiagram(controller_options));
  multibody::ArmPlantBase* plant = nullptr;
  if (options.plant == PlantKind::kSimbody) {
    plant = builder.AddSystem(std::make_unique<multibody::SimbodyArmPlant>(
        options.arm, options.limits, options.plant_options));
  } else {
    plant = builder.AddSystem(std::make_unique<multibody::AnalyticArmPlant>(
        options.arm, options.limits, options.plant_options));
  }
  plant->set_name("plant");

  builder.Connect(reference->get_stacked_output(), controller->GetInputPort("reference"));
  builder.Connect(reference->get_preview_output(), controller->GetInputPort("reference_preview"));
  if (options.guard_enabled) {
    builder.Connect(reference->get_far_preview_output(),
                    controller->GetInputPort("reference_far_preview"));
  }
  builder.Connect(plant->get_state_output_port(), controller->GetInputPort("measured"));
  builder.Connect(controller->GetOutputPort("torque"), plant->get_torque_input_port());

  const RunInstruments instruments =
      AddRunInstruments(&builder, options, plant->get_state_output_port(), *reference, *controller,
                        options.log_period, options.duration);

  result.diagram = builder.Build("simulation");
  result.controller = controller;
  result.plant = plant;
  result.reference = reference;
  result.recorder = instruments.recorder;
  result.monitor = instruments.monitor;
  return result;
}

std::unique_ptr<systems::Simulator> MakeSimulator(const SimulationDiagram& diagram,
                                                  const SimulationOptions& options) {
  auto simulator = std::make_unique<systems::Simulator>(*diagram.diagram);
  simulator->set_integrator(options.integrator, options.integrator_settings);
  simulator->set_check_interval(options.check_interval);
  // The guard's committed state was set to the same state when it was built.
  std::array<double, 2> q{}, v{};
  InitialState(options, *diagram.reference_trajectory, &q, &v);
  systems::Context& context = simulator->get_mutable_context();
  diagram.plant->SetState(&diagram.diagram->GetMutableSubsystemContext(*diagram.plant, &context),
                          {q[0], q[1]}, {v[0], v[1]});
  return simulator;
}

SimulationResult RunSimulation(const SimulationOptions& options) {
  const SimulationDiagram diagram = MakeSimulationDiagram(options);
  auto simulator = MakeSimulator(diagram, options);
  simulator->AdvanceTo(options.duration);
  const systems::Context& context = simulator->get_context();
  SimulationResult result;
  result.metrics =
      diagram.monitor->GetMetrics(diagram.diagram->GetSubsystemContext(*diagram.monitor, context));
  const systems::Context& plant_context =
      diagram.diagram->GetSubsystemContext(*diagram.plant, context);
  result.collisions = diagram.plant->GetCollisions(plant_context);
  result.saturation = diagram.plant->GetSaturation(plant_context);
  result.simulator = simulator->get_statistics();
  result.log =
      diagram.recorder->GetLog(diagram.diagram->GetSubsystemContext(*diagram.recorder, context));
  result.log.csv.reset();
  return result;
}

}  // namespace armguard::diagrams
