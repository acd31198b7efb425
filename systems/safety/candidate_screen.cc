#include "armguard/systems/safety/candidate_screen.h"

#include <cmath>
#include <limits>

namespace armguard::safety {
namespace {

// The torque (1) at one state for both ends of the payload interval; false
// when either end's torque exceeds a limit by more than the tolerance. The
// sines and cosines are the state's, computed once for both ends.
bool TorqueWithinLimits(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v,
                        const Vec2<double>& a) {
  const multibody::ArmTrigonometry<double> trig = multibody::TrigonometryAt(q);
  for (const multibody::ArmModel<double>& arm : model.payload_end_arms) {
    const Vec2<double> tau = multibody::InverseDynamics(arm, trig, v, a);
    for (int j = 0; j < 2; ++j) {
      // NaN compares false: a NaN torque rules the candidate out.
      if (!(std::fabs(tau[j]) <= model.torque_limit[j] * (1.0 + kScreenTolerance))) return false;
    }
  }
  return true;
}

}  // namespace

bool StopPasses(const GuardModel& model, const StopPlan& plan) {
  // Samples in the path parameter r = rho of the fastest joint (as in
  // CheckStopTorque()), at the times s = -2 ln(r) / c, c the largest gain.
  double fastest = 0.0;
  for (int i = 0; i < 2; ++i) {
    if (plan.direction[i] == 0) continue;
    if (!(plan.distance[i] > 0.0 && std::isfinite(plan.gain[i]))) return false;
    fastest = std::max(fastest, plan.gain[i]);
  }
  for (int k = 0; k < kScreenStopSamples; ++k) {
    const double r = 1.0 - static_cast<double>(k) / (kScreenStopSamples - 1);
    double s = std::numeric_limits<double>::infinity();  // r = 0: at rest on the targets
    if (r > 0.0) s = fastest > 0.0 ? -2.0 * std::log(r) / fastest : 0.0;
    Vec2<double> q, v, a;
    EvaluateStop(plan, s, &q, &v, &a);
    if (!TorqueWithinLimits(model, q, v, a)) return false;
  }
  return true;
}

bool StepPasses(const GuardModel& model, const CommittedSegment& step) {
  for (int k = 0; k < kScreenStepSamples; ++k) {
    const double x = static_cast<double>(k) / (kScreenStepSamples - 1);
    Vec2<double> q, v, a;
    EvaluateSegment(step, step.start_time + x * step.period, &q, &v, &a);
    for (int i = 0; i < 2; ++i) {
      if (!(q[i] >= model.check_lower[i] - kScreenTolerance &&
            q[i] <= model.check_upper[i] + kScreenTolerance)) {
        return false;
      }
      if (!(std::fabs(v[i]) <= model.velocity_limit[i] * (1.0 + kScreenTolerance))) return false;
    }
    if (!TorqueWithinLimits(model, q, v, a)) return false;
  }
  return true;
}

}  // namespace armguard::safety
