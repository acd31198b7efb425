#pragma once
/// @file
/// One sample of the N-joint guard (docs/method.md section 8). From the
/// committed state (q, v) at t and the reference's state at t + T:
///
///   TRACK  a Hermite step to the reference's next state, or a join to it
///          over P = 1, 2, 4, ... max_join_periods periods, passes the step
///          check and its end the stop check: follow it. A join's target
///          for this period is the reference plus the error cubic from the
///          current error (e, e') = (q - q_ref(t), v - v_ref(t)) to (0, 0)
///          over P periods, at t + T; the smallest P that verifies is taken,
///          so the guard resumes TRACK as soon as the reference lets it,
///          without the 6 e / T^2 + 4 e' / T a one-period join to a state
///          off the reference needs (docs/method.md section 5).
///   LIMIT  otherwise, towards the reference's next state pulled inside
///          the margin-limits (a joint whose reference is beyond its limit
///          aims at the limit, at rest), a constant-acceleration step from
///          the committed state (q1 = q + v T + a T^2 / 2, v1 = v + a T) of
///          the one-parameter family
///            a(alpha) = a_stop + alpha (a_ref - a_stop),  alpha in [0, 1],
///          a_stop the verified stop's mean acceleration over the period and
///          a_ref the unconstrained minimiser of the LIMIT objective (within
///          twice each joint's reach tau_max_i / M_ii(q) of a_stop):
///          alpha = 1 when it passes the probe (below) and verifies (step
///          and stop checks; it is the best the search can find). Else
///          the search picks a candidate in doubles (docs/method.md
///          section 8, "The search in doubles"): the largest alpha that
///          bisection finds passing the probe (the candidate screen with
///          search_headroom of every torque limit left unused), then each
///          joint's own alpha_i moved towards 1 (the whole way first, else
///          by halving) while the objective falls and the probe passes
///          (from alpha = 0 when no alpha passed: the joints that can
///          still move towards their targets do while one the reference
///          drives into its limit stops). Only the candidate picked is checked, and the family's
///          candidate at the alpha found when that fails: picked with room
///          under every limit, a candidate takes the checks a few pieces,
///          where one on the boundary of what verifies takes hundreds.
///   BRAKE  nothing verified (alpha = 0 is the stop itself): one more period
///          of the verified stop, which needs no check (every point of a
///          verified stop is valid).
///
/// A candidate's step and stop are verified by the boxes ahead
/// (chain_boxes_ahead.h) when they lie inside them, by the point checks
/// otherwise; after a TRACK sample the boxes that did not answer are built
/// again, ahead of the motion. The point checks verify a candidate's end
/// state with the stop of the settings' stop_horizon H first and, when
/// that stop is ruled out (it needs more torque at its start than the arm
/// has), with the stop to the margin-limits (docs/method.md section 8,
/// "The stop horizon"); the state records which, so that BRAKE follows the
/// stop that was verified.
///
/// Work: at most J + 3 candidates checked (J the join lengths tried,
/// 1 + log2 max_join_periods; alpha = 1; the candidate picked; the
/// family's), each a step check of at most max_step_pieces and at most two
/// stop checks of at most max_stop_pieces torque enclosures, each enclosure
/// one recursive Newton-Euler pass in intervals, O(N); at most
/// 1 + family_bisections + N (1 + joint_bisections) probes, each
/// kScreenStepSamples + 2 kScreenStopSamples passes in doubles at both
/// ends of the payload interval, O(N); and never more than max_enclosures
/// enclosures in all (the boxes' checks, at most 2 kMaxBoxPieces, among
/// them). So a sample's work grows as N^2, not 2^N. With a
/// controller-brake condition (ChainGuardSettings::controller_brake) every
/// candidate the checks verify is also checked against it (at most
/// kMaxBrakeConditionWork enclosures each; its solve is O(N^3)), LIMIT
/// tries at most 4 gentler candidates when it rejects one, and BRAKE
/// checks its period with what the bound leaves: max_enclosures still
/// bounds the whole.
///
/// Invariant (by induction from a verified committed state): every
/// committed segment is verified within the position, speed and torque
/// limits over its whole period and ends in a verified-valid state, or is a
/// piece of a verified stop. ChainGuardStep() does not allocate.

#include "armguard/systems/safety/chain_boxes_ahead.h"
#include "armguard/systems/safety/chain_segment.h"
#include "armguard/systems/safety/controlled_stop.h"
#include "armguard/systems/safety/guard_statistics.h"

namespace armguard::safety {

/// A controlled stop of N joints (controlled_stop.h: each joint's speed
/// decays critically damped with time constant tau from (q0, v0) at t0).
struct ChainControlledStop {
  double start_time = 0.0;       ///< t0, s
  JointVector<double> q{}, v{};  ///< q0 (rad) and v0 (rad/s)
  double time_constant = 0.1;    ///< tau, s (> 0)
};

/// What the guard carries from one sample to the next.
struct ChainGuardState {
  JointVector<double> q{}, v{};        ///< the committed state (end of `segment`)
  ChainSegment segment;                ///< the segment committed last sample
  GuardMode mode = GuardMode::kTrack;  ///< the mode that committed it
  bool verified = false;               ///< the committed state is known valid
  /// The stop horizon of the committed state's verified stop (the
  /// settings' stop_horizon, or +inf when only the stop to the
  /// margin-limits verified): what BRAKE follows from it.
  double stop_horizon = kStopAtTheLimits;
  /// A controlled stop was requested (RequestChainControlledStop): the
  /// guard follows `controlled_stop` instead of its reference inputs.
  bool stopping = false;
  ChainControlledStop controlled_stop;  ///< valid when `stopping`
  /// The verified boxes ahead of the TRACK candidates (chain_boxes_ahead.h).
  ChainBoxesAhead boxes;
};

/// Per-sample statistics.
struct ChainGuardStatistics {
  GuardMode mode = GuardMode::kTrack;  ///< mode of the period committed
  long torque_enclosures = 0;          ///< interval evaluations of the dynamics
  int candidates = 0;                  ///< candidates checked (TRACK's included)
  int screened = 0;                    ///< of those, ruled out by the screen (no enclosure)
  int box_answers = 0;                 ///< checks a verified box answered (no enclosure)
  int probes = 0;                      ///< LIMIT candidates judged in doubles only (Probe)
  /// Candidates the controller-brake condition was checked on (those the
  /// guard's own checks verified; ChainGuardSettings::controller_brake).
  int brake_checks = 0;
  /// BRAKE with a controller-brake condition: this period of the stop is
  /// not verified to keep it (the guard follows the stop regardless).
  bool brake_unverified = false;
  bool budget_cut = false;  ///< max_enclosures stopped a check
  double alpha = 0.0;       ///< LIMIT: the family's alpha the search found (1 on TRACK)
  double objective = 0.0;   ///< the LIMIT objective of the committed end state
  int join_periods = 0;     ///< TRACK: the join's length P in periods (1: on the reference)
  int fault = kFaultNone;   ///< GuardFault bits
};

/// The state before the first sample: (q, v) at `time`, held by a
/// zero-acceleration segment, not yet verified (the first sample checks it).
ChainGuardState MakeInitialChainGuardState(const ChainGuardModel& model,
                                           const JointVector<double>& q,
                                           const JointVector<double>& v, double time);

/// A state of the reference.
struct ChainReferenceState {
  JointVector<double> q{}, v{};  ///< position (rad) and velocity (rad/s)
};

/// The controlled stop's state at `time` for `joints` joints (before t0:
/// its start state).
ChainReferenceState EvaluateChainControlledStop(int joints, const ChainControlledStop& stop,
                                                double time);

/// Requests a controlled stop with time constant `time_constant` (s,
/// finite and > 0, else std::invalid_argument) from the committed state,
/// starting where the committed segment ends: from the next sample on the
/// guard follows it instead of its reference, verified as any reference
/// is (TRACK while the stop is feasible and its end can still stop inside
/// the limits, else LIMIT or BRAKE), and comes to rest at q0 + 2 v0 tau or
/// short of it; tau is shortened where that rest would lie beyond a
/// margin-limit (ControlledStopTimeConstant()). A second request while
/// stopping changes nothing.
void RequestChainControlledStop(const ChainGuardModel& model, double time_constant,
                                ChainGuardState* state);

/// One sample at `time` (the start of the period committed) with the
/// reference's state at `time` and at time + T (ignored while a controlled
/// stop is under way: the stop is the reference then).
void ChainGuardStep(const ChainGuardModel& model, double time,
                    const ChainReferenceState& reference_now,
                    const ChainReferenceState& reference_next, ChainGuardState* state,
                    ChainGuardStatistics* statistics);

/// BRAKE without a search, for a sample whose plan was late (planned ahead,
/// chain_guard_planner.h): one more period of the committed state's
/// verified stop, from `time`. No check is needed (every point of a
/// verified stop is valid); an unverified committed state is reported
/// (kFaultUnverifiedStop), as is one outside the limits.
void FollowVerifiedChainStop(const ChainGuardModel& model, double time, ChainGuardState* state,
                             ChainGuardStatistics* statistics);

}  // namespace armguard::safety
