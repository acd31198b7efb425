#include "armguard/systems/safety/chain_step_check.h"

#include <array>

#include "armguard/systems/safety/chain_segment.h"
#include "armguard/systems/safety/chain_stop_check.h"
#include "armguard/systems/safety/depth_first_bisection.h"

namespace armguard::safety {
namespace {

constexpr int kMaxDepth = 40;

using Cubics = std::array<HermiteCoefficients<Interval>, multibody::kMaxChainJoints>;

// The cubic is enclosed from its coefficients computed in intervals from
// the double end states.
Cubics MakeCubics(const ChainGuardModel& model, const JointVector<double>& q0,
                  const JointVector<double>& v0, const JointVector<double>& q1,
                  const JointVector<double>& v1) {
  Cubics cubics;
  for (int i = 0; i < model.joints; ++i) {
    cubics[i] =
        MakeHermite(Point(q0[i]), Point(v0[i]), Point(q1[i]), Point(v1[i]), model.settings.period);
  }
  return cubics;
}

ChainMotionEnclosure EnclosePiece(const ChainGuardModel& model, const Cubics& cubics,
                                  const Interval& x) {
  ChainMotionEnclosure piece;
  for (int i = 0; i < model.joints; ++i) {
    EvaluateHermite(cubics[i], x, model.settings.period, &piece.q[i], &piece.v[i], &piece.a[i]);
  }
  return piece;
}

// A joint's position and speed on the piece x, tightened by the cubic
// expanded about the piece's upper end u, d = x - u in [x_lower - u, 0]:
//   q = q(u) + d (T q'(u) + d (k + d c3)),  T q' = T q'(u) + d (2 k + 3 d c3),
// k = c2 + 3 c3 u. Horner's form in x is about h (|T v0| + 2 |c2| + 3 |c3|)
// wide on a piece of width h, this one about h |T q'(u)| + h^2 |k|: tight
// where a step ends at rest, as a LIMIT step that holds a joint on its
// margin-limit does, whose last piece must fit within the position slack.
void TightenAboutTheEnd(const HermiteCoefficients<Interval>& h, const Interval& x, double period,
                        Interval* q, Interval* v) {
  const Interval u = Point(x.upper());
  const Interval d((Point(x.lower()) - u).lower(), 0.0);
  const Interval k = h.c2 + 3.0 * h.c3 * u;
  const Interval q_at_u = h.q0 + u * (h.tv0 + u * (h.c2 + u * h.c3));
  const Interval tv_at_u = h.tv0 + u * (2.0 * h.c2 + 3.0 * u * h.c3);
  *q = IntersectEnclosures(*q, q_at_u + d * (tv_at_u + d * (k + d * h.c3)));
  *v = IntersectEnclosures(*v, (tv_at_u + d * (2.0 * k + 3.0 * d * h.c3)) / period);
}

Verdict JointRangeVerdict(const ChainGuardModel& model, int i, const Interval& q,
                          const Interval& v) {
  return Both(RangeVerdict(q, model.check_lower[i], model.check_upper[i]),
              RangeVerdict(v, -model.velocity_limit[i], model.velocity_limit[i]));
}

// Positions and speeds of one piece against their limits (a joint that
// Horner's form leaves undecided tightened about the piece's end), then
// its torque.
Verdict StepPieceVerdict(const ChainGuardModel& model, const Cubics& cubics, const Interval& x,
                         CheckCounters* counters) {
  const int n = model.joints;
  ChainMotionEnclosure piece = EnclosePiece(model, cubics, x);
  Verdict verdict = Verdict::kValid;
  for (int i = 0; i < n; ++i) {
    Verdict joint = JointRangeVerdict(model, i, piece.q[i], piece.v[i]);
    if (joint == Verdict::kUndecided) {
      TightenAboutTheEnd(cubics[i], x, model.settings.period, &piece.q[i], &piece.v[i]);
      joint = JointRangeVerdict(model, i, piece.q[i], piece.v[i]);
    }
    verdict = Both(verdict, joint);
    if (verdict == Verdict::kInvalid) return verdict;
  }
  if (counters->OutOfWork()) return Verdict::kUndecided;
  ++counters->torque_enclosures;
  return Both(verdict, ChainTorqueVerdict(
                           n, multibody::InverseDynamics(model.arm, piece.q, piece.v, piece.a),
                           model.torque_limit));
}

}  // namespace

ChainMotionEnclosure EncloseChainStep(const ChainGuardModel& model, const JointVector<double>& q0,
                                      const JointVector<double>& v0, const JointVector<double>& q1,
                                      const JointVector<double>& v1) {
  return EnclosePiece(model, MakeCubics(model, q0, v0, q1, v1), Interval(0.0, 1.0));
}

Verdict CheckChainStep(const ChainGuardModel& model, const JointVector<double>& q0,
                       const JointVector<double>& v0, const JointVector<double>& q1,
                       const JointVector<double>& v1, int max_pieces, CheckCounters* counters) {
  const Cubics cubics = MakeCubics(model, q0, v0, q1, v1);
  // The end of the step is examined first: that is where a step towards a
  // limit is closest to it.
  return BisectDepthFirst<kMaxDepth>(
      0.0, 1.0, false, 0, max_pieces, counters, [&](double lower, double upper) {
        return StepPieceVerdict(model, cubics, Interval(lower, upper), counters);
      });
}

}  // namespace armguard::safety
