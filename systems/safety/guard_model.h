#pragma once
/// @file
/// GuardModel: the immutable data every guard check reads (Pinocchio style:
/// the model is built once, the algorithms are free functions on it). It
/// holds the interval arm model for the guard's payload interval and the
/// limits in the form the checks use.

#include <array>
#include <memory>
#include <optional>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_parameters.h"
#include "armguard/multibody/interval.h"
#include "armguard/systems/safety/guard_settings.h"

namespace armguard::safety {

using multibody::Interval;
/// Per-joint pair of values (multibody's 2-vector).
template <typename T>
using Vec2 = multibody::Vec2<T>;

/// Pieces of the payload interval the controller-brake check splits into.
inline constexpr int kBrakePayloadPieces = 4;

/// The guard's model: settings, interval arm and derived limits, built once by
/// MakeGuardModel.
struct GuardModel {
  /// The settings the model was built from (validated).
  GuardSettings settings;
  /// The arm's physical parameters (payload field ignored).
  multibody::ArmParameters parameters;
  /// Closed-form model whose constants enclose every payload in
  /// [payload_lower, payload_upper].
  multibody::ArmModel<Interval> arm;
  /// The same arm split by payload, tau = tau_base + P tau_per_kg
  /// (multibody::PayloadSplitModel): set only when the payload interval has
  /// a nonzero width, where it makes the torque enclosures far tighter
  /// (EncloseTorque()); for a point payload the folded constants are as
  /// tight and the split would only cost time. Not set with a
  /// controller-brake condition: the condition's own check encloses the
  /// payload folded (brake_arms), the search does not model the condition,
  /// and on the hard scenario with the condition the split made the search
  /// pick steps at the torque limit that the condition then rejected: 33
  /// BRAKE samples instead of 10 and an RMS distance to the reference of
  /// 0.382 rad instead of 0.361 (tests/safety/controller_brake_condition_test.cc).
  std::optional<multibody::PayloadSplitModel<Interval>> payload_split;
  /// This model with the payload folded into the constants (no
  /// payload_split), set whenever payload_split is: TRACK tries it first
  /// with one enclosure per check (guard_step.cc, TryTrack()), since one set
  /// of constants costs half the split's two, and far from every limit,
  /// where most TRACK samples are, the folded enclosure already verifies.
  std::shared_ptr<const GuardModel> folded;
  /// The arm in doubles at the two ends of the payload interval
  /// (payload_lower, payload_upper): the candidate screen's models
  /// (candidate_screen.h); the torque is affine in the payload, so its
  /// extremes over the interval are at these two.
  std::array<multibody::ArmModel<double>, 2> payload_end_arms;
  /// False when the arm moves in a horizontal plane (gravity 0).
  bool has_gravity = false;
  /// Margin-limits: where every stop ends (limit pulled in by the margin).
  /// Lower: position_lower + margin, rad.
  Vec2<double> stop_lower{};
  /// Upper: position_upper - margin, rad.
  Vec2<double> stop_upper{};
  /// Margin-limits widened by the position slack: positions are checked
  /// against these. Lower: stop_lower - position_slack, rad.
  Vec2<double> check_lower{};
  /// Upper: stop_upper + position_slack, rad.
  Vec2<double> check_upper{};
  /// Torque the guard plans with: (1 - max(torque_reserve,
  /// feedback_reserve)) tau_max, rounded down.
  Vec2<double> torque_limit{};
  /// Speed limits, rad/s.
  Vec2<double> velocity_limit{};
  /// The controller's brake the condition checks against
  /// (controller_brake_condition.h; settings.controller_brake's brake, its
  /// held torque set per segment). Empty without a condition.
  std::optional<ControllerBrakeParameters> controller_brake;
  /// The guard's arm over pieces of its payload interval (kBrakePayloadPieces
  /// equal pieces): the controller-brake check runs on each, since an
  /// enclosure of the delay's dynamics on the whole interval at once is far
  /// wider (every term of M, C and G varies with the payload together).
  std::array<multibody::ArmModel<Interval>, kBrakePayloadPieces> brake_arms;
  /// The model the controller computes its command with (the condition's
  /// command_payload, else the guard's payload interval).
  multibody::ArmModel<Interval> command_arm;
  /// The search's stopping tolerance on its objective J(v) = |v - v*|^2,
  /// in (rad/s)^2: settings.objective_tolerance (rad^2, on positions) times
  /// (2 / T)^2.
  double search_tolerance = 0.0;
};

/// Validates both arguments and builds the model.
GuardModel MakeGuardModel(const multibody::ArmParameters& parameters,
                          const GuardSettings& settings);

/// A state every check may start from: finite, positions within the
/// margin-limits widened by the slack (check_lower, check_upper), speeds
/// within the velocity limits.
bool WithinCheckLimits(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v);

}  // namespace armguard::safety
