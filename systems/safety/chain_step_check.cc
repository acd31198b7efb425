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

// Positions and speeds of one piece against their limits, then its torque.
Verdict StepPieceVerdict(const ChainGuardModel& model, const Cubics& cubics, const Interval& x,
                         CheckCounters* counters) {
  const int n = model.joints;
  const ChainMotionEnclosure piece = EnclosePiece(model, cubics, x);
  const JointVector<Interval>&q = piece.q, &v = piece.v, &a = piece.a;
  Verdict verdict = Verdict::kValid;
  for (int i = 0; i < n; ++i) {
    verdict = Both(verdict, RangeVerdict(q[i], model.check_lower[i], model.check_upper[i]));
    verdict = Both(verdict, RangeVerdict(v[i], -model.velocity_limit[i], model.velocity_limit[i]));
    if (verdict == Verdict::kInvalid) return verdict;
  }
  if (counters->OutOfWork()) return Verdict::kUndecided;
  ++counters->torque_enclosures;
  return Both(verdict, ChainTorqueVerdict(n, multibody::InverseDynamics(model.arm, q, v, a),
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
