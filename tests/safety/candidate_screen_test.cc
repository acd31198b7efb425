// The candidate screen (candidate_screen.h) against the interval checks and
// against the dense simulation of the stop: it never rules out what the
// interval checks verify, and what it rules out really exceeds a limit.

#include "armguard/systems/safety/candidate_screen.h"

#include <gtest/gtest.h>

#include <random>

#include "armguard/systems/safety/segment_enclosure.h"
#include "armguard/testing/stop_oracle.h"
#include "armguard/tests/safety/random_stop_case.h"

namespace armguard::safety {
namespace {

using V2 = test::V2;

// The stop check's random cases, with a period for the steps.
RandomCase MakeCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RandomCase c = MakeRandomCase(rng);
  c.settings.period = unit(rng) < 0.5 ? 0.01 : 0.001 + 0.2 * unit(rng);
  return c;
}

// The largest torque over the limit, |tau_j| / limit_j, of the stop from
// the case's state in the dense simulation (RK4 of the closed loop, the
// existing oracle) at both ends of the payload interval; -1 for a state
// the stop check rejects before any stop (outside the limits, or on a
// margin-limit moving out).
double DenseStopTorqueRatio(const GuardModel& model, const RandomCase& c, double step_fraction) {
  if (!WithinCheckLimits(model, c.q, c.v)) return -1.0;
  const StopPlan plan = MakeStopPlan(model, c.q, c.v);
  V2 target;
  for (int i = 0; i < 2; ++i) {
    if (plan.direction[i] != 0 && !(plan.distance[i] > 0.0)) return -1.0;
    target[i] = c.v[i] > 0 ? model.stop_upper[i] : model.stop_lower[i];
  }
  double worst = 0.0;
  for (double payload : {c.settings.payload_lower, c.settings.payload_upper}) {
    const auto arm = multibody::MakeArmModel<double>(model.parameters, payload);
    const test::StopTruth truth = test::SimulateStop(arm, c.q, c.v, target, step_fraction);
    for (int j = 0; j < 2; ++j)
      worst = std::max(worst, truth.max_torque[j] / model.torque_limit[j]);
  }
  return worst;
}

// The oracle is the dense simulation, not the interval check (which runs
// the screen itself): a stop that keeps 0.5 % inside its torque limits at
// every simulated step, for both ends of the payload interval, passes (the
// steps let rho fall by 0.25 %, so a peak between two of them is within
// that of a simulated one).
TEST(CandidateScreen, NeverRulesOutAStopTheDenseSimulationKeepsWithinTheLimits) {
  std::mt19937_64 rng(31);
  const long count = test::RandomCount(1000);
  long within = 0;
  for (long k = 0; k < count; ++k) {
    const RandomCase c = MakeCase(rng);
    const GuardModel model = MakeGuardModel(c.arm, c.settings);
    const double ratio = DenseStopTorqueRatio(model, c, 0.005);
    if (ratio < 0.0 || ratio > 1.0 - 5e-3) continue;
    ++within;
    ASSERT_TRUE(StopPasses(model, MakeStopPlan(model, c.q, c.v)))
        << k << ": q = (" << c.q[0] << ", " << c.q[1] << "), v = (" << c.v[0] << ", " << c.v[1]
        << "), dense torque ratio " << ratio;
  }
  EXPECT_GT(within, count / 10);
}

TEST(CandidateScreen, NeverRulesOutAStepTheIntervalCheckVerifies) {
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long count = test::RandomCount(20000);
  long verified = 0;
  for (long k = 0; k < count; ++k) {
    const RandomCase c = MakeCase(rng);
    const GuardModel model = MakeGuardModel(c.arm, c.settings);
    // A step to a nearby end state, some too violent to be valid.
    const double period = c.settings.period;
    V2 v1, q1;
    for (int i = 0; i < 2; ++i) {
      v1[i] = c.v[i] + c.settings.limits.velocity[i] * 0.2 * (2.0 * unit(rng) - 1.0);
      q1[i] = c.q[i] + 0.5 * period * (c.v[i] + v1[i]);
    }
    CheckCounters counters;
    // No screen inside the check: the interval verdict alone.
    const Verdict verdict =
        CheckSegment(model, EncloseHermite(c.q, c.v, q1, v1, period), 4096, &counters);
    if (verdict != Verdict::kValid) continue;
    ++verified;
    ASSERT_TRUE(StepPasses(model, HermiteSegment(c.q, c.v, q1, v1, 0.0, period))) << k;
  }
  EXPECT_GT(verified, count / 10);
}

TEST(CandidateScreen, WhatItRulesOutExceedsALimitInTheDenseSimulation) {
  std::mt19937_64 rng(33);
  const long count = test::RandomCount(1000);
  long ruled_out = 0;
  for (long k = 0; k < count; ++k) {
    const RandomCase c = MakeCase(rng);
    const GuardModel model = MakeGuardModel(c.arm, c.settings);
    // The same steps: a screen sample over the limit is within 0.25 % of a
    // simulated one.
    if (StopPasses(model, MakeStopPlan(model, c.q, c.v))) continue;
    const double worst = DenseStopTorqueRatio(model, c, 0.005);
    if (worst < 0.0) continue;
    ++ruled_out;
    ASSERT_GT(worst, 1.0 - 5e-3) << k << ": the screen ruled out a stop that needs at most "
                                 << worst << " of the torque limit";
  }
  EXPECT_GT(ruled_out, count / 10);
}

}  // namespace
}  // namespace armguard::safety
