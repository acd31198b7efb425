// The one place where a Scenario meets the diagrams: Scenario <->
// diagrams::SimulationOptions, and the run's metrics -> RunResult.
#include "armguard/cli/run_options.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>

#include "armguard/cli/presets.h"
#include "armguard/diagrams/plots.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/primitives/sinusoid_trajectory.h"
#include "armguard/systems/safety/guard_settings.h"

namespace armguard::cli {
namespace {

std::shared_ptr<const systems::Trajectory> MakeReference(const ReferenceSpec& reference) {
  switch (reference.type) {
    case ReferenceType::kPaper:
      return nullptr;  // the diagrams' default: (51)-(52)
    case ReferenceType::kKnots:
    case ReferenceType::kCsv: {
      const bool cubic = reference.velocities.size() == reference.knots.size();
      Eigen::MatrixXd knots(static_cast<int>(reference.knots.size()), cubic ? 5 : 3);
      for (std::size_t k = 0; k < reference.knots.size(); ++k) {
        const Knot& knot = reference.knots[k];
        knots.row(static_cast<int>(k)).head(3) << knot.t, knot.q[0], knot.q[1];
        if (cubic) {
          knots.row(static_cast<int>(k)).tail(2) << reference.velocities[k][0],
              reference.velocities[k][1];
        }
      }
      return std::make_shared<systems::PiecewisePolynomial>(
          cubic ? systems::MakeCubicHermiteTrajectory(knots, systems::KnotEnds::kHold)
                : systems::MakePiecewiseLinearTrajectory(knots, systems::KnotEnds::kHold));
    }
    case ReferenceType::kSinusoid: {
      std::vector<systems::SinusoidComponent> components(2);
      for (int i = 0; i < 2; ++i) {
        components[i] = {reference.offset[i], reference.amplitude[i], reference.frequency[i],
                         reference.phase[i]};
      }
      return std::make_shared<systems::SinusoidTrajectory>(std::move(components));
    }
  }
  throw std::logic_error("unknown reference type");
}

// The metrics (even of a run cut short) as the summary reports them.
}  // namespace

safety::GuardSettings GuardSettingsOf(const Scenario& s) {
  safety::GuardSettings g = s.guard;
  g.limits = s.limits;
  // The refinement is part of the budget: a smaller max_boxes bounds it.
  g.refinement_boxes = std::min(g.refinement_boxes, g.max_boxes);
  return g;
}

diagrams::SimulationOptions SimulationOptionsOf(const Scenario& s, const RunOutputs& outputs) {
  diagrams::SimulationOptions o;
  o.arm = s.arm;
  o.limits = s.limits;
  o.reference = MakeReference(s.reference);
  o.duration = s.simulation.duration;
  o.initial_state_from_reference = s.initial_state.on_reference;
  o.initial_position = s.initial_state.q;
  o.initial_velocity = s.initial_state.v;

  o.guard_enabled = s.guard.enabled;
  o.guard = GuardSettingsOf(s);

  o.gains.kv = s.controller.kv;
  o.gains.kp = s.controller.kp;
  o.nominal_payload = s.controller.payload;

  o.plant = s.simulation.plant;
  o.integrator = s.simulation.integrator;
  o.integrator_settings.rtol = s.simulation.rtol;
  o.integrator_settings.atol = s.simulation.atol;
  o.log_period = s.simulation.log_period;
  o.csv_path = outputs.log_csv;
  o.keep_log = false;  // the command reads only log.csv and the metrics
  return o;
}

Scenario ScenarioOf(const diagrams::SimulationOptions& o) {
  if (o.reference) {
    throw std::invalid_argument("ScenarioOf: only options with the paper's reference (null)");
  }
  Scenario s = DefaultScenario();
  s.arm = multibody::WithSlenderRodDefaults(o.arm);
  const auto paper = PresetArm(ArmPreset::kPaper);
  bool is_paper = paper.gravity == s.arm.gravity;
  for (int i = 0; i < 2; ++i) {
    const auto& a = paper.links[i];
    const auto& b = s.arm.links[i];
    is_paper = is_paper && a.mass == b.mass && a.length == b.length && a.com == b.com &&
               a.inertia == b.inertia;
  }
  s.preset = is_paper ? ArmPreset::kPaper : ArmPreset::kNone;
  s.limits = o.limits;
  s.reference = ReferenceSpec{};
  s.simulation.duration = o.duration;
  s.initial_state.on_reference = o.initial_state_from_reference;
  s.initial_state.q = o.initial_state_from_reference ? JointPair{0, 0} : o.initial_position;
  s.initial_state.v = o.initial_state_from_reference ? JointPair{0, 0} : o.initial_velocity;
  static_cast<safety::GuardSettings&>(s.guard) = o.guard;
  s.guard.enabled = o.guard_enabled;
  s.controller.kv = o.gains.kv;
  s.controller.kp = o.gains.kp;
  s.controller.payload = o.nominal_payload;
  s.simulation.plant = o.plant;
  s.simulation.integrator = o.integrator;
  s.simulation.rtol = o.integrator_settings.rtol;
  s.simulation.atol = o.integrator_settings.atol;
  s.simulation.log_period = o.log_period > 0 ? o.log_period : s.simulation.log_period;
  return s;
}

RunResult RunSimulationOptions(const diagrams::SimulationOptions& options,
                               diagrams::SimulationResult* detail,
                               const std::function<bool()>& stop_requested) {
  RunResult result;
  try {
    const diagrams::SimulationDiagram diagram = diagrams::MakeSimulationDiagram(options);
    auto simulator = diagrams::MakeSimulator(diagram, options);
    if (stop_requested) {
      simulator->set_monitor(
          [&stop_requested](const systems::Context&) { return !stop_requested(); });
    }
    // Whatever happens in the run, the metrics up to that point are kept.
    std::string failure;
    try {
      simulator->AdvanceTo(options.duration);
    } catch (const std::exception& e) {
      failure = e.what();
      if (failure.empty()) failure = "the simulation failed";
    }
    const systems::Context& context = simulator->get_context();
    const auto& plant_context = diagram.diagram->GetSubsystemContext(*diagram.plant, context);
    const diagrams::RunMetrics metrics = diagram.monitor->GetMetrics(
        diagram.diagram->GetSubsystemContext(*diagram.monitor, context));
    const auto collisions = diagram.plant->GetCollisions(plant_context);
    CollectRunResult(metrics, collisions, simulator->get_statistics(), &result);
    result.interrupted = simulator->stopped_by_monitor();
    if (detail) {
      detail->metrics = metrics;
      detail->collisions = collisions;
      detail->saturation = diagram.plant->GetSaturation(plant_context);
      detail->simulator = simulator->get_statistics();
    }
    if (!failure.empty()) {
      result.error = "at t = " + std::to_string(context.get_time()) + " s: " + failure;
    }
  } catch (const std::exception& e) {
    result.error = e.what();
  }
  result.status = Classify(result);
  return result;
}

void CollectRunResult(const diagrams::RunMetrics& m,
                      const std::vector<multibody::CollisionEvent>& collisions,
                      const systems::SimulatorStatistics& simulator, RunResult* r) {
  for (const auto& c : collisions) r->collisions.push_back({c.joint + 1, c.time, c.speed});
  double squares = 0.0;
  double time = 0.0;
  for (int i = 0; i < 2; ++i) {
    r->min_limit_distance[i] = std::min(m.min_distance_lower[i], m.min_distance_upper[i]);
    r->max_torque_ratio[i] = m.max_torque_ratio[i];
    r->max_plan_error[i] = m.max_plan_error[i];
    // One RMS over both joints, each weighted by the time its raw reference
    // spends inside the allowed range.
    if (std::isfinite(m.rms_tracking_error[i]) && m.time_reference_inside[i] > 0) {
      squares += m.rms_tracking_error[i] * m.rms_tracking_error[i] * m.time_reference_inside[i];
      time += m.time_reference_inside[i];
    }
  }
  r->rms_tracking_error = time > 0 ? std::sqrt(squares / time) : 0.0;
  r->guard.samples = m.guard_time.samples;
  r->guard.track = m.mode_samples[0];
  r->guard.limit = m.mode_samples[1];
  r->guard.brake = m.mode_samples[2];
  r->guard.faults = m.guard_fault_samples;  // -1 (null) with the guard off
  r->guard.brake_unverified = m.guard_brake_unverified_samples;
  r->guard.boxes_max = m.max_boxes_evaluated;
  r->guard.time_us_median = m.guard_time.median_us;
  r->guard.time_us_p99 = m.guard_time.p99_us;
  r->guard.time_us_max = m.guard_time.max_us;
  r->guard.time_us_total = m.guard_time.total_us;
  r->simulation.steps = simulator.steps;
  r->simulation.derivative_evaluations = simulator.derivative_evaluations;
  r->simulation.wall_s = simulator.wall_seconds;
  r->simulation.realtime_factor = simulator.achieved_realtime_rate();
  r->simulated_s = simulator.simulated_seconds;
  if (m.non_finite) {
    r->error =
        "a signal became NaN or infinite at t = " + std::to_string(m.first_non_finite_time) + " s";
  }
}

void ValidateForRun(const Scenario& scenario) {
  const diagrams::SimulationOptions options = SimulationOptionsOf(scenario, RunOutputs{});
  diagrams::Validate(options);
  safety::Validate(options.guard);
}

RunResult RunScenario(const Scenario& scenario, const RunOutputs& outputs) {
  return RunSimulationOptions(SimulationOptionsOf(scenario, outputs), nullptr,
                              outputs.stop_requested);
}

diagrams::PlotSettings PlotSettingsOf(const Scenario& scenario, const std::string& title) {
  diagrams::PlotSettings settings;
  settings.limits = scenario.limits;
  settings.length1 = scenario.arm.links[0].length;
  settings.length2 = scenario.arm.links[1].length;
  settings.title = title;
  return settings;
}

std::vector<std::string> PlotScenarioRun(const Scenario& scenario, const std::string& log_csv,
                                         const std::string& prefix, const std::string& title) {
  return diagrams::PlotRun(log_csv, prefix, PlotSettingsOf(scenario, title)).images;
}

}  // namespace armguard::cli
