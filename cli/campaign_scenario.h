#pragma once
/// @file
/// The scenarios of `armguard campaign`: run i of the campaign with seed S
/// is a scenario that depends only on (base, S, i), so any run can be
/// replayed on any machine, and a campaign split into shards runs exactly
/// the runs of the whole.
///
/// What a run randomises (the rest comes from the base scenario: simulation
/// settings and the guard's margin, lambda, epsilon, max_boxes, check and
/// torque reserve):
///   - the plane: horizontal (g = 0) or vertical (g = 9.81 m/s^2);
///   - the arm: link masses, lengths, centres of mass and inertias;
///   - the limits: position ranges, speed limits, torque limits scaled to the
///     arm (in a vertical plane every limit holds the arm against gravity
///     anywhere, with a factor of at least 1.3);
///   - the reference: a sinusoid, a ramp, a step or random knots, always
///     starting at rest inside the limits and leaving the allowed region;
///   - the guard's period (log-uniform in [0.005, 0.2] s);
///   - the payload: exact, or the true payload anywhere in the guard's
///     interval with the controller's nominal value elsewhere in it; then
///     the gains are the robust ones of controllers/robust_gains.h, and the
///     guard keeps at least kMismatchTorqueReserve of each torque limit and
///     1-4 kMismatchMargin to each joint limit for the tracking error (as the
///     paper's payload runs), the interval shrunk about the true payload
///     until the tracking error it can cause fits in the margin
///     and its feedback torque in the reserve (EstimateMismatch).

#include <cstdint>
#include <string>

#include "armguard/cli/scenario.h"

namespace armguard::cli {

/// Least torque reserve of a run with payload mismatch (a fraction of
/// tau_max, as the paper's payload runs).
inline constexpr double kMismatchTorqueReserve = 0.10;
/// Least margin of a run with payload mismatch, rad: the margin is drawn in
/// [1, 4] times this (and is kept if the base's is larger).
inline constexpr double kMismatchMargin = 0.02;

/// Crude sizes of what a payload mismatch can cause, from the torque the
/// controller's model leaves out, D |J_i| (g + a_tip) (D the largest
/// distance of a payload in the guard's interval to the controller's
/// nominal one, |J_1| = l1 + l2 and |J_2| = l2 the arm's lever arms, a_tip
/// from the torque limits about the stretched arm and the speed limits).
/// They ignore the filtering of the closed loop and that an arm rarely uses
/// its whole capacity, so they are pessimistic; kMismatchErrorFraction and
/// kMismatchTorqueFraction say how much of them a campaign assumes real.
struct MismatchEstimate {
  /// |q - q_r|: that torque through M^-1 (its smallest eigenvalue over q2)
  /// and the stiffness kp, rad. Over 200 mismatch runs of a campaign the
  /// largest measured plan error was 0.032 of it.
  double tracking_error = 0.0;
  /// Per joint, that torque over the joint's torque limit. Over 487 joints
  /// of mismatch runs whose command exceeded the planned (1 - reserve)
  /// share, the excess was at most 0.33 of it.
  JointPair torque_fraction{};
};

/// The estimate for `scenario`'s arm, limits, payload interval and gains.
MismatchEstimate EstimateMismatch(const Scenario& scenario);

/// The fractions of EstimateMismatch() a campaign assumes real (twice the
/// largest measured): the guard's payload interval is shrunk about the true
/// payload until the error fits in half the margin and the torque in half
/// the torque reserve. This one applies to MismatchEstimate::tracking_error.
inline constexpr double kMismatchErrorFraction = 0.064;
/// The fraction of MismatchEstimate::torque_fraction a campaign assumes real.
inline constexpr double kMismatchTorqueFraction = 0.66;

/// The base used without --base: the default scenario on the analytic plant
/// for 3 s, integrated by CVODE Adams, with a 1 % torque reserve for the
/// feedback.
Scenario DefaultCampaignBase();

/// Run `index` of the campaign with seed `seed`: a valid scenario
/// (ValidateScenario) that depends on (base, seed, index) only. `kind`, if
/// given, receives a short description ("vertical sinusoid, mismatch").
Scenario CampaignScenario(const Scenario& base, std::uint64_t seed, long long index,
                          std::string* kind = nullptr);

}  // namespace armguard::cli
