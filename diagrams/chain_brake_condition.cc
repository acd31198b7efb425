#include "armguard/diagrams/chain_brake_condition.h"

#include <cmath>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::diagrams {

safety::ChainControllerBrakeParameters ChainControllerBrakeParametersOf(
    const drivers::ChainBrakeConstants& c, const drivers::ChainBrakeProgram& program,
    std::span<const drivers::GalilAxisScaling> axes, double line_us) {
  if (!(line_us > 0.0 && std::isfinite(line_us))) {
    systems::RejectValue("controller brake", "line_us", line_us, "finite and > 0 us");
  }
  if (static_cast<int>(axes.size()) != c.joints) {
    systems::RejectValue("controller brake", "axes", static_cast<double>(axes.size()),
                         "one axis per joint of the brake's constants");
  }
  safety::ChainControllerBrakeParameters p;
  p.joints = c.joints;
  for (int j = 0; j < c.joints; ++j) {
    p.target_lower[j] = c.target_lower[j];
    p.target_upper[j] = c.target_upper[j];
    p.min_deceleration[j] = c.min_deceleration[j];
    p.max_deceleration[j] = c.max_deceleration[j];
    // What the axis makes at its clamp whatever the amplifier's bias.
    p.torque_limit[j] = (axes[j].voltage_limit - std::abs(axes[j].voltage_offset)) *
                        std::abs(axes[j].torque_per_volt());
  }
  p.rest_speed = c.rest_speed;
  p.damping = c.damping;
  const double idle_pass = 1e-3 * c.loop_wait_ms + 1e-6 * line_us * program.loop_lines;
  p.loop_time = idle_pass + 1e-6 * line_us * program.brake_lines;
  p.reaction_delay = 1e-3 * c.watchdog_ms + idle_pass + p.loop_time;
  p.timeout = 1e-3 * c.timeout_ms;
  p.rest_hold = 1e-3 * c.hold_ms;
  safety::Validate(p);
  return p;
}

}  // namespace armguard::diagrams
