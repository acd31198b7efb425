#include "armguard/diagrams/chain_simulation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "armguard/multibody/analytic_chain_plant.h"
#include "armguard/multibody/simbody_chain_plant.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/controllers/chain_computed_torque_controller.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/trajectory_source.h"
#include "armguard/systems/safety/chain_interval_guard.h"

namespace armguard::diagrams {
namespace {

std::unique_ptr<multibody::ChainPlantBase> MakePlant(const ChainSimulationOptions& options) {
  if (options.plant == ChainPlantKind::kAnalytic) {
    return std::make_unique<multibody::AnalyticChainPlant>(options.chain);
  }
  return std::make_unique<multibody::SimbodyChainPlant>(options.chain);
}

// The state at t = 0 (ChainSimulationOptions::q0, v0).
void InitialState(const ChainSimulationOptions& options, Eigen::VectorXd* q0, Eigen::VectorXd* v0) {
  const multibody::SerialChain& chain = options.chain;
  const int n = chain.size();
  q0->resize(n);
  v0->setZero(n);
  if (!options.q0.empty()) {
    if (static_cast<int>(options.q0.size()) != n || static_cast<int>(options.v0.size()) != n) {
      throw std::invalid_argument("ChainSimulationOptions: q0 and v0 need one value per joint");
    }
    for (int i = 0; i < n; ++i) {
      (*q0)[i] = options.q0[i];
      (*v0)[i] = options.v0[i];
    }
    return;
  }
  Eigen::VectorXd start(n);
  options.reference->Eval(0.0, 0, start);
  for (int i = 0; i < n; ++i) {
    const multibody::ChainJointLimits& l = chain.limits[i];
    (*q0)[i] = std::clamp(start[i], l.position_lower + 0.2, l.position_upper - 0.2);
  }
}

}  // namespace

ChainSimulationResult RunChainSimulation(const ChainSimulationOptions& options) {
  const multibody::SerialChain& chain = options.chain;
  const int n = chain.size();
  const double period = options.guard.period;
  systems::DiagramBuilder builder;
  auto* source =
      builder.AddSystem(std::make_unique<systems::TrajectorySource>(options.reference, period));
  const double believed =
      options.controller_payload >= 0.0 ? options.controller_payload : chain.payload;
  auto* controller = builder.AddSystem(
      std::make_unique<controllers::ChainComputedTorqueController>(chain, believed, options.kv));
  auto* plant = builder.AddSystem(MakePlant(options));
  const safety::ChainIntervalGuard* guard = nullptr;
  const systems::OutputPort* desired = &source->get_stacked_output();
  if (options.guarded) {
    guard = builder.AddSystem(std::make_unique<safety::ChainIntervalGuard>(chain, options.guard));
    builder.Connect(source->get_stacked_output(), guard->get_reference_input_port());
    builder.Connect(source->get_preview_output(), guard->get_reference_preview_input_port());
    builder.Connect(guard->get_desired_output_port(), controller->get_desired_input_port());
    desired = &guard->get_desired_output_port();
  } else {
    builder.Connect(source->get_stacked_output(), controller->get_desired_input_port());
  }
  builder.Connect(plant->get_state_output_port(), controller->get_measured_input_port());
  builder.Connect(controller->get_torque_output_port(), plant->get_torque_input_port());
  auto diagram = builder.Build("chain_simulation");
  systems::Simulator simulator(*diagram);
  simulator.set_integrator(options.integrator, {options.rtol, options.atol});
  simulator.set_check_interval(options.check_interval);

  Eigen::VectorXd q0, v0;
  InitialState(options, &q0, &v0);
  systems::Context& context = simulator.get_mutable_context();
  plant->SetState(&diagram->GetMutableSubsystemContext(*plant, &context), q0, v0);
  if (guard != nullptr) {
    multibody::JointVector<double> q_guard{}, v_guard{};
    for (int i = 0; i < n; ++i) {
      q_guard[i] = q0[i];
      v_guard[i] = v0[i];
    }
    guard->SetCommittedState(&diagram->GetMutableSubsystemContext(*guard, &context), q_guard,
                             v_guard);
  }

  // The systems whose outputs a sample reads, in the diagram's context.
  const auto output = [&](const systems::LeafSystem& system,
                          const systems::OutputPort& port) -> const Eigen::VectorXd& {
    return system.EvalOutput(diagram->GetSubsystemContext(system, simulator.get_context()),
                             port.get_index());
  };
  const systems::LeafSystem& desired_system =
      guard != nullptr ? static_cast<const systems::LeafSystem&>(*guard) : *source;

  ChainSimulationResult result;
  Eigen::VectorXd reference(n);
  ChainSample sample;
  const long samples = std::lround(options.duration / period);
  for (long k = 1; k <= samples; ++k) {
    if (options.stop_requested && options.stop_requested()) {
      result.interrupted = true;
      break;
    }
    const double t = k * period;
    simulator.AdvanceTo(t);
    sample.time = t;
    const Eigen::VectorXd& x = output(*plant, plant->get_state_output_port());
    const Eigen::VectorXd& plan = output(desired_system, *desired);
    const Eigen::VectorXd& torque = output(*controller, controller->get_torque_output_port());
    options.reference->Eval(t, 0, reference);
    for (int i = 0; i < n; ++i) {
      sample.q[i] = x[i];
      sample.v[i] = x[n + i];
      sample.reference[i] = reference[i];
      sample.plan_q[i] = plan[i];
      sample.plan_v[i] = plan[n + i];
      sample.plan_a[i] = plan[2 * n + i];
      sample.torque[i] = torque[i];
    }
    sample.mode = 0;
    if (guard != nullptr) {
      sample.mode = static_cast<int>(output(*guard, guard->get_mode_output_port())[0]);
      safety::ChainGuardState state;
      safety::ChainGuardStatistics statistics;
      guard->GetGuardState(diagram->GetSubsystemContext(*guard, simulator.get_context()), &state,
                           &statistics);
      sample.torque_enclosures = statistics.torque_enclosures;
      sample.budget_cut = statistics.budget_cut;
    }
    ++result.samples;
    result.simulated = t;
    if (options.on_sample) options.on_sample(sample);
    if (options.keep_samples) {
      result.time.push_back(t);
      result.q.push_back(sample.q);
      result.reference.push_back(sample.reference);
      result.plan.push_back(sample.plan_q);
      result.mode.push_back(sample.mode);
    }
  }
  const systems::Context& plant_context =
      diagram->GetSubsystemContext(*plant, simulator.get_context());
  result.collisions = plant->GetCollisions(plant_context);
  const multibody::ChainSaturationRecord& saturation = plant->GetSaturation(plant_context);
  for (int i = 0; i < n; ++i) {
    result.peak_torque[i] = saturation.peak_request[i];
    result.peak_torque_ratio =
        std::max(result.peak_torque_ratio, saturation.peak_request[i] / chain.limits[i].torque);
  }
  return result;
}

}  // namespace armguard::diagrams
