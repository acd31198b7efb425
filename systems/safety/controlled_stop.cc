#include "armguard/systems/safety/controlled_stop.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace armguard::safety {

ControlledStopJoint EvaluateControlledStopJoint(double q0, double v0, double tau, double s) {
  s = std::max(0.0, s);
  const double decay = std::exp(-s / tau);
  ControlledStopJoint joint;
  joint.q = q0 + 2.0 * v0 * tau - (2.0 * v0 * tau + v0 * s) * decay;
  joint.v = v0 * (1.0 + s / tau) * decay;
  joint.a = -v0 * (s / (tau * tau)) * decay;
  return joint;
}

ReferenceSample EvaluateControlledStop(const ControlledStop& stop, double time) {
  ReferenceSample sample;
  for (int i = 0; i < 2; ++i) {
    const ControlledStopJoint joint = EvaluateControlledStopJoint(
        stop.q[i], stop.v[i], stop.time_constant, time - stop.start_time);
    sample.q[i] = joint.q;
    sample.v[i] = joint.v;
    sample.a[i] = joint.a;
  }
  return sample;
}

double ControlledStopTimeConstant(double requested, int joints, const double* q, const double* v,
                                  const double* lower, const double* upper) {
  double tau = requested;
  for (int i = 0; i < joints; ++i) {
    if (!(v[i] != 0.0)) continue;
    const double room = v[i] > 0.0 ? upper[i] - q[i] : q[i] - lower[i];
    if (!(room > 0.0)) continue;
    tau = std::min(tau, kControlledStopRoomShare * room / (2.0 * std::fabs(v[i])));
  }
  return tau;
}

void ValidateControlledStopTimeConstant(double time_constant) {
  if (!(std::isfinite(time_constant) && time_constant > 0.0)) {
    throw std::invalid_argument(
        "controlled stop: time_constant = " + std::to_string(time_constant) +
        " s is not accepted; accepted: finite and > 0");
  }
}

}  // namespace armguard::safety
