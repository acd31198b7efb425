#pragma once
/// @file
/// One sample of the interval guard (docs/method.md section 5): from the
/// committed state and the reference (now and one period ahead), decide
/// TRACK / LIMIT / BRAKE and commit the segment to follow over [t, t + T].
///
///   TRACK  the reference's next state (qd, qd')(t+T) is valid and a join to
///          it (or towards it, see below) is verified over the whole period:
///          position, speed and torque limits, and the join's end passes the
///          stop check. The join is the cubic Hermite segment from the
///          committed state: on the reference it reproduces the reference
///          (exactly for references up to cubic between samples).
///   LIMIT  otherwise, the better for objective (53) of two verified
///          candidates: the constant-acceleration step to the next velocity
///          the search (velocity_search.h) returns, and one period of the
///          verified stop from the committed state (its end state is the
///          candidate). A constant-acceleration (or cubic) step over a long
///          period cannot shed speed near a limit without reversing, because
///          its positions must stay inside the limits over the whole step;
///          the exponential stop can. Without the stop candidate the guard
///          chattered by +-2 rad/s at the limit at T = 0.2 s (+-0.09 rad/s
///          at 0.01 s), swung 0.2 rad below it and ended in BRAKE. The stop
///          needs no check: the committed state is verified valid, so its
///          stop is torque-feasible inside the limits and every point of it
///          is valid (docs/method.md section 5). The reported objective gap is
///          taken over both candidates.
///   BRAKE  no verified next state (or unusable input): the verified stop
///          from the committed state. A stop already under way (chosen by
///          BRAKE or by LIMIT) continues along the same verified curve.
///
/// Returning to TRACK in bounded time: a one-period join from a state off
/// the reference needs about 4 |dv| / T + 6 |dq| / T^2 of extra
/// acceleration, which a small velocity error left by LIMIT can make
/// infeasible for ever. So a TRACK join may span N periods: its target for
/// this period is the reference plus an error e(T) that follows the cubic
/// Hermite from the current error (e, e') to (0, 0) over N T. The next
/// sample continues the same error cubic with N - 1 (it is the same cubic),
/// so the arm is exactly on the reference after N periods. N is the
/// continued countdown if that is still verified, else the smallest of
/// 1, 2, 4, ..., max_join_periods that is. Hence, once the reference is
/// back inside the valid region with room for the catch-up, TRACK resumes
/// as soon as some N <= max_join_periods verifies and the arm is back on the
/// reference at most max_join_periods periods later.
///
/// Invariant (by induction from a valid committed state): every committed
/// segment is verified torque-feasible within the limits and ends in a
/// verified-valid state, or is (the continuation of) a verified stop.
/// Non-finite or out-of-range input gives BRAKE and a fault flag, never
/// NaN. GuardStep() does not allocate.

#include "armguard/systems/safety/committed_segment.h"
#include "armguard/systems/safety/controlled_stop.h"
#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/guard_statistics.h"
#include "armguard/systems/safety/reference_sample.h"
#include "armguard/systems/safety/velocity_search.h"

namespace armguard::safety {

/// Everything the guard carries from one sample to the next.
struct GuardState {
  Vec2<double> q{};                    ///< committed position (end of `segment`)
  Vec2<double> v{};                    ///< committed velocity
  CommittedSegment segment;            ///< the segment committed last sample
  GuardMode mode = GuardMode::kTrack;  ///< the mode that committed it
  /// TRACK: periods left of the current join, this one included (1: the
  /// join ends on the reference).
  int join_periods = 0;
  /// The last committed step was a Hermite (TRACK or LIMIT) step, so
  /// previous_acceleration holds; false after a stop step or a recovery.
  bool has_previous_acceleration = false;
  /// Acceleration of the last Hermite step, (v1 - v0) / T, rad/s^2: the
  /// search's warm start.
  Vec2<double> previous_acceleration{};
  /// The committed state is known valid (the end of a verified segment, a
  /// point of a verified stop, or checked). False for an initial state
  /// until the first sample checks it.
  bool verified = false;
  /// A controlled stop was requested (IntervalGuard::RequestStop): the
  /// guard follows `controlled_stop` instead of its reference inputs.
  bool stopping = false;
  /// The requested stop, starting at the end of the segment committed when
  /// it was requested (valid when `stopping`).
  ControlledStop controlled_stop;
};

/// The state before the first sample: committed (q, v) at `time`, held by
/// a zero-acceleration segment that ends there, not yet verified. (q, v)
/// should be valid (the diagrams start on the reference): the first sample
/// checks it. If it is outside the limits that sample reports
/// kFaultStateOutOfLimits; if it fails the stop check, TRACK and LIMIT are
/// still verified segments (they end in valid states), but a BRAKE from it
/// reports kFaultUnverifiedStop.
GuardState MakeInitialGuardState(const GuardModel& model, const Vec2<double>& q,
                                 const Vec2<double>& v, double time);

/// Requests a controlled stop (controlled_stop.h) with time constant
/// `time_constant` (s, finite and > 0; std::invalid_argument otherwise),
/// starting from the committed state at the end of the committed segment.
/// From the next sample on GuardStep() follows it instead of the reference
/// it is given, verified as any reference is. The time constant is
/// shortened where the stop would come to rest beyond a margin-limit
/// (ControlledStopTimeConstant()). A stop already requested is kept as it
/// is.
void RequestControlledStop(const GuardModel& model, double time_constant, GuardState* state);

/// One sample at time `time` (the start of the committed period).
/// `search` is the workspace (sized for `model`). While a controlled stop
/// is requested, `now` and `next` are ignored.
void GuardStep(const GuardModel& model, VelocitySearch* search, double time,
               const ReferenceSample& now, const ReferenceSample& next, GuardState* state,
               GuardStatistics* statistics);

/// The sample when no plan can be had in time (a late planner,
/// guard_planner.h): the verified stop from the committed state, or the
/// continuation of the stop under way (BRAKE), with the statistics of a
/// BRAKE sample. Cheap (no search) and free of allocation.
void FollowVerifiedStop(const GuardModel& model, double time, GuardState* state,
                        GuardStatistics* statistics);

}  // namespace armguard::safety
