#include "armguard/systems/safety/candidate_screen.h"

#include <cmath>

namespace armguard::safety {
namespace {

// The torque (1) at one state for both ends of the payload interval, with
// the trigonometry shared; false when either end's torque exceeds a limit
// by more than the tolerance.
bool TorqueWithinLimits(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v,
                        const Vec2<double>& a) {
  const double sin_q2 = std::sin(q[1]), cos_q2 = std::cos(q[1]);
  double cos_q1 = 0.0, cos_q12 = 0.0;
  if (model.has_gravity) {
    cos_q1 = std::cos(q[0]);
    cos_q12 = std::cos(q[0] + q[1]);
  }
  const double coriolis0 = -(2.0 * v[0] * v[1] + v[1] * v[1]);
  const double coriolis1 = v[0] * v[0];
  for (const multibody::ArmModel<double>& arm : model.payload_end_arms) {
    const double bc = arm.beta * cos_q2;
    const double h = arm.beta * sin_q2;
    const double m11 = arm.alpha + 2.0 * bc;
    const double m12 = arm.delta + bc;
    double tau0 = m11 * a[0] + m12 * a[1] + h * coriolis0;
    double tau1 = m12 * a[0] + arm.delta * a[1] + h * coriolis1;
    if (model.has_gravity) {
      tau0 += arm.gravity1 * cos_q1 + arm.gravity2 * cos_q12;
      tau1 += arm.gravity2 * cos_q12;
    }
    // NaN compares false: a NaN torque rules the candidate out.
    if (!(std::fabs(tau0) <= model.torque_limit[0] * (1.0 + kScreenTolerance))) return false;
    if (!(std::fabs(tau1) <= model.torque_limit[1] * (1.0 + kScreenTolerance))) return false;
  }
  return true;
}

}  // namespace

bool StopPasses(const GuardModel& model, const StopPlan& plan) {
  // The path parameter r = rho of the fastest joint (as in
  // CheckStopTorque()): rho_i = r^(kv_i / c), c the largest gain.
  double fastest = 0.0;
  for (int i = 0; i < 2; ++i) {
    if (plan.direction[i] == 0) continue;
    if (!(plan.distance[i] > 0.0 && std::isfinite(plan.gain[i]))) return false;
    fastest = std::max(fastest, plan.gain[i]);
  }
  for (int k = 0; k < kScreenStopSamples; ++k) {
    const double r = 1.0 - static_cast<double>(k) / (kScreenStopSamples - 1);
    Vec2<double> q, v, a;
    for (int i = 0; i < 2; ++i) {
      const int d = plan.direction[i];
      if (d == 0) {
        q[i] = plan.position[i];
        v[i] = a[i] = 0.0;
        continue;
      }
      const double rho = r > 0.0 ? std::pow(r, plan.gain[i] / fastest) : 0.0;
      const double e = plan.distance[i], w = plan.speed[i];
      q[i] = plan.target[i] - d * (e * rho);
      v[i] = d * (w * rho);
      a[i] = -d * ((w * w / e) * rho);
    }
    if (!TorqueWithinLimits(model, q, v, a)) return false;
  }
  return true;
}

bool StepPasses(const GuardModel& model, const Vec2<double>& q0, const Vec2<double>& v0,
                const Vec2<double>& q1, const Vec2<double>& v1, double period) {
  for (int k = 0; k < kScreenStepSamples; ++k) {
    const double x = static_cast<double>(k) / (kScreenStepSamples - 1);  // s / T
    // The cubic Hermite basis and its derivatives at s = x T.
    const double h00 = (2.0 * x - 3.0) * x * x + 1.0, h10 = ((x - 2.0) * x + 1.0) * x;
    const double h01 = (3.0 - 2.0 * x) * x * x, h11 = (x - 1.0) * x * x;
    const double d00 = 6.0 * x * (x - 1.0), d10 = (3.0 * x - 4.0) * x + 1.0;
    const double d11 = (3.0 * x - 2.0) * x;
    const double s00 = 12.0 * x - 6.0, s10 = 6.0 * x - 4.0, s11 = 6.0 * x - 2.0;
    Vec2<double> q, v, a;
    for (int i = 0; i < 2; ++i) {
      const double dq = q1[i] - q0[i];
      q[i] = h00 * q0[i] + h01 * q1[i] + period * (h10 * v0[i] + h11 * v1[i]);
      v[i] = -d00 * dq / period + d10 * v0[i] + d11 * v1[i];
      a[i] = (s00 * -dq / period + s10 * v0[i] + s11 * v1[i]) / period;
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

bool JoinPasses(const GuardModel& model, const Vec2<double>& q0, const Vec2<double>& v0,
                const Vec2<double>& q1, const Vec2<double>& v1, double period) {
  return StepPasses(model, q0, v0, q1, v1, period) &&
         StopPasses(model, MakeStopPlan(model, q1, v1));
}

}  // namespace armguard::safety
