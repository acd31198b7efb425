#pragma once
/// @file
/// Physical parameters of the planar two-link arm (docs/method.md section 1) and
/// its limits. Plain data; Validate() checks them with messages that name the
/// field, the value and what is accepted.

#include <array>
#include <string>

namespace armguard::multibody {

/// One rigid link. `com` is the distance of the centre of mass from the
/// link's joint along the link; `inertia` is about the centre of mass, about
/// the axis normal to the plane. Defaults of 0 for com / inertia mean
/// "uniform slender rod" (com = l/2, inertia = m l^2 / 12); use
/// WithSlenderRodDefaults() to fill them in explicitly.
struct LinkParameters {
  double mass = 1.0;      ///< kg, > 0
  double length = 1.0;    ///< m, > 0
  double com = -1.0;      ///< m, in [0, length]; < 0 means length / 2
  double inertia = -1.0;  ///< kg m^2, >= 0; < 0 means mass length^2 / 12
};

/// The arm: two links, an in-plane gravity component along -y, and the
/// payload (a point mass at the tip of link 2) the arm actually carries.
struct ArmParameters {
  std::array<LinkParameters, 2> links{};  ///< link 1 (base) and link 2
  double gravity = 0.0;                   ///< m/s^2 along -y in the arm's plane, >= 0
  double payload = 0.0;                   ///< kg at the tip of link 2, >= 0
};

/// Joint limits: position ranges (rad), speed limits (rad/s) and actuator
/// torque limits (Nm), per joint.
struct ArmLimits {
  std::array<double, 2> position_lower{};  ///< rad, q_i >= position_lower[i]
  std::array<double, 2> position_upper{};  ///< rad, q_i <= position_upper[i]
  std::array<double, 2> velocity{};        ///< |q_i'| <= velocity[i]
  std::array<double, 2> torque{};          ///< |tau_i| <= torque[i]
};

/// Returns `parameters` with com / inertia defaults resolved.
ArmParameters WithSlenderRodDefaults(ArmParameters parameters);

/// Throws std::invalid_argument on a non-finite value, a non-positive mass
/// or length, a centre of mass outside its link, a negative inertia,
/// gravity or payload. The message names the field (e.g. "links[1].com"),
/// the value and the accepted range.
void Validate(const ArmParameters& parameters);
/// Throws std::invalid_argument unless lower < upper, velocity > 0 and
/// torque > 0 for both joints, all finite.
void Validate(const ArmLimits& limits);

}  // namespace armguard::multibody
