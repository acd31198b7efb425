// The transition check's control points (segment_enclosure.h) against
// 192-bit MPFR: every enclosed control point contains the real control
// point of the segment whose data are the given doubles, and stays within a
// few ulps of it.
#include "armguard/systems/safety/segment_enclosure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "armguard/tests/multibody/mpfr_oracle.h"

namespace armguard::safety {
namespace {

using multibody::test::Real;

// Encloses `exact` (a 192-bit value, within 2^-190 relative of the real
// one, far inside the one-double outward step of every bound) and is no
// wider than 32 ulps of `scale`, the largest term the control point is
// computed from (a difference of nearly equal terms is tight relative to
// them, not to itself).
::testing::AssertionResult EnclosesTightly(const Interval& enclosure, const Real& exact,
                                           double scale) {
  const bool encloses = multibody::test::AtOrBelow(enclosure.lower(), exact.get()) &&
                        multibody::test::AtOrAbove(enclosure.upper(), exact.get());
  const double allowed = 32.0 * 0x1p-52 * scale + 0x1p-1000;
  if (encloses && enclosure.upper() - enclosure.lower() <= allowed) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "[" << enclosure.lower() << ", " << enclosure.upper() << "] "
         << (encloses ? "is wider than allowed around " : "does not enclose ") << exact.ToDouble();
}

// A velocity or position of either sign, sometimes exactly 0 (a joint at
// rest), over several scales.
double Draw(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  if (rng() % 8 == 0) return 0.0;
  return std::ldexp(scale * unit(rng), static_cast<int>(rng() % 12) - 6);
}

// A period between 0.25 ms and 1.5 s, every binary scale between alike.
double DrawPeriod(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return std::ldexp(0.5 + unit(rng), -static_cast<int>(rng() % 12));
}

TEST(EncloseHermite, ContainsTheRealControlPoints) {
  std::mt19937_64 rng(41);
  const long count = multibody::test::RandomCount(100000);
  for (long k = 0; k < count; ++k) {
    const double period = DrawPeriod(rng);
    const Vec2<double> q0{Draw(rng, 3.0), Draw(rng, 3.0)};
    const Vec2<double> q1{q0[0] + Draw(rng, 0.1), q0[1] + Draw(rng, 0.1)};
    const Vec2<double> v0{Draw(rng, 4.0), Draw(rng, 4.0)};
    const Vec2<double> v1{Draw(rng, 4.0), Draw(rng, 4.0)};
    const SegmentEnclosure s = EncloseHermite(q0, v0, q1, v1, period);
    const Real t(period);
    for (int i = 0; i < 2; ++i) {
      const Real a(q0[i]), b(q1[i]), va(v0[i]), vb(v1[i]);
      const Real delta = b - a;
      const Real shape = Real(6.0) * delta / (t * t);
      const double d = std::abs(q1[i] - q0[i]), wa = std::abs(v0[i]), wb = std::abs(v1[i]);
      const double reach = period * (wa + wb);
      const std::string where = "case " + std::to_string(k) + " joint " + std::to_string(i);
      ASSERT_TRUE(EnclosesTightly(s.position[0][i], a, 0.0)) << where;
      ASSERT_TRUE(
          EnclosesTightly(s.position[1][i], a + t * va / Real(3.0), std::abs(q0[i]) + reach))
          << where;
      ASSERT_TRUE(
          EnclosesTightly(s.position[2][i], b - t * vb / Real(3.0), std::abs(q1[i]) + reach))
          << where;
      ASSERT_TRUE(EnclosesTightly(s.position[3][i], b, 0.0)) << where;
      ASSERT_TRUE(EnclosesTightly(s.velocity[0][i], va, 0.0)) << where;
      ASSERT_TRUE(EnclosesTightly(s.velocity[1][i], Real(3.0) * delta / t - va - vb,
                                  3.0 * d / period + wa + wb))
          << where;
      ASSERT_TRUE(EnclosesTightly(s.velocity[2][i], vb, 0.0)) << where;
      const double acceleration_scale = 6.0 * d / (period * period) + 6.0 * (wa + wb) / period;
      ASSERT_TRUE(EnclosesTightly(
          s.acceleration[0][i], shape - (Real(4.0) * va + Real(2.0) * vb) / t, acceleration_scale))
          << where;
      ASSERT_TRUE(EnclosesTightly(
          s.acceleration[1][i], (Real(2.0) * va + Real(4.0) * vb) / t - shape, acceleration_scale))
          << where;
    }
  }
}

TEST(EncloseConstantAcceleration, ContainsTheRealControlPointsOfEveryEndVelocity) {
  std::mt19937_64 rng(43);
  const long count = multibody::test::RandomCount(100000);
  for (long k = 0; k < count; ++k) {
    const double period = DrawPeriod(rng);
    const Vec2<double> q0{Draw(rng, 3.0), Draw(rng, 3.0)};
    const Vec2<double> v0{Draw(rng, 4.0), Draw(rng, 4.0)};
    Vec2<Interval> v1;
    for (int i = 0; i < 2; ++i) {
      const double lo = Draw(rng, 4.0);
      v1[i] = rng() % 3 == 0 ? Interval(lo) : Interval(lo, lo + std::abs(Draw(rng, 0.1)));
    }
    const SegmentEnclosure s = EncloseConstantAcceleration(q0, v0, v1, period);
    const Real t(period);
    for (int i = 0; i < 2; ++i) {
      const Real a(q0[i]), va(v0[i]);
      const std::string where = "case " + std::to_string(k) + " joint " + std::to_string(i);
      // Each control point is linear in v1: containing it at both ends of
      // the box contains it for every end velocity between.
      for (const double end : {v1[i].lower(), v1[i].upper()}) {
        const Real vb(end);
        const Real coast = a + t * va / Real(2.0);
        const auto contains = [](const Interval& x, const Real& exact) {
          return multibody::test::AtOrBelow(x.lower(), exact.get()) &&
                 multibody::test::AtOrAbove(x.upper(), exact.get());
        };
        ASSERT_TRUE(contains(s.position[0][i], a)) << where;
        ASSERT_TRUE(contains(s.position[1][i], a + t * va / Real(3.0))) << where;
        ASSERT_TRUE(contains(s.position[2][i], coast + t * vb / Real(6.0))) << where;
        ASSERT_TRUE(contains(s.position[3][i], coast + t * vb / Real(2.0))) << where;
        ASSERT_TRUE(contains(s.velocity[0][i], va)) << where;
        ASSERT_TRUE(contains(s.velocity[1][i], (va + vb) / Real(2.0))) << where;
        ASSERT_TRUE(contains(s.velocity[2][i], vb)) << where;
        ASSERT_TRUE(contains(s.acceleration[0][i], (vb - va) / t)) << where;
        ASSERT_TRUE(contains(s.acceleration[1][i], (vb - va) / t)) << where;
      }
      if (v1[i].lower() == v1[i].upper()) {
        // A point box: each point within a few ulps of the real one.
        const Real vb(v1[i].lower());
        const double reach = period * (std::abs(v0[i]) + std::abs(vb.ToDouble()));
        ASSERT_TRUE(EnclosesTightly(s.position[3][i], a + t * (va + vb) / Real(2.0),
                                    std::abs(q0[i]) + reach))
            << where;
        ASSERT_TRUE(EnclosesTightly(s.acceleration[0][i], (vb - va) / t, reach / (period * period)))
            << where;
      }
    }
  }
}

}  // namespace
}  // namespace armguard::safety
