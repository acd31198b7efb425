#include "armguard/diagrams/run_monitor.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::diagrams {
namespace {

bool AllFinite(const Eigen::VectorXd& values) { return values.allFinite(); }

/// The q-th quantile (q in [0, 1]) of sorted values, nearest rank.
double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return RunMetrics::kNaN;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

int ModeIndex(double mode) {
  if (!std::isfinite(mode)) return 3;
  return std::clamp(static_cast<int>(std::lround(mode)), 0, 3);
}

}  // namespace

void Validate(const MetricsSettings& settings) {
  auto check = [](const char* field, double value) {
    if (!(std::isfinite(value) && value > 0.0)) {
      systems::RejectValue("MetricsSettings", field, value, "finite and > 0");
    }
  };
  check("position_tolerance", settings.position_tolerance);
  check("velocity_tolerance", settings.velocity_tolerance);
}

RunMonitor::RunMonitor(const RunMonitorSettings& settings, int statistics_size)
    : settings_(settings) {
  multibody::Validate(settings_.limits);
  Validate(settings_.metrics);
  if (!(std::isfinite(settings_.guard_period) && settings_.guard_period >= 0.0)) {
    systems::RejectValue("RunMonitorSettings", "guard_period", settings_.guard_period,
                         "finite and >= 0 (0 = no guard)");
  }
  if (statistics_size < 1 || settings_.statistics_time_index < -1 ||
      settings_.statistics_time_index >= statistics_size) {
    throw std::invalid_argument("invalid RunMonitorSettings: statistics_time_index = " +
                                std::to_string(settings_.statistics_time_index) +
                                " is not accepted for " + std::to_string(statistics_size) +
                                " statistics: -1 or an index into them");
  }
  set_name("run_monitor");
  DeclareVectorInputPort("state", 4);
  DeclareVectorInputPort("reference", 6);
  DeclareVectorInputPort("desired", 6);
  DeclareVectorInputPort("torque", 2);
  DeclareVectorInputPort("mode", 1);
  DeclareVectorInputPort("statistics", statistics_size);
  RunMonitorRecord model;
  model.guard_microseconds.reserve(std::max(0, settings_.reserve_samples));
  record_ = DeclareRecord(std::move(model));
  DeclarePerStepPublishEvent(&RunMonitor::CheckStep);
  if (settings_.guard_period > 0.0) {
    DeclarePeriodicPublishEvent(settings_.guard_period, 0.5 * settings_.guard_period,
                                &RunMonitor::ReadStatistics);
  }
}

void RunMonitor::CheckStep(const systems::Context& context) const {
  RunMonitorRecord& record = context.get_mutable_record<RunMonitorRecord>(record_);
  RunMetrics& m = record.metrics;
  const double t = context.get_time();
  const Eigen::VectorXd& state = EvalInput(context, 0);
  const Eigen::VectorXd& reference = EvalInput(context, 1);
  const Eigen::VectorXd& desired = EvalInput(context, 2);
  const Eigen::VectorXd& torque = EvalInput(context, 3);
  const int mode = ModeIndex(EvalInput(context, 4)[0]);
  if (!(AllFinite(state) && AllFinite(reference) && AllFinite(desired) && AllFinite(torque))) {
    if (!m.non_finite) m.first_non_finite_time = t;
    m.non_finite = true;
    return;  // nothing else can be judged from non-finite values
  }
  const multibody::ArmLimits& limits = settings_.limits;
  const MetricsSettings& tolerance = settings_.metrics;
  const double dt = record.started ? t - record.last_time : 0.0;
  ++m.steps;
  bool excess = false;
  for (int i = 0; i < 2; ++i) {
    const double q = state[i], v = state[2 + i];
    m.min_distance_lower[i] = std::min(m.min_distance_lower[i], q - limits.position_lower[i]);
    m.min_distance_upper[i] = std::min(m.min_distance_upper[i], limits.position_upper[i] - q);
    const double ratio = std::abs(torque[i]) / limits.torque[i];
    if (ratio > m.max_torque_ratio[i]) {
      m.max_torque_ratio[i] = ratio;
      m.max_torque_ratio_time[i] = t;
    }
    if (std::abs(torque[i]) > limits.torque[i]) excess = true;
    m.max_speed_ratio[i] = std::max(m.max_speed_ratio[i], std::abs(v) / limits.velocity[i]);
    m.max_plan_error[i] = std::max(m.max_plan_error[i], std::abs(q - desired[i]));

    // Tracking error against the raw reference, while it is inside.
    const double qd = reference[i], vd = reference[2 + i];
    const double error_squared = (q - qd) * (q - qd);
    const bool inside = qd >= limits.position_lower[i] && qd <= limits.position_upper[i];
    if (record.started) {
      if (inside && record.last_inside[i]) {
        m.time_reference_inside[i] += dt;
        record.error_squared_integral[i] +=
            0.5 * dt * (error_squared + record.last_error_squared[i]);
      }
      if (inside && !record.last_inside[i]) {
        m.reference_return_time[i] = t;
        m.return_start_time[i] = RunMetrics::kNaN;
      }
      if (inside && !std::isnan(m.reference_return_time[i]) && std::isnan(m.return_start_time[i]) &&
          std::abs(v) > tolerance.velocity_tolerance) {
        m.return_start_time[i] = t;
      }
      m.velocity_total_variation[i] += std::abs(v - record.last_velocity[i]);
      m.desired_velocity_total_variation[i] +=
          std::abs(desired[2 + i] - record.last_desired_velocity[i]);
    }
    record.last_inside[i] = inside;
    record.last_error_squared[i] = error_squared;
    record.last_velocity[i] = v;
    record.last_desired_velocity[i] = desired[2 + i];

    // Departure from and return to the reference.
    const bool off = std::abs(q - qd) > tolerance.position_tolerance ||
                     std::abs(v - vd) > tolerance.velocity_tolerance;
    if (off) {
      if (std::isnan(m.departure_time[i])) m.departure_time[i] = t;
      record.last_off_time[i] = t;
      m.back_on_reference_time[i] = RunMetrics::kNaN;
    } else if (!std::isnan(record.last_off_time[i]) && std::isnan(m.back_on_reference_time[i])) {
      m.back_on_reference_time[i] = t;
    }
  }
  if (excess) ++m.torque_excess_steps;
  if (record.started) m.mode_time[mode] += dt;
  record.last_time = t;
  record.started = true;
}

void RunMonitor::ReadStatistics(const systems::Context& context) const {
  RunMonitorRecord& record = context.get_mutable_record<RunMonitorRecord>(record_);
  const int mode = ModeIndex(EvalInput(context, 4)[0]);
  ++record.metrics.mode_samples[mode];
  if ((mode == 1 || mode == 2) && std::isnan(record.metrics.first_intervention_time)) {
    // Read half a period after the sample that chose the mode.
    record.metrics.first_intervention_time = context.get_time() - 0.5 * settings_.guard_period;
  }
  const Eigen::VectorXd& statistics = EvalInput(context, 5);
  if (settings_.statistics_boxes_index >= 0) {
    const long boxes = static_cast<long>(statistics[settings_.statistics_boxes_index]);
    record.metrics.max_boxes_evaluated = std::max(record.metrics.max_boxes_evaluated, boxes);
  }
  if (settings_.statistics_fault_index >= 0) {
    record.metrics.guard_fault_samples = std::max(record.metrics.guard_fault_samples, 0L);
    if (statistics[settings_.statistics_fault_index] != 0.0) ++record.metrics.guard_fault_samples;
  }
  if (settings_.statistics_brake_unverified_index >= 0) {
    long& count = record.metrics.guard_brake_unverified_samples;
    count = std::max(count, 0L);
    if (statistics[settings_.statistics_brake_unverified_index] != 0.0) ++count;
  }
  if (settings_.statistics_time_index < 0) return;
  const double microseconds = statistics[settings_.statistics_time_index];
  if (std::isfinite(microseconds)) record.guard_microseconds.push_back(microseconds);
}

RunMetrics RunMonitor::GetMetrics(const systems::Context& context) const {
  ValidateContext(context);
  const RunMonitorRecord& record = context.get_record<RunMonitorRecord>(record_);
  RunMetrics metrics = record.metrics;
  for (int i = 0; i < 2; ++i) {
    if (metrics.time_reference_inside[i] > 0.0) {
      metrics.rms_tracking_error[i] =
          std::sqrt(record.error_squared_integral[i] / metrics.time_reference_inside[i]);
    }
  }
  std::vector<double> sorted = record.guard_microseconds;
  std::sort(sorted.begin(), sorted.end());
  metrics.guard_time.samples = static_cast<long>(sorted.size());
  if (!sorted.empty()) {
    metrics.guard_time.median_us = Quantile(sorted, 0.5);
    metrics.guard_time.p99_us = Quantile(sorted, 0.99);
    metrics.guard_time.max_us = sorted.back();
    for (double microseconds : sorted) metrics.guard_time.total_us += microseconds;
  }
  return metrics;
}

}  // namespace armguard::diagrams
