#include "armguard/drivers/galil/galil_axis_scaling.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::drivers {
namespace {

using systems::FormatValue;

[[noreturn]] void Reject(const char* field, const char* member, const std::string& value,
                         const std::string& accepted) {
  throw systems::ConfigurationError("GalilAxisScaling", std::string(field) + "." + member, value,
                                    accepted);
}

void RequirePositive(const char* field, const char* member, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    Reject(field, member, FormatValue(value), "finite and > 0");
  }
}

}  // namespace

std::array<GalilAxisScaling, 2> DefaultGalilAxes() {
  std::array<GalilAxisScaling, 2> axes{};
  axes[0].axis = 'A';
  axes[0].torque_constant = 0.55;
  axes[1].axis = 'B';
  axes[1].torque_constant = 0.22;
  return axes;
}

std::vector<GalilAxisScaling> GalilAxesForTorques(std::span<const double> torque_limits) {
  if (torque_limits.empty() || torque_limits.size() > 8) {
    throw systems::ConfigurationError("GalilAxesForTorques", "torque_limits",
                                      std::to_string(torque_limits.size()) + " entries",
                                      "1 to 8, one per joint (the axes A to H)");
  }
  std::vector<GalilAxisScaling> axes(torque_limits.size());
  for (std::size_t j = 0; j < axes.size(); ++j) {
    if (!(std::isfinite(torque_limits[j]) && torque_limits[j] > 0.0)) {
      throw systems::ConfigurationError("GalilAxesForTorques",
                                        "torque_limits[" + std::to_string(j) + "]",
                                        FormatValue(torque_limits[j]), "finite and > 0 (N m)");
    }
    axes[j].axis = static_cast<char>('A' + j);
    // 10 % more than the limit at the largest command, as DefaultGalilAxes().
    axes[j].torque_constant = 1.1 * torque_limits[j] / (kGalilMaxVolts * axes[j].amplifier_gain);
  }
  return axes;
}

void Validate(const GalilAxisScaling& s, const char* field) {
  if (s.axis < 'A' || s.axis > 'H') {
    Reject(field, "axis", std::string("'") + s.axis + "'", "an axis letter 'A' to 'H'");
  }
  RequirePositive(field, "counts_per_radian", s.counts_per_radian);
  RequirePositive(field, "amplifier_gain", s.amplifier_gain);
  RequirePositive(field, "torque_constant", s.torque_constant);
  if (s.direction != 1 && s.direction != -1) {
    Reject(field, "direction", std::to_string(s.direction), "+1 or -1");
  }
  if (!std::isfinite(s.position_offset)) {
    Reject(field, "position_offset", FormatValue(s.position_offset), "finite (rad)");
  }
  if (!(s.voltage_limit > 0.0 && s.voltage_limit <= kGalilMaxVolts)) {
    Reject(field, "voltage_limit", FormatValue(s.voltage_limit),
           "in (0, 9.998] V (the range of Galil's TL)");
  }
  if (!(std::abs(s.voltage_offset) < s.voltage_limit)) {
    Reject(field, "voltage_offset", FormatValue(s.voltage_offset),
           "finite and smaller in magnitude than voltage_limit = " + FormatValue(s.voltage_limit) +
               " V");
  }
}

double JointAngle(const GalilAxisScaling& s, double counts) {
  return s.position_offset + s.direction * counts / s.counts_per_radian;
}

double JointVelocity(const GalilAxisScaling& s, double counts_per_second) {
  return s.direction * counts_per_second / s.counts_per_radian;
}

double EncoderCounts(const GalilAxisScaling& s, double joint_angle) {
  return s.direction * (joint_angle - s.position_offset) * s.counts_per_radian;
}

double CommandVolts(const GalilAxisScaling& s, double torque, bool* clamped) {
  const double volts = s.direction * torque / s.torque_per_volt() + s.voltage_offset;
  // NaN fails both comparisons: it becomes 0 V rather than reaching the amplifier.
  double out = std::isnan(volts) ? 0.0 : std::clamp(volts, -s.voltage_limit, s.voltage_limit);
  if (clamped != nullptr) *clamped = std::isnan(volts) || out != volts;
  return out;
}

double TorqueFromVolts(const GalilAxisScaling& s, double volts) {
  return s.direction * volts * s.torque_per_volt();
}

}  // namespace armguard::drivers
