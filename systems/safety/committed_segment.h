#pragma once
/// @file
/// The segment the guard commits for one period, and its evaluation in
/// doubles: what the controller receives as (q_r, q_r', q_r'') at every
/// instant (docs/method.md section 5).

#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/stop_check.h"

namespace armguard::safety {

/// Stable codes (they are stored in the guard's discrete state).
enum class SegmentKind : int {
  /// Cubic Hermite from (q0, v0) to (q1, v1) over the period: TRACK joins
  /// and LIMIT steps (a LIMIT step's ends make it the constant-acceleration
  /// parabola (16)-(17), up to the rounding of q1).
  kHermite = 0,
  /// The verified critically damped stop: BRAKE.
  kStop = 1,
};

/// One committed period: either a Hermite segment between two states or a
/// piece of the verified stop. Plain data, copied into the guard's state.
struct CommittedSegment {
  /// Which of the two forms the segment is (selects the fields used).
  SegmentKind kind = SegmentKind::kHermite;
  double start_time = 0.0;  ///< t: the segment covers [t, t + period]
  double period = 0.0;      ///< T
  Vec2<double> q0{}, v0{};  ///< state at t
  Vec2<double> q1{}, v1{};  ///< state at t + T (the committed state)
  /// kStop: the stop being followed.
  StopPlan stop;
  /// kStop: how long the stop has run at `start_time`, s.
  double stop_elapsed = 0.0;
};

/// (q_r, q_r', q_r'') of the segment at `time`. Hermite segments are
/// evaluated at time clamped to [t, t + T]; a stop at any time after its
/// start. Finite for finite segment data.
void EvaluateSegment(const CommittedSegment& segment, double time, Vec2<double>* q, Vec2<double>* v,
                     Vec2<double>* a);

/// The Hermite segment (q0, v0) -> (q1, v1) over [start_time, start_time +
/// period].
CommittedSegment HermiteSegment(const Vec2<double>& q0, const Vec2<double>& v0,
                                const Vec2<double>& q1, const Vec2<double>& v1, double start_time,
                                double period);

/// A segment that holds (q, v) reached at `time` (the state before the
/// guard's first sample): the Hermite that ends there, coming from
/// q - v T with velocity v (zero acceleration).
CommittedSegment HoldingSegment(const Vec2<double>& q, const Vec2<double>& v, double time,
                                double period);

}  // namespace armguard::safety
