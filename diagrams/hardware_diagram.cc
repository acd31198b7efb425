#include "armguard/diagrams/hardware_diagram.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "armguard/diagrams/limit_crossing_record.h"
#include "armguard/diagrams/planner_thread_scheduling.h"
#include "armguard/diagrams/run_instruments.h"
#include "armguard/diagrams/still_window.h"
#include "armguard/drivers/galil/per_joint.h"
#include "armguard/systems/framework/configuration_error.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/reference_trajectories.h"

namespace armguard::diagrams {
namespace {

std::shared_ptr<const systems::Trajectory> ReferenceOf(const SimulationOptions& options) {
  if (options.reference) return options.reference;
  return std::make_shared<systems::PiecewisePolynomial>(systems::MakePaperReference());
}

}  // namespace

drivers::GalilArmDriverOptions DriverOptionsOf(const HardwareOptions& options) {
  drivers::GalilArmDriverOptions driver = options.driver;
  const SimulationOptions& run = options.run;
  if (run.initial_state_from_reference) {
    Eigen::VectorXd value(2);
    ReferenceOf(run)->Eval(0.0, 0, value);
    driver.initial_position = {value[0], value[1]};
  } else {
    driver.initial_position = drivers::PerJoint(run.initial_position);
  }
  driver.position_lower = drivers::PerJoint(run.limits.position_lower);
  driver.position_upper = drivers::PerJoint(run.limits.position_upper);
  driver.max_speed = drivers::PerJoint(run.limits.velocity);
  // A little beyond the limits: the guard keeps the plan inside them, the
  // arm follows it within the tracking error (docs/method.md section 5); the
  // driver stops a run that has clearly left them.
  for (int j = 0; j < 2; ++j) {
    const double range = run.limits.position_upper[j] - run.limits.position_lower[j];
    driver.position_lower[j] -= 0.02 * range;
    driver.position_upper[j] += 0.02 * range;
    driver.max_speed[j] *= 1.5;
  }
  return driver;
}

void Validate(const HardwareOptions& options) {
  Validate(options.run);
  ValidateStopSettings("HardwareOptions", options.stop_time_constant, options.stop_speed,
                       options.stop_timeout);
}

HardwareDiagram MakeHardwareDiagram(const HardwareOptions& options) {
  Validate(options);
  const SimulationOptions& run = options.run;
  HardwareDiagram result;
  result.reference_trajectory = ReferenceOf(run);
  systems::DiagramBuilder builder;

  auto* reference = builder.AddSystem(
      std::make_unique<systems::TrajectorySource>(result.reference_trajectory, run.guard.period));
  reference->set_name("reference");
  ControllerDiagramOptions controller_options = ControllerOptionsOf(run);
  controller_options.guard_execution = options.guard_execution;
  auto* controller = builder.AddSystem(MakeControllerDiagram(controller_options));
  auto* driver =
      builder.AddSystem(std::make_unique<drivers::GalilArmDriver>(DriverOptionsOf(options)));
  driver->set_name("driver");

  builder.Connect(reference->get_stacked_output(), controller->GetInputPort("reference"));
  builder.Connect(reference->get_preview_output(), controller->GetInputPort("reference_preview"));
  if (run.guard_enabled &&
      options.guard_execution.scheduling != safety::GuardScheduling::kAtSample) {
    builder.Connect(reference->get_far_preview_output(),
                    controller->GetInputPort("reference_far_preview"));
  }
  builder.Connect(driver->get_state_output_port(), controller->GetInputPort("measured"));
  builder.Connect(controller->GetOutputPort("torque"), driver->get_torque_input_port());

  // The same log and metrics as the simulation's; the log every driver
  // cycle unless asked otherwise (there are no integrator steps); room for
  // the stop after the run.
  const RunInstruments instruments =
      AddRunInstruments(&builder, run, driver->get_state_output_port(), *reference, *controller,
                        run.log_period > 0.0 ? run.log_period : options.driver.period,
                        run.duration + options.stop_timeout);

  result.diagram = builder.Build("hardware");
  result.controller = controller;
  result.driver = driver;
  result.reference = reference;
  result.recorder = instruments.recorder;
  result.monitor = instruments.monitor;
  return result;
}

const char* ToString(HardwareEnd end) {
  switch (end) {
    case HardwareEnd::kCompleted:
      return "completed";
    case HardwareEnd::kInterrupted:
      return "interrupted";
    case HardwareEnd::kSurvivedFault:
      return "driver fault (survived)";
    case HardwareEnd::kGuardFault:
      return "guard fault";
    case HardwareEnd::kDriverFault:
      return "driver fault";
  }
  return "unknown";
}

namespace {

std::string FormatSpeeds(const Eigen::VectorXd& x) {
  char text[64];
  const double speed1 = std::abs(x[2]), speed2 = std::abs(x[3]);
  std::snprintf(text, sizeof(text), "|q'| = (%.4f, %.4f) rad/s", speed1, speed2);
  return text;
}

// After the run: the guard's controlled stop until the arm is at rest (or
// the timeout), period by period, so that the motors go off on an arm
// that is not moving (still_window.h says when it is at rest).
void StopTheArm(const HardwareDiagram& diagram, const HardwareOptions& options,
                systems::Simulator* simulator, HardwareResult* result) {
  const drivers::GalilArmDriver& driver = *diagram.driver;
  const safety::IntervalGuard* guard = GetGuard(*diagram.controller);
  if (guard == nullptr) {
    const Eigen::VectorXd& x = driver.last_measurement();
    result->speed_at_motors_off = {std::abs(x[2]), std::abs(x[3])};
    result->stopped_at_rest =
        std::abs(x[2]) < options.stop_speed && std::abs(x[3]) < options.stop_speed;
    driver.Log("shutdown: the guard is off, no controlled stop; " + FormatSpeeds(x));
    return;
  }
  systems::Context& context =
      diagram.diagram->GetMutableSubsystemContext(*guard, &simulator->get_mutable_context());
  const double start = simulator->get_context().get_time();
  const auto wall_start = std::chrono::steady_clock::now();
  const long misses_before = driver.statistics().deadline_misses;
  guard->RequestStop(&context, options.stop_time_constant);
  driver.Log("shutdown: controlled stop (time constant " +
             std::to_string(options.stop_time_constant) + " s) from " +
             FormatSpeeds(driver.last_measurement()));
  safety::GuardState plan;
  safety::GuardStatistics statistics;
  const double end = start + options.stop_timeout;
  // Until a window is measured (and with a zero timeout): one cycle's speeds.
  StillWindow still(2, options.stop_speed);
  still.Start(start, driver.last_measurement());
  // Whole periods, the last one cut at the timeout; counted, not summed:
  // a sum of periods can fall short of `end` by a rounding error, and a
  // last step of 1e-14 s divided the travel of one encoder count into a
  // mean speed of 9e8 rad/s (StillWindow::mean_speed()).
  const long periods = std::lround(std::ceil(options.stop_timeout / guard->period() - 1e-9));
  for (long k = 1; k <= periods; ++k) {
    const double t = std::min(end, start + static_cast<double>(k) * guard->period());
    simulator->AdvanceTo(t);
    guard->GetGuardState(context, &plan, &statistics);
    const bool plan_at_rest =
        std::abs(plan.v[0]) < options.stop_speed && std::abs(plan.v[1]) < options.stop_speed;
    if (still.Update(t, driver.last_measurement(), plan_at_rest)) {
      result->stopped_at_rest = true;
      break;
    }
  }
  result->speed_at_motors_off = {still.mean_speed()[0], still.mean_speed()[1]};
  result->stop_seconds = simulator->get_context().get_time() - start;
  result->stop_wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result->stop_deadline_misses = driver.statistics().deadline_misses - misses_before;
  char text[320];
  std::snprintf(text, sizeof(text), "%s after %.3f s: ",
                result->stopped_at_rest ? "at rest" : "NOT at rest (stop timeout)",
                result->stop_seconds);
  std::snprintf(text + std::strlen(text), sizeof(text) - std::strlen(text),
                "mean |q'| over the last %.3f s = (%.4f, %.4f) rad/s; the stop took %.3f s of "
                "wall time, %ld late cycles",
                simulator->get_context().get_time() - still.window_start(),
                result->speed_at_motors_off[0], result->speed_at_motors_off[1],
                result->stop_wall_seconds, result->stop_deadline_misses);
  driver.Log("shutdown: " + std::string(text));
}

// The run proper, in steps of at most one guard period (10 ms at most), so
// that a stop request, a fault the driver survived or a guard fault ends it
// within a period: each step ends at a guard sample, whose statistics are
// then the last ones.
void RunUntilEnd(const HardwareDiagram& diagram, const HardwareOptions& options,
                 systems::Simulator* simulator, HardwareResult* result) {
  const safety::IntervalGuard* guard = GetGuard(*diagram.controller);
  const double step = std::min(0.01, options.run.guard.period);
  const double duration = options.run.duration;
  safety::GuardState state;
  safety::GuardStatistics statistics;
  for (long k = 1;; ++k) {
    const double t = std::min(duration, static_cast<double>(k) * step);
    simulator->AdvanceTo(t);
    const double now = simulator->get_context().get_time();
    if (options.stop_requested && options.stop_requested()) {
      result->end = HardwareEnd::kInterrupted;
      result->end_cause = "stop requested (interrupt)";
    } else if (diagram.driver->has_pending_fault()) {
      result->end = HardwareEnd::kSurvivedFault;
      result->end_cause = diagram.driver->pending_fault();
    } else if (guard != nullptr) {
      guard->GetGuardState(diagram.diagram->GetSubsystemContext(*guard, simulator->get_context()),
                           &state, &statistics);
      if (statistics.fault != safety::kFaultNone) {
        result->end = HardwareEnd::kGuardFault;
        result->end_cause = "guard fault flags " + std::to_string(statistics.fault) +
                            " (safety/guard_statistics.h)";
      }
    }
    if (result->end != HardwareEnd::kCompleted) {
      result->end_time = now;
      return;
    }
    if (t >= duration) return;
  }
}

}  // namespace

HardwareResult RunHardware(const HardwareOptions& run_options) {
  HardwareOptions options = run_options;
  PlannerThreadGrant planner_grant;
  options.guard_execution =
      planner_grant.Wrap(run_options.guard_execution, run_options.planner_scheduling);
  const HardwareDiagram diagram = MakeHardwareDiagram(options);
  systems::Simulator simulator(*diagram.diagram);
  simulator.set_target_realtime_rate(1.0);
  HardwareResult result;
  try {
    // Start the arm first: the guard must plan from the state it is in.
    diagram.driver->StartUp();
    const Eigen::VectorXd& start = diagram.driver->last_measurement();
    result.start_state = {start[0], start[1], start[2], start[3]};
    if (const safety::IntervalGuard* guard = GetGuard(*diagram.controller)) {
      const auto& x = result.start_state;
      guard->SetCommittedState(
          &diagram.diagram->GetMutableSubsystemContext(*guard, &simulator.get_mutable_context()),
          {x[0], x[1]}, {x[2], x[3]}, 0.0);
    }
    // The motors are on and the watchdog armed: the first cycle follows at
    // once (Initialize() only reads the start-up measurement).
    RunUntilEnd(diagram, options, &simulator, &result);
    if (result.end != HardwareEnd::kCompleted) {
      diagram.driver->Log(std::string("run ended early at t = ") + std::to_string(result.end_time) +
                          " s (" + ToString(result.end) + "): " + result.end_cause +
                          "; stopping the arm under control");
    }
    StopTheArm(diagram, options, &simulator, &result);
    result.shutdown_confirmed = diagram.driver->Shutdown();
  } catch (const drivers::DriverFault& fault) {
    result.faulted = true;
    result.end = HardwareEnd::kDriverFault;
    result.end_cause = fault.what();
    result.end_time = simulator.get_context().get_time();
    result.fault_kind = fault.kind();
    result.fault = fault.what();
    result.motors_off_confirmed = fault.motors_off_confirmed();
  } catch (...) {
    // Not a driver fault (e.g. the guard or the recorder threw): the arm
    // must not be left running on its last command.
    diagram.driver->Shutdown();
    throw;
  }
  const systems::Context& context = simulator.get_context();
  result.simulated_s = context.get_time();
  result.metrics =
      diagram.monitor->GetMetrics(diagram.diagram->GetSubsystemContext(*diagram.monitor, context));
  result.simulator = simulator.get_statistics();
  result.log =
      diagram.recorder->GetLog(diagram.diagram->GetSubsystemContext(*diagram.recorder, context));
  result.log.csv.reset();
  result.limit_crossings = LimitCrossings(result.log, options.run.limits);
  result.loop = diagram.driver->statistics();
  if (const safety::IntervalGuard* guard = GetGuard(*diagram.controller)) {
    result.planner = guard->GetPlannerStatistics(
        diagram.diagram->GetSubsystemContext(*guard, simulator.get_context()));
  }
  result.planner_scheduling = planner_grant.granted();
  result.driver_log = diagram.driver->log_lines();
  return result;
}

std::vector<multibody::CollisionEvent> LimitCrossings(const systems::VectorLog& log,
                                                      const multibody::ArmLimits& limits) {
  std::vector<multibody::CollisionEvent> crossings;
  LimitCrossingRecord record(drivers::PerJoint(limits.position_lower),
                             drivers::PerJoint(limits.position_upper));
  for (int k = 0; k < log.num_samples(); ++k) {
    const double q[2] = {log.value(k, 0), log.value(k, 1)};
    const double v[2] = {log.value(k, 2), log.value(k, 3)};
    record.Add(log.times[k], q, v, &crossings);
  }
  // Joint by joint, each in time order.
  std::stable_sort(crossings.begin(), crossings.end(),
                   [](const auto& a, const auto& b) { return a.joint < b.joint; });
  return crossings;
}

}  // namespace armguard::diagrams
