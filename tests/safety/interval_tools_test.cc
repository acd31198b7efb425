// The guard's torque enclosure against the model it restates
// (multibody::InverseDynamics, interval and double), and the small helpers.

#include "armguard/systems/safety/interval_tools.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "armguard/testing/stop_oracle.h"

namespace armguard::safety {
namespace {

Interval RandomInterval(std::mt19937_64& rng, double centre_range, double width_max) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double centre = centre_range * (2.0 * unit(rng) - 1.0);
  const double width = unit(rng) < 0.2 ? 0.0 : width_max * unit(rng);
  return Interval(centre - width / 2, centre + width / 2);
}

// The guard model of a random arm with a payload interval [lower, lower +
// width] (lower uniform in [0, 1]), gravity off with probability
// no_gravity.
GuardModel RandomModel(std::mt19937_64& rng, double width, double no_gravity = 0.0) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  GuardSettings settings;
  multibody::ArmParameters arm = test::RandomArm(rng);
  if (unit(rng) < no_gravity) arm.gravity = 0.0;
  settings.payload_lower = unit(rng);
  settings.payload_upper = settings.payload_lower + width;
  settings.limits = test::RandomLimits(rng, arm, settings.payload_upper);
  return MakeGuardModel(arm, settings);
}

TEST(EncloseTorque, ContainsTheDoubleModelAndIsNoWiderThanInverseDynamics) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long count = test::RandomCount(20000);
  for (long k = 0; k < count; ++k) {
    const GuardModel model = RandomModel(rng, unit(rng) < 0.3 ? 0.0 : unit(rng));
    const GuardSettings& settings = model.settings;
    Vec2<Interval> q, v, a;
    for (int i = 0; i < 2; ++i) {
      q[i] = RandomInterval(rng, 3.5, 0.5);
      v[i] = RandomInterval(rng, 4.0, 1.0);
      a[i] = RandomInterval(rng, 50.0, 20.0);
    }
    CheckCounters counters;
    const Vec2<Interval> tau = EncloseTorque(model, q, v, a, &counters);
    ASSERT_EQ(counters.torque_enclosures, 1);
    const Vec2<Interval> reference = multibody::InverseDynamics(model.arm, q, v, a);
    // With a point payload the same arrangement as InverseDynamics; with a
    // payload interval the split form, which over wide boxes may be the
    // wider of the two (each encloses the torque: see the samples below).
    if (!model.payload_split) {
      for (int j = 0; j < 2; ++j) {
        // SinCos may differ from sin/cos by an ulp or so.
        const double slack = 1e-12 * (1.0 + Magnitude(reference[j]));
        EXPECT_LE(Width(tau[j]), Width(reference[j]) + slack) << k;
      }
    }
    for (int sample = 0; sample < 4; ++sample) {
      test::V2 qp, vp, ap;
      for (int i = 0; i < 2; ++i) {
        qp[i] = q[i].lower() + unit(rng) * (q[i].upper() - q[i].lower());
        vp[i] = v[i].lower() + unit(rng) * (v[i].upper() - v[i].lower());
        ap[i] = a[i].lower() + unit(rng) * (a[i].upper() - a[i].lower());
      }
      const double payload =
          settings.payload_lower + unit(rng) * (settings.payload_upper - settings.payload_lower);
      const auto point_model = multibody::MakeArmModel<double>(model.parameters, payload);
      const test::V2 exact = multibody::InverseDynamics(point_model, qp, vp, ap);
      for (int j = 0; j < 2; ++j) {
        // The double model itself carries round-off of a few ulps of its
        // largest term.
        const double slack = 1e-13 * (1.0 + Magnitude(tau[j]));
        ASSERT_GE(exact[j], tau[j].lower() - slack) << k;
        ASSERT_LE(exact[j], tau[j].upper() + slack) << k;
      }
    }
  }
}

TEST(EncloseTorque, AtAPointStateTheSplitPayloadIsTheExactSpread) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long count = test::RandomCount(20000);
  for (long k = 0; k < count; ++k) {
    const GuardModel model = RandomModel(rng, 0.01 + unit(rng));
    const GuardSettings& settings = model.settings;
    ASSERT_TRUE(model.payload_split.has_value());
    test::V2 qp, vp, ap;
    for (int i = 0; i < 2; ++i) {
      qp[i] = 3.5 * (2.0 * unit(rng) - 1.0);
      vp[i] = 4.0 * (2.0 * unit(rng) - 1.0);
      ap[i] = 50.0 * (2.0 * unit(rng) - 1.0);
    }
    CheckCounters counters;
    const Vec2<Interval> tau =
        EncloseTorque(model, {Point(qp[0]), Point(qp[1])}, {Point(vp[0]), Point(vp[1])},
                      {Point(ap[0]), Point(ap[1])}, &counters);
    // The torque is affine in the payload: its range is between the ends'.
    const test::V2 low = multibody::InverseDynamics(
        multibody::MakeArmModel<double>(model.parameters, settings.payload_lower), qp, vp, ap);
    const test::V2 high = multibody::InverseDynamics(
        multibody::MakeArmModel<double>(model.parameters, settings.payload_upper), qp, vp, ap);
    for (int j = 0; j < 2; ++j) {
      const double spread = std::fabs(high[j] - low[j]);
      const double slack = 1e-12 * (1.0 + std::fabs(low[j]) + std::fabs(high[j]));
      ASSERT_LE(Width(tau[j]), spread + slack) << k;
      ASSERT_LE(tau[j].lower(), std::min(low[j], high[j]) + slack) << k;
      ASSERT_GE(tau[j].upper(), std::max(low[j], high[j]) - slack) << k;
    }
  }
}

// The derivative of the torque along a path through a point state, by
// central differences of the double model, against EncloseTorqueSlope() at
// that point; and over boxes, the differences at points of the box lie in
// the slope's enclosure.
TEST(EncloseTorqueSlope, ContainsTheDerivativeAlongThePath) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long count = test::RandomCount(20000);
  for (long k = 0; k < count; ++k) {
    const GuardModel model = RandomModel(rng, unit(rng) < 0.3 ? 0.0 : unit(rng), 0.3);
    const GuardSettings& settings = model.settings;
    Vec2<Interval> q, v, a, dq, dv, da;
    for (int i = 0; i < 2; ++i) {
      q[i] = RandomInterval(rng, 3.5, 0.3);
      v[i] = RandomInterval(rng, 4.0, 0.5);
      a[i] = RandomInterval(rng, 50.0, 10.0);
      dq[i] = RandomInterval(rng, 4.0, 0.5);
      dv[i] = RandomInterval(rng, 50.0, 10.0);
      da[i] = RandomInterval(rng, 500.0, 100.0);
    }
    CheckCounters counters;
    const Vec2<Interval> slope = EncloseTorqueSlope(model, q, dq, v, dv, a, da, &counters);
    ASSERT_EQ(counters.torque_enclosures, 1);
    const auto pick = [&](const Interval& x) {
      return x.lower() + unit(rng) * (x.upper() - x.lower());
    };
    for (int sample = 0; sample < 4; ++sample) {
      test::V2 qp, vp, ap, dqp, dvp, dap;
      for (int i = 0; i < 2; ++i) {
        qp[i] = pick(q[i]), vp[i] = pick(v[i]), ap[i] = pick(a[i]);
        dqp[i] = pick(dq[i]), dvp[i] = pick(dv[i]), dap[i] = pick(da[i]);
      }
      const double payload = pick(Interval(settings.payload_lower, settings.payload_upper));
      const auto point_model = multibody::MakeArmModel<double>(model.parameters, payload);
      const double h = 1e-6;
      const auto at = [&](double t) {
        test::V2 qt, vt, at_;
        for (int i = 0; i < 2; ++i) {
          qt[i] = qp[i] + t * dqp[i];
          vt[i] = vp[i] + t * dvp[i];
          at_[i] = ap[i] + t * dap[i];
        }
        return multibody::InverseDynamics(point_model, qt, vt, at_);
      };
      const test::V2 plus = at(h), minus = at(-h);
      for (int j = 0; j < 2; ++j) {
        const double derivative = (plus[j] - minus[j]) / (2.0 * h);
        // Central differences: truncation O(h^2) times the third derivative,
        // round-off about eps |tau| / h.
        const double slack = 1e-6 * (1.0 + std::fabs(derivative) + Magnitude(slope[j]));
        ASSERT_GE(derivative, slope[j].lower() - slack) << k << " joint " << j;
        ASSERT_LE(derivative, slope[j].upper() + slack) << k << " joint " << j;
      }
    }
  }
}

// ScalePositive, MultiplyPositive and DividePositive are Boost's c * x,
// x * y and x / y for positive c and y under Interval's rounding policy,
// bit for bit, on operands of every
// sign, zeros, points, infinite bounds and empty ones.
TEST(PositiveScalingAndDivision, EqualTheBoostOperators) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto same = [](const Interval& a, const Interval& b) {
    const bool both_empty = std::isnan(a.lower()) && std::isnan(b.lower());
    return both_empty || (a.lower() == b.lower() && a.upper() == b.upper());
  };
  const double infinity = std::numeric_limits<double>::infinity();
  const long count = test::RandomCount(200000);
  for (long k = 0; k < count; ++k) {
    Interval x = RandomInterval(rng, 10.0, unit(rng) < 0.5 ? 1.0 : 30.0);
    if (k % 7 == 0) x = Interval(0.0, 0.0);
    if (k % 11 == 0) x = Interval(-infinity, x.upper());
    if (k % 13 == 0) x = Interval::empty();
    const double c = std::ldexp(0.5 + unit(rng), static_cast<int>(unit(rng) * 20.0) - 10);
    const Interval y(c, c * (unit(rng) < 0.3 ? 1.0 : 1.0 + unit(rng)));
    ASSERT_TRUE(same(ScalePositive(c, x), c * x)) << k;
    ASSERT_TRUE(same(DividePositive(x, c), x / c)) << k;
    ASSERT_TRUE(same(DividePositive(x, y), x / y)) << k;
    ASSERT_TRUE(same(MultiplyPositive(x, y), x * y)) << k;
  }
  EXPECT_TRUE(std::isnan(DividePositive(Interval(1.0, 2.0), Interval::empty()).lower()));
}

// EncloseQuotient(x, y) contains the real x / y: with y > 0, lower <= x / y
// exactly when x - lower y >= 0, whose sign the fused multiply-add gets
// right (one rounding of the exact value); likewise the upper bound, and
// both flip for y < 0.
TEST(EncloseQuotient, ContainsTheRealQuotient) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const long count = test::RandomCount(200000);
  for (long k = 0; k < count; ++k) {
    const double x = std::ldexp(unit(rng), static_cast<int>(40.0 * unit(rng)));
    double y = std::ldexp(unit(rng), static_cast<int>(40.0 * unit(rng)));
    if (y == 0.0) y = 1.0;
    const Interval q = EncloseQuotient(x, y);
    const double below = std::fma(-q.lower(), y, x);  // x - lower y
    const double above = std::fma(-q.upper(), y, x);  // x - upper y
    if (y > 0.0) {
      ASSERT_GE(below, 0.0) << x << " / " << y;
      ASSERT_LE(above, 0.0) << x << " / " << y;
    } else {
      ASSERT_LE(below, 0.0) << x << " / " << y;
      ASSERT_GE(above, 0.0) << x << " / " << y;
    }
    ASSERT_LT(q.lower(), q.upper());
  }
}

TEST(Verdicts, CombineAsTheirMeaningSays) {
  EXPECT_EQ(Both(Verdict::kValid, Verdict::kValid), Verdict::kValid);
  EXPECT_EQ(Both(Verdict::kValid, Verdict::kUndecided), Verdict::kUndecided);
  EXPECT_EQ(Both(Verdict::kUndecided, Verdict::kInvalid), Verdict::kInvalid);
  EXPECT_EQ(Union(Verdict::kInvalid, Verdict::kInvalid), Verdict::kInvalid);
  EXPECT_EQ(Union(Verdict::kValid, Verdict::kInvalid), Verdict::kUndecided);
  EXPECT_EQ(RangeVerdict(Interval(0.0, 1.0), 0.0, 1.0), Verdict::kValid);
  EXPECT_EQ(RangeVerdict(Interval(1.5, 2.0), 0.0, 1.0), Verdict::kInvalid);
  EXPECT_EQ(RangeVerdict(Interval(0.5, 2.0), 0.0, 1.0), Verdict::kUndecided);
  EXPECT_EQ(RangeVerdict(Interval::empty(), 0.0, 1.0), Verdict::kUndecided);
}

}  // namespace
}  // namespace armguard::safety
