#pragma once
/// @file
/// The compliant joint hard stop shared by SimbodyArm (as Simbody's
/// Force::MobilityLinearStop) and AnalyticArmPlant (as StopTorque below), so
/// both plants feel the same stop.
///
/// Hunt-Crossley-like law (the one Force::MobilityLinearStop implements),
/// with x the violation of a bound and k, d the settings below:
///
///   tau_stop = 0                              lower <= q <= upper
///            = min(0, -k x (1 + d q')),  x = q - upper > 0
///            = max(0, -k x (1 - d q')),  x = q - lower < 0
///
/// The stop torque is zero at first contact (no jump in the right-hand side
/// when the joint reaches its limit), it dissipates while the joint is
/// pressed in and comes out, and it never pulls the joint into the stop.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace armguard::multibody {

/// Material of the joint hard stops.
struct HardStopSettings {
  /// k, Nm/rad. With the default a joint pressed by 2.5 Nm sits 2.5e-4 rad
  /// inside its limit; an impact at w rad/s on an effective inertia I
  /// penetrates at most w sqrt(I / k) (elastic bound).
  double stiffness = 1e4;
  /// d, s/rad: dissipation per unit penetration speed. 1 s/rad makes impacts
  /// of about 1 rad/s and faster strongly inelastic.
  double dissipation = 1.0;
};

/// Throws std::invalid_argument unless stiffness and dissipation are finite
/// and >= 0.
inline void Validate(const HardStopSettings& stop) {
  auto check = [](const char* field, double value) {
    if (!(std::isfinite(value) && value >= 0.0)) {
      throw std::invalid_argument(std::string("invalid HardStopSettings: ") + field + " = " +
                                  std::to_string(value) +
                                  " is not accepted: must be finite and >= 0");
    }
  };
  check("stiffness", stop.stiffness);
  check("dissipation", stop.dissipation);
}

/// Generalized torque of the stop on a joint at position q, speed v, with
/// mechanical limits [lower, upper] (see the file comment).
inline double StopTorque(double q, double v, double lower, double upper,
                         const HardStopSettings& stop) {
  if (q > upper) {
    const double x = q - upper;
    return std::min(0.0, -stop.stiffness * x * (1.0 + stop.dissipation * v));
  }
  if (q < lower) {
    const double x = q - lower;
    return std::max(0.0, -stop.stiffness * x * (1.0 - stop.dissipation * v));
  }
  return 0.0;
}

}  // namespace armguard::multibody
