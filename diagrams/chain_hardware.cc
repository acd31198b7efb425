#include "armguard/diagrams/chain_hardware.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "armguard/diagrams/chain_brake_condition.h"
#include "armguard/diagrams/limit_crossing_record.h"
#include "armguard/diagrams/planner_thread_scheduling.h"
#include "armguard/diagrams/still_window.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/controllers/chain_computed_torque_controller.h"
#include "armguard/systems/framework/configuration_error.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/trajectory_source.h"
#include "armguard/systems/safety/chain_interval_guard.h"

namespace armguard::diagrams {
namespace {

void Validate(const ChainHardwareOptions& options) {
  multibody::Validate(options.chain);
  auto reject = [](const char* field, double value, const char* accepted) {
    systems::RejectValue("ChainHardwareOptions", field, value, accepted);
  };
  if (!options.reference) {
    throw systems::ConfigurationError("ChainHardwareOptions", "reference", "null",
                                      "a trajectory of the chain's joints");
  }
  if (!(std::isfinite(options.duration) && options.duration > 0.0)) {
    reject("duration", options.duration, "finite and > 0 (s)");
  }
  ValidateStopSettings("ChainHardwareOptions", options.stop_time_constant, options.stop_speed,
                       options.stop_timeout);
  const std::size_t n = options.chain.joints.size();
  if (!options.initial_position.empty() && options.initial_position.size() != n) {
    throw systems::ConfigurationError(
        "ChainHardwareOptions", "initial_position",
        std::to_string(options.initial_position.size()) + " entries",
        "empty (from the reference) or one per joint (" + std::to_string(n) + ")");
  }
  if (options.driver.axes.size() != n) {
    throw systems::ConfigurationError("ChainHardwareOptions", "driver.axes",
                                      std::to_string(options.driver.axes.size()) + " axes",
                                      "one per joint of the chain (" + std::to_string(n) + ")");
  }
}

// Every joint's planned speed below `speed`.
bool PlanAtRest(const multibody::JointVector<double>& plan_v, int joints, double speed) {
  return std::all_of(plan_v.begin(), plan_v.begin() + joints,
                     [&](double v) { return std::abs(v) < speed; });
}

// The built diagram and the blocks a run reads.
struct ChainHardwareDiagram {
  std::unique_ptr<systems::Diagram> diagram;
  const systems::TrajectorySource* source = nullptr;
  const safety::ChainIntervalGuard* guard = nullptr;  // null when unguarded
  const controllers::ChainComputedTorqueController* controller = nullptr;
  const drivers::GalilArmDriver* driver = nullptr;
};

ChainHardwareDiagram MakeChainHardwareDiagram(const ChainHardwareOptions& options,
                                              const safety::GuardExecution& execution) {
  ChainHardwareDiagram built;
  const multibody::SerialChain& chain = options.chain;
  systems::DiagramBuilder builder;
  auto* source = builder.AddSystem(
      std::make_unique<systems::TrajectorySource>(options.reference, options.guard.period));
  auto* controller = builder.AddSystem(std::make_unique<controllers::ChainComputedTorqueController>(
      chain, chain.payload, options.kv));
  auto* driver =
      builder.AddSystem(std::make_unique<drivers::GalilArmDriver>(ChainDriverOptionsOf(options)));
  driver->set_name("driver");
  if (options.guarded) {
    auto* guard = builder.AddSystem(std::make_unique<safety::ChainIntervalGuard>(
        chain, ChainGuardSettingsOf(options), multibody::JointVector<double>{},
        multibody::JointVector<double>{}, execution));
    builder.Connect(source->get_stacked_output(), guard->get_reference_input_port());
    builder.Connect(source->get_preview_output(), guard->get_reference_preview_input_port());
    if (guard->plans_ahead()) {
      builder.Connect(source->get_far_preview_output(),
                      guard->get_reference_far_preview_input_port());
    }
    builder.Connect(guard->get_desired_output_port(), controller->get_desired_input_port());
    built.guard = guard;
  } else {
    builder.Connect(source->get_stacked_output(), controller->get_desired_input_port());
  }
  builder.Connect(driver->get_state_output_port(), controller->get_measured_input_port());
  builder.Connect(controller->get_torque_output_port(), driver->get_torque_input_port());
  built.diagram = builder.Build("chain_hardware");
  built.source = source;
  built.controller = controller;
  built.driver = driver;
  return built;
}

// Reads one sample of the run at the context's time into `sample`.
class ChainSampler {
 public:
  ChainSampler(const ChainHardwareDiagram& built, const ChainHardwareOptions& options)
      : built_(built), options_(options), reference_(options.chain.size()) {}

  void Read(const systems::Context& root, ChainSample* sample) {
    const int n = options_.chain.size();
    const auto output = [&](const systems::LeafSystem& system,
                            const systems::OutputPort& port) -> const Eigen::VectorXd& {
      return system.EvalOutput(built_.diagram->GetSubsystemContext(system, root), port.get_index());
    };
    const Eigen::VectorXd& x = built_.driver->last_measurement();
    const Eigen::VectorXd& plan =
        built_.guard != nullptr ? output(*built_.guard, built_.guard->get_desired_output_port())
                                : output(*built_.source, built_.source->get_stacked_output());
    const Eigen::VectorXd& torque =
        output(*built_.controller, built_.controller->get_torque_output_port());
    const double t = root.get_time();
    options_.reference->Eval(t, 0, reference_);
    sample->time = t;
    for (int i = 0; i < n; ++i) {
      sample->q[i] = x[i];
      sample->v[i] = x[n + i];
      sample->reference[i] = reference_[i];
      sample->plan_q[i] = plan[i];
      sample->plan_v[i] = plan[n + i];
      sample->plan_a[i] = plan[2 * n + i];
      sample->torque[i] = torque[i];
    }
    sample->mode = 0;
    if (built_.guard != nullptr) {
      sample->mode =
          static_cast<int>(output(*built_.guard, built_.guard->get_mode_output_port())[0]);
      built_.guard->GetGuardState(built_.diagram->GetSubsystemContext(*built_.guard, root), &state_,
                                  &statistics_);
      sample->torque_enclosures = statistics_.torque_enclosures;
      sample->budget_cut = statistics_.budget_cut;
      sample->brake_unverified = statistics_.brake_unverified;
    }
  }

  const safety::ChainGuardStatistics& statistics() const { return statistics_; }

 private:
  const ChainHardwareDiagram& built_;
  const ChainHardwareOptions& options_;
  Eigen::VectorXd reference_;
  safety::ChainGuardState state_;
  safety::ChainGuardStatistics statistics_;
};

}  // namespace

drivers::GalilArmDriverOptions ChainDriverOptionsOf(const ChainHardwareOptions& options) {
  drivers::GalilArmDriverOptions driver = options.driver;
  const multibody::SerialChain& chain = options.chain;
  const int n = chain.size();
  driver.initial_position = options.initial_position;
  if (driver.initial_position.empty()) {
    Eigen::VectorXd start(n);
    options.reference->Eval(0.0, 0, start);
    driver.initial_position.resize(n);
    for (int j = 0; j < n; ++j) {
      const multibody::ChainJointLimits& l = chain.limits[j];
      driver.initial_position[j] =
          std::clamp(start[j], l.position_lower + 0.2, l.position_upper - 0.2);
    }
  }
  if (options.require_brake_program) {
    driver.expected_brake_program_id = ChainBrakeProgramOf(options).id;
  }
  if (!options.driver_limits_from_chain) return driver;
  driver.position_lower.resize(n);
  driver.position_upper.resize(n);
  driver.max_speed.resize(n);
  // A little beyond the limits, as for two joints (hardware_diagram.cc):
  // the arm follows the guard's plan within the tracking error; the driver
  // stops a run that has clearly left them.
  for (int j = 0; j < n; ++j) {
    const multibody::ChainJointLimits& l = chain.limits[j];
    const double range = l.position_upper - l.position_lower;
    driver.position_lower[j] = l.position_lower - 0.02 * range;
    driver.position_upper[j] = l.position_upper + 0.02 * range;
    driver.max_speed[j] = 1.5 * l.velocity;
  }
  return driver;
}

drivers::ChainBrakeProgram ChainBrakeProgramOf(const ChainHardwareOptions& run) {
  return drivers::MakeChainBrakeProgram(
      run.chain, drivers::MakeChainBrakeConstants(run.chain, run.driver.axes));
}

safety::ChainGuardSettings ChainGuardSettingsOf(const ChainHardwareOptions& run) {
  safety::ChainGuardSettings settings = run.guard;
  if (!run.guard_keeps_brake || !run.require_brake_program || settings.controller_brake) {
    return settings;
  }
  const drivers::ChainBrakeConstants constants =
      drivers::MakeChainBrakeConstants(run.chain, run.driver.axes);
  safety::ChainControllerBrakeCondition condition;
  condition.brake = ChainControllerBrakeParametersOf(
      constants, drivers::MakeChainBrakeProgram(run.chain, constants), run.driver.axes,
      run.brake_line_us);
  condition.position_allowance = run.brake_position_allowance;
  condition.velocity_allowance = run.brake_velocity_allowance;
  for (int j = 0; j < run.chain.size() && j < static_cast<int>(run.kv.size()); ++j) {
    condition.kv[j] = run.kv[j];
    condition.kp[j] = 0.25 * run.kv[j] * run.kv[j];  // kp = kv^2 / 4, as the controller's
  }
  condition.command_payload = run.chain.payload;
  settings.controller_brake = condition;
  return settings;
}

drivers::GalilEmulatorOptions ChainEmulatorOptionsOf(const ChainHardwareOptions& run) {
  const multibody::SerialChain& chain = run.chain;
  const int n = chain.size();
  drivers::GalilEmulatorOptions options;
  options.chain = chain;
  // Its brake program is ChainBrakeProgramOf(run): the controller's model
  // carries what the computed-torque controller assumes.
  options.brake_payload = chain.payload;
  int axes = n;
  for (const drivers::GalilAxisScaling& a : run.driver.axes)
    axes = std::max(axes, a.axis - 'A' + 1);
  options.controller.axes = axes;
  options.controller.model = "DMC40" + std::to_string(axes) + "0";
  options.axes = run.driver.axes;
  options.amplifier_bias.assign(n, 0.0);
  options.stop_lower.clear();
  options.stop_upper.clear();
  for (const multibody::ChainJointLimits& l : chain.limits) {
    options.stop_lower.push_back(l.position_lower);
    options.stop_upper.push_back(l.position_upper);
  }
  options.initial_position = ChainDriverOptionsOf(run).initial_position;
  options.initial_velocity.assign(n, 0.0);
  if (chain.gravity.norm() > 0.0) {
    for (const multibody::ChainJointLimits& l : chain.limits) {
      options.holding_brake.push_back(2.0 * l.torque);
    }
    options.brake_slip_speed = 0.01;
    options.integrator = systems::IntegratorKind::kCvodeBdf;
  }
  return options;
}

ChainHardwareResult RunChainHardware(const ChainHardwareOptions& options) {
  Validate(options);
  PlannerThreadGrant planner_grant;
  const ChainHardwareDiagram built = MakeChainHardwareDiagram(
      options, planner_grant.Wrap(options.guard_execution, options.planner_scheduling));
  const int n = options.chain.size();
  const double period = options.guard.period;
  systems::Simulator simulator(*built.diagram);
  simulator.set_target_realtime_rate(1.0);
  ChainHardwareResult result;
  ChainSampler sampler(built, options);
  std::vector<double> lower, upper;
  for (const multibody::ChainJointLimits& l : options.chain.limits) {
    lower.push_back(l.position_lower);
    upper.push_back(l.position_upper);
  }
  LimitCrossingRecord crossings(std::move(lower), std::move(upper));
  ChainSample sample;
  // One sample at the context's time: its crossings and torques, kept,
  // streamed.
  const auto take_sample = [&] {
    sampler.Read(simulator.get_context(), &sample);
    ++result.sample_count;
    crossings.Add(sample.time, sample.q.data(), sample.v.data(), &result.limit_crossings);
    for (int j = 0; j < n; ++j) {
      result.peak_torque[j] = std::max(result.peak_torque[j], std::abs(sample.torque[j]));
      result.peak_torque_ratio = std::max(result.peak_torque_ratio,
                                          result.peak_torque[j] / options.chain.limits[j].torque);
    }
    if (options.keep_samples) result.samples.push_back(sample);
    if (options.on_sample) options.on_sample(sample);
  };
  const drivers::GalilArmDriver& driver = *built.driver;
  try {
    driver.StartUp();
    const Eigen::VectorXd& start = driver.last_measurement();
    result.start_state.assign(start.data(), start.data() + start.size());
    if (built.guard != nullptr) {
      multibody::JointVector<double> q{}, v{};
      for (int j = 0; j < n; ++j) {
        q[j] = start[j];
        v[j] = start[n + j];
      }
      built.guard->SetCommittedState(&built.diagram->GetMutableSubsystemContext(
                                         *built.guard, &simulator.get_mutable_context()),
                                     q, v, 0.0);
    }
    // The run proper, a guard period at a time.
    const long samples = std::lround(options.duration / period);
    for (long k = 1; k <= samples; ++k) {
      simulator.AdvanceTo(static_cast<double>(k) * period);
      take_sample();
      if (options.stop_requested && options.stop_requested()) {
        result.end = HardwareEnd::kInterrupted;
        result.end_cause = "stop requested (interrupt)";
      } else if (driver.has_pending_fault()) {
        result.end = HardwareEnd::kSurvivedFault;
        result.end_cause = driver.pending_fault();
      } else if (built.guard != nullptr && sampler.statistics().fault != safety::kFaultNone) {
        result.end = HardwareEnd::kGuardFault;
        result.end_cause = "guard fault flags " + std::to_string(sampler.statistics().fault) +
                           " (safety/guard_statistics.h)";
      }
      if (result.end != HardwareEnd::kCompleted) {
        result.end_time = simulator.get_context().get_time();
        driver.Log("run ended early at t = " + std::to_string(result.end_time) + " s (" +
                   ToString(result.end) + "): " + result.end_cause +
                   "; stopping the arm under control");
        break;
      }
    }
    // The controlled stop, then motors off on an arm at rest.
    const double stop_start = simulator.get_context().get_time();
    StillWindow still(n, options.stop_speed);
    still.Start(stop_start, driver.last_measurement());
    if (built.guard != nullptr) {
      built.guard->RequestStop(&built.diagram->GetMutableSubsystemContext(
                                   *built.guard, &simulator.get_mutable_context()),
                               options.stop_time_constant);
      driver.Log("shutdown: controlled stop (time constant " +
                 std::to_string(options.stop_time_constant) + " s)");
      for (double t = stop_start; t < stop_start + options.stop_timeout - 1e-9;) {
        t += period;
        simulator.AdvanceTo(t);
        take_sample();
        if (still.Update(t, driver.last_measurement(),
                         PlanAtRest(sample.plan_v, n, options.stop_speed))) {
          result.stopped_at_rest = true;
          break;
        }
      }
    } else {
      driver.Log("shutdown: the guard is off, no controlled stop");
    }
    result.stop_seconds = simulator.get_context().get_time() - stop_start;
    result.speed_at_motors_off = still.mean_speed();
    char text[160];
    std::snprintf(text, sizeof(text), "shutdown: %s after %.3f s",
                  result.stopped_at_rest ? "at rest" : "NOT at rest", result.stop_seconds);
    driver.Log(text);
    result.shutdown_confirmed = driver.Shutdown();
  } catch (const drivers::DriverFault& fault) {
    result.faulted = true;
    result.end = HardwareEnd::kDriverFault;
    result.end_cause = fault.what();
    result.end_time = simulator.get_context().get_time();
    result.fault = fault.what();
    result.motors_off_confirmed = fault.motors_off_confirmed();
  } catch (...) {
    // Not a driver fault: the arm must not be left running on its last command.
    driver.Shutdown();
    throw;
  }
  result.simulated_s = simulator.get_context().get_time();
  result.loop = driver.statistics();
  if (built.guard != nullptr) {
    result.planner = built.guard->GetPlannerStatistics(
        built.diagram->GetSubsystemContext(*built.guard, simulator.get_context()));
  }
  result.planner_scheduling = planner_grant.granted();
  result.driver_log = driver.log_lines();
  return result;
}

}  // namespace armguard::diagrams
