#pragma once
/// @file
/// The transition check of docs/method.md section 4 (rigour fix 2): a segment
/// of duration T from the committed state is torque-feasible, and its
/// positions and speeds stay inside the limits, over the whole step, not
/// only at its end.
///
/// A segment (or a family of segments, for a box of end velocities) is
/// enclosed by the Bezier control points of its position (cubic), velocity
/// (quadratic) and acceleration (linear) over a piece of [0, T]. By the
/// convex hull property the curve over the piece lies in the hull of its
/// control points, so
///   tau(s) = M(q(s)) q''(s) + C(q(s), q'(s)) q'(s) + G(q(s)),  s in the piece,
/// is enclosed by one natural interval evaluation at the hulls. Pieces are
/// bisected (de Casteljau at the midpoint, in interval arithmetic, so the
/// sub-control points of every member of the family stay enclosed) until
/// decided.

#include <array>

#include "armguard/systems/safety/committed_segment.h"
#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/interval_tools.h"
#include "armguard/systems/safety/verdict.h"

namespace armguard::safety {

/// Control points of a segment family over one piece, in time units:
/// position[k][joint] (rad), velocity[k][joint] (rad/s),
/// acceleration[k][joint] (rad/s^2).
struct SegmentEnclosure {
  std::array<Vec2<Interval>, 4> position;      ///< cubic Bezier points, rad
  std::array<Vec2<Interval>, 3> velocity;      ///< quadratic Bezier points, rad/s
  std::array<Vec2<Interval>, 2> acceleration;  ///< linear Bezier points, rad/s^2
};

/// The cubic Hermite segment from (q0, v0) to (q1, v1) over duration T
/// (TRACK joins; the committed LIMIT segment, whose ends are exact doubles).
SegmentEnclosure EncloseHermite(const Vec2<double>& q0, const Vec2<double>& v0,
                                const Vec2<double>& q1, const Vec2<double>& v1, double period);

/// The constant-acceleration segments (16)-(17) from (q0, v0) to every end
/// velocity in the box v1, over duration T: a = (v1 - v0) / T,
/// q(T) = q0 + (v0 + v1) T / 2. Each control point is written with v1 once,
/// so the enclosure of the family is tight.
SegmentEnclosure EncloseConstantAcceleration(const Vec2<double>& q0, const Vec2<double>& v0,
                                             const Vec2<Interval>& v1, double period);

/// Splits a piece at its middle (de Casteljau).
void BisectSegment(const SegmentEnclosure& piece, SegmentEnclosure* first,
                   SegmentEnclosure* second);

/// Position, speed and torque constraints over one piece, one evaluation:
/// valid when every member of the family satisfies them over the whole
/// piece, invalid when for every member they fail somewhere in it.
Verdict CheckSegmentPiece(const GuardModel& model, const SegmentEnclosure& piece,
                          CheckCounters* counters);

/// The whole segment: depth-first bisection (start of the step first) until
/// every piece is decided, one is invalid, or max_pieces enclosures are
/// spent (undecided). For a single segment, `screen` is that segment in
/// doubles (committed_segment.h): when
/// the whole segment's enclosure is undecided, the candidate screen runs
/// before the bisection, and a segment it rules out is undecided at once.
Verdict CheckSegment(const GuardModel& model, const SegmentEnclosure& segment, int max_pieces,
                     CheckCounters* counters, const CommittedSegment* screen = nullptr);

}  // namespace armguard::safety
