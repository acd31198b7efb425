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

void ValidateControlledStopTimeConstant(double time_constant) {
  if (!(std::isfinite(time_constant) && time_constant > 0.0)) {
    throw std::invalid_argument(
        "controlled stop: time_constant = " + std::to_string(time_constant) +
        " s is not accepted; accepted: finite and > 0");
  }
}

}  // namespace armguard::safety
