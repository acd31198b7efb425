// Interval arithmetic against an MPFR oracle (docs/platform.md item 3): every
// operation's result must contain the exact real range of the operation over
// its input intervals.
#include "armguard/multibody/interval.h"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include "armguard/tests/multibody/mpfr_oracle.h"

namespace armguard::multibody {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDenormMin = std::numeric_limits<double>::denorm_min();
constexpr double kMax = std::numeric_limits<double>::max();

TEST(NextUpDown, MatchesNextafter) {
  for (double x : {0.0, -0.0, kDenormMin, -kDenormMin, 1.0, -1.0, 0.1, kMax, -kMax, kInf, -kInf,
                   2.2250738585072014e-308, -2.2250738585072014e-308, 1e300, 4.9e-320}) {
    EXPECT_EQ(NextUp(x), std::nextafter(x, kInf)) << x;
    EXPECT_EQ(NextDown(x), std::nextafter(x, -kInf)) << x;
  }
  EXPECT_TRUE(std::isnan(NextUp(std::nan(""))));
  EXPECT_TRUE(std::isnan(NextDown(std::nan(""))));
}

TEST(IntervalBasics, EnclosesInexactResults) {
  const Interval third = Interval(1.0) / Interval(3.0);
  EXPECT_LT(Lower(third), 1.0 / 3.0);
  EXPECT_GT(Upper(third), 1.0 / 3.0);
  const Interval root = sqrt(Interval(2.0));
  EXPECT_LT(Lower(root) * Lower(root), 2.0);
  EXPECT_GT(Upper(root) * Upper(root), 2.0);
}

TEST(IntervalBasics, SquareIsTight) {
  const Interval s = Square(Interval(-1.0, 2.0));
  EXPECT_EQ(Lower(s), 0.0);
  EXPECT_GE(Upper(s), 4.0);
  const Interval product = Interval(-1.0, 2.0) * Interval(-1.0, 2.0);
  EXPECT_LT(Lower(product), 0.0);
}

TEST(IntervalBasics, EmptyPropagatesWithoutThrowing) {
  const Interval empty = sqrt(Interval(-2.0, -1.0));
  EXPECT_TRUE(IsEmpty(empty));
  EXPECT_TRUE(IsEmpty(empty + Interval(1.0)));
  EXPECT_TRUE(IsEmpty(sin(empty)));
  EXPECT_TRUE(IsEmpty(Interval(2.0, 1.0)));
  EXPECT_TRUE(IsEmpty(Interval(std::nan(""), 1.0)));
  EXPECT_FALSE(Upper(empty) <= 1.0);
  EXPECT_FALSE(Lower(empty) >= -1.0);
  const Interval whole = Interval(1.0) / Interval(-1.0, 2.0);
  EXPECT_EQ(Lower(whole), -kInf);
  EXPECT_EQ(Upper(whole), kInf);
}

TEST(IntervalBasics, OverflowAndUnderflowStayEnclosed) {
  const Interval big = Interval(kMax) * Interval(2.0);
  EXPECT_EQ(Upper(big), kInf);
  EXPECT_EQ(Lower(big), kMax);
  const Interval tiny = Interval(kDenormMin) * Interval(0.25);
  EXPECT_LE(Lower(tiny), 0.0);
  EXPECT_GT(Upper(tiny), 0.0);
}

// The exact product x * y of doubles is p + e with p = fl(x * y) and
// e = fma(x, y, -p) exactly (no underflow here): whether a bound b lies
// below (or above) the exact product, decided without rounding.
bool AtMost(double b, double x, double y) {
  const double p = x * y;
  const double e = std::fma(x, y, -p);
  return b < p || (b == p && e >= 0.0);
}
bool AtLeast(double b, double x, double y) {
  const double p = x * y;
  const double e = std::fma(x, y, -p);
  return b > p || (b == p && e <= 0.0);
}

// Centre uniform in [-centre_range, centre_range], a point one time in
// five, else a width uniform in [0, width_max].
Interval RandomBox(std::mt19937_64& rng, double centre_range, double width_max) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double centre = centre_range * (2.0 * unit(rng) - 1.0);
  const double width = unit(rng) < 0.2 ? 0.0 : width_max * unit(rng);
  return Interval(centre - width / 2, centre + width / 2);
}

// operator* (interval.h's, without Boost's case analysis) gives Boost's
// bounds under the same rounding policy, bit for bit, on operands of every
// sign, points and zero bounds, and encloses the exact corner products and
// interior ones; an empty operand and 0 times an infinite bound take
// Boost's path. (The MPFR campaign below checks it on every scale.)
TEST(IntervalProduct, EqualsBoostsCaseAnalysisAndEnclosesTheExactProducts) {
  using Policies = Interval::traits_type;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long count = test::RandomCount(200000);
  for (long k = 0; k < count; ++k) {
    Interval x = RandomBox(rng, 10.0, unit(rng) < 0.5 ? 1.0 : 30.0);
    Interval y = RandomBox(rng, 10.0, unit(rng) < 0.5 ? 1.0 : 30.0);
    if (k % 7 == 0) x = Interval(0.0, x.upper() > 0.0 ? x.upper() : 1.0);
    if (k % 11 == 0) y = Interval(y.lower() < 0.0 ? y.lower() : -1.0, 0.0);
    if (k % 13 == 0) x = Interval(0.0, 0.0);  // a joint at rest
    const Interval m = x * y;
    const Interval boost = boost::numeric::operator*<double, Policies>(x, y);
    ASSERT_EQ(m.lower(), boost.lower()) << k;
    ASSERT_EQ(m.upper(), boost.upper()) << k;
    for (double a : {x.lower(), x.upper()}) {
      for (double b : {y.lower(), y.upper()}) {
        ASSERT_TRUE(AtMost(m.lower(), a, b)) << k;
        ASSERT_TRUE(AtLeast(m.upper(), a, b)) << k;
      }
    }
    const double a = x.lower() + unit(rng) * (x.upper() - x.lower());
    const double b = y.lower() + unit(rng) * (y.upper() - y.lower());
    ASSERT_TRUE(AtMost(m.lower(), a, b)) << k;
    ASSERT_TRUE(AtLeast(m.upper(), a, b)) << k;
  }
  EXPECT_TRUE(IsEmpty(Interval::empty() * Interval(1.0, 2.0)));
  const Interval half_line(0.0, kInf);
  const Interval fallback = half_line * Interval(0.0, 1.0);
  const Interval expected =
      boost::numeric::operator*<double, Policies>(half_line, Interval(0.0, 1.0));
  EXPECT_EQ(fallback.lower(), expected.lower());
  EXPECT_EQ(fallback.upper(), expected.upper());
}

// Exact results are not stepped outward (interval.h): zeros stay exact
// zeros, so that no subnormal bounds arise from them, and a sum that
// small is exact; inexact results still are stepped.
TEST(IntervalBasics, ExactZerosAndTinySumsStayExact) {
  const auto exact = [](const Interval& x, double lower, double upper) {
    return Lower(x) == lower && Upper(x) == upper;
  };
  const Interval zero(0.0);
  EXPECT_TRUE(exact(zero + zero, 0.0, 0.0));
  EXPECT_TRUE(exact(Interval(1.0) - Interval(1.0), 0.0, 0.0));
  EXPECT_TRUE(exact(Interval(0.0, 2.0) * Interval(1.0, 3.0), 0.0, NextUp(6.0)));
  EXPECT_TRUE(exact(0.5 * Interval(0.0, 2.0), 0.0, NextUp(1.0)));
  EXPECT_TRUE(exact(Interval(0.0, 1.0) / Interval(2.0), 0.0, NextUp(0.5)));
  // 2^-1022 minus the double below it is 2^-1074: subnormal, so exact.
  EXPECT_TRUE(exact(Interval(0x1p-1022) - Interval(NextDown(0x1p-1022)), kDenormMin, kDenormMin));
  // A product of nonzero factors that underflows is not exact.
  const Interval tiny = Interval(0x1p-600) * Interval(0x1p-600);
  EXPECT_LT(Lower(tiny), 0.0);
  EXPECT_GT(Upper(tiny), 0.0);
  EXPECT_TRUE(exact(Interval(1.0) + Interval(0x1p-60), NextDown(1.0), NextUp(1.0)));
}

TEST(IntervalBasics, SinCosOverExtrema) {
  const Interval s = sin(Interval(1.0, 2.0));  // contains pi/2
  EXPECT_EQ(Upper(s), 1.0);
  EXPECT_LE(Lower(s), std::sin(1.0));
  const Interval c = cos(Interval(3.0, 3.5));  // contains pi
  EXPECT_EQ(Lower(c), -1.0);
  const Interval w = sin(Interval(0.0, 7.0));
  EXPECT_EQ(Lower(w), -1.0);
  EXPECT_EQ(Upper(w), 1.0);
  const Interval m = sin(Interval(-0.5, 0.5));  // monotone, no extremum
  EXPECT_LT(Upper(m), 0.48);
  EXPECT_GT(Lower(m), -0.48);
  const Interval infinite = cos(Interval(0.0, kInf));
  EXPECT_EQ(Lower(infinite), -1.0);
  EXPECT_EQ(Upper(infinite), 1.0);
}

TEST(IntervalBasics, Helpers) {
  const Interval x(1.0, 3.0);
  EXPECT_TRUE(Contains(x, 2.0));
  EXPECT_FALSE(Contains(x, 3.5));
  EXPECT_TRUE(Contains(x, Interval(1.5, 2.0)));
  EXPECT_FALSE(Contains(x, Interval(0.5, 2.0)));
  EXPECT_EQ(Mid(x), 2.0);
  EXPECT_GE(Width(x), 2.0);
  EXPECT_TRUE(SameBounds(Hull(3.0, 1.0), x));
  EXPECT_TRUE(SameBounds(Hull(Interval(1.0), Interval(3.0)), x));
  Interval low, high;
  Bisect(x, &low, &high);
  EXPECT_TRUE(SameBounds(low, Interval(1.0, 2.0)));
  EXPECT_TRUE(SameBounds(high, Interval(2.0, 3.0)));
  EXPECT_EQ(Magnitude(Interval(-4.0, 3.0)), 4.0);
  // Split points of unbounded intervals stay finite and inside.
  EXPECT_EQ(Mid(Interval(-kInf, kInf)), 0.0);
  EXPECT_EQ(Mid(Interval(-kInf, 5.0)), -kMax);
  EXPECT_EQ(Mid(Interval(5.0, kInf)), kMax);
  EXPECT_TRUE(
      Contains(Interval(kDenormMin, 3 * kDenormMin), Mid(Interval(kDenormMin, 3 * kDenormMin))));
}

// ---------------------------------------------------------------------------
// Random campaign against MPFR. For each operation the oracle computes the
// exact range of the real function over the input box: the minimum rounded
// down, the maximum rounded up, at 256 bits (sin/cos endpoint values at 128,
// critical-point tests at 320). An enclosure failure is a result bound on the
// wrong side of those. Every result bound is at least half an ulp away from
// the exact value, far more than the oracle's own error, so the test cannot
// report a false failure from oracle rounding. A tightness check bounds the
// overestimation: each bound within a few doubles of the exact one.

using test::AtOrAbove;
using test::AtOrBelow;
using test::Mpfr;

constexpr mpfr_prec_t kPrecision = 256;
constexpr mpfr_prec_t kTrigPrecision = 128;
constexpr mpfr_prec_t kReductionPrecision = 320;

using Rng = std::mt19937_64;

double Uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

int UniformInt(Rng& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

double RandomSign(Rng& rng) { return (rng() & 1) ? 1.0 : -1.0; }

// |x| = (1 + f) 2^e with e uniform in [min_exponent, max_exponent]: every
// scale equally often, subnormals included when min_exponent < -1022.
double LogUniform(Rng& rng, int min_exponent, int max_exponent) {
  return std::ldexp(1.0 + Uniform(rng, 0.0, 1.0), UniformInt(rng, min_exponent, max_exponent));
}

// Steps x by n doubles (n may be negative).
double StepDoubles(double x, int n) {
  for (; n > 0; --n) x = NextUp(x);
  for (; n < 0; ++n) x = NextDown(x);
  return x;
}

// Arguments for the arithmetic operations: ordinary values, every scale
// from subnormal to near overflow, and special values.
double ArithmeticArgument(Rng& rng) {
  static constexpr std::array<double, 10> kSpecial = {
      0.0, -0.0, kDenormMin, -kDenormMin, kMax, -kMax, 1.0, -1.0, 3.0, 2.2250738585072014e-308};
  switch (UniformInt(rng, 0, 9)) {
    case 0:
    case 1:
    case 2:
      return Uniform(rng, -10.0, 10.0);
    case 3:
    case 4:
      return RandomSign(rng) * LogUniform(rng, -1074, 1023);
    case 5:
    case 6:
      return RandomSign(rng) * LogUniform(rng, -40, 40);
    case 7:
      return RandomSign(rng) * std::ldexp(UniformInt(rng, 1, 1 << 20), UniformInt(rng, -30, 10));
    case 8:
      return StepDoubles(Uniform(rng, -2.0, 2.0) > 0 ? 1.0 : -1.0, UniformInt(rng, -5, 5));
    default:
      return kSpecial[UniformInt(rng, 0, kSpecial.size() - 1)];
  }
}

// Arguments for sin and cos: ordinary, the doubles nearest to k pi/2 (where
// the result is tiny and glibc's reduction matters most), huge, tiny.
double TrigArgument(Rng& rng) {
  switch (UniformInt(rng, 0, 9)) {
    case 0:
    case 1:
    case 2:
      return Uniform(rng, -10.0, 10.0);
    case 3:
      return Uniform(rng, -1e6, 1e6);
    case 4: {
      const double k = UniformInt(rng, -2000000, 2000000);
      return StepDoubles(k * (M_PI / 2.0), UniformInt(rng, -3, 3));
    }
    case 5: {
      const double k = UniformInt(rng, -20, 20);
      return StepDoubles(k * (M_PI / 2.0), UniformInt(rng, -3, 3));
    }
    case 6:
      return RandomSign(rng) * LogUniform(rng, 20, 73);  // up to 1.9e22
    case 7:
      return RandomSign(rng) * LogUniform(rng, -1074, -20);
    case 8:
      return RandomSign(rng) * LogUniform(rng, -20, 20);
    default:
      return RandomSign(rng) * Uniform(rng, 1e6, 1e22);
  }
}

// An interval starting at x: a point, a few ulps, a relative width, or an
// absolute one; `wide` adds the widths that span extrema of sin and cos.
Interval IntervalAt(Rng& rng, double x, bool wide) {
  double width = 0.0;
  switch (UniformInt(rng, 0, wide ? 7 : 5)) {
    case 0:
    case 1:
      width = 0.0;
      break;
    case 2: {
      const double hi = StepDoubles(x, UniformInt(rng, 1, 1000));
      return std::isfinite(hi) ? Interval(x, hi) : Interval(x);
    }
    case 3:
      width = std::abs(x) * std::pow(10.0, Uniform(rng, -15.0, -1.0));
      break;
    case 4:
      width = std::pow(10.0, Uniform(rng, -15.0, 0.0));
      break;
    case 5:
      width = Uniform(rng, 0.0, 1.0);
      break;
    case 6:
      width = Uniform(rng, 0.0, 8.0);
      break;
    default:
      width = (rng() & 1) ? Uniform(rng, 2.8, 3.4) : Uniform(rng, 6.0, 6.5);
  }
  double hi = x + width;
  if (!std::isfinite(hi)) hi = kMax;
  return Interval(std::min(x, hi), std::max(x, hi));
}

std::string Show(const Interval& x) {
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), "[%a, %a]", Lower(x), Upper(x));
  return buffer;
}

// The exact range [min, max] of an operation over its inputs: min rounded
// down, max rounded up.
struct ExactRange {
  Mpfr min{kPrecision};
  Mpfr max{kPrecision};
};

// Tally of one operation's campaign.
struct Tally {
  long cases = 0;
  long enclosure_failures = 0;
  long tightness_failures = 0;
  std::string first_failure;
};

// Whether result contains the exact range.
bool Encloses(const Interval& result, const ExactRange& exact) {
  return !IsEmpty(result) && AtOrBelow(Lower(result), exact.min) &&
         AtOrAbove(Upper(result), exact.max);
}

// Counts one case of the tally and keeps the first failure's description.
void Record(const char* op, const std::string& inputs, const Interval& result,
            const ExactRange& exact, bool encloses, bool tight, Tally* tally) {
  ++tally->cases;
  if (encloses && tight) return;
  (encloses ? tally->tightness_failures : tally->enclosure_failures) += 1;
  if (tally->first_failure.empty()) {
    tally->first_failure = std::string(op) + inputs + " = " + Show(result) +
                           (encloses ? " is not tight" : " does not enclose") +
                           " the exact range [" + exact.min.ToString() + ", " +
                           exact.max.ToString() + "]";
  }
}

// Checks result against the exact range; `slack` is how many doubles beyond
// the nearest double to the exact bound a result bound may lie.
void Check(const char* op, const std::string& inputs, const Interval& result,
           const ExactRange& exact, int slack, Tally* tally) {
  const bool encloses = Encloses(result, exact);
  bool tight = true;
  if (encloses) {
    const double min_nearest = mpfr_get_d(exact.min, MPFR_RNDN);
    const double max_nearest = mpfr_get_d(exact.max, MPFR_RNDN);
    tight = Lower(result) >= StepDoubles(min_nearest, -slack) &&
            Upper(result) <= StepDoubles(max_nearest, slack);
  }
  Record(op, inputs, result, exact, encloses, tight, tally);
}

void Report(const char* op, const Tally& tally) {
  std::printf("%-10s %ld cases: %ld enclosure failures, %ld tightness failures\n", op, tally.cases,
              tally.enclosure_failures, tally.tightness_failures);
  EXPECT_EQ(tally.enclosure_failures, 0) << op << ": " << tally.first_failure;
  EXPECT_EQ(tally.tightness_failures, 0) << op << ": " << tally.first_failure;
}

// Sets `range` to the hull of the candidate values produced by `eval`
// (called once per candidate index) with each bound rounded outward.
template <typename Eval>
void HullOfCandidates(int count, Eval eval, ExactRange* range) {
  Mpfr down(kPrecision), up(kPrecision);
  for (int k = 0; k < count; ++k) {
    eval(k, down, MPFR_RNDD);
    eval(k, up, MPFR_RNDU);
    if (k == 0 || mpfr_less_p(down, range->min)) mpfr_set(range->min, down, MPFR_RNDD);
    if (k == 0 || mpfr_greater_p(up, range->max)) mpfr_set(range->max, up, MPFR_RNDU);
  }
}

// Half of the cases are points (degenerate intervals), half short or wide
// intervals, as IntervalAt chooses.
Interval RandomArithmeticInterval(Rng& rng, long index) {
  const double x = ArithmeticArgument(rng);
  return index % 2 == 0 ? Interval(x) : IntervalAt(rng, x, false);
}

using BinaryOp = std::function<Interval(const Interval&, const Interval&)>;
using MpfrBinary = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t);

// +, -, *, /: the exact range is the hull of the four endpoint results.
// Division skips denominators that contain 0 (tested separately above).
void RunBinary(const char* op, const BinaryOp& interval_op, MpfrBinary mpfr_op,
               bool nonzero_denominator, std::uint64_t seed) {
  Rng rng(seed);
  Tally tally;
  const long count = test::RandomCount(1000000);
  std::array<Mpfr, 2> xs{Mpfr(kPrecision), Mpfr(kPrecision)};
  std::array<Mpfr, 2> ys{Mpfr(kPrecision), Mpfr(kPrecision)};
  ExactRange exact;
  for (long i = 0; i < count; ++i) {
    const Interval x = RandomArithmeticInterval(rng, i);
    Interval y = RandomArithmeticInterval(rng, i);
    while (nonzero_denominator && Lower(y) <= 0.0 && Upper(y) >= 0.0) {
      y = RandomArithmeticInterval(rng, i);
    }
    const Interval result = interval_op(x, y);
    mpfr_set_d(xs[0], Lower(x), MPFR_RNDN);
    mpfr_set_d(xs[1], Upper(x), MPFR_RNDN);
    mpfr_set_d(ys[0], Lower(y), MPFR_RNDN);
    mpfr_set_d(ys[1], Upper(y), MPFR_RNDN);
    HullOfCandidates(
        4, [&](int k, Mpfr& out, mpfr_rnd_t rnd) { mpfr_op(out, xs[k / 2], ys[k % 2], rnd); },
        &exact);
    Check(op, Show(x) + ", " + Show(y), result, exact, 1, &tally);
  }
  Report(op, tally);
}

TEST(IntervalOracle, Add) {
  RunBinary(
      "add", [](const Interval& x, const Interval& y) { return x + y; }, mpfr_add, false, 1);
}

TEST(IntervalOracle, Subtract) {
  RunBinary(
      "sub", [](const Interval& x, const Interval& y) { return x - y; }, mpfr_sub, false, 2);
}

TEST(IntervalOracle, Multiply) {
  RunBinary(
      "mul", [](const Interval& x, const Interval& y) { return x * y; }, mpfr_mul, false, 3);
}

TEST(IntervalOracle, Divide) {
  RunBinary(
      "div", [](const Interval& x, const Interval& y) { return x / y; }, mpfr_div, true, 4);
}

TEST(IntervalOracle, Square) {
  Rng rng(5);
  Tally tally;
  const long count = test::RandomCount(1000000);
  Mpfr lo(kPrecision), hi(kPrecision);
  ExactRange exact;
  for (long i = 0; i < count; ++i) {
    const Interval x = RandomArithmeticInterval(rng, i);
    const Interval result = Square(x);
    mpfr_set_d(lo, Lower(x), MPFR_RNDN);
    mpfr_set_d(hi, Upper(x), MPFR_RNDN);
    HullOfCandidates(
        2, [&](int k, Mpfr& out, mpfr_rnd_t rnd) { mpfr_sqr(out, k == 0 ? lo : hi, rnd); }, &exact);
    if (Lower(x) <= 0.0 && Upper(x) >= 0.0) mpfr_set_zero(exact.min, 1);
    Check("sqr", Show(x), result, exact, 1, &tally);
  }
  Report("sqr", tally);
}

TEST(IntervalOracle, Sqrt) {
  Rng rng(6);
  Tally tally;
  const long count = test::RandomCount(1000000);
  Mpfr lo(kPrecision), hi(kPrecision);
  ExactRange exact;
  for (long i = 0; i < count; ++i) {
    const double start = std::abs(ArithmeticArgument(rng));
    const Interval x = i % 2 == 0 ? Interval(start) : IntervalAt(rng, start, false);
    const Interval result = sqrt(x);
    mpfr_set_d(lo, Lower(x), MPFR_RNDN);
    mpfr_set_d(hi, Upper(x), MPFR_RNDN);
    mpfr_sqrt(exact.min, lo, MPFR_RNDD);
    mpfr_sqrt(exact.max, hi, MPFR_RNDU);
    Check("sqrt", Show(x), result, exact, 1, &tally);
  }
  Report("sqrt", tally);
}

// Finds whether [a, b] contains a point q pi/2 + 2 k pi for an integer k
// (q = 0..3), exactly for arguments below 2^74 at this precision.
class CriticalPoints {
 public:
  CriticalPoints() {
    mpfr_const_pi(two_pi_, MPFR_RNDN);
    mpfr_mul_ui(two_pi_, two_pi_, 2, MPFR_RNDN);
  }
  bool Contains(const Mpfr& a, const Mpfr& b, int quarter) {
    // t = x / (2 pi) - q / 4; the interval holds one iff ceil(t_a) <= floor(t_b).
    mpfr_div(ta_, a, two_pi_, MPFR_RNDN);
    mpfr_div(tb_, b, two_pi_, MPFR_RNDN);
    mpfr_sub_d(ta_, ta_, quarter / 4.0, MPFR_RNDN);
    mpfr_sub_d(tb_, tb_, quarter / 4.0, MPFR_RNDN);
    mpfr_ceil(ta_, ta_);
    mpfr_floor(tb_, tb_);
    return mpfr_lessequal_p(ta_, tb_);
  }

 private:
  Mpfr two_pi_{kReductionPrecision};
  Mpfr ta_{kReductionPrecision};
  Mpfr tb_{kReductionPrecision};
};

// The exact range of sin or cos over [a, b] (a <= b, MPFR numbers of any
// precision): endpoint values plus +-1 where the interval holds a maximum or
// minimum (found exactly at 320 bits for arguments below 2^74).
class TrigOracle {
 public:
  // max_quarters: 1 for sin (maxima at pi/2 + 2 k pi, minima at 3 pi/2), 0
  // for cos (maxima at 2 k pi, minima at pi).
  void Range(int (*mpfr_op)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t), int max_quarters, const Mpfr& a,
             const Mpfr& b, ExactRange* exact) {
    // One correctly rounded (nearest) evaluation per endpoint: its 128-bit
    // neighbours bracket the exact value (the exact value is below the
    // upper neighbour, so the test stays strict).
    for (int k = 0; k < 2; ++k) {
      mpfr_op(value_, k == 0 ? a : b, MPFR_RNDN);
      mpfr_set(below_, value_, MPFR_RNDN);
      mpfr_nextbelow(below_);
      mpfr_set(above_, value_, MPFR_RNDN);
      mpfr_nextabove(above_);
      // |sin|, |cos| <= 1 exactly, also where the neighbour steps past it.
      if (mpfr_cmp_si(below_, -1) < 0) mpfr_set_si(below_, -1, MPFR_RNDN);
      if (mpfr_cmp_si(above_, 1) > 0) mpfr_set_si(above_, 1, MPFR_RNDN);
      if (k == 0 || mpfr_less_p(below_, exact->min)) mpfr_set(exact->min, below_, MPFR_RNDD);
      if (k == 0 || mpfr_greater_p(above_, exact->max)) mpfr_set(exact->max, above_, MPFR_RNDU);
    }
    if (critical_.Contains(a, b, max_quarters)) mpfr_set_si(exact->max, 1, MPFR_RNDU);
    if (critical_.Contains(a, b, max_quarters + 2)) mpfr_set_si(exact->min, -1, MPFR_RNDD);
  }

 private:
  Mpfr value_{kTrigPrecision};
  Mpfr below_{kTrigPrecision};
  Mpfr above_{kTrigPrecision};
  CriticalPoints critical_;
};

// sin or cos over random intervals. The same cases also check the matching
// output of SinCos().
void RunTrig(const char* op, Interval (*interval_op)(const Interval&),
             int (*mpfr_op)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t), int max_quarters,
             std::uint64_t seed) {
  Rng rng(seed);
  Tally tally, sincos_tally;
  const bool is_sin = interval_op == static_cast<Interval (*)(const Interval&)>(&sin);
  const long count = test::RandomCount(1000000);
  Mpfr a(kReductionPrecision), b(kReductionPrecision);
  ExactRange exact;
  TrigOracle oracle;
  for (long i = 0; i < count; ++i) {
    const double start = TrigArgument(rng);
    const Interval x = i % 2 == 0 ? Interval(start) : IntervalAt(rng, start, true);
    const Interval result = interval_op(x);
    mpfr_set_d(a, Lower(x), MPFR_RNDN);
    mpfr_set_d(b, Upper(x), MPFR_RNDN);
    oracle.Range(mpfr_op, max_quarters, a, b, &exact);
    Check(op, Show(x), result, exact, 3, &tally);
    Interval sin_x, cos_x;
    SinCos(x, &sin_x, &cos_x);
    Check("SinCos", Show(x), is_sin ? sin_x : cos_x, exact, 3, &sincos_tally);
  }
  Report(op, tally);
  Report(is_sin ? "SinCos.sin" : "SinCos.cos", sincos_tally);
}

TEST(IntervalOracle, Sin) {
  // Maxima of sin at pi/2 + 2 k pi (one quarter of 2 pi), minima at 3 pi/2.
  RunTrig("sin", &sin, mpfr_sin, 1, 7);
}

TEST(IntervalOracle, Cos) {
  // Maxima of cos at 2 k pi, minima at pi.
  RunTrig("cos", &cos, mpfr_cos, 0, 8);
}

// Checks that result encloses the exact range and that each bound lies
// within `absolute` of it (the sum's ranges carry an absolute error bound,
// interval.cc, so a bound in doubles would mean nothing near 0).
void CheckAbsolute(const char* op, const std::string& inputs, const Interval& result,
                   const ExactRange& exact, double absolute, Tally* tally) {
  const bool encloses = Encloses(result, exact);
  const bool tight = encloses && Lower(result) >= mpfr_get_d(exact.min, MPFR_RNDD) - absolute &&
                     Upper(result) <= mpfr_get_d(exact.max, MPFR_RNDU) + absolute;
  Record(op, inputs, result, exact, encloses, tight, tally);
}

// SinCosOfTwoAngles: the ranges over x and over y as tight as sin() and
// cos(), the ranges over the exact sums {s + t} within 2^-47 of exact on
// the addition formulas' path (sums narrower than 1.5 rad).
// The cases: the guard's angles (a few radians, narrow to wide), sums that
// land within a few ulps of an axis k pi/2 (where a sign is uncertain and
// the quadrant rule reads the end one axis wide), sums wider than the
// 1.5 rad of the addition formulas' path (the fallback), and huge, tiny
// and subnormal arguments. The sum's endpoints are formed exactly (2200
// bits hold the sum of any two doubles).
TEST(IntervalOracle, SinCosOfTwoAngles) {
  Rng rng(31);
  const long count = test::RandomCount(300000);
  Tally sin_x, cos_x, sin_y, cos_y, sin_sum, cos_sum;
  constexpr mpfr_prec_t kSumPrecision = 2200;
  Mpfr xa(kReductionPrecision), xb(kReductionPrecision), ya(kReductionPrecision),
      yb(kReductionPrecision), sa(kSumPrecision), sb(kSumPrecision), axis(kReductionPrecision);
  ExactRange exact;
  TrigOracle oracle;
  long near_axis = 0, fallback = 0;
  for (long i = 0; i < count; ++i) {
    const int kind = UniformInt(rng, 0, 9);
    const double x0 = kind < 7 ? Uniform(rng, -4.0, 4.0) : TrigArgument(rng);
    const Interval x = i % 3 == 0 ? Interval(x0) : IntervalAt(rng, x0, kind == 6);
    double y0 = kind < 7 ? Uniform(rng, -4.0, 4.0) : TrigArgument(rng);
    if (kind >= 4 && kind <= 6) {
      // y0 = the double nearest k pi/2 - Lower(x), stepped a few doubles:
      // the sum's lower end sits on an axis to within a few ulps.
      mpfr_const_pi(axis, MPFR_RNDN);
      mpfr_mul_si(axis, axis, UniformInt(rng, -6, 6), MPFR_RNDN);
      mpfr_div_ui(axis, axis, 2, MPFR_RNDN);
      mpfr_sub_d(axis, axis, Lower(x), MPFR_RNDN);
      y0 = StepDoubles(mpfr_get_d(axis, MPFR_RNDN), UniformInt(rng, -3, 3));
      ++near_axis;
    }
    const Interval y = i % 3 == 1 ? Interval(y0) : IntervalAt(rng, y0, kind == 6);
    const TwoAngleSinCos r = SinCosOfTwoAngles(x, y);
    const std::string inputs = Show(x) + ", " + Show(y);
    mpfr_set_d(xa, Lower(x), MPFR_RNDN);
    mpfr_set_d(xb, Upper(x), MPFR_RNDN);
    mpfr_set_d(ya, Lower(y), MPFR_RNDN);
    mpfr_set_d(yb, Upper(y), MPFR_RNDN);
    ASSERT_EQ(mpfr_add(sa, xa, ya, MPFR_RNDN), 0) << inputs;  // exact
    ASSERT_EQ(mpfr_add(sb, xb, yb, MPFR_RNDN), 0) << inputs;
    // The fallback's SinCos(x + y) is as tight as SinCos() over the
    // outward-rounded sum, which for huge arguments is much wider than the
    // exact sums: there only the enclosure is checked. The fallback is
    // taken where SinCosOfTwoAngles takes it: an enclosed width of the sum
    // of 1.5 rad or more.
    const Interval width =
        (Interval(Upper(x)) - Interval(Lower(x))) + (Interval(Upper(y)) - Interval(Lower(y)));
    const bool falls_back = !(Upper(width) < 1.5);
    if (falls_back) ++fallback;
    const double sum_slack = falls_back ? kInf : 0x1p-47;
    oracle.Range(mpfr_sin, 1, xa, xb, &exact);
    Check("sin x", inputs, r.sin_x, exact, 3, &sin_x);
    oracle.Range(mpfr_cos, 0, xa, xb, &exact);
    Check("cos x", inputs, r.cos_x, exact, 3, &cos_x);
    oracle.Range(mpfr_sin, 1, ya, yb, &exact);
    Check("sin y", inputs, r.sin_y, exact, 3, &sin_y);
    oracle.Range(mpfr_cos, 0, ya, yb, &exact);
    Check("cos y", inputs, r.cos_y, exact, 3, &cos_y);
    oracle.Range(mpfr_sin, 1, sa, sb, &exact);
    CheckAbsolute("sin(x+y)", inputs, r.sin_sum, exact, sum_slack, &sin_sum);
    oracle.Range(mpfr_cos, 0, sa, sb, &exact);
    CheckAbsolute("cos(x+y)", inputs, r.cos_sum, exact, sum_slack, &cos_sum);
  }
  Report("sin x", sin_x);
  Report("cos x", cos_x);
  Report("sin y", sin_y);
  Report("cos y", cos_y);
  Report("sin(x+y)", sin_sum);
  Report("cos(x+y)", cos_sum);
  // The near-axis and fallback cases were drawn.
  EXPECT_GT(near_axis, count / 5);
  EXPECT_GT(fallback, count / 100);
}

}  // namespace
}  // namespace armguard::multibody
