#include "armguard/diagrams/run_instruments.h"

#include <algorithm>
#include <climits>
#include <memory>
#include <vector>

#include "armguard/systems/primitives/demultiplexer.h"

namespace armguard::diagrams {

namespace {

// Room for `samples` samples, reserved up front so that the real-time path
// (a hardware run) does not allocate as the log grows. What a run may ask
// for is bounded by the scenario's rules (cli: duration over log period and
// guard period); the int range bounds the rest.
int ReserveFor(double samples) {
  return static_cast<int>(std::min(samples + 2.0, static_cast<double>(INT_MAX)));
}

}  // namespace

RunInstruments AddRunInstruments(systems::DiagramBuilder* builder, const SimulationOptions& run,
                                 const systems::OutputPort& arm_state,
                                 const systems::TrajectorySource& reference,
                                 const systems::Diagram& controller, double log_period,
                                 double longest_run) {
  // The log: state (4), raw reference q (2), desired (6), torque (2), mode (1).
  auto* log_mux =
      builder->AddSystem(std::make_unique<systems::Multiplexer>(std::vector<int>{4, 2, 6, 2, 1}));
  log_mux->set_name("log_mux");
  builder->Connect(arm_state, log_mux->get_input_port(0));
  builder->Connect(reference.get_value_output(), log_mux->get_input_port(1));
  builder->Connect(controller.GetOutputPort("desired"), log_mux->get_input_port(2));
  builder->Connect(controller.GetOutputPort("torque"), log_mux->get_input_port(3));
  builder->Connect(controller.GetOutputPort("mode"), log_mux->get_input_port(4));
  systems::RecorderSettings recorder_settings;
  recorder_settings.period = log_period;
  recorder_settings.column_names = LogColumnNames();
  recorder_settings.value_names = LogValueNames();
  recorder_settings.csv_path = run.csv_path;
  recorder_settings.keep_in_memory = run.keep_log;
  // Every step: the number of steps is not known in advance. Nothing kept,
  // nothing reserved.
  recorder_settings.reserve = !run.keep_log      ? 0
                              : log_period > 0.0 ? ReserveFor(longest_run / log_period)
                                                 : 4096;
  auto* recorder = builder->AddSystem(std::make_unique<systems::Recorder>(
      static_cast<int>(LogColumnNames().size()), recorder_settings));
  recorder->set_name("recorder");
  builder->Connect(log_mux->get_output_port(0), recorder->get_input_port(0));

  RunMonitorSettings monitor_settings;
  monitor_settings.limits = run.limits;
  monitor_settings.metrics = run.metrics;
  monitor_settings.guard_period = run.guard_enabled ? run.guard.period : 0.0;
  if (run.guard_enabled) {  // else no guard statistics (the defaults, -1)
    monitor_settings.statistics_time_index = safety::IntervalGuard::kMicroseconds;
    monitor_settings.statistics_boxes_index = safety::IntervalGuard::kBoxesEvaluated;
    monitor_settings.statistics_fault_index = safety::IntervalGuard::kFaultFlags;
    monitor_settings.statistics_brake_unverified_index = safety::IntervalGuard::kBrakeUnverified;
    monitor_settings.reserve_samples = ReserveFor(longest_run / run.guard.period);
  }
  auto* monitor = builder->AddSystem(
      std::make_unique<RunMonitor>(monitor_settings, ControllerStatisticsSize()));
  builder->Connect(arm_state, monitor->GetInputPort("state"));
  builder->Connect(reference.get_stacked_output(), monitor->GetInputPort("reference"));
  builder->Connect(controller.GetOutputPort("desired"), monitor->GetInputPort("desired"));
  builder->Connect(controller.GetOutputPort("torque"), monitor->GetInputPort("torque"));
  builder->Connect(controller.GetOutputPort("mode"), monitor->GetInputPort("mode"));
  builder->Connect(controller.GetOutputPort("statistics"), monitor->GetInputPort("statistics"));
  return {recorder, monitor};
}

}  // namespace armguard::diagrams
