// The arm model (arm_model.h) evaluated on Interval over random boxes of
// states, with random arm parameters and payload intervals, checked against
// an independent MPFR evaluation of docs/method.md section 1's closed form at
// random points of each box. The oracle folds the payload into link 2 the
// way docs/method.md states it (c2' and I2' divided by m2'), not in the linear
// forms arm_model.h uses, so it also checks that algebra.
#include "armguard/multibody/arm_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "armguard/multibody/arm_presets.h"
#include "armguard/multibody/interval.h"
#include "armguard/tests/multibody/mpfr_oracle.h"

namespace armguard::multibody {
namespace {

using test::Real;
using Rng = std::mt19937_64;

double Uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

double LogUniform(Rng& rng, double lo, double hi) {
  return std::exp(Uniform(rng, std::log(lo), std::log(hi)));
}

// ---------------------------------------------------------------------------
// The oracle: docs/method.md section 1 in 192-bit arithmetic at one point.

struct OracleResult {
  Real mass[2][2];
  Real inverse[2][2];
  Real bias[2];     // C(q, q') q'
  Real gravity[2];  // G(q)
  Real tau[2];      // M a + C q' + G
  Real accel[2];    // M^-1 (tau_in - C q' - G)
  Real det;
  Real tip[2];  // p_WE
};

// `p` must have its slender-rod defaults resolved.
OracleResult Oracle(const ArmParameters& p, double payload, const Vec2<double>& q,
                    const Vec2<double>& v, const Vec2<double>& a, const Vec2<double>& tau_in) {
  const Real m1 = p.links[0].mass, l1 = p.links[0].length, c1 = p.links[0].com,
             i1 = p.links[0].inertia;
  const Real m2 = p.links[1].mass, l2 = p.links[1].length, c2 = p.links[1].com,
             i2 = p.links[1].inertia;
  const Real g = p.gravity, mp = payload;
  // The payload folded into link 2, as docs/method.md writes it.
  const Real m2f = m2 + mp;
  const Real c2f = (m2 * c2 + mp * l2) / m2f;
  const Real i2f = i2 + m2 * (c2 - c2f) * (c2 - c2f) + mp * (l2 - c2f) * (l2 - c2f);
  const Real q1 = q[0], q2 = q[1], v1 = v[0], v2 = v[1];
  const Real cos2 = cos(q2), sin2 = sin(q2), cos1 = cos(q1), cos12 = cos(q1 + q2);

  OracleResult r;
  r.mass[0][0] =
      i1 + m1 * c1 * c1 + i2f + m2f * (l1 * l1 + c2f * c2f + Real(2.0) * l1 * c2f * cos2);
  r.mass[0][1] = i2f + m2f * (c2f * c2f + l1 * c2f * cos2);
  r.mass[1][0] = r.mass[0][1];
  r.mass[1][1] = i2f + m2f * c2f * c2f;
  const Real h = m2f * l1 * c2f * sin2;
  r.bias[0] = -h * (Real(2.0) * v1 * v2 + v2 * v2);
  r.bias[1] = h * v1 * v1;
  r.gravity[0] = g * ((m1 * c1 + m2f * l1) * cos1 + m2f * c2f * cos12);
  r.gravity[1] = g * m2f * c2f * cos12;
  r.det = r.mass[0][0] * r.mass[1][1] - r.mass[0][1] * r.mass[1][0];
  r.inverse[0][0] = r.mass[1][1] / r.det;
  r.inverse[0][1] = -r.mass[0][1] / r.det;
  r.inverse[1][0] = -r.mass[1][0] / r.det;
  r.inverse[1][1] = r.mass[0][0] / r.det;
  for (int i = 0; i < 2; ++i) {
    r.tau[i] = r.mass[i][0] * Real(a[0]) + r.mass[i][1] * Real(a[1]) + r.bias[i] + r.gravity[i];
  }
  const Real f0 = Real(tau_in[0]) - r.bias[0] - r.gravity[0];
  const Real f1 = Real(tau_in[1]) - r.bias[1] - r.gravity[1];
  for (int i = 0; i < 2; ++i) r.accel[i] = r.inverse[i][0] * f0 + r.inverse[i][1] * f1;
  r.tip[0] = l1 * cos1 + l2 * cos12;
  r.tip[1] = l1 * sin(q1) + l2 * sin(q1 + q2);
  return r;
}

bool Inside(const Interval& x, const Real& value) {
  return !IsEmpty(x) && mpfr_cmp_d(value.get(), Lower(x)) >= 0 &&
         mpfr_cmp_d(value.get(), Upper(x)) <= 0;
}

// ---------------------------------------------------------------------------
// Random arms, boxes and points.

ArmParameters RandomArm(Rng& rng) {
  for (;;) {
    ArmParameters p;
    for (LinkParameters& link : p.links) {
      link.mass = LogUniform(rng, 0.05, 30.0);
      link.length = LogUniform(rng, 0.03, 2.0);
      link.com = (rng() % 3 == 0) ? -1.0 : Uniform(rng, 0.0, link.length);
      link.inertia =
          (rng() % 3 == 0) ? -1.0 : Uniform(rng, 0.0, link.mass * link.length * link.length / 4);
    }
    switch (rng() % 3) {
      case 0:
        p.gravity = 0.0;
        break;
      case 1:
        p.gravity = 9.81;
        break;
      default:
        p.gravity = Uniform(rng, 0.0, 20.0);
    }
    try {
      Validate(p);
      return WithSlenderRodDefaults(p);
    } catch (const std::invalid_argument&) {
      // A link with no inertia about its joint: draw again.
    }
  }
}

// An interval around a centre: a point, a tiny, a moderate or a wide box.
Interval RandomBoxSide(Rng& rng, double centre) {
  double half_width = 0.0;
  switch (rng() % 5) {
    case 0:
      half_width = 0.0;
      break;
    case 1:
      half_width = std::pow(10.0, Uniform(rng, -12.0, -6.0));
      break;
    case 2:
      half_width = std::pow(10.0, Uniform(rng, -6.0, -1.0));
      break;
    case 3:
      half_width = Uniform(rng, 0.0, 0.5);
      break;
    default:
      half_width = Uniform(rng, 0.0, 2.5);
  }
  return Interval(centre - half_width, centre + half_width);
}

Interval RandomPayload(Rng& rng) {
  switch (rng() % 4) {
    case 0:
      return Interval(0.0);
    case 1:
      return Interval(Uniform(rng, 0.0, 5.0));
    default: {
      const double lo = Uniform(rng, 0.0, 3.0);
      return Interval(lo, lo + Uniform(rng, 0.0, 3.0));
    }
  }
}

// A random point of x; the two bounds and the midpoint now and then.
double PointIn(Rng& rng, const Interval& x) {
  switch (rng() % 8) {
    case 0:
      return Lower(x);
    case 1:
      return Upper(x);
    case 2:
      return Mid(x);
    default:
      return std::clamp(Uniform(rng, Lower(x), Upper(x)), Lower(x), Upper(x));
  }
}

struct Box {
  Vec2<Interval> q, v, a, tau;
  Interval payload;
};

Box RandomBox(Rng& rng) {
  Box box;
  const double angle_range = (rng() % 4 == 0) ? 12.0 : std::numbers::pi;
  for (int i = 0; i < 2; ++i) {
    box.q[i] = RandomBoxSide(rng, Uniform(rng, -angle_range, angle_range));
    box.v[i] = RandomBoxSide(rng, Uniform(rng, -6.0, 6.0));
    box.a[i] = RandomBoxSide(rng, Uniform(rng, -50.0, 50.0));
    box.tau[i] = RandomBoxSide(rng, Uniform(rng, -100.0, 100.0));
  }
  box.payload = RandomPayload(rng);
  return box;
}

// Every quantity of the model over one box.
struct Enclosure {
  Mat2<Interval> mass, inverse;
  Vec2<Interval> bias, gravity, tau, accel;
  Interval det;
  // The same torques from the payload-split model.
  Mat2<Interval> split_mass;
  Vec2<Interval> split_bias, split_gravity, split_tau;
  Vec2<Interval> tip;
};

Enclosure Enclose(const ArmParameters& p, const Box& box) {
  const ArmModel<Interval> model = MakeArmModel<Interval>(p, box.payload);
  Enclosure e;
  e.mass = MassMatrix(model, box.q);
  e.inverse = InverseMassMatrix(model, box.q);
  e.bias = CoriolisTimesVelocity(model, box.q, box.v);
  e.gravity = Gravity(model, box.q);
  e.tau = InverseDynamics(model, box.q, box.v, box.a);
  e.accel = ForwardDynamics(model, box.q, box.v, box.tau);
  e.det = MassMatrixDeterminant(model, box.q);
  e.tip = EndEffectorPosition(model, box.q);
  const PayloadSplitModel<Interval> split = MakePayloadSplitModel<Interval>(p, box.payload);
  e.split_mass = MassMatrix(split, box.q);
  e.split_bias = CoriolisTimesVelocity(split, box.q, box.v);
  e.split_gravity = Gravity(split, box.q);
  e.split_tau = InverseDynamics(split, box.q, box.v, box.a);
  return e;
}

std::string Describe(const ArmParameters& p, const Box& box) {
  char buffer[1024];
  std::snprintf(buffer, sizeof(buffer),
                "arm m=(%a,%a) l=(%a,%a) c=(%a,%a) I=(%a,%a) g=%a payload=[%a,%a] "
                "q1=[%a,%a] q2=[%a,%a] v1=[%a,%a] v2=[%a,%a]",
                p.links[0].mass, p.links[1].mass, p.links[0].length, p.links[1].length,
                p.links[0].com, p.links[1].com, p.links[0].inertia, p.links[1].inertia, p.gravity,
                Lower(box.payload), Upper(box.payload), Lower(box.q[0]), Upper(box.q[0]),
                Lower(box.q[1]), Upper(box.q[1]), Lower(box.v[0]), Upper(box.v[0]), Lower(box.v[1]),
                Upper(box.v[1]));
  return buffer;
}

// Tally per quantity: "evaluations" counts oracle points checked.
struct Tally {
  long evaluations = 0;
  long failures = 0;
  std::string first;
  // `describe` runs only for the first failure.
  template <typename Describe>
  void Record(bool ok, const Describe& describe) {
    ++evaluations;
    if (ok) return;
    if (failures++ == 0) first = describe();
  }
};

// ---------------------------------------------------------------------------

TEST(ArmModelIntervalOracle, RandomBoxesContainMpfrPoints) {
  Rng rng(20240611);
  const long boxes = test::RandomCount(1000000) / 40;
  constexpr int kPointsPerBox = 40;
  Tally mass, inverse, bias, gravity, tau, accel, det_positive, split, tip;
  for (long b = 0; b < boxes; ++b) {
    const ArmParameters p = RandomArm(rng);
    const Box box = RandomBox(rng);
    const Enclosure e = Enclose(p, box);
    const auto where = [&] { return Describe(p, box); };
    det_positive.Record(Lower(e.det) > 0.0, where);
    for (int k = 0; k < kPointsPerBox; ++k) {
      const Vec2<double> q = {PointIn(rng, box.q[0]), PointIn(rng, box.q[1])};
      const Vec2<double> v = {PointIn(rng, box.v[0]), PointIn(rng, box.v[1])};
      const Vec2<double> a = {PointIn(rng, box.a[0]), PointIn(rng, box.a[1])};
      const Vec2<double> t = {PointIn(rng, box.tau[0]), PointIn(rng, box.tau[1])};
      const double payload = PointIn(rng, box.payload);
      const OracleResult r = Oracle(p, payload, q, v, a, t);
      bool m_ok = true, inv_ok = true, bias_ok = true, g_ok = true, tau_ok = true, accel_ok = true,
           split_ok = true, tip_ok = true;
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
          m_ok = m_ok && Inside(e.mass(i, j), r.mass[i][j]);
          inv_ok = inv_ok && Inside(e.inverse(i, j), r.inverse[i][j]);
          split_ok = split_ok && Inside(e.split_mass(i, j), r.mass[i][j]);
        }
        tip_ok = tip_ok && Inside(e.tip[i], r.tip[i]);
        split_ok = split_ok && Inside(e.split_bias[i], r.bias[i]) &&
                   Inside(e.split_gravity[i], r.gravity[i]) && Inside(e.split_tau[i], r.tau[i]);
        bias_ok = bias_ok && Inside(e.bias[i], r.bias[i]);
        g_ok = g_ok && Inside(e.gravity[i], r.gravity[i]);
        tau_ok = tau_ok && Inside(e.tau[i], r.tau[i]);
        accel_ok = accel_ok && Inside(e.accel[i], r.accel[i]);
      }
      mass.Record(m_ok, where);
      inverse.Record(inv_ok, where);
      bias.Record(bias_ok, where);
      gravity.Record(g_ok, where);
      tau.Record(tau_ok, where);
      accel.Record(accel_ok, where);
      split.Record(split_ok, where);
      tip.Record(tip_ok, where);
    }
  }
  const std::pair<const char*, const Tally*> all[] = {{"M(q)", &mass},
                                                      {"M^-1(q)", &inverse},
                                                      {"C(q,q')q'", &bias},
                                                      {"G(q)", &gravity},
                                                      {"tau", &tau},
                                                      {"q''", &accel},
                                                      {"det M > 0", &det_positive},
                                                      {"split M, C q', G, tau", &split},
                                                      {"p_WE", &tip}};
  for (const auto& [name, tally] : all) {
    std::printf("%-22s %ld evaluations, %ld failures\n", name, tally->evaluations, tally->failures);
    EXPECT_EQ(tally->failures, 0) << name << ": first failure " << tally->first;
  }
}

// Containment property: evaluating the model in double at any double point of
// the box gives a value inside the interval result (rounding is monotone, so
// each outward-rounded operation also encloses its round-to-nearest twin).
TEST(ArmModelIntervalOracle, DoublePointsInsideIntervalResults) {
  Rng rng(77);
  const long boxes = test::RandomCount(1000000) / 10;
  long evaluations = 0, failures = 0;
  std::string first;
  for (long b = 0; b < boxes; ++b) {
    const ArmParameters p = RandomArm(rng);
    const Box box = RandomBox(rng);
    const Enclosure e = Enclose(p, box);
    for (int k = 0; k < 10; ++k) {
      const Vec2<double> q = {PointIn(rng, box.q[0]), PointIn(rng, box.q[1])};
      const Vec2<double> v = {PointIn(rng, box.v[0]), PointIn(rng, box.v[1])};
      const Vec2<double> a = {PointIn(rng, box.a[0]), PointIn(rng, box.a[1])};
      const Vec2<double> t = {PointIn(rng, box.tau[0]), PointIn(rng, box.tau[1])};
      const ArmModel<double> model = MakeArmModel<double>(p, PointIn(rng, box.payload));
      const Mat2<double> mass = MassMatrix(model, q);
      const Mat2<double> inverse = InverseMassMatrix(model, q);
      const Vec2<double> bias = CoriolisTimesVelocity(model, q, v);
      const Vec2<double> gravity = Gravity(model, q);
      const Vec2<double> tau = InverseDynamics(model, q, v, a);
      const Vec2<double> accel = ForwardDynamics(model, q, v, t);
      bool ok = Contains(e.det, MassMatrixDeterminant(model, q));
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
          ok = ok && Contains(e.mass(i, j), mass(i, j)) && Contains(e.inverse(i, j), inverse(i, j));
        }
        ok = ok && Contains(e.bias[i], bias[i]) && Contains(e.gravity[i], gravity[i]) &&
             Contains(e.tau[i], tau[i]) && Contains(e.accel[i], accel[i]);
      }
      ++evaluations;
      if (!ok && failures++ == 0) first = Describe(p, box);
    }
  }
  std::printf("double points: %ld evaluations, %ld outside\n", evaluations, failures);
  EXPECT_EQ(failures, 0) << "first: " << first;
}

// Point boxes give near-point enclosures: each bound within a small multiple
// of the rounding error of the terms that make up the quantity.
TEST(ArmModelIntervalOracle, PointBoxesAreTight) {
  Rng rng(5);
  for (int n = 0; n < 20000; ++n) {
    const ArmParameters p = RandomArm(rng);
    Box box;
    for (int i = 0; i < 2; ++i) {
      box.q[i] = Interval(Uniform(rng, -4.0, 4.0));
      box.v[i] = Interval(Uniform(rng, -6.0, 6.0));
      box.a[i] = Interval(Uniform(rng, -50.0, 50.0));
      box.tau[i] = Interval(Uniform(rng, -100.0, 100.0));
    }
    box.payload = Interval(Uniform(rng, 0.0, 3.0));
    const Enclosure e = Enclose(p, box);
    const ArmModel<double> model = MakeArmModel<double>(p, Lower(box.payload));
    // Magnitudes of the terms each quantity sums.
    const double v1 = Lower(box.v[0]), v2 = Lower(box.v[1]);
    const double mass_scale = model.alpha + 2 * model.beta;
    const double bias_scale = model.beta * (v1 * v1 + 2 * std::abs(v1 * v2) + v2 * v2);
    const double gravity_scale = model.gravity1 + model.gravity2;
    constexpr double kRelative = 64 * std::numeric_limits<double>::epsilon();
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        EXPECT_LE(Width(e.mass(i, j)), kRelative * mass_scale) << Describe(p, box);
      }
      EXPECT_LE(Width(e.bias[i]), kRelative * bias_scale + 1e-300) << Describe(p, box);
      EXPECT_LE(Width(e.gravity[i]), kRelative * gravity_scale + 1e-300) << Describe(p, box);
    }
    EXPECT_LE(Width(e.det), kRelative * (model.det0 + model.beta * model.beta));
  }
}

// A payload known only to lie in [a, b]: the enclosure over the interval
// contains the model of every payload in it, and det M stays positive even
// over the whole joint range (docs/method.md section 1: the linear forms keep the
// dependency that a naive fold through c2' = (m2 c2 + m_p l2) / m2' loses).
TEST(ArmModelIntervalOracle, PayloadIntervalEnclosesEveryPayload) {
  Rng rng(99);
  struct Case {
    ArmParameters arm;
    double lo, hi;
  };
  std::vector<Case> cases = {{PaperArmParameters(), 0.8, 1.3},
                             {PaperArmParameters(), 0.0, 5.0},
                             {VerticalArmParameters(), 0.0, 3.0},
                             {VerticalArmParameters(), 0.22, 1.06}};
  for (int n = 0; n < 100; ++n) {
    const double lo = Uniform(rng, 0.0, 5.0);
    cases.push_back({RandomArm(rng), lo, lo + Uniform(rng, 0.0, 10.0)});
  }
  long evaluations = 0, failures = 0;
  std::string first;
  for (const Case& c : cases) {
    const ArmParameters p = WithSlenderRodDefaults(c.arm);
    const Interval payload(c.lo, c.hi);
    // The whole range of q2 (and of q1) at once: det M must stay positive.
    const Vec2<Interval> full_range = {Interval(-std::numbers::pi, std::numbers::pi),
                                       Interval(-std::numbers::pi, std::numbers::pi)};
    const ArmModel<Interval> model = MakeArmModel<Interval>(p, payload);
    EXPECT_GT(Lower(MassMatrixDeterminant(model, full_range)), 0.0)
        << "payload [" << c.lo << ", " << c.hi << "]";
    EXPECT_GT(Lower(model.det0), 0.0);
    for (int b = 0; b < 50; ++b) {
      Box box = RandomBox(rng);
      box.payload = payload;
      const Enclosure e = Enclose(p, box);
      EXPECT_GT(Lower(e.det), 0.0);
      constexpr int kPayloads = 21;  // a grid including both ends
      for (int k = 0; k < kPayloads; ++k) {
        const double mp = k == kPayloads - 1 ? c.hi : c.lo + (c.hi - c.lo) * k / (kPayloads - 1);
        const Vec2<double> q = {PointIn(rng, box.q[0]), PointIn(rng, box.q[1])};
        const Vec2<double> v = {PointIn(rng, box.v[0]), PointIn(rng, box.v[1])};
        const Vec2<double> a = {PointIn(rng, box.a[0]), PointIn(rng, box.a[1])};
        const Vec2<double> t = {PointIn(rng, box.tau[0]), PointIn(rng, box.tau[1])};
        const OracleResult r = Oracle(p, std::min(mp, c.hi), q, v, a, t);
        bool ok = Inside(e.det, r.det);
        for (int i = 0; i < 2; ++i) {
          for (int j = 0; j < 2; ++j) {
            ok = ok && Inside(e.mass(i, j), r.mass[i][j]) &&
                 Inside(e.inverse(i, j), r.inverse[i][j]);
          }
          ok = ok && Inside(e.bias[i], r.bias[i]) && Inside(e.gravity[i], r.gravity[i]) &&
               Inside(e.tau[i], r.tau[i]) && Inside(e.accel[i], r.accel[i]);
        }
        ++evaluations;
        if (!ok && failures++ == 0) first = Describe(p, box);
      }
    }
  }
  std::printf("payload grid: %ld evaluations, %ld failures\n", evaluations, failures);
  EXPECT_EQ(failures, 0) << "first: " << first;
}

// At a point state the torque is affine in the payload, so the split model's
// enclosure over [a, b] is the exact spread |tau(b) - tau(a)| (from the MPFR
// oracle) plus rounding, while the constants-as-intervals model is far wider.
TEST(ArmModelIntervalOracle, SplitModelIsTightOverPayloadAtPointStates) {
  Rng rng(123);
  double worst_unsplit_ratio = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const ArmParameters p = RandomArm(rng);
    const double lo = Uniform(rng, 0.0, 3.0), hi = lo + Uniform(rng, 0.01, 3.0);
    Vec2<double> q, v, a;
    for (int i = 0; i < 2; ++i) {
      q[i] = Uniform(rng, -4.0, 4.0);
      v[i] = Uniform(rng, -6.0, 6.0);
      a[i] = Uniform(rng, -50.0, 50.0);
    }
    const Vec2<Interval> qi = {Interval(q[0]), Interval(q[1])};
    const Vec2<Interval> vi = {Interval(v[0]), Interval(v[1])};
    const Vec2<Interval> ai = {Interval(a[0]), Interval(a[1])};
    const Vec2<Interval> split =
        InverseDynamics(MakePayloadSplitModel<Interval>(p, Interval(lo, hi)), qi, vi, ai);
    const Vec2<Interval> unsplit =
        InverseDynamics(MakeArmModel<Interval>(p, Interval(lo, hi)), qi, vi, ai);
    const OracleResult at_lo = Oracle(p, lo, q, v, a, a);
    const OracleResult at_hi = Oracle(p, hi, q, v, a, a);
    // Scale of the terms summed, for the rounding allowance.
    const ArmModel<double> heavy = MakeArmModel<double>(p, hi);
    const double scale =
        (heavy.alpha + 3 * heavy.beta + heavy.delta) *
            (std::abs(a[0]) + std::abs(a[1]) + Square(std::abs(v[0]) + std::abs(v[1]))) +
        heavy.gravity1 + heavy.gravity2;
    for (int j = 0; j < 2; ++j) {
      ASSERT_TRUE(Inside(split[j], at_lo.tau[j]) && Inside(split[j], at_hi.tau[j]));
      const double spread = std::abs((at_hi.tau[j] - at_lo.tau[j]).ToDouble());
      EXPECT_LE(Width(split[j]), spread * (1 + 1e-12) + 64 * 2.2e-16 * scale)
          << "joint " << j << " spread " << spread;
      if (spread > 1e-3 * scale) {
        worst_unsplit_ratio = std::max(worst_unsplit_ratio, Width(unsplit[j]) / spread);
      }
    }
  }
  std::printf("worst constants-as-intervals width / true spread: %.1f\n", worst_unsplit_ratio);
}

}  // namespace
}  // namespace armguard::multibody
