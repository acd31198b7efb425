#pragma once
/// @file
/// What the N-joint guard's tests share: the arms under test (the presets
/// and random DH arms of 3 to 6 joints, with payload intervals), random
/// states within their limits, and a stop sampled densely for LimitOracle.

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "armguard/multibody/chain_presets.h"
#include "armguard/systems/safety/chain_stop_check.h"
#include "armguard/testing/random_chain.h"
#include "armguard/tests/safety/chain_limit_oracle.h"

namespace armguard::safety {

using Rng = std::mt19937_64;

inline double Uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// The stop from a plan, densely: 400 steps out to where every moving
// joint's rho is below 1e-9 (the rest of the way the state changes by less).
inline void SampleStop(const ChainStopPlan& plan, LimitOracle* oracle, const std::string& where) {
  double slowest = INFINITY;
  for (int i = 0; i < plan.joints; ++i) {
    if (plan.direction[i] != 0) slowest = std::min(slowest, plan.gain[i]);
  }
  const double end = std::isfinite(slowest) ? 2.0 * std::log(1e9) / slowest : 0.0;
  JointVector<double> q{}, v{}, a{};
  for (int k = 0; k <= 400; ++k) {
    // Denser near the start, where the deceleration peaks.
    const double s = end * std::pow(k / 400.0, 2.0);
    EvaluateChainStop(plan, s, &q, &v, &a);
    oracle->Check(q, v, a, where + " s " + std::to_string(s));
  }
}

inline ChainGuardSettings Settings(double period, double payload_lower, double payload_upper) {
  ChainGuardSettings s;
  s.period = period;
  s.payload_lower = payload_lower;
  s.payload_upper = payload_upper;
  return s;
}

inline JointVector<double> RandomState(Rng& rng, const multibody::SerialChain& chain,
                                       double speed_fraction, JointVector<double>* v) {
  JointVector<double> q{};
  for (int i = 0; i < chain.size(); ++i) {
    q[i] = Uniform(rng, chain.limits[i].position_lower, chain.limits[i].position_upper);
    (*v)[i] = speed_fraction * Uniform(rng, -chain.limits[i].velocity, chain.limits[i].velocity);
  }
  return q;
}

// A chain and the payload interval its guard is built for.
struct Case {
  multibody::SerialChain chain;
  double payload_lower, payload_upper;
};

// The presets with payloads they can carry (planar3's last joint holds 0.5
// kg at its tip with 1 N m to spare), and random arms of 3 to 6 joints
// described by DH tables, as industrial arms are (testing/random_chain.h),
// whose torque limits are three times the most gravity demands over 200
// random poses plus what accelerates each joint alone at 10 rad/s^2 there.
inline std::vector<Case> CasesUnderTest(Rng& rng) {
  std::vector<Case> cases = {{multibody::Planar3Chain(), 0.0, 0.5},
                             {multibody::Puma560Chain(), 0.5, 1.5}};
  for (int n = 3; n <= 6; ++n) {
    multibody::SerialChain chain = testing::RandomDhChain(rng, n);
    for (int i = 0; i < n; ++i) chain.limits[i] = {-2.5, 2.5, 2.0, 1.0};
    const multibody::ChainModel<double> arm = multibody::MakeChainModel<double>(chain, 1.0);
    JointVector<double> worst_gravity{}, worst_inertia{};
    for (int k = 0; k < 200; ++k) {
      JointVector<double> v{};
      const JointVector<double> q = RandomState(rng, chain, 0.0, &v);
      const JointVector<double> g = multibody::Gravity(arm, q);
      const multibody::JointMatrix<double> m = multibody::MassMatrix(arm, q);
      for (int i = 0; i < n; ++i) {
        worst_gravity[i] = std::max(worst_gravity[i], std::fabs(g[i]));
        worst_inertia[i] = std::max(worst_inertia[i], m[i][i]);
      }
    }
    for (int i = 0; i < n; ++i)
      chain.limits[i].torque = 3.0 * worst_gravity[i] + 10.0 * worst_inertia[i];
    chain.name = "random" + std::to_string(n);
    cases.push_back({chain, 0.0, 1.0});
  }
  return cases;
}

}  // namespace armguard::safety
