#pragma once
/// @file
/// LimitOracle: the N-joint guard's limits checked at points of a motion by
/// point evaluation in doubles (position, speed, and the torque of the
/// closed-form Newton-Euler at both ends of the guard's payload interval),
/// independent of the interval checks it tests. Shared by the N-joint
/// guard's tests.

#include <cmath>
#include <string>

#include "armguard/multibody/chain_dynamics.h"
#include "armguard/systems/safety/chain_guard_model.h"

namespace armguard::safety {

// Dense samples of a motion must satisfy the limits, with a relative
// allowance of 1e-9 for the rounding of the double evaluation (the checks
// enclose the exact motion).
struct LimitOracle {
  explicit LimitOracle(const ChainGuardModel& checked) : model(checked) {}
  const ChainGuardModel& model;
  long samples = 0, violations = 0;
  std::string first;

  void Check(const JointVector<double>& q, const JointVector<double>& v,
             const JointVector<double>& a, const std::string& where) {
    ++samples;
    for (int i = 0; i < model.joints; ++i) {
      const double slack = 1e-9 * (1.0 + std::fabs(q[i]));
      if (q[i] < model.check_lower[i] - slack || q[i] > model.check_upper[i] + slack ||
          std::fabs(v[i]) > model.velocity_limit[i] * (1.0 + 1e-9)) {
        Fail(where + ": joint " + std::to_string(i + 1) + " q " + std::to_string(q[i]) + " v " +
             std::to_string(v[i]));
        return;
      }
    }
    for (const multibody::ChainModel<double>& arm : model.payload_end_arms) {
      const JointVector<double> tau = multibody::InverseDynamics(arm, q, v, a);
      for (int j = 0; j < model.joints; ++j) {
        if (std::fabs(tau[j]) > model.torque_limit[j] * (1.0 + 1e-9)) {
          Fail(where + ": torque " + std::to_string(j + 1) + " = " + std::to_string(tau[j]) +
               " of " + std::to_string(model.torque_limit[j]));
          return;
        }
      }
    }
  }
  void Fail(const std::string& what) {
    if (violations++ == 0) first = what;
  }
};

}  // namespace armguard::safety
