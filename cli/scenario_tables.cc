// The tables of the scenario file's regular sections (scenario_tables.h).
#include "armguard/cli/scenario_tables.h"

#include <limits>

#include "armguard/cli/run_bounds.h"

namespace armguard::cli {
namespace {

constexpr double kNoLimit = std::numeric_limits<double>::infinity();
constexpr Bounds kPositive{0.0, kNoLimit, true};
constexpr Bounds kNonNegative{0.0, kNoLimit};
// The file's cap on counts (cycles), where the driver only needs >= 1.
constexpr Bounds kCount{1, 1000000};

}  // namespace

const Fields<GuardSpec>& GuardFields() {
  using G = GuardSpec;
  using safety::CheckMethod;
  static const Fields<G> fields{
      {.key = "enabled", .member = &G::enabled},
      {.key = "period",
       .member = &G::period,
       .accepted = "a finite number > 0 (s)",
       .library_fields = {"period"}},
      {.key = "margin",
       .member = &G::margin,
       .accepted = "a finite number >= 0 (rad), less than half of each joint's range",
       .library_fields = {"margin"}},
      {.key = "lambda",
       .member = &G::lambda,
       .accepted = "a number in [0, 1]",
       .library_fields = {"lambda"}},
      {.key = "epsilon",
       .member = &G::epsilon,
       .accepted = "a finite number > 0 (rad/s)",
       .library_fields = {"epsilon"}},
      {.key = "max_boxes",
       .member = &G::max_boxes,
       .accepted = "an integer in [1, 1000000]",
       .library_fields = {"max_boxes"}},
      {.key = "check",
       .member = Names<G, CheckMethod>(
           &G::check_method, {{"path", CheckMethod::kPath}, {"paper", CheckMethod::kPaperBox}})},
      // One key for the library's two members: its texts name them.
      {.key = "payload",
       .member = Interval<G>{&G::payload_lower, &G::payload_upper},
       .accepted = "a pair [lo, hi] (kg) with 0 <= lo <= hi",
       .library_fields = {"payload_lower", "payload_upper"},
       .library_text = false},
      {.key = "torque_reserve",
       .member = &G::torque_reserve,
       .accepted = "a number in [0, 1) (fraction of each torque limit)",
       .library_fields = {"torque_reserve"}},
  };
  return fields;
}

const Fields<ControllerSpec>& ControllerFields() {
  using C = ControllerSpec;
  static const Fields<C> fields{
      {.key = "kv", .member = &C::kv, .bounds = kPositive, .unit = "1/s"},
      {.key = "kp", .member = &C::kp, .bounds = kPositive, .unit = "1/s^2"},
      {.key = "payload", .member = &C::payload, .bounds = kNonNegative, .unit = "kg"},
  };
  return fields;
}

const Fields<SimulationSpec>& SimulationFields() {
  using S = SimulationSpec;
  using diagrams::PlantKind;
  using systems::IntegratorKind;
  const auto integrator = [](IntegratorKind kind) {
    return std::pair<std::string, IntegratorKind>{systems::ToString(kind), kind};
  };
  const auto plant = [](PlantKind kind) {
    return std::pair<std::string, PlantKind>{diagrams::ToString(kind), kind};
  };
  static const Fields<S> fields{
      {.key = "duration",
       .member = &S::duration,
       .bounds = Bounds{0.0, kMostDuration, true},
       .unit = "s"},
      {.key = "plant",
       .member = Names<S, PlantKind>(&S::plant,
                                     {plant(PlantKind::kSimbody), plant(PlantKind::kAnalytic)})},
      {.key = "integrator",
       .member = Names<S, IntegratorKind>(
           &S::integrator,
           {integrator(IntegratorKind::kCvodeBdf), integrator(IntegratorKind::kCvodeAdams),
            integrator(IntegratorKind::kArkodeDormandPrince)})},
      {.key = "rtol", .member = &S::rtol, .bounds = Bounds{0.0, 1.0, true, true}},
      {.key = "atol", .member = &S::atol, .bounds = kPositive},
      {.key = "log_period",
       .member = &S::log_period,
       .accepted = "a finite number in (0, duration] (s)"},
  };
  return fields;
}

// The file's timeouts are in ms where the driver's are in nanoseconds, with
// upper bounds the driver does not set: the file keeps its own ranges, and
// a driver error on them (it cannot come after these) shows the file's.
const Fields<HardwareSpec>& HardwareFields() {
  using H = HardwareSpec;
  static const Fields<H> fields{
      {.key = "address",
       .member = &H::address,
       .accepted = "\"HOST:PORT\" with PORT in [1, 65535], e.g. \"127.0.0.1:23\""},
      {.key = "period",
       .member = &H::period,
       .bounds = Bounds{0.0, 1.0, true},
       .unit = "s, the servo loop's period",
       .library_fields = {"period"},
       .library_text = false},
      {.key = "cycle_timeout_ms",
       .member = &H::cycle_timeout_ms,
       .bounds = Bounds{0.0, 10000.0, true},
       .unit = "ms",
       .library_fields = {"cycle_timeout"},
       .library_text = false},
      {.key = "setup_timeout_ms",
       .member = &H::setup_timeout_ms,
       .bounds = Bounds{0.0, 60000.0, true},
       .unit = "ms",
       .library_fields = {"setup_timeout"},
       .library_text = false},
      {.key = "connect_timeout_ms",
       .member = &H::connect_timeout_ms,
       .bounds = Bounds{0.0, 60000.0, true},
       .unit = "ms",
       .library_fields = {"connect_timeout"},
       .library_text = false},
      {.key = "max_late_cycles",
       .member = &H::max_late_cycles,
       .bounds = kCount,
       .library_fields = {"max_consecutive_deadline_misses"},
       .library_text = false},
      {.key = "max_lateness_ms",
       .member = &H::max_lateness_ms,
       .bounds = Bounds{0.0, 60000.0, true},
       .unit = "ms",
       .library_fields = {"max_lateness"},
       .library_text = false},
      {.key = "velocity_source",
       .member = Names<H, drivers::GalilVelocitySource>(
           &H::velocity_source,
           {{"differentiated", drivers::GalilVelocitySource::kDifferentiatedPositions},
            {"tv", drivers::GalilVelocitySource::kControllerTV}})},
      {.key = "define_positions", .member = &H::define_positions},
      {.key = "require_watchdog", .member = &H::require_watchdog},
      {.key = "heartbeat_every",
       .member = &H::heartbeat_every,
       .bounds = kCount,
       .unit = "cycles",
       .library_fields = {"heartbeat_every"},
       .library_text = false},
  };
  return fields;
}

const Fields<drivers::GalilAxisScaling>& AxisFields() {
  using A = drivers::GalilAxisScaling;
  static const Fields<A> fields{
      {.key = "axis",
       .member = &A::axis,
       .accepted = "an axis letter A to H",
       .library_fields = {"axis"}},
      {.key = "counts_per_radian",
       .member = &A::counts_per_radian,
       .accepted = "a finite number > 0",
       .unit = "encoder counts per joint radian",
       .library_fields = {"counts_per_radian"}},
      {.key = "amplifier_gain",
       .member = &A::amplifier_gain,
       .accepted = "a finite number > 0",
       .unit = "A/V",
       .library_fields = {"amplifier_gain"}},
      {.key = "torque_constant",
       .member = &A::torque_constant,
       .accepted = "a finite number > 0",
       .unit = "Nm/A at the joint",
       .library_fields = {"torque_constant"}},
      {.key = "direction",
       .member = &A::direction,
       .accepted = "+1 or -1",
       .library_fields = {"direction"}},
      {.key = "position_offset",
       .member = &A::position_offset,
       .accepted = "a finite number (rad)",
       .library_fields = {"position_offset"}},
      {.key = "voltage_offset",
       .member = &A::voltage_offset,
       .accepted = "a finite number smaller in magnitude than voltage_limit (V)",
       .library_fields = {"voltage_offset"}},
      {.key = "voltage_limit",
       .member = &A::voltage_limit,
       .accepted = "a number in (0, 9.998] (V)",
       .library_fields = {"voltage_limit"}},
  };
  return fields;
}

const Fields<HardwareStopSpec>& StopFields() {
  using S = HardwareStopSpec;
  static const Fields<S> fields{
      {.key = "time_constant",
       .member = &S::time_constant,
       .accepted = "a finite number > 0 (s)",
       .library_fields = {"stop_time_constant"}},
      {.key = "speed",
       .member = &S::speed,
       .accepted = "a finite number > 0 (rad/s)",
       .library_fields = {"stop_speed"}},
      {.key = "timeout",
       .member = &S::timeout,
       .accepted = "a number in [0, 60] (s)",
       .library_fields = {"stop_timeout"}},
  };
  return fields;
}

const Fields<HardwareStartSpec>& StartFields() {
  using S = HardwareStartSpec;
  static const Fields<S> fields{
      {.key = "speed",
       .member = &S::speed,
       .accepted = "a finite number > 0 (rad/s)",
       .library_fields = {"start_speed_limit"}},
      {.key = "interval",
       .member = &S::speed_interval,
       .accepted = "a number in (0, 1] (s)",
       .library_fields = {"start_speed_interval"}},
      {.key = "pose_check",
       .member = Names<S, drivers::GalilStartPoseCheck>(
           &S::pose_check, {{"auto", drivers::GalilStartPoseCheck::kAuto},
                            {"required", drivers::GalilStartPoseCheck::kRequired},
                            {"off", drivers::GalilStartPoseCheck::kOff}})},
      {.key = "pose_tolerance",
       .member = &S::pose_tolerance,
       .accepted = "a finite number > 0 (rad)",
       .library_fields = {"start_pose_tolerance"}},
      {.key = "sole_client", .member = &S::sole_client},
  };
  return fields;
}

// diagrams::MakeGalilBrakeCondition judges some of these, but only while
// building the hardware run (with the arm and the axes) and with a plain
// std::invalid_argument: the file checks its own ranges.
const Fields<HardwareControllerBrakeSpec>& ControllerBrakeFields(ControllerBrakeKeys keys) {
  using B = HardwareControllerBrakeSpec;
  static const Fields<B> fields{
      {.key = "guard_keeps", .member = &B::guard_keeps},
      {.key = "watchdog_ms",
       .member = &B::watchdog_ms,
       .bounds = Bounds{0.0, 10000.0, true},
       .unit = "ms"},
      {.key = "loop_ms", .member = &B::loop_ms, .bounds = Bounds{0.0, 1000.0, true}, .unit = "ms"},
      {.key = "margin",
       .member = &B::margin,
       .bounds = Bounds{0.0, 0.5, false, true},
       .unit = "rad"},
      {.key = "position_allowance",
       .member = &B::position_allowance,
       .bounds = kNonNegative,
       .unit = "rad"},
      {.key = "velocity_allowance",
       .member = &B::velocity_allowance,
       .bounds = kNonNegative,
       .unit = "rad/s"},
      {.key = "feedback_torque",
       .member = &B::feedback_torque,
       .bounds = kNonNegative,
       .unit = "Nm"},
  };
  // A chain's program fixes its own timing and targets: the rest only.
  static const Fields<B> chain = [] {
    Fields<B> kept;
    for (const Field<B>& field : fields) {
      const std::string key = field.key;
      if (key == "guard_keeps" || key == "position_allowance" || key == "velocity_allowance") {
        kept.push_back(field);
      }
    }
    return kept;
  }();
  return keys == ControllerBrakeKeys::kChain ? chain : fields;
}

}  // namespace armguard::cli
