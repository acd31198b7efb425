#pragma once
/// @file
/// The guard for serial chains of N joints (docs/method.md section 8):
/// its settings and the immutable model every check reads, built once.
/// The two-joint guard (guard_model.h) is unchanged; this one runs on the
/// chain dynamics (multibody/chain_dynamics.h) for any N up to
/// kMaxChainJoints.

#include <array>
#include <limits>
#include <optional>

#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/interval.h"
#include "armguard/multibody/serial_chain.h"
#include "armguard/systems/safety/chain_controller_brake.h"

namespace armguard::safety {

using multibody::Interval;
/// A per-joint vector of the chain (entries 0 .. N - 1 used).
template <typename T>
using JointVector = multibody::JointVector<T>;

/// The stop horizon of the stop to the margin-limits (the paper's stop).
inline constexpr double kStopAtTheLimits = std::numeric_limits<double>::infinity();

/// The settings of the N-joint guard.
struct ChainGuardSettings {
  double period = 0.01;  ///< T, s, > 0
  double margin = 1e-3;  ///< stops end this far inside each limit, rad, >= 0
  double position_slack =
      1e-9;  ///< positions are checked against the margin-limits widened by this, rad
  double torque_reserve =
      0.0;  ///< fraction of tau_max the plan leaves to the controller's feedback, [0, 1)
  double payload_lower = 0.0;  ///< the payload interval the guard is safe for, kg, >= 0
  double payload_upper = 0.0;  ///< its upper end, >= payload_lower
  /// Weight of the velocity change against the position error in the
  /// LIMIT objective, [0, 1] (docs/method.md section 4, (53) in velocity units).
  double lambda = 0.5;
  int max_stop_pieces = 256;   ///< torque enclosures one stop check may spend, >= 1
  int max_step_pieces = 64;    ///< torque enclosures one step check may spend, >= 1
  long max_enclosures = 3000;  ///< torque enclosures one sample may spend, >= 1
  /// Halvings of the family of candidates between the verified stop and the
  /// reference (section 8), >= 1.
  int family_bisections = 8;
  /// Halvings per joint when each joint is then moved towards its own
  /// target, >= 0 (0: no per-joint refinement).
  int joint_bisections = 4;
  /// Fraction of each torque limit the LIMIT search leaves unused when it
  /// picks its candidate in doubles, [0, 1) (docs/method.md section 8,
  /// "The search in doubles"): the checks then verify the one candidate
  /// picked, with that much room, in a few pieces, where verifying every
  /// candidate of the bisections on the boundary of what verifies took
  /// hundreds of enclosures each.
  double search_headroom = 0.02;
  /// Longest TRACK join back to the reference, in periods: joins of 1, 2,
  /// 4, ... up to this are tried (a power of two, 1 to 1024).
  int max_join_periods = 16;
  /// Stops end within w H of where they start, w the joint's speed and H
  /// this horizon (s, > 0; +inf: at the margin-limit, as the two-joint
  /// guard's): docs/method.md section 8, "The stop horizon".
  double stop_horizon = 0.5;
  /// Keep verified boxes ahead of the TRACK candidates, so that a
  /// candidate inside them needs no enclosure (docs/method.md section 8,
  /// "Verified boxes ahead"). The guarantees are the same either way;
  /// false runs the point checks on every candidate (the baseline).
  bool boxes_ahead = true;
  /// On hardware: the controller's brake for a lost link, which every
  /// segment committed must leave able to stop the arm short of its
  /// limits (chain_controller_brake_condition.h). Unset: no condition (a
  /// simulation, or a controller without the brake program).
  std::optional<ChainControllerBrakeCondition> controller_brake;
};

/// Throws systems::ConfigurationError (object "ChainGuardSettings") naming
/// the field, the value and what is accepted.
void Validate(const ChainGuardSettings& settings);

/// What the checks read: the interval arm over the payload interval in the
/// split form, its two ends in doubles, and the limits as the checks use
/// them.
struct ChainGuardModel {
  ChainGuardSettings settings;          ///< validated
  int joints = 0;                       ///< N
  multibody::CanonicalChain canonical;  ///< the chain's canonical form
  /// tau = tau_base + P tau_per_kg with P the payload interval: P enters
  /// each torque once, so a point state's enclosure is exact up to rounding.
  multibody::ChainSplitModel<Interval> arm;
  /// The arm in doubles at the two ends of the payload interval: the torque
  /// is affine in the payload, so its extremes over the interval are at
  /// these (the dense-simulation oracles of the tests use them).
  std::array<multibody::ChainModel<double>, 2> payload_end_arms;
  JointVector<double> stop_lower{}, stop_upper{};    ///< margin-limits, where stops end
  JointVector<double> check_lower{}, check_upper{};  ///< margin-limits widened by the slack
  JointVector<double> torque_limit{};                ///< (1 - torque_reserve) tau_max, rounded down
  JointVector<double> velocity_limit{};              ///< rad/s
  /// With a controller-brake condition: the hull of the payload interval
  /// and the controller's payload (the brake's torque and the delay's
  /// dynamics), kg.
  Interval brake_payload{0.0};
};

/// Validates both and builds the model. A margin that leaves a joint no
/// room (2 margin >= its range) is a ConfigurationError on "margin".
ChainGuardModel MakeChainGuardModel(const multibody::SerialChain& chain,
                                    const ChainGuardSettings& settings);

}  // namespace armguard::safety
