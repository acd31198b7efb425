#pragma once
// A random guard configuration and state for the stop check's tests
// (stop_check_test.cc, candidate_screen_test.cc): a random arm and limits,
// a point or interval payload, a margin and a reserve, and a state that is
// sometimes on or just beyond a margin-limit and sometimes over a speed
// limit.

#include <random>

#include "armguard/systems/safety/guard_settings.h"
#include "armguard/testing/stop_oracle.h"

namespace armguard::safety {

struct RandomCase {
  multibody::ArmParameters arm;
  GuardSettings settings;
  test::V2 q{}, v{};
};

inline RandomCase MakeRandomCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RandomCase c;
  c.arm = test::RandomArm(rng);
  GuardSettings& s = c.settings;
  if (unit(rng) < 0.5) {
    s.payload_lower = s.payload_upper = unit(rng) < 0.5 ? 0.0 : 2.0 * unit(rng);
  } else {
    s.payload_lower = unit(rng);
    s.payload_upper = s.payload_lower + unit(rng);
  }
  s.limits = test::RandomLimits(rng, c.arm, s.payload_upper);
  s.margin = unit(rng) < 0.5 ? 1e-3 : 0.05 * unit(rng);
  s.torque_reserve = unit(rng) < 0.7 ? 0.0 : 0.05;
  for (int i = 0; i < 2; ++i) {
    const double lo = s.limits.position_lower[i] + s.margin;
    const double hi = s.limits.position_upper[i] - s.margin;
    const double pick = unit(rng);
    if (pick < 0.03) {
      c.q[i] = hi;  // on the margin-limit
    } else if (pick < 0.06) {
      c.q[i] = lo;
    } else {
      c.q[i] = lo + (hi - lo) * (-0.01 + 1.02 * unit(rng));
    }
    const double vmax = s.limits.velocity[i];
    c.v[i] = unit(rng) < 0.1 ? 0.0 : vmax * (-1.05 + 2.1 * unit(rng));
  }
  return c;
}

}  // namespace armguard::safety
