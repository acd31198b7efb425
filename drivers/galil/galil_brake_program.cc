#include "armguard/drivers/galil/galil_brake_program.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "armguard/drivers/galil/galil_language.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/systems/framework/configuration_error.h"

namespace armguard::drivers {
namespace {

[[noreturn]] void Reject(const std::string& field, double value, const char* accepted) {
  systems::RejectValue("GalilBrakeConstants", field, value, accepted);
}

}  // namespace

void ValidateBrakeJoint(const char* owner, int joint, const BrakeJointConstants& c,
                        double deceleration_bound) {
  const std::string i = "[" + std::to_string(joint) + "]";
  auto reject = [&](const char* field, double value, const std::string& accepted) {
    systems::RejectValue(owner, field + i, value, accepted);
  };
  if (c.axis < 'A' || c.axis > 'H') reject("axes", c.axis, "a letter A to H");
  if (!(std::isfinite(c.counts_per_radian) && std::abs(c.counts_per_radian) >= 1.0)) {
    reject("counts_per_radian", c.counts_per_radian, "finite, |value| >= 1");
  }
  if (!(std::isfinite(c.torque_per_volt) && std::abs(c.torque_per_volt) > 1e-3)) {
    reject("torque_per_volt", c.torque_per_volt, "finite, |value| > 0.001 Nm/V");
  }
  if (!std::isfinite(c.angle_at_zero)) reject("angle_at_zero", c.angle_at_zero, "finite");
  if (!(c.target_lower < c.target_upper)) {
    reject("target_lower", c.target_lower, "below target_upper");
  }
  if (!(c.min_deceleration > 0.0 && c.min_deceleration <= c.max_deceleration &&
        c.max_deceleration < deceleration_bound)) {
    char bound[32];
    std::snprintf(bound, sizeof(bound), "%g", deceleration_bound);
    reject("min_deceleration", c.min_deceleration,
           std::string("> 0 and <= max_deceleration (< ") + bound + " rad/s^2)");
  }
}

void ValidateBrakeTiming(const char* owner, double rest_speed, double damping,
                         double least_deceleration, double loop_wait_ms, double timeout_ms,
                         double hold_ms) {
  if (!(rest_speed > 0.0 && rest_speed < 1.0)) {
    systems::RejectValue(owner, "rest_speed", rest_speed, "in (0, 1) rad/s");
  }
  if (!(damping >= 0.0 && damping * rest_speed <= least_deceleration)) {
    systems::RejectValue(owner, "damping", damping,
                         ">= 0 with damping x rest_speed <= each min_deceleration");
  }
  if (!(loop_wait_ms >= 1.0 && loop_wait_ms <= 100.0)) {
    systems::RejectValue(owner, "loop_wait_ms", loop_wait_ms, "1 to 100 ms");
  }
  if (!(timeout_ms > 0.0 && timeout_ms <= 60000.0)) {
    systems::RejectValue(owner, "timeout_ms", timeout_ms, "in (0, 60000] ms");
  }
  if (!(hold_ms >= 0.0 && hold_ms < timeout_ms)) {
    systems::RejectValue(owner, "hold_ms", hold_ms, ">= 0 and below timeout_ms");
  }
}

void Validate(const GalilBrakeConstants& c) {
  for (int j = 0; j < 2; ++j) {
    ValidateBrakeJoint(
        "GalilBrakeConstants", j,
        {c.axes[j], c.counts_per_radian[j], c.angle_at_zero[j], c.torque_per_volt[j],
         c.target_lower[j], c.target_upper[j], c.min_deceleration[j], c.max_deceleration[j]},
        1e5);
  }
  ValidateBrakeTiming("GalilBrakeConstants", c.rest_speed, c.damping,
                      std::min(c.min_deceleration[0], c.min_deceleration[1]), c.loop_wait_ms,
                      c.timeout_ms, c.hold_ms);
  if (!(c.alpha > 0.0 && c.delta > 0.0 && c.beta >= 0.0 && std::isfinite(c.gravity1) &&
        std::isfinite(c.gravity2))) {
    Reject("alpha", c.alpha, "a model with alpha, delta > 0, beta >= 0, finite gravity terms");
  }
}

GalilBrakeConstants MakeGalilBrakeConstants(const multibody::ArmParameters& arm,
                                            const std::array<GalilAxisScaling, 2>& axes,
                                            const std::array<double, 2>& lower,
                                            const std::array<double, 2>& upper, double margin) {
  const auto model = multibody::MakeArmModel(arm, arm.payload);
  GalilBrakeConstants c;
  std::array<double, 2> torque{};
  for (int j = 0; j < 2; ++j) {
    Validate(axes[j], ("axes[" + std::to_string(j) + "]").c_str());
    c.axes[j] = axes[j].axis;
    c.counts_per_radian[j] = axes[j].direction * axes[j].counts_per_radian;
    c.angle_at_zero[j] = axes[j].position_offset;
    c.torque_per_volt[j] = axes[j].direction * axes[j].torque_per_volt();
    c.target_lower[j] = lower[j] + margin;
    c.target_upper[j] = upper[j] - margin;
    torque[j] = kGalilMaxVolts * axes[j].torque_per_volt();
  }
  c.alpha = model.alpha;
  c.beta = model.beta;
  c.delta = model.delta;
  c.gravity1 = model.gravity1;
  c.gravity2 = model.gravity2;
  // |M a| at rest with a = k (1, 2), worst over cos q2 in [-1, 1]:
  //   |tau1| <= k (alpha + 2 beta + 2 (delta + beta)),  |tau2| <= k (delta + beta + 2 delta),
  // plus gravity |g1| + |g2| and |g2|; half of each axis's torque.
  const double g1 = std::abs(model.gravity1) + std::abs(model.gravity2);
  const double g2 = std::abs(model.gravity2);
  const double k1 =
      (0.5 * torque[0] - g1) / (model.alpha + 2.0 * model.beta + 2.0 * (model.delta + model.beta));
  const double k2 = (0.5 * torque[1] - g2) / (model.delta + model.beta + 2.0 * model.delta);
  const double k = std::min(k1, k2);
  if (!(k > 0.0)) {
    throw std::invalid_argument(
        "MakeGalilBrakeConstants: the axes cannot hold the arm against gravity with half "
        "their torque (need k > 0, got " +
        std::to_string(k) + ")");
  }
  c.min_deceleration = {k, 2.0 * k};
  c.max_deceleration = {std::max(100.0, 2.0 * k), std::max(200.0, 4.0 * k)};
  // At rest below 0.01 rad/s, or 2.5 counts per 4 ms loop on coarse
  // encoders: a count per loop must not read as moving (the hold before MO,
  // within a count over hold_ms, is what makes the arm still).
  const double counts =
      std::min(std::abs(c.counts_per_radian[0]), std::abs(c.counts_per_radian[1]));
  c.rest_speed = std::max(0.01, 2.5 / (counts * 0.004));
  c.damping = std::min(20.0, k / c.rest_speed);
  Validate(c);
  return c;
}

GalilBrakeConstants DefaultGalilBrakeConstants() {
  const double limit = 2.0 * M_PI / 3.0;
  return MakeGalilBrakeConstants(multibody::PaperArmParameters(), DefaultGalilAxes(),
                                 {-limit, -limit}, {limit, limit});
}

std::string BrakeConstantsAsDmc(const GalilBrakeConstants& c) {
  std::string text;
  auto put = [&text](const char* name, double value) {
    char line[64];
    std::snprintf(line, sizeof(line), "%s=%.4f\n", name, RoundToGalilFraction(value));
    text += line;
  };
  put("CPR1", c.counts_per_radian[0]);
  put("CPR2", c.counts_per_radian[1]);
  put("QZ1", c.angle_at_zero[0]);
  put("QZ2", c.angle_at_zero[1]);
  put("NMV1", 1000.0 * c.torque_per_volt[0]);
  put("NMV2", 1000.0 * c.torque_per_volt[1]);
  put("QLO1", c.target_lower[0]);
  put("QLO2", c.target_lower[1]);
  put("QHI1", c.target_upper[0]);
  put("QHI2", c.target_upper[1]);
  put("BMN1", c.min_deceleration[0]);
  put("BMN2", c.min_deceleration[1]);
  put("AMX1", c.max_deceleration[0]);
  put("AMX2", c.max_deceleration[1]);
  put("VRS", c.rest_speed);
  put("KRS", c.damping);
  put("MAL", 1000.0 * c.alpha);
  put("MBE", 1000.0 * c.beta);
  put("MDE", 1000.0 * c.delta);
  put("MG1", 1000.0 * c.gravity1);
  put("MG2", 1000.0 * c.gravity2);
  put("BLW", c.loop_wait_ms);
  put("BTMX", c.timeout_ms);
  put("BHLD", c.hold_ms);
  return text;
}

}  // namespace armguard::drivers
