#include "armguard/drivers/galil/galil_arm_driver.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <span>
#include <thread>

#include "armguard/drivers/galil/galil_connection.h"
#include "armguard/drivers/galil/galil_errors.h"
#include "armguard/drivers/galil/galil_language.h"
#include "armguard/systems/framework/configuration_error.h"

namespace armguard::drivers {
namespace {

using Clock = std::chrono::steady_clock;

// Latency histogram: 1 us bins up to 100 ms (beyond: the last bin).
constexpr int kHistogramBins = 100000;
// Fields of the cycle's MG for N joints: TIME, TP x N, TV x N, MO x N (and
// BRKON when the controller runs the brake program, after them).
constexpr int MeasurementFields(int joints) { return 1 + 3 * joints; }
constexpr int kMostMeasurementFields = MeasurementFields(kGalilMaxJoints) + 1;

// Numbers in log lines and fault messages: 6 significant digits, for people
// (configuration errors show values exactly, systems::FormatValue).
std::string Format(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

double Microseconds(Clock::duration d) {
  return std::chrono::duration<double, std::micro>(d).count();
}

// Appends to a fixed buffer; the cycle's commands are built with these.
struct CommandBuffer {
  // "DP" with eight 10-digit counts, or "OF" with eight volts, fits.
  std::array<char, 160> text{};
  std::size_t size = 0;
  void Clear() { size = 0; }
  void Append(std::string_view part) {
    const std::size_t n = std::min(part.size(), text.size() - size);
    std::copy_n(part.data(), n, text.data() + size);
    size += n;
  }
  void Append(char c) { Append(std::string_view(&c, 1)); }
  void AppendFixed4(double value) {
    // 4 decimals: below the 0.0003 V resolution of OF.
    const auto result = std::to_chars(text.data() + size, text.data() + text.size(), value,
                                      std::chars_format::fixed, 4);
    if (result.ec == std::errc()) size = static_cast<std::size_t>(result.ptr - text.data());
  }
  void AppendInteger(long long value) {
    const auto result = std::to_chars(text.data() + size, text.data() + text.size(), value);
    if (result.ec == std::errc()) size = static_cast<std::size_t>(result.ptr - text.data());
  }
  // The operands of an axis command ("OF 1.5000,,-0.2500"): each joint's
  // value at its axis's position among A..H (axis_index: 0 for A), the axes
  // between them left empty (unchanged), as integers or with 4 decimals.
  void AppendAxisValues(std::span<const int> axis_index, std::span<const double> values,
                        bool integer) {
    const int last = *std::max_element(axis_index.begin(), axis_index.end());
    for (int i = 0; i <= last; ++i) {
      if (i > 0) Append(',');
      for (std::size_t j = 0; j < axis_index.size(); ++j) {
        if (i != axis_index[j]) continue;
        if (integer) {
          AppendInteger(std::llround(values[j]));
        } else {
          AppendFixed4(values[j]);
        }
      }
    }
  }
  std::string_view view() const { return {text.data(), size}; }
};

// "OF 0,0" on the joints' axes: no torque.
CommandBuffer ZeroTorqueCommand(std::span<const int> axis_index) {
  const std::array<double, kGalilMaxJoints> zeros{};
  CommandBuffer zero;
  zero.Append("OF ");
  zero.AppendAxisValues(axis_index, std::span<const double>(zeros.data(), axis_index.size()), true);
  return zero;
}

// "(0.1, -0.2, 0.3)": a joint vector in a log line or a message.
std::string FormatJoints(std::span<const double> values) {
  std::string text = "(";
  for (std::size_t j = 0; j < values.size(); ++j) {
    if (j > 0) text += ", ";
    text += Format(values[j]);
  }
  return text + ")";
}

DriverFaultKind KindOf(const GalilError& error) {
  if (dynamic_cast<const GalilTimeoutError*>(&error)) return DriverFaultKind::kTimeout;
  if (dynamic_cast<const GalilConnectionError*>(&error)) return DriverFaultKind::kConnection;
  if (dynamic_cast<const GalilCommandRejected*>(&error)) return DriverFaultKind::kRejected;
  return DriverFaultKind::kProtocol;
}

// Why a measured state (q, v) is outside the driver's limits, or "" when
// it is not: the same check at start-up and at every cycle.
std::string OutsideLimits(const GalilArmDriverOptions& o, std::span<const double> q,
                          std::span<const double> v) {
  // Strings only on the way out: the cycle must not allocate.
  for (std::size_t j = 0; j < q.size(); ++j) {
    if (!(q[j] >= o.position_lower[j] && q[j] <= o.position_upper[j])) {
      return "joint " + std::to_string(j + 1) + " measured at q = " + Format(q[j]) +
             " rad, outside its limits [" + Format(o.position_lower[j]) + ", " +
             Format(o.position_upper[j]) + "]";
    }
    if (!(std::abs(v[j]) <= o.max_speed[j])) {
      return "joint " + std::to_string(j + 1) + " measured at q' = " + Format(v[j]) +
             " rad/s, above its speed limit " + Format(o.max_speed[j]);
    }
  }
  return std::string();
}

}  // namespace

const char* ToString(DriverFaultKind kind) {
  switch (kind) {
    case DriverFaultKind::kTimeout:
      return "timeout";
    case DriverFaultKind::kConnection:
      return "connection";
    case DriverFaultKind::kRejected:
      return "command rejected";
    case DriverFaultKind::kProtocol:
      return "protocol";
    case DriverFaultKind::kStartUp:
      return "start-up";
    case DriverFaultKind::kLimits:
      return "joint limits";
    case DriverFaultKind::kMotorOff:
      return "motor off";
    case DriverFaultKind::kDeadlines:
      return "deadlines";
    case DriverFaultKind::kInput:
      return "input";
    case DriverFaultKind::kPowerOff:
      return "power off";
    case DriverFaultKind::kControllerBrake:
      return "controller brake";
  }
  return "unknown";
}

const char* ToString(GalilStartPoseCheck check) {
  switch (check) {
    case GalilStartPoseCheck::kAuto:
      return "auto";
    case GalilStartPoseCheck::kRequired:
      return "required";
    case GalilStartPoseCheck::kOff:
      return "off";
  }
  return "unknown";
}

void Validate(const GalilArmDriverOptions& o) {
  auto reject = [](const std::string& field, const std::string& value,
                   const std::string& accepted) {
    throw systems::ConfigurationError("GalilArmDriverOptions", field, value, accepted);
  };
  using systems::FormatValue;
  const std::size_t joints = o.axes.size();
  if (joints < 1 || joints > static_cast<std::size_t>(kGalilMaxJoints)) {
    reject("axes", std::to_string(joints) + " entries",
           "1 to 8 (one per joint, on the controller's axes A to H)");
  }
  for (const auto& [name, size] :
       {std::pair<const char*, std::size_t>{"initial_position", o.initial_position.size()},
        {"position_lower", o.position_lower.size()},
        {"position_upper", o.position_upper.size()},
        {"max_speed", o.max_speed.size()}}) {
    if (size != joints) {
      reject(name, std::to_string(size) + " entries",
             std::to_string(joints) + ", one per joint (as many as axes)");
    }
  }
  if (o.expected_brake && joints != 2) {
    reject("expected_brake", "set for " + std::to_string(joints) + " joints",
           "only for two joints: the controller's brake program (watchdog.dmc) brakes the "
           "two-link arm; leave it unset for another arm");
  }
  for (std::size_t j = 0; j < joints; ++j) {
    const std::string index = "[" + std::to_string(j) + "]";
    Validate(o.axes[j], ("axes" + index).c_str());
    if (!(o.position_lower[j] < o.position_upper[j])) {
      reject("position_lower" + index, FormatValue(o.position_lower[j]),
             "below position_upper" + index + " = " + FormatValue(o.position_upper[j]));
    }
    if (!(o.max_speed[j] > 0.0)) reject("max_speed" + index, FormatValue(o.max_speed[j]), "> 0");
    if (o.define_positions && !(o.initial_position[j] >= o.position_lower[j] &&
                                o.initial_position[j] <= o.position_upper[j])) {
      reject("initial_position" + index, FormatValue(o.initial_position[j]),
             "within [position_lower, position_upper]" + index);
    }
  }
  for (std::size_t j = 0; j < joints; ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (o.axes[i].axis == o.axes[j].axis) {
        reject("axes[" + std::to_string(j) + "].axis", std::string("'") + o.axes[j].axis + "'",
               "must differ from axes[" + std::to_string(i) + "].axis: one axis per joint");
      }
    }
  }
  if (!(o.period > 0.0 && std::isfinite(o.period))) {
    reject("period", FormatValue(o.period), "finite and > 0 (s)");
  }
  for (const auto& [name, value] :
       {std::pair<const char*, std::chrono::nanoseconds>{"connect_timeout", o.connect_timeout},
        {"setup_timeout", o.setup_timeout},
        {"cycle_timeout", o.cycle_timeout},
        {"fault_timeout", o.fault_timeout}}) {
    if (value.count() <= 0) reject(name, std::to_string(value.count()) + " ns", "> 0");
  }
  if (!(o.controller_tick_scale > 0.0 && std::isfinite(o.controller_tick_scale))) {
    reject("controller_tick_scale", FormatValue(o.controller_tick_scale), "finite and > 0");
  }
  if (!IsGalilVariableName(o.heartbeat_variable)) {
    reject("heartbeat_variable", "'" + o.heartbeat_variable + "'",
           "a Galil variable name (a letter, then letters or digits, at most 8)");
  }
  if (!IsGalilVariableName(o.watchdog_timeout_variable)) {
    reject("watchdog_timeout_variable", "'" + o.watchdog_timeout_variable + "'",
           "a Galil variable name (a letter, then letters or digits, at most 8)");
  }
  if (o.heartbeat_every < 1) reject("heartbeat_every", std::to_string(o.heartbeat_every), ">= 1");
  if (o.stop_cycle_timeout.count() <= 0) {
    reject("stop_cycle_timeout", std::to_string(o.stop_cycle_timeout.count()) + " ns", "> 0");
  }
  if (o.max_failed_cycles < 1) {
    reject("max_failed_cycles", std::to_string(o.max_failed_cycles), ">= 1");
  }
  if (!(o.max_lateness > std::chrono::nanoseconds::zero())) {
    reject("max_lateness", std::to_string(o.max_lateness.count()) + " ns", "> 0");
  }
  if (o.max_consecutive_deadline_misses < 1) {
    reject("max_consecutive_deadline_misses", std::to_string(o.max_consecutive_deadline_misses),
           ">= 1");
  }
  if (!(o.start_speed_limit > 0.0 && std::isfinite(o.start_speed_limit))) {
    reject("start_speed_limit", FormatValue(o.start_speed_limit), "finite and > 0 (rad/s)");
  }
  if (!(o.start_speed_interval > 0.0 && o.start_speed_interval <= 1.0)) {
    reject("start_speed_interval", FormatValue(o.start_speed_interval), "in (0, 1] (s)");
  }
  if (!(o.start_pose_tolerance > 0.0 && std::isfinite(o.start_pose_tolerance))) {
    reject("start_pose_tolerance", FormatValue(o.start_pose_tolerance), "finite and > 0 (rad)");
  }
  for (std::size_t j = 0; j < joints; ++j) {
    // The speed check must resolve its limit: one count over the interval
    // (an encoder sitting on a count's edge) at most half of it.
    const double count = 1.0 / o.axes[j].counts_per_radian;
    if (!(count / o.start_speed_interval <= 0.5 * o.start_speed_limit)) {
      reject("start_speed_interval", FormatValue(o.start_speed_interval),
             "at least " + Format(2.0 * count / o.start_speed_limit) +
                 " s (or a larger start_speed_limit): one encoder count of joint " +
                 std::to_string(j + 1) + " over it is " + Format(count / o.start_speed_interval) +
                 " rad/s, more than half of start_speed_limit = " + Format(o.start_speed_limit) +
                 " rad/s");
    }
    if (!(o.start_pose_tolerance >= count)) {
      reject("start_pose_tolerance", FormatValue(o.start_pose_tolerance),
             "at least one encoder count of joint " + std::to_string(j + 1) + " (" + Format(count) +
                 " rad)");
    }
  }
}

std::string GalilLoopStatistics::Summary() const {
  char text[400];
  std::snprintf(text, sizeof(text),
                "cycles %ld, achieved rate %.1f Hz over %.3f s, cycle latency median %.1f us / "
                "p99 %.1f us / max %.1f us, deadline misses %ld (at most %d in a row), "
                "max lateness %.1f us, voltage clamps %ld, heartbeats %ld, failed cycles %ld, "
                "resynchronizations %ld",
                cycles, achieved_rate_hz, wall_seconds, latency_median_us, latency_p99_us,
                latency_max_us, deadline_misses, max_consecutive_misses, lateness_max_us,
                voltage_clamps, heartbeats, failed_cycles, resynchronizations);
  return text;
}

struct GalilArmDriver::Runtime {
  GalilConnection connection;
  bool started = false;
  bool faulted = false;
  bool shut_down = false;
  std::string identity;
  double tick_seconds = 0.0;
  double watchdog_timeout_ms = std::numeric_limits<double>::quiet_NaN();
  int joints = 0;
  std::array<int, kGalilMaxJoints> axis_index{};
  std::string measure_command;  // built once
  CommandBuffer command;        // the cycle's OF / heartbeat
  long heartbeat = 0;
  long cycle_index = 0;
  Clock::time_point last_heartbeat{};

  // The latest measurement.
  std::array<double, kMostMeasurementFields> fields{};
  int measure_fields = 0;
  // The controller runs drivers/galil/watchdog.dmc's brake (BRKON defined):
  // a fault hands the stop to it (BRK=1) instead of turning the motors off.
  bool controller_brake = false;
  std::array<double, kGalilMaxJoints> q{}, v{}, tv{};
  std::array<bool, kGalilMaxJoints> motor_off{};
  Eigen::VectorXd measurement;  // q1..qN v1..vN, allocated once
  std::span<const int> axes() const {
    return {axis_index.data(), static_cast<std::size_t>(joints)};
  }
  std::span<const double> positions() const { return {q.data(), static_cast<std::size_t>(joints)}; }
  std::span<const double> speeds() const { return {v.data(), static_cast<std::size_t>(joints)}; }
  // The field of BRKON in the cycle's MG (after TIME, TP, TV and MO).
  int brake_field() const { return MeasurementFields(joints); }
  void StoreMeasurement() {
    for (int j = 0; j < joints; ++j) {
      measurement[j] = q[j];
      measurement[joints + j] = v[j];
    }
  }
  double ticks = 0.0;
  bool have_previous = false;

  // Statistics.
  std::vector<std::uint32_t> histogram = std::vector<std::uint32_t>(kHistogramBins, 0);
  double latency_max_us = 0.0;
  double lateness_max_us = 0.0;
  long cycles = 0, misses = 0, clamps = 0, heartbeats = 0;
  int consecutive_misses = 0, max_consecutive_misses = 0;
  bool anchored = false;
  // The schedule: the cycle at simulated time t is due at anchor + t, where
  // anchor is the earliest phase (cycle start - t) seen so far. The Simulator
  // paces to a schedule of its own and is never ahead of it, so the earliest
  // phase is its schedule's; a cycle's lateness is its phase minus that.
  // A slow first cycle (a slow first guard sample) is then late by as much
  // as the burst of cycles that catches it up shows, and a schedule that
  // merely started later than the first cycle is no lateness at all.
  Clock::time_point anchor{}, first_cycle{}, last_cycle{};
  Clock::time_point latest_phase{};  // the latest phase seen

  // The first fault survived (see has_pending_fault()).
  bool pending = false;
  DriverFaultKind pending_kind = DriverFaultKind::kDeadlines;
  std::string pending_message;
  bool deadline_fault_noted = false;
  int failed_cycles = 0;                                       // in a row
  DriverFaultKind first_failure = DriverFaultKind::kProtocol;  // of the ones in a row
  long failed_cycles_total = 0;

  std::vector<std::string> log_lines;
};

GalilArmDriver::GalilArmDriver(GalilArmDriverOptions options)
    : options_(std::move(options)), runtime_(std::make_unique<Runtime>()) {
  Validate(options_);
  Runtime& r = *runtime_;
  const int n = num_joints();
  r.joints = n;
  for (int j = 0; j < n; ++j) r.axis_index[j] = options_.axes[j].axis - 'A';
  r.measure_command = "MG TIME";
  for (const char* operand : {",_TP", ",_TV", ",_MO"}) {
    for (int j = 0; j < n; ++j)
      r.measure_command += operand + std::string(1, options_.axes[j].axis);
  }
  r.measure_fields = MeasurementFields(n);
  r.measurement = Eigen::VectorXd::Zero(2 * Eigen::Index{n});
  set_name("galil_arm_driver");
  DeclareVectorInputPort("torque", n);
  DeclareVectorOutputPort("state", 2 * n, &GalilArmDriver::CalcState, systems::kNoInputs);
  DeclareDiscreteState(Eigen::VectorXd::Zero(2 * Eigen::Index{n}));
  DeclareInitializationEvent([this](systems::Context* context) { Initialize(context); });
  DeclarePeriodicDiscreteUpdateEvent(options_.period, 0.0, &GalilArmDriver::Cycle);
}

GalilArmDriver::~GalilArmDriver() {
  if (runtime_->started && !runtime_->shut_down && !runtime_->faulted) Shutdown();
}

bool GalilArmDriver::started() const { return runtime_->started; }

std::string GalilArmDriver::controller_identity() const { return runtime_->identity; }

const Eigen::VectorXd& GalilArmDriver::last_measurement() const { return runtime_->measurement; }

double GalilArmDriver::last_measurement_time() const {
  return runtime_->ticks * runtime_->tick_seconds;
}

std::vector<std::string> GalilArmDriver::log_lines() const { return runtime_->log_lines; }

bool GalilArmDriver::has_pending_fault() const { return runtime_->pending; }

DriverFaultKind GalilArmDriver::pending_fault_kind() const { return runtime_->pending_kind; }

std::string GalilArmDriver::pending_fault() const { return runtime_->pending_message; }

void GalilArmDriver::NotePendingFault(DriverFaultKind kind, double time,
                                      const std::string& what) const {
  Runtime& r = *runtime_;
  const std::string line = std::string(ToString(kind)) + " at t = " + Format(time) + " s: " + what;
  Log("FAULT survived (" + line + "); the link works: the run stops the arm under control");
  if (r.pending) return;
  r.pending = true;
  r.pending_kind = kind;
  r.pending_message = line;
}

void GalilArmDriver::Log(const std::string& line) const {
  runtime_->log_lines.push_back(line);
  if (options_.log) {
    options_.log(line);
  } else {
    std::clog << "galil: " << line << std::endl;
  }
}

void GalilArmDriver::CalcState(const systems::Context& context, Eigen::VectorXd* state) const {
  *state = context.get_discrete_state();
}

void GalilArmDriver::Fault(DriverFaultKind kind, double time, const std::string& what) const {
  Runtime& r = *runtime_;
  r.faulted = true;
  const std::string when = std::isnan(time) ? "during start-up" : "at t = " + Format(time) + " s";
  Log("FAULT (" + std::string(ToString(kind)) + ") " + when + ": " + what);
  bool confirmed = false;
  bool braked = false;
  std::string why_not = "the link is down";
  // With the arm possibly moving (a fault during the run) and the brake
  // program on the controller, the controller stops it (IEC 60204-1
  // category 1); motors off at once only on request (category 0), during
  // start-up, or without the program.
  const bool hand_over =
      r.controller_brake && !std::isnan(time) && kind != DriverFaultKind::kPowerOff;
  if (r.connection.is_open() && hand_over) {
    try {
      if (kind != DriverFaultKind::kControllerBrake) {
        r.connection.CommandAccepted("BRK=1", options_.fault_timeout);
        Log("fault: the stop is handed to the controller's brake program (BRK=1): it brakes the "
            "arm to rest, then turns the motors off");
      }
      confirmed = braked = WaitForControllerBrake();
    } catch (const GalilError& e) {
      why_not = e.what();
      Log("fault: the controller's brake could not be followed: " + why_not +
          "; its watchdog brakes the arm once the heartbeat stops");
    }
  } else if (r.connection.is_open()) {
    try {
      const CommandBuffer zero = ZeroTorqueCommand(r.axes());
      r.connection.CommandAccepted(zero.view(), options_.fault_timeout);
      r.connection.CommandAccepted("MO", options_.fault_timeout);
      confirmed = true;
      Log("fault: zero torque (OF) and motors off (MO) acknowledged by the controller");
    } catch (const GalilError& e) {
      why_not = e.what();
      Log("fault: could not command the motors off: " + why_not);
    }
  }
  r.connection.Close();
  std::string message =
      "Galil driver fault (" + std::string(ToString(kind)) + ") " + when + ": " + what + "; ";
  if (braked) {
    message += "the controller's brake brought the arm to rest, then turned the motors off";
  } else if (confirmed) {
    message += "zero torque and motors off acknowledged by the controller";
  } else {
    message +=
        "the motors could not be commanded off (" + why_not + "); once the heartbeat stops" +
        (std::isnan(r.watchdog_timeout_ms) ? std::string()
                                           : " (after " + Format(r.watchdog_timeout_ms) + " ms)") +
        (r.controller_brake ? " the controller's brake program brakes the arm to rest and then "
                              "turns them off"
                            : " the controller's heartbeat watchdog turns them off");
  }
  throw DriverFault(kind, time, confirmed, message);
}

bool GalilArmDriver::WaitForControllerBrake() const {
  Runtime& r = *runtime_;
  std::string ask = "MG ";
  for (int j = 0; j < r.joints; ++j) ask += std::string("_MO") + options_.axes[j].axis + ",";
  ask += "BRKON";
  const auto start = Clock::now();
  const auto deadline = start + options_.controller_brake_wait;
  std::array<double, kGalilMaxJoints + 1> state{};
  const std::span<double> read(state.data(), static_cast<std::size_t>(r.joints) + 1);
  while (Clock::now() < deadline) {
    r.connection.CommandNumbers(ask, read, options_.fault_timeout);
    const bool all_off =
        std::all_of(read.begin(), read.end() - 1, [](double mo) { return mo != 0.0; });
    if (all_off && read.back() == 0.0) {
      Log("fault: the controller's brake brought the arm to rest and turned the motors off after " +
          Format(std::chrono::duration<double>(Clock::now() - start).count()) + " s");
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  Log("fault: the controller's brake did not finish within " +
      Format(std::chrono::duration<double>(options_.controller_brake_wait).count()) +
      " s: motors off (MO)");
  r.connection.CommandAccepted("MO", options_.fault_timeout);
  return false;
}

void GalilArmDriver::Measure(std::chrono::nanoseconds timeout) const {
  Runtime& r = *runtime_;
  r.connection.CommandNumbers(
      r.measure_command,
      std::span<double>(r.fields.data(), static_cast<std::size_t>(r.measure_fields)), timeout);
  const double ticks = r.fields[0];
  const int n = r.joints;
  for (int j = 0; j < n; ++j) {
    const double q = JointAngle(options_.axes[j], r.fields[1 + j]);
    r.tv[j] = JointVelocity(options_.axes[j], r.fields[1 + n + j]);
    if (options_.velocity_source == GalilVelocitySource::kControllerTV || !r.have_previous) {
      r.v[j] = r.tv[j];
    } else if (ticks > r.ticks) {
      // Positions differentiated over the controller's own sample times.
      r.v[j] = (q - r.q[j]) / ((ticks - r.ticks) * r.tick_seconds);
    }  // same servo tick as the last read: the same sample, keep v
    r.q[j] = q;
    r.motor_off[j] = r.fields[1 + 2 * n + j] != 0.0;
  }
  if (r.have_previous && ticks < r.ticks) {
    throw GalilProtocolError("the controller's clock went backwards (TIME " + Format(r.ticks) +
                             " -> " + Format(ticks) + "): was it reset?");
  }
  r.ticks = ticks;
  r.have_previous = true;
  r.StoreMeasurement();
}

void GalilArmDriver::CheckSoleClient(std::string* step) const {
  Runtime& r = *runtime_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // TH prints this connection's handle as "IHx TCP PORT <controller port>
  // TO IP ADDRESS a,b,c,d PORT <our port>" (drivers/galil/README.md).
  std::string address = r.connection.local_address();
  std::replace(address.begin(), address.end(), '.', ',');
  const std::string ours_ends =
      "TO IP ADDRESS " + address + " PORT " + std::to_string(r.connection.local_port());
  std::string ours, listing;
  std::vector<std::string> others;
  *step = "list the Ethernet handles (TH)";
  for (int attempt = 1;; ++attempt) {
    std::string reply;
    try {
      reply = std::string(r.connection.Command("TH", options_.setup_timeout).data);
    } catch (const GalilCommandRejected& e) {
      Fault(DriverFaultKind::kStartUp, nan,
            "the controller rejected TH (TC1: " + std::to_string(e.code()) + " " + e.text() +
                "), so start-up cannot tell whether another client is connected; accepted: a "
                "controller that lists its Ethernet handles with TH, or require_sole_client = "
                "false");
    }
    ours.clear();
    listing.clear();
    others.clear();
    std::size_t begin = 0;
    while (begin <= reply.size()) {
      std::size_t end = reply.find('\n', begin);
      if (end == std::string::npos) end = reply.size();
      std::string line = reply.substr(begin, end - begin);
      begin = end + 1;
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      while (!line.empty() && line.front() == ' ') line.erase(0, 1);
      if (line.size() < 3 || line.compare(0, 2, "IH") != 0) continue;  // the controller's line
      if (!listing.empty()) listing += "; ";
      listing += line;
      if (line.find("AVAILABLE") != std::string::npos) continue;
      if (line.size() >= ours_ends.size() &&
          line.compare(line.size() - ours_ends.size(), ours_ends.size(), ours_ends) == 0) {
        ours = line;
      } else {
        others.push_back(line);
      }
    }
    if (ours.empty()) {
      Fault(DriverFaultKind::kStartUp, nan,
            "TH lists no handle for this connection (a line ending '" + ours_ends +
                "'), so start-up cannot tell this driver from other clients; TH listed: " +
                (listing.empty() ? std::string("no handle") : listing) +
                "; accepted: a TH listing with this connection in it (behind address "
                "translation set require_sole_client = false)");
    }
    // A client that has just closed its connection may hold its handle a
    // moment longer: look again twice before refusing.
    if (others.empty() || attempt == 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::string others_text;
  for (const std::string& other : others) others_text += (others_text.empty() ? "" : "; ") + other;
  Log("start-up: Ethernet handles (TH): this driver on " + ours.substr(0, 3) + ", " +
      (others.empty() ? std::string("no other client") : "other clients: " + others_text));
  if (!others.empty()) {
    Fault(DriverFaultKind::kStartUp, nan,
          "another client is connected to the controller: TH lists " + others_text +
              " besides this driver's " + ours +
              "; accepted: no Ethernet handle in use but this driver's (close the other "
              "program: it could command the motors during the run), or require_sole_client = "
              "false");
  }
}

void GalilArmDriver::RequireBrakeProgram(const std::string& refusal) const {
  if (!runtime_->controller_brake) {
    Fault(DriverFaultKind::kStartUp, std::numeric_limits<double>::quiet_NaN(), refusal);
  }
}

void GalilArmDriver::CheckBrakeProgramId() const {
  Runtime& r = *runtime_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const long expected = *options_.expected_brake_program_id;
  const std::string load =
      " Download the brake program armguard generates for this arm (brake_program.dmc, which "
      "armguard hardware writes into its run folder) and run it from #AUTO.";
  RequireBrakeProgram(
      "the controller runs no brake program (MG BRKON was rejected): a lost link would turn the "
      "motors off with the arm moving." +
      load);
  std::array<double, 1> id{};
  try {
    r.connection.CommandNumbers("MG BRKID", id, options_.setup_timeout);
  } catch (const GalilCommandRejected&) {
    Fault(DriverFaultKind::kStartUp, nan,
          "the controller's brake program has no BRKID: it is not one generated for an arm of "
          "N joints (expected BRKID = " +
              std::to_string(expected) + ")." + load);
  }
  if (id[0] != static_cast<double>(expected)) {
    Fault(DriverFaultKind::kStartUp, nan,
          "the controller's brake program is BRKID = " + Format(id[0]) +
              ", the one for this arm, "
              "its axes and its limits is BRKID = " +
              std::to_string(expected) + "." + load);
  }
  Log("start-up: the controller's brake program is this arm's (BRKID = " +
      std::to_string(expected) + ")");
}

void GalilArmDriver::CheckControllerBrakeProgram() const {
  Runtime& r = *runtime_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const GalilBrakeConstants& e = *options_.expected_brake;
  const std::string refuse =
      " The guard keeps the arm where that brake stops it if the link is lost "
      "(hardware.controller_brake); load drivers/galil/watchdog.dmc with the constants "
      "BrakeConstantsAsDmc() prints for this scenario, or set guard_keeps: false.";
  RequireBrakeProgram(
      "the guard relies on the controller's brake program, but the controller runs none "
      "(MG BRKON was rejected)." +
      refuse);
  if (!(r.watchdog_timeout_ms <= options_.expected_watchdog_ms)) {
    Fault(DriverFaultKind::kStartUp, nan,
          "the controller's heartbeat timeout " + options_.watchdog_timeout_variable + " = " +
              Format(r.watchdog_timeout_ms) + " ms is longer than the " +
              Format(options_.expected_watchdog_ms) +
              " ms the guard's condition assumes (hardware.controller_brake.watchdog_ms)." +
              refuse);
  }
  std::array<double, 10> read{};
  r.connection.CommandNumbers("MG QLO1,QLO2,QHI1,QHI2,BMN1,BMN2,AMX1,AMX2,NMV1,NMV2", read,
                              options_.setup_timeout);
  const std::array<const char*, 10> names{"QLO1", "QLO2", "QHI1", "QHI2", "BMN1",
                                          "BMN2", "AMX1", "AMX2", "NMV1", "NMV2"};
  // NMV is in mNm per volt in the program.
  const std::array<double, 10> expected{e.target_lower[0],
                                        e.target_lower[1],
                                        e.target_upper[0],
                                        e.target_upper[1],
                                        e.min_deceleration[0],
                                        e.min_deceleration[1],
                                        e.max_deceleration[0],
                                        e.max_deceleration[1],
                                        1000.0 * e.torque_per_volt[0],
                                        1000.0 * e.torque_per_volt[1]};
  for (std::size_t k = 0; k < read.size(); ++k) {
    const double tolerance = kBrakeConstantTolerance * std::max(1.0, std::abs(expected[k]));
    if (!(std::abs(read[k] - expected[k]) <= tolerance)) {
      Fault(DriverFaultKind::kStartUp, nan,
            std::string("the controller's brake program has ") + names[k] + " = " +
                Format(read[k]) + ", the guard assumes " + Format(expected[k]) + " (within " +
                Format(tolerance) + ")." + refuse);
    }
  }
  Log("start-up: the controller's brake program matches the guard's condition (WDT " +
      Format(r.watchdog_timeout_ms) + " ms <= " + Format(options_.expected_watchdog_ms) +
      " ms; targets, decelerations and Nm per volt agree)");
}

void GalilArmDriver::CheckAtRestAndPose(std::string* step) const {
  Runtime& r = *runtime_;
  const GalilArmDriverOptions& o = options_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // The speed from two position reads a known interval apart on the
  // controller's own clock (TIME): TV alone averages over about 0.25 s and
  // lags a motion that has just begun, so both must be below the limit.
  const int n = r.joints;
  std::array<double, kMostMeasurementFields> first_fields{}, second_fields{};
  const auto fields = static_cast<std::size_t>(MeasurementFields(n));
  const std::span<double> first(first_fields.data(), fields), second(second_fields.data(), fields);
  *step = "measure the speed with the motors off (" + r.measure_command + ", twice)";
  r.connection.CommandNumbers(r.measure_command, first, o.setup_timeout);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.start_speed_interval));
  r.connection.CommandNumbers(r.measure_command, second, o.setup_timeout);
  const double elapsed = (second[0] - first[0]) * r.tick_seconds;
  if (!(elapsed > 0.0)) {
    Fault(DriverFaultKind::kStartUp, nan,
          "the controller's clock did not advance between two reads " +
              Format(o.start_speed_interval * 1e3) + " ms apart (TIME " + Format(first[0]) +
              " -> " + Format(second[0]) + "), so the arm's speed cannot be measured");
  }
  std::vector<double> speed(n), tv(n), q(n);
  for (int j = 0; j < n; ++j) {
    speed[j] =
        (JointAngle(o.axes[j], second[1 + j]) - JointAngle(o.axes[j], first[1 + j])) / elapsed;
    tv[j] = JointVelocity(o.axes[j], second[1 + n + j]);
    q[j] = JointAngle(o.axes[j], second[1 + j]);
  }
  Log("start-up: at rest: q' = " + FormatJoints(speed) + " rad/s from the positions over " +
      Format(elapsed * 1e3) + " ms of the controller's clock, TV " + FormatJoints(tv) +
      " rad/s; accepted: at most " + Format(o.start_speed_limit) + " rad/s");
  for (int j = 0; j < n; ++j) {
    if (!(std::abs(speed[j]) <= o.start_speed_limit && std::abs(tv[j]) <= o.start_speed_limit)) {
      Fault(DriverFaultKind::kStartUp, nan,
            "the arm is moving with the motors off: joint " + std::to_string(j + 1) +
                " at q' = " + Format(speed[j]) + " rad/s (positions over " + Format(elapsed * 1e3) +
                " ms of the controller's clock; TV " + Format(tv[j]) +
                " rad/s); accepted: at most start_speed_limit = " + Format(o.start_speed_limit) +
                " rad/s on every joint, by both measures: bring the arm to rest (and stop "
                "whatever moves it) before starting");
    }
  }

  const bool check_pose = o.start_pose_check == GalilStartPoseCheck::kRequired ||
                          (o.start_pose_check == GalilStartPoseCheck::kAuto && !o.define_positions);
  if (!check_pose) {
    Log(o.start_pose_check == GalilStartPoseCheck::kOff
            ? "start-up: the encoders are not checked against the start pose (start_pose_check "
              "off)"
            : "start-up: the encoders are not checked against the start pose: DP defines them "
              "from it (start_pose_check 'required' compares them first)");
    return;
  }
  const std::string why = o.define_positions
                              ? "start_pose_check is 'required': the encoders were referenced "
                                "before, DP only re-asserts the pose"
                              : "define_positions is off: the counts are the pose";
  Log("start-up: the encoders read q = " + FormatJoints(q) + " rad, the start pose is " +
      FormatJoints(o.initial_position) + " rad; accepted: within " +
      Format(o.start_pose_tolerance) + " rad (" + why + ")");
  for (int j = 0; j < n; ++j) {
    const double off = q[j] - o.initial_position[j];
    if (!(std::abs(off) <= o.start_pose_tolerance)) {
      Fault(DriverFaultKind::kStartUp, nan,
            "the encoders disagree with the start pose: joint " + std::to_string(j + 1) +
                " reads q = " + Format(q[j]) + " rad, initial_position[" + std::to_string(j) +
                "] = " + Format(o.initial_position[j]) + " rad, off by " + Format(off) +
                " rad; accepted: at most start_pose_tolerance = " + Format(o.start_pose_tolerance) +
                " rad (checked because " + why +
                "): bring the arm to the start pose, home it, or correct the start pose");
    }
  }
}

void GalilArmDriver::StartUp() const {
  Runtime& r = *runtime_;
  if (r.started) return;
  if (r.faulted || r.shut_down) {
    throw DriverFault(DriverFaultKind::kStartUp, std::numeric_limits<double>::quiet_NaN(), false,
                      "Galil driver: a driver that has faulted or shut down cannot start again; "
                      "make a new one");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto timeout = options_.setup_timeout;
  const int n = r.joints;
  // "KP 0,0" with the joints' axes at their positions among A..H, each
  // joint's value from `value_of(j)`.
  auto axis_command = [&](const char* name, const auto& value_of, bool integer) {
    std::array<double, kGalilMaxJoints> values{};
    for (int j = 0; j < n; ++j) values[j] = value_of(j);
    CommandBuffer c;
    c.Append(name);
    c.Append(' ');
    c.AppendAxisValues(r.axes(), std::span<const double>(values.data(), n), integer);
    return std::string(c.view());
  };
  const auto zero = [](int) { return 0.0; };
  std::string axis_letters;
  for (int j = 0; j < n; ++j) axis_letters += options_.axes[j].axis;
  std::string step = "connect";
  auto send = [&](const std::string& what, const std::string& command) {
    step = what + " (" + command + ")";
    r.connection.CommandAccepted(command, timeout);
    Log("start-up: " + what + ": " + command);
  };
  try {
    Log("start-up: connecting to " + options_.host + ":" + std::to_string(options_.port));
    r.connection.Connect(options_.host, options_.port, options_.connect_timeout);
    Log("start-up: connected to " + r.connection.address() + " (TCP_NODELAY " +
        (r.connection.no_delay() ? "on" : "OFF") + ")");

    step = "identify (^R^V)";
    r.identity = std::string(r.connection.Command("\x12\x16", timeout).data);
    Log("start-up: controller identifies as '" + r.identity + "'");
    if (r.identity.rfind(options_.expected_model_prefix, 0) != 0) {
      Fault(DriverFaultKind::kStartUp, nan,
            "the controller identifies as '" + r.identity + "', expected a model starting with '" +
                options_.expected_model_prefix + "'");
    }
    if (options_.require_sole_client) {
      CheckSoleClient(&step);
    } else {
      Log("start-up: WARNING: other clients on the controller are not checked "
          "(require_sole_client is off)");
    }

    step = "read the servo period (MG _TM)";
    std::array<double, 1> tm{};
    r.connection.CommandNumbers("MG _TM", tm, timeout);
    r.tick_seconds = tm[0] * 1e-6 * options_.controller_tick_scale;
    Log("start-up: servo period TM " + Format(tm[0]) + " us (servo tick " +
        Format(r.tick_seconds * 1e6) + " us)");

    send("motors off", "MO");
    send("zero command", axis_command("OF", zero, false));
    send("proportional gain to zero", axis_command("KP", zero, false));
    send("integral gain to zero", axis_command("KI", zero, false));
    send("derivative gain to zero", axis_command("KD", zero, false));
    send("off-on-error off (no position loop)", axis_command("OE", zero, true));
    send("torque (voltage) limits",
         axis_command(
             "TL", [&](int j) { return options_.axes[j].voltage_limit; }, false));

    step = "check the heartbeat watchdog (MG " + options_.watchdog_timeout_variable + ")";
    try {
      std::array<double, 1> wdt{};
      r.connection.CommandNumbers("MG " + options_.watchdog_timeout_variable, wdt, timeout);
      r.watchdog_timeout_ms = wdt[0];
      const double heartbeat_ms = options_.heartbeat_every * options_.period * 1e3;
      Log("start-up: heartbeat watchdog present: timeout " + Format(wdt[0]) +
          " ms, heartbeat every " + Format(heartbeat_ms) + " ms");
      if (!(heartbeat_ms < 0.5 * wdt[0])) {
        Fault(DriverFaultKind::kStartUp, nan,
              "a heartbeat every " + Format(heartbeat_ms) + " ms is too slow for the watchdog's " +
                  Format(wdt[0]) +
                  " ms timeout (it must be under half of it: lower heartbeat_every)");
      }
    } catch (const GalilCommandRejected& e) {
      if (options_.require_watchdog) {
        Fault(DriverFaultKind::kStartUp, nan,
              "the controller runs no heartbeat watchdog: 'MG " +
                  options_.watchdog_timeout_variable +
                  "' was rejected (TC1: " + std::to_string(e.code()) + " " + e.text() +
                  "); load and run drivers/galil/watchdog.dmc on the controller, or set "
                  "require_watchdog = false");
      }
      Log("start-up: WARNING: no heartbeat watchdog on the controller (require_watchdog is off)");
    }
    send("reset the heartbeat", options_.heartbeat_variable + "=0");
    CheckAtRestAndPose(&step);
    if (!std::isnan(r.watchdog_timeout_ms)) {
      step = "look for the controller's brake (MG BRKON)";
      try {
        std::array<double, 1> braking{};
        r.connection.CommandNumbers("MG BRKON", braking, timeout);
        r.controller_brake = true;
        r.measure_command += ",BRKON";
        r.measure_fields = MeasurementFields(n) + 1;
        Log("start-up: the controller's brake program is present (BRKON): a fault the host "
            "cannot stop the arm from hands the stop to it (BRK=1)");
      } catch (const GalilCommandRejected&) {
        Log("start-up: WARNING: the controller runs no brake program (BRKON undefined): on a "
            "fault the motors go off at once (drivers/galil/watchdog.dmc has the brake)");
      }
    }
    if (options_.expected_brake) {
      step = "check the controller's brake against the guard's (MG QLO1,...)";
      CheckControllerBrakeProgram();
    }
    if (options_.expected_brake_program_id) {
      step = "check the controller's brake program (MG BRKID)";
      CheckBrakeProgramId();
    }

    if (options_.define_positions) {
      send("define positions from the initial pose",
           axis_command(
               "DP",
               [&](int j) { return EncoderCounts(options_.axes[j], options_.initial_position[j]); },
               true));
    }
    step = "first measurement (" + r.measure_command + ")";
    Measure(timeout);
    Log("start-up: q = " + FormatJoints(r.positions()) +
        " rad, TV q' = " + FormatJoints(r.speeds()) + " rad/s");
    const std::string outside = OutsideLimits(options_, r.positions(), r.speeds());
    if (!outside.empty()) Fault(DriverFaultKind::kLimits, nan, outside + " before servo on");
    send("servo on", "SH " + axis_letters);
    r.heartbeat = 1;
    send("arm the heartbeat", options_.heartbeat_variable + "=1");
    r.last_heartbeat = Clock::now();
    r.started = true;
    Log("start-up: done; cycle every " + Format(options_.period * 1e3) + " ms, command timeout " +
        Format(std::chrono::duration<double, std::milli>(options_.cycle_timeout).count()) + " ms");
  } catch (const GalilError& e) {
    Fault(KindOf(e), nan, "start-up failed at '" + step + "': " + e.what());
  }
}

bool GalilArmDriver::Shutdown() const {
  Runtime& r = *runtime_;
  if (r.shut_down || !r.connection.is_open()) {
    r.shut_down = true;
    return false;
  }
  bool ok = true;
  try {
    const CommandBuffer zero = ZeroTorqueCommand(r.axes());
    r.connection.CommandAccepted(zero.view(), options_.setup_timeout);
    Log("shutdown: zero command: " + std::string(zero.view()));
  } catch (const GalilError& e) {
    ok = false;
    Log(std::string("shutdown: zero command failed: ") + e.what());
  }
  try {
    r.connection.CommandAccepted("MO", options_.setup_timeout);
    Log("shutdown: motors off: MO");
  } catch (const GalilError& e) {
    ok = false;
    Log(std::string("shutdown: motors off failed: ") + e.what());
  }
  r.connection.Close();
  r.shut_down = true;
  Log("shutdown: connection closed; " + statistics().Summary());
  return ok;
}

void GalilArmDriver::Initialize(systems::Context* context) const {
  StartUp();
  context->get_mutable_discrete_state() = runtime_->measurement;
}

void GalilArmDriver::Cycle(const systems::Context& context,
                           Eigen::Ref<Eigen::VectorXd> next) const {
  Runtime& r = *runtime_;
  const double t = context.get_time();
  if (!r.started || r.faulted || r.shut_down) {
    Fault(DriverFaultKind::kConnection, t,
          r.shut_down ? "the driver was shut down" : "the driver is not started");
  }
  const Clock::time_point start = Clock::now();
  const Clock::time_point phase =
      start - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t));
  if (!r.anchored) {
    r.anchor = r.latest_phase = phase;
    r.first_cycle = start;
    r.anchored = true;
  }
  r.anchor = std::min(r.anchor, phase);
  r.latest_phase = std::max(r.latest_phase, phase);
  const Clock::time_point due =
      r.anchor + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t));
  r.lateness_max_us = Microseconds(r.latest_phase - r.anchor);

  if (options_.power_off_requested && options_.power_off_requested()) {
    Fault(DriverFaultKind::kPowerOff, t,
          "power off requested (category 0 stop: motors off at once, the arm is not braked)");
  }
  const Eigen::VectorXd& torque = EvalInput(context, 0);
  const int n = r.joints;
  if (!torque.allFinite()) {
    Fault(DriverFaultKind::kInput, t,
          "the torque input is not finite " +
              FormatJoints(std::span<const double>(torque.data(), n)));
  }
  try {
    // 1. Torque as volts.
    std::array<double, kGalilMaxJoints> volts{};
    bool any_clamped = false;
    for (int j = 0; j < n; ++j) {
      bool clamped = false;
      volts[j] = CommandVolts(options_.axes[j], torque[j], &clamped);
      any_clamped = any_clamped || clamped;
    }
    if (any_clamped) ++r.clamps;
    r.command.Clear();
    r.command.Append("OF ");
    r.command.AppendAxisValues(r.axes(), std::span<const double>(volts.data(), n), false);
    // After a survived fault the stop runs at whatever rate the link allows.
    const auto timeout = r.pending ? options_.stop_cycle_timeout : options_.cycle_timeout;
    r.connection.CommandAccepted(r.command.view(), timeout);
    // 2. Heartbeat: every heartbeat_every cycles, or sooner when the cycles
    // run late: once heartbeat_every periods have passed on the host's
    // clock, and every cycle after a survived fault. Counted in cycles
    // alone, late cycles (replies 2 ms late) spaced the heartbeats beyond
    // the controller's 30 ms watchdog, whose brake then took the stop over
    // from the host's controlled stop.
    const bool heartbeat_due = ++r.cycle_index % options_.heartbeat_every == 0 || r.pending ||
                               std::chrono::duration<double>(start - r.last_heartbeat).count() >=
                                   options_.heartbeat_every * options_.period;
    if (heartbeat_due) {
      r.last_heartbeat = start;
      r.heartbeat = r.heartbeat >= 1000000000 ? 1 : r.heartbeat + 1;
      r.command.Clear();
      r.command.Append(options_.heartbeat_variable);
      r.command.Append('=');
      r.command.AppendInteger(r.heartbeat);
      r.connection.CommandAccepted(r.command.view(), timeout);
      ++r.heartbeats;
    }
    // 3. Measurement.
    Measure(timeout);
    r.failed_cycles = 0;
  } catch (const GalilConnectionError& e) {
    Fault(DriverFaultKind::kConnection, t, e.what());
  } catch (const GalilError& e) {
    // Late, malformed or rejected, with the link open: the cycle keeps the
    // last measurement (the connection resynchronizes before its next
    // command). A malformed or rejected reply, or more than
    // max_failed_cycles late ones in a row, is a fault survived so that the
    // arm can still be stopped under control; during that stop, more than
    // max_failed_cycles failed cycles in a row end the run.
    ++r.failed_cycles_total;
    if (r.failed_cycles++ == 0) r.first_failure = KindOf(e);
    const bool late = dynamic_cast<const GalilTimeoutError*>(&e) != nullptr;
    if (!r.connection.is_open() || (r.pending && r.failed_cycles > options_.max_failed_cycles)) {
      // Named after the first failure in the row: the cause (a garbage
      // reply); the last may be a resynchronization that timed out.
      Fault(r.first_failure, t,
            std::string(e.what()) + " (" + std::to_string(r.failed_cycles) +
                " failed cycles in a row; at most " + std::to_string(options_.max_failed_cycles) +
                " are survived)");
    }
    if (!r.pending && !late) {
      NotePendingFault(KindOf(e), t, e.what());
    } else if (!r.pending && r.failed_cycles > options_.max_failed_cycles) {
      NotePendingFault(DriverFaultKind::kTimeout, t,
                       std::to_string(r.failed_cycles) + " cycles in a row without a reply in " +
                           "time; the last: " + e.what());
      r.failed_cycles = 0;  // the stop's own budget
    }
  }
  const Clock::time_point end = Clock::now();

  // Statistics.
  const double latency_us = Microseconds(end - start);
  ++r.histogram[std::clamp(static_cast<int>(latency_us), 0, kHistogramBins - 1)];
  r.latency_max_us = std::max(r.latency_max_us, latency_us);
  ++r.cycles;
  r.last_cycle = end;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.period));
  if (end > due + period) {
    ++r.misses;
    r.max_consecutive_misses = std::max(r.max_consecutive_misses, ++r.consecutive_misses);
  } else {
    r.consecutive_misses = 0;
  }
  // Safety checks on what was measured.
  if (r.controller_brake && r.fields[r.brake_field()] != 0.0) {
    Fault(DriverFaultKind::kControllerBrake, t,
          "the controller's brake program took over (the heartbeat was late by more than its "
          "timeout): it brings the arm to rest, then turns the motors off");
  }
  for (int j = 0; j < n; ++j) {
    if (r.motor_off[j]) {
      Fault(DriverFaultKind::kMotorOff, t,
            std::string("the controller turned motor ") + options_.axes[j].axis + " (joint " +
                std::to_string(j + 1) +
                ") off by itself (heartbeat watchdog, off-on-error or an amplifier fault)");
    }
  }
  const std::string outside = OutsideLimits(options_, r.positions(), r.speeds());
  if (!outside.empty()) Fault(DriverFaultKind::kLimits, t, outside);

  // The loop's own timing, after what the controller reported (a brake or
  // a motor off it started is the cause, the late cycles its symptom).
  // Only while the run goes on: a failed cycle is late by its timeout and
  // has its own budget (max_failed_cycles), and the stop after a survived
  // fault runs at whatever rate the link allows.
  // However many late cycles are allowed in a row, a loop that falls behind
  // its schedule runs the guard's plan slower than the arm moves: each
  // command is held longer than the plan assumes (docs/drivers.md, "Real
  // time on a shared machine").
  const bool too_many_late = r.consecutive_misses > options_.max_consecutive_deadline_misses;
  const bool too_far_behind = end - due > options_.max_lateness;
  if ((too_many_late || too_far_behind) && !r.deadline_fault_noted && !r.pending &&
      r.failed_cycles == 0) {
    r.deadline_fault_noted = true;
    const std::string why =
        too_many_late
            ? std::to_string(r.consecutive_misses) +
                  " cycles in a row ended after their deadline (the last " +
                  Format(Microseconds(end - due - period)) + " us late; at most " +
                  std::to_string(options_.max_consecutive_deadline_misses) + " allowed)"
            : "the cycle ended " + Format(Microseconds(end - due) / 1000.0) +
                  " ms behind its schedule (at most " +
                  Format(std::chrono::duration<double, std::milli>(options_.max_lateness).count()) +
                  " ms allowed)";
    // A host that cannot keep its period cannot keep its own controlled
    // stop either: its commands would be held as long as its cycles are
    // late. The controller's brake program runs on the controller's clock,
    // so it takes the stop where it is loaded (docs/drivers.md, "Stops").
    // Without it the host's stop, late as it is, is still better than
    // motors off: the cycles go on while the run stops the arm.
    if (r.controller_brake) Fault(DriverFaultKind::kDeadlines, t, why);
    NotePendingFault(DriverFaultKind::kDeadlines, t, why);
  }
  next = r.measurement;
}

GalilLoopStatistics GalilArmDriver::statistics() const {
  const Runtime& r = *runtime_;
  GalilLoopStatistics s;
  s.cycles = r.cycles;
  s.deadline_misses = r.misses;
  s.max_consecutive_misses = r.max_consecutive_misses;
  s.latency_max_us = r.latency_max_us;
  s.lateness_max_us = r.lateness_max_us;
  s.voltage_clamps = r.clamps;
  s.heartbeats = r.heartbeats;
  s.failed_cycles = r.failed_cycles_total;
  s.resynchronizations = r.connection.resynchronizations();
  if (r.cycles > 0) {
    // Bin i holds latencies in [i, i + 1) us: report its middle.
    const auto percentile = [&](double fraction) {
      const double wanted = fraction * static_cast<double>(r.cycles);
      double seen = 0.0;
      for (int i = 0; i < kHistogramBins; ++i) {
        seen += r.histogram[i];
        if (seen >= wanted) return std::min(i + 0.5, r.latency_max_us);
      }
      return r.latency_max_us;
    };
    s.latency_median_us = percentile(0.5);
    s.latency_p99_us = percentile(0.99);
  }
  if (r.cycles > 1) {
    s.wall_seconds = std::chrono::duration<double>(r.last_cycle - r.first_cycle).count();
    if (s.wall_seconds > 0.0) s.achieved_rate_hz = (r.cycles - 1) / s.wall_seconds;
  }
  return s;
}

}  // namespace armguard::drivers
