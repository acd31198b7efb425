#include "armguard/systems/safety/segment_enclosure.h"

#include "armguard/systems/safety/candidate_screen.h"

namespace armguard::safety {
namespace {

// Deepest bisection of a step: 2^-30 of a period is far below anything the
// torque enclosure can resolve.
constexpr int kMaxDepth = 30;

Interval HullOf(const Interval& a, const Interval& b) { return Hull(a, b); }

Interval Middle(const Interval& a, const Interval& b) { return ScalePositive(0.5, a + b); }

// Enclosures of the period's constants the control points need, each
// with one division: the real constants lie inside, so the control points
// computed from them enclose the real control points.
struct PeriodConstants {
  Interval third;             // T / 3
  Interval half;              // T / 2
  Interval sixth;             // T / 6
  Interval inverse;           // 1 / T
  Interval two_over;          // 2 / T
  Interval three_over;        // 3 / T
  Interval four_over;         // 4 / T
  Interval six_over_squared;  // 6 / T^2
};

PeriodConstants ConstantsOf(double period) {
  PeriodConstants k;
  k.third = EncloseQuotient(period, 3.0);
  k.half = ScalePositive(0.5, Point(period));
  k.sixth = EncloseQuotient(period, 6.0);
  k.inverse = EncloseQuotient(1.0, period);
  k.two_over = ScalePositive(2.0, k.inverse);
  k.three_over = ScalePositive(3.0, k.inverse);
  k.four_over = ScalePositive(4.0, k.inverse);
  k.six_over_squared = MultiplyPositive(ScalePositive(6.0, k.inverse), k.inverse);
  return k;
}

// x c for a double x and a positive constant c.
Interval Times(double x, const Interval& c) { return MultiplyPositive(Point(x), c); }

}  // namespace

SegmentEnclosure EncloseHermite(const Vec2<double>& q0, const Vec2<double>& v0,
                                const Vec2<double>& q1, const Vec2<double>& v1, double period) {
  // The divisions by T, 3 and T^2 are products with the enclosed constants
  // (three divisions a segment instead of twenty); the products by
  // positive constants go through the helpers of interval_tools.h.
  const PeriodConstants k = ConstantsOf(period);
  SegmentEnclosure s;
  for (int i = 0; i < 2; ++i) {
    const Interval a = Point(q0[i]), b = Point(q1[i]);
    const double va = v0[i], vb = v1[i];
    const Interval delta = b - a;
    s.position[0][i] = a;
    s.position[1][i] = a + Times(va, k.third);
    s.position[2][i] = b - Times(vb, k.third);
    s.position[3][i] = b;
    s.velocity[0][i] = Point(va);
    s.velocity[1][i] = MultiplyPositive(delta, k.three_over) - Point(va) - Point(vb);
    s.velocity[2][i] = Point(vb);
    const Interval shape = MultiplyPositive(delta, k.six_over_squared);  // 6 (q1 - q0) / T^2
    s.acceleration[0][i] = shape - (Times(va, k.four_over) + Times(vb, k.two_over));
    s.acceleration[1][i] = Times(va, k.two_over) + Times(vb, k.four_over) - shape;
  }
  return s;
}

SegmentEnclosure EncloseConstantAcceleration(const Vec2<double>& q0, const Vec2<double>& v0,
                                             const Vec2<Interval>& v1, double period) {
  const PeriodConstants k = ConstantsOf(period);
  SegmentEnclosure s;
  for (int i = 0; i < 2; ++i) {
    const Interval a = Point(q0[i]);
    const double va = v0[i];
    const Interval coast = a + Times(va, k.half);  // q0 + v0 T / 2
    s.position[0][i] = a;
    s.position[1][i] = a + Times(va, k.third);
    s.position[2][i] = coast + MultiplyPositive(v1[i], k.sixth);
    s.position[3][i] = coast + MultiplyPositive(v1[i], k.half);
    s.velocity[0][i] = Point(va);
    s.velocity[1][i] = ScalePositive(0.5, Point(va) + v1[i]);
    s.velocity[2][i] = v1[i];
    s.acceleration[0][i] = MultiplyPositive(v1[i] - Point(va), k.inverse);
    s.acceleration[1][i] = s.acceleration[0][i];
  }
  return s;
}

void BisectSegment(const SegmentEnclosure& piece, SegmentEnclosure* first,
                   SegmentEnclosure* second) {
  for (int i = 0; i < 2; ++i) {
    const auto& p = piece.position;
    const Interval p01 = Middle(p[0][i], p[1][i]);
    const Interval p12 = Middle(p[1][i], p[2][i]);
    const Interval p23 = Middle(p[2][i], p[3][i]);
    const Interval p012 = Middle(p01, p12);
    const Interval p123 = Middle(p12, p23);
    const Interval p0123 = Middle(p012, p123);
    first->position[0][i] = p[0][i];
    first->position[1][i] = p01;
    first->position[2][i] = p012;
    first->position[3][i] = p0123;
    second->position[0][i] = p0123;
    second->position[1][i] = p123;
    second->position[2][i] = p23;
    second->position[3][i] = p[3][i];
    const auto& v = piece.velocity;
    const Interval v01 = Middle(v[0][i], v[1][i]);
    const Interval v12 = Middle(v[1][i], v[2][i]);
    const Interval v012 = Middle(v01, v12);
    first->velocity[0][i] = v[0][i];
    first->velocity[1][i] = v01;
    first->velocity[2][i] = v012;
    second->velocity[0][i] = v012;
    second->velocity[1][i] = v12;
    second->velocity[2][i] = v[2][i];
    const auto& a = piece.acceleration;
    const Interval a01 = Middle(a[0][i], a[1][i]);
    first->acceleration[0][i] = a[0][i];
    first->acceleration[1][i] = a01;
    second->acceleration[0][i] = a01;
    second->acceleration[1][i] = a[1][i];
  }
}

Verdict CheckSegmentPiece(const GuardModel& model, const SegmentEnclosure& piece,
                          CheckCounters* counters) {
  Vec2<Interval> q, v, a;
  Verdict limits = Verdict::kValid;
  for (int i = 0; i < 2; ++i) {
    const double lo = model.check_lower[i], hi = model.check_upper[i];
    const double vmax = model.velocity_limit[i];
    // The first and last control points are values of the curve itself: if
    // one of them is wholly outside, every member leaves the limits.
    if (RangeVerdict(piece.position[0][i], lo, hi) == Verdict::kInvalid ||
        RangeVerdict(piece.position[3][i], lo, hi) == Verdict::kInvalid ||
        RangeVerdict(piece.velocity[0][i], -vmax, vmax) == Verdict::kInvalid ||
        RangeVerdict(piece.velocity[2][i], -vmax, vmax) == Verdict::kInvalid) {
      return Verdict::kInvalid;
    }
    q[i] = HullOf(HullOf(piece.position[0][i], piece.position[1][i]),
                  HullOf(piece.position[2][i], piece.position[3][i]));
    v[i] = HullOf(HullOf(piece.velocity[0][i], piece.velocity[1][i]), piece.velocity[2][i]);
    a[i] = HullOf(piece.acceleration[0][i], piece.acceleration[1][i]);
    limits = Both(limits, RangeVerdict(q[i], lo, hi));
    limits = Both(limits, RangeVerdict(v[i], -vmax, vmax));
  }
  if (limits == Verdict::kInvalid) return Verdict::kInvalid;
  if (counters->OutOfWork()) return Verdict::kUndecided;
  return Both(limits, TorqueVerdict(EncloseTorque(model, q, v, a, counters), model.torque_limit));
}

namespace {

// Depth first, the start of the step first; `budget` counts the
// enclosures left. Returns invalid as soon as one piece is.
Verdict CheckPieces(const GuardModel& model, const SegmentEnclosure& piece, int depth, int* budget,
                    CheckCounters* counters, const CommittedSegment* screen) {
  if (*budget <= 0) return Verdict::kUndecided;
  --*budget;
  const Verdict verdict = CheckSegmentPiece(model, piece, counters);
  if (verdict != Verdict::kUndecided) return verdict;
  // The whole segment left open: the screen before the bisection.
  if (depth == 0 && screen != nullptr && !StepPasses(model, *screen)) {
    return Verdict::kUndecided;
  }
  if (depth >= kMaxDepth || counters->Spent()) return Verdict::kUndecided;
  SegmentEnclosure first, second;
  BisectSegment(piece, &first, &second);
  const Verdict early = CheckPieces(model, first, depth + 1, budget, counters, nullptr);
  if (early != Verdict::kValid) return early;
  return CheckPieces(model, second, depth + 1, budget, counters, nullptr);
}

}  // namespace

Verdict CheckSegment(const GuardModel& model, const SegmentEnclosure& segment, int max_pieces,
                     CheckCounters* counters, const CommittedSegment* screen) {
  int budget = max_pieces;
  return CheckPieces(model, segment, 0, &budget, counters, screen);
}

}  // namespace armguard::safety
