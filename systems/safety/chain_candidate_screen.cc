#include "armguard/systems/safety/chain_candidate_screen.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace armguard::safety {
namespace {

// The torque (1) at one state for both ends of the payload interval,
// within (1 - headroom) of the limits: the kinematics once, the payload's
// part apart (multibody::SplitInverseDynamics()).
bool TorqueWithinLimits(const ChainGuardModel& model, const JointVector<double>& q,
                        const JointVector<double>& v, const JointVector<double>& a,
                        double headroom) {
  const double fraction = (1.0 - headroom) * (1.0 + kScreenTolerance);
  const multibody::SplitTorque<double> tau =
      multibody::SplitInverseDynamics(model.canonical, q, v, a);
  for (const double payload : {model.settings.payload_lower, model.settings.payload_upper}) {
    for (int j = 0; j < model.joints; ++j) {
      // NaN compares false: a NaN torque rules the candidate out.
      const double torque = tau.base[j] + payload * tau.per_kg[j];
      if (!(std::fabs(torque) <= model.torque_limit[j] * fraction)) return false;
    }
  }
  return true;
}

}  // namespace

bool ChainStepPasses(const ChainGuardModel& model, const ChainSegment& step, double headroom) {
  for (int k = 0; k < kScreenStepSamples; ++k) {
    const double x = static_cast<double>(k) / (kScreenStepSamples - 1);
    JointVector<double> q{}, v{}, a{};
    EvaluateChainSegment(step, step.start_time + x * step.period, &q, &v, &a);
    for (int i = 0; i < model.joints; ++i) {
      if (!(q[i] >= model.check_lower[i] - kScreenTolerance &&
            q[i] <= model.check_upper[i] + kScreenTolerance)) {
        return false;
      }
      if (!(std::fabs(v[i]) <= model.velocity_limit[i] * (1.0 + kScreenTolerance))) return false;
    }
    if (!TorqueWithinLimits(model, q, v, a, headroom)) return false;
  }
  return true;
}

bool ChainStopPasses(const ChainGuardModel& model, const ChainStopPlan& plan, double headroom) {
  // Samples in the path parameter r = rho of the fastest joint, at the
  // times s = -2 ln(r) / c, c the largest gain (the point check bisects
  // the slowest joint's instead: chain_stop_check.cc).
  double fastest = 0.0;
  for (int i = 0; i < plan.joints; ++i) {
    if (plan.direction[i] == 0) continue;
    if (!(plan.distance[i] > 0.0 && std::isfinite(plan.gain[i]))) return false;
    fastest = std::max(fastest, plan.gain[i]);
  }
  for (int k = 0; k < kScreenStopSamples; ++k) {
    const double r = 1.0 - static_cast<double>(k) / (kScreenStopSamples - 1);
    double s = std::numeric_limits<double>::infinity();  // r = 0: at rest on the targets
    if (r > 0.0) s = fastest > 0.0 ? -2.0 * std::log(r) / fastest : 0.0;
    JointVector<double> q{}, v{}, a{};
    EvaluateChainStop(plan, s, &q, &v, &a);
    if (!TorqueWithinLimits(model, q, v, a, headroom)) return false;
  }
  return true;
}

}  // namespace armguard::safety
