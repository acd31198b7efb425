#include "armguard/diagrams/galil_brake_condition.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::diagrams {

safety::ControllerBrakeParameters ControllerBrakeParametersOf(
    const drivers::GalilBrakeConstants& c, const std::array<drivers::GalilAxisScaling, 2>& axes,
    double watchdog_s, double loop_s) {
  safety::ControllerBrakeParameters p;
  p.target_lower = c.target_lower;
  p.target_upper = c.target_upper;
  p.min_deceleration = c.min_deceleration;
  p.max_deceleration = c.max_deceleration;
  for (int j = 0; j < 2; ++j) {
    p.torque_limit[j] = axes[j].voltage_limit * std::abs(axes[j].torque_per_volt());
  }
  p.rest_speed = c.rest_speed;
  p.damping = c.damping;
  // One loop to notice the stale heartbeat, one to output the first brake
  // torque (docs/method.md section 7, "The reaction delay").
  p.reaction_delay = watchdog_s + 2.0 * loop_s;
  p.loop_time = loop_s;
  p.timeout = c.timeout_ms * 1e-3;
  p.rest_hold = c.hold_ms * 1e-3;
  return p;
}

GalilBrakeCondition MakeGalilBrakeCondition(const multibody::ArmParameters& arm,
                                            const std::array<drivers::GalilAxisScaling, 2>& axes,
                                            const std::array<double, 2>& lower,
                                            const std::array<double, 2>& upper, double margin,
                                            double watchdog_ms, double loop_ms,
                                            double position_allowance, double velocity_allowance) {
  auto reject = [](const char* field, double value, const char* accepted) {
    systems::RejectValue("controller brake", field, value, accepted);
  };
  if (!(watchdog_ms > 0.0 && watchdog_ms <= 10000.0)) {
    reject("watchdog_ms", watchdog_ms, "in (0, 10000] ms");
  }
  if (!(loop_ms > 0.0 && loop_ms <= 1000.0)) reject("loop_ms", loop_ms, "in (0, 1000] ms");
  GalilBrakeCondition out;
  out.constants = drivers::MakeGalilBrakeConstants(arm, axes, lower, upper, margin);
  out.watchdog_ms = watchdog_ms;
  out.condition.brake =
      ControllerBrakeParametersOf(out.constants, axes, watchdog_ms * 1e-3, loop_ms * 1e-3);
  out.condition.position_allowance = position_allowance;
  out.condition.velocity_allowance = velocity_allowance;
  // held_torque is the guard's to set (safety::GuardModel); any valid
  // interval passes the parameters' validation here.
  safety::Validate(out.condition.brake);
  if (!(position_allowance >= 0.0 && std::isfinite(position_allowance))) {
    reject("position_allowance", position_allowance, "finite and >= 0 rad");
  }
  if (!(velocity_allowance >= 0.0 && std::isfinite(velocity_allowance))) {
    reject("velocity_allowance", velocity_allowance, "finite and >= 0 rad/s");
  }
  return out;
}

std::array<double, 2> FeedbackTorqueBound(const multibody::ArmParameters& arm, double payload_lower,
                                          double payload_upper, const std::array<double, 2>& kp,
                                          const std::array<double, 2>& kv,
                                          double position_allowance, double velocity_allowance) {
  using multibody::Interval;
  const auto model = multibody::MakeArmModel<Interval>(multibody::WithSlenderRodDefaults(arm),
                                                       Interval(payload_lower, payload_upper));
  // M depends on q2 only: every posture.
  const auto mass = multibody::MassMatrix(
      model,
      multibody::Vec2<Interval>{Interval(0.0), Interval(-std::numbers::pi, std::numbers::pi)});
  std::array<double, 2> bound{};
  for (int j = 0; j < 2; ++j) {
    Interval torque(0.0);
    for (int i = 0; i < 2; ++i) {
      const double correction = kp[i] * position_allowance + kv[i] * velocity_allowance;
      torque = torque + mass(j, i) * Interval(-correction, correction);
    }
    bound[j] = multibody::Magnitude(torque);
  }
  return bound;
}

}  // namespace armguard::diagrams
