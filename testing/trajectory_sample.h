#pragma once
/// @file
/// A two-joint trajectory's position, velocity and acceleration at one
/// time, as the guard's ReferenceSample: how a run samples its reference,
/// for tests and benchmarks that drive the guard alone.

#include <Eigen/Core>

#include "armguard/systems/primitives/trajectory.h"
#include "armguard/systems/safety/reference_sample.h"

namespace armguard::safety::test {

inline ReferenceSample SampleOf(const systems::Trajectory& reference, double t) {
  Eigen::VectorXd x(2);
  ReferenceSample r;
  reference.Eval(t, 0, x);
  r.q = {x[0], x[1]};
  reference.Eval(t, 1, x);
  r.v = {x[0], x[1]};
  reference.Eval(t, 2, x);
  r.a = {x[0], x[1]};
  return r;
}

}  // namespace armguard::safety::test
