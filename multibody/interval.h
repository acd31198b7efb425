#pragma once
/// @file
/// The project's interval scalar, armguard::multibody::Interval: closed
/// intervals of doubles whose operations return rigorous enclosures of the
/// exact real result, for the guard's evaluation of the arm dynamics
/// (arm_model.h) over boxes of states and payloads.
///
/// Built on Boost.Interval with a rounding policy of our own, because the
/// Boost policies that switch the FPU rounding mode are slow (one switch per
/// operation) and, for sin/cos, wrong on this platform: glibc's sin/cos
/// ignore the rounding mode (docs/platform.md item 3).
///
/// ## Why OutwardRounding is rigorous
///
/// Every operation is computed in the current rounding mode (round to
/// nearest in this project) and its result r is then stepped one double
/// outward: the lower bound becomes pred(r), the upper bound succ(r).
///
/// * +, -, *, /, sqrt are correctly rounded by IEEE 754 in every rounding
///   mode, so r is one of the two doubles that bracket the exact result x
///   (r = x when x is representable). Hence pred(r) <= x <= succ(r): if x
///   were above succ(r), succ(r) would be a closer (or, under directed
///   rounding, a permitted) double than r. The argument needs only a
///   faithful rounding, so the policy is rigorous whatever the rounding mode
///   is and whatever constant folding the compiler does (it folds in round to
///   nearest, which is one such rounding); it does not rely on
///   -frounding-math.
/// * Subnormal results: the spacing of doubles is uniform (2^-1074) there,
///   the argument above is unchanged. A nonzero x that rounds to 0 gets
///   [-2^-1074, 2^-1074], which contains it.
/// * Results known to be exact are not stepped: a sum or difference below
///   the smallest normal double in magnitude, 0 included (the exact sum of
///   two doubles is a multiple of 2^-1074, so one that small is a double),
///   a product with a factor 0, and 0 / y. Otherwise every exact zero would
///   become a subnormal bound, and arithmetic on subnormals runs in
///   microcode: half the time of an interval Newton-Euler pass went there
///   (docs/multibody.md, "Cost of an enclosure"). This, like gradual
///   underflow itself, assumes the FPU does not flush subnormals to zero
///   (nothing in the project sets FTZ or DAZ).
/// * Overflow: r = +inf only when x >= DBL_MAX (round to nearest: x >=
///   DBL_MAX + ulp/2), and the lower bound pred(+inf) = DBL_MAX is still
///   <= x; the upper bound stays +inf. Symmetrically for -inf.
/// * sin, cos: glibc computes them in round to nearest with an observed
///   error of at most 0.514 ulp for every finite double argument (its range
///   reduction is exact, Payne-Hanek style, for huge arguments too). The
///   point values are therefore widened by 2 ulps each way, then clamped to
///   [-1, 1]. The interval functions need no range reduction of their own
///   (see sin() below). The MPFR oracle test (interval_test.cc)
///   checks this assumption on millions of arguments, including the doubles
///   nearest to multiples of pi/2, huge (1e22) and subnormal arguments.
///
/// Other exact results are widened by one ulp per bound all the same; that
/// costs a few ulps over a whole dynamics evaluation and saves the
/// error-free transformations a tighter policy would need.
///
/// ## Checking policy: no exceptions in the hot path
///
/// checking_base<double>: an empty interval (the result of sqrt of a
/// negative interval, of x / [0, 0], of an operand that is NaN, or of
/// Interval(lo, hi) with lo > hi or a NaN bound) is represented by NaN
/// bounds, propagates through every operation, and never throws. Every
/// comparison with a NaN bound is false, so a test of the form
/// `Upper(tau) <= limit && Lower(tau) >= -limit` fails safely on it: the
/// guard reads an empty or NaN result as "not verified". Division by an
/// interval containing 0 returns a half line or the whole line (Boost's
/// extended division), again without throwing.
///
/// Boost's own comparison operators between intervals (x < y, x == y, ...)
/// throw when the answer is uncertain; they are deleted for Interval below.
/// Compare bounds explicitly (Lower(x) > 0.0, Upper(x) <= limit).
///
/// Boost's other transcendental functions (exp, log, tan, atan, ...) need
/// members this policy deliberately lacks, so using one fails to compile
/// instead of returning something unverified.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <boost/numeric/interval.hpp>

namespace armguard::multibody {

/// 2^-1074 and 2^-1022, as bit patterns and a hex literal: the
/// numeric_limits constants are long double literals converted to double,
/// which -frounding-math keeps GCC from folding (an x87 load on every use).
inline constexpr double kSmallestSubnormal = std::bit_cast<double>(std::uint64_t{1});
inline constexpr double kSmallestNormal = 0x1p-1022;

/// The next double above x (x itself for +inf and NaN, the smallest
/// subnormal for +-0). Equivalent to std::nextafter(x, +inf), without the
/// library call: for finite nonzero doubles, the IEEE bit patterns are
/// ordered like the values within each sign.
inline double NextUp(double x) {
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  // Positive: one step away from 0 (+1). Negative (sign bit set): one step
  // towards 0 (-1); -2^-1074 becomes -0, -inf becomes -DBL_MAX. Written
  // without branches (selects), since every interval operation calls it.
  const std::uint64_t stepped = bits + 1 - ((bits >> 63) << 1);
  const double up = x == 0.0 ? kSmallestSubnormal : std::bit_cast<double>(stepped);
  return x < std::numeric_limits<double>::infinity() ? up : x;  // +inf, NaN unchanged
}

/// The next double below x (x itself for -inf and NaN).
inline double NextDown(double x) { return -NextUp(-x); }

/// Boost.Interval rounding policy: compute in the current (round-to-nearest)
/// mode, step each bound one double outward. Never touches the FPU mode.
/// See the file comment for why this encloses the exact result.
struct OutwardRounding {
  /// Boost's protect/unprotect machinery: there is no mode to save.
  using unprotected_rounding = OutwardRounding;

  /// A lower bound of x + y.
  static double add_down(double x, double y) { return SumDown(x + y); }
  /// An upper bound of x + y.
  static double add_up(double x, double y) { return SumUp(x + y); }
  /// A lower bound of x - y.
  static double sub_down(double x, double y) { return SumDown(x - y); }
  /// An upper bound of x - y.
  static double sub_up(double x, double y) { return SumUp(x - y); }
  /// A lower bound of x * y.
  static double mul_down(double x, double y) { return ProductDown(x, y, x * y); }
  /// An upper bound of x * y.
  static double mul_up(double x, double y) { return ProductUp(x, y, x * y); }
  /// A lower bound of x / y (0 / y is exact).
  static double div_down(double x, double y) { return x == 0.0 ? x / y : NextDown(x / y); }
  /// An upper bound of x / y.
  static double div_up(double x, double y) { return x == 0.0 ? x / y : NextUp(x / y); }
  /// A lower bound of sqrt(x).
  static double sqrt_down(double x) { return NextDown(std::sqrt(x)); }
  /// An upper bound of sqrt(x).
  static double sqrt_up(double x) { return NextUp(std::sqrt(x)); }
  /// A point of [x, y] near its middle (used as a split point, not as a
  /// bound, so it needs no rounding direction). Finite for unbounded
  /// intervals: 0 for the whole line, -+DBL_MAX for a half line.
  static double median(double x, double y) {
    constexpr double kMax = std::numeric_limits<double>::max();
    double m = 0.5 * x + 0.5 * y;  // no overflow for huge bounds
    if (m != m) m = 0.0;           // [-inf, +inf]
    m = m < -kMax ? -kMax : (m > kMax ? kMax : m);
    return m < x ? x : (m > y ? y : m);
  }
  /// floor(x), exact.
  static double int_down(double x) { return std::floor(x); }
  /// ceil(x), exact.
  static double int_up(double x) { return std::ceil(x); }
  /// A lower bound of the exact sum or difference whose rounding is r: r
  /// itself when it is below the smallest normal double in magnitude (then
  /// exact, see the file comment), else the next double down.
  static double SumDown(double r) { return std::fabs(r) < kSmallestNormal ? r : NextDown(r); }
  /// An upper bound of the exact sum or difference whose rounding is r.
  static double SumUp(double r) { return std::fabs(r) < kSmallestNormal ? r : NextUp(r); }
  /// A lower bound of x y, whose rounding is r: r itself when a factor is
  /// 0 (0 times an infinite bound stays NaN), else the next double down.
  static double ProductDown(double x, double y, double r) {
    return x == 0.0 || y == 0.0 ? r : NextDown(r);
  }
  /// An upper bound of x y, whose rounding is r (see ProductDown).
  static double ProductUp(double x, double y, double r) {
    return x == 0.0 || y == 0.0 ? r : NextUp(r);
  }
  /// Conversions from other arithmetic types (Interval(1), Interval(n)).
  /// Exact for float, double and integers up to 2^53 in magnitude; any other
  /// value is rounded to nearest and stepped outward.
  template <typename U>
  static double conv_down(const U& value) {
    const double r = static_cast<double>(value);
    return ConvertsExactly(value) ? r : NextDown(r);
  }
  /// An upper bound of `value` as a double (see conv_down).
  template <typename U>
  static double conv_up(const U& value) {
    const double r = static_cast<double>(value);
    return ConvertsExactly(value) ? r : NextUp(r);
  }

 private:
  template <typename U>
  static bool ConvertsExactly(const U& value) {
    static_cast<void>(value);  // unused in some instantiations
    if constexpr (std::is_same_v<U, double> || std::is_same_v<U, float>) {
      return true;
    } else if constexpr (std::is_integral_v<U>) {
      if constexpr (std::numeric_limits<U>::digits <= 53) {
        return true;
      } else {
        constexpr U kLimit = U{1} << 53;  // every integer up to 2^53 is a double
        if constexpr (std::is_signed_v<U>) {
          return -kLimit <= value && value <= kLimit;
        } else {
          return value <= kLimit;
        }
      }
    } else {
      return false;
    }
  }
};

/// Non-throwing checking: empty is [NaN, NaN] (see the file comment).
using IntervalChecking = boost::numeric::interval_lib::checking_base<double>;

/// THE interval type of the project.
using Interval = boost::numeric::interval<
    double, boost::numeric::interval_lib::policies<OutwardRounding, IntervalChecking>>;

/// x * y: an enclosure of {s t : s in x, t in y}, without Boost's nine-way
/// case analysis on the signs, which the compiler neither inlines nor
/// predicts well. The exact extremes are among the four end-point
/// products, rounding to nearest and the outward step are monotone, so
/// the next double below the least rounded product is a lower bound (and
/// the bound Boost's case picks); likewise above. Operands with a bound 0
/// (whose zero products are exact and are not stepped, see
/// OutwardRounding), an infinite bound (0 times it is NaN) or NaN bounds (an
/// empty operand) go to Boost's own operator. Found by argument-dependent
/// lookup (OutwardRounding puts this namespace among Interval's associated
/// ones) and preferred to Boost's template as a non-template exact match.
inline Interval operator*(const Interval& x, const Interval& y) {
  const double xl = x.lower(), xu = x.upper(), yl = y.lower(), yu = y.upper();
  const double p1 = xl * yl, p2 = xl * yu, p3 = xu * yl, p4 = xu * yu;
  // The product of all four bounds: 0 if one is 0, infinite or NaN if one
  // is infinite or NaN (and 0 when it underflows, which Boost's operator
  // handles as well).
  const double all = std::fabs(p1 * p4);
  if (!(all > 0.0 && all < std::numeric_limits<double>::infinity())) {
    return boost::numeric::operator*<double, Interval::traits_type>(x, y);
  }
  const double lower = std::min(std::min(p1, p2), std::min(p3, p4));
  const double upper = std::max(std::max(p1, p2), std::max(p3, p4));
  return Interval(NextDown(lower), NextUp(upper), true);
}

/// sin over the whole interval x: an enclosure of {sin t : t in x}, within a
/// few ulps of the exact range, for any x (wide intervals spanning extrema,
/// huge arguments). Found by argument-dependent lookup, so `using std::sin;
/// sin(x)` in templated code picks it. Empty input gives empty; an infinite
/// bound, or a width of 2 pi or more, gives [-1, 1].
///
/// No range reduction of its own. (Boost's transc.hpp reduces by an
/// interval 2 pi, which is rigorous but widens the result in proportion to
/// |t|: with 2-ulp point functions, cos of the point 1e6 comes out 1.6e-10
/// wide, of 1e15 0.33 wide, of 1e16 [-1, 1]; this one stays 2-4 ulps.)
/// the quadrants of the two endpoints, from the signs of the enclosures of
/// sin and cos there (point evaluations that glibc reduces exactly for every
/// double), say which axes k pi/2 the interval crosses and therefore which
/// extrema it contains. Two glibc sincos calls per call, one sin for a point
/// interval.
Interval sin(const Interval& x);

/// cos over the whole interval x; see sin().
Interval cos(const Interval& x);

/// sin(x) and cos(x) together, for the cost of one of them (both need the
/// sine and cosine of the endpoints).
void SinCos(const Interval& x, Interval* sin_x, Interval* cos_x);

/// sin and cos over x, over y and over their sum {s + t : s in x, t in y}.
struct TwoAngleSinCos {
  Interval sin_x, cos_x, sin_y, cos_y, sin_sum, cos_sum;
};

/// The six ranges of TwoAngleSinCos for the cost of x's and y's (at most
/// four glibc sincos calls, where SinCos(x + y) would add two): the sum's
/// endpoints are the exact sums Lower(x) + Lower(y) and Upper(x) + Upper(y),
/// whose sines and cosines the angle-addition formulas give from the
/// library's values at the endpoints already evaluated, within a rigorous
/// absolute error bound of 2^-48 (interval.cc); the rule of sin() then finds
/// the extrema between them. The sum's ranges are as rigorous as
/// SinCos(x + y) and within 2^-47 of the exact ranges. A sum wider than 1.5
/// rad, or an unbounded or empty x or y, falls back to SinCos(x + y). For
/// the two-link arm's torque, which needs cos q1, sin q2, cos q2 and
/// cos(q1 + q2) (interval_tools.h). interval_test.cc checks every range
/// against MPFR.
TwoAngleSinCos SinCosOfTwoAngles(const Interval& x, const Interval& y);

/// x^2 as one operation: [0, max(lo^2, hi^2)] when x contains 0, tighter
/// than x * x (which would give [lo * hi, ...] < 0). The customisation point
/// arm_model.h calls.
inline Interval Square(const Interval& x) { return boost::numeric::square(x); }

/// Lower bound (NaN for an empty interval).
inline double Lower(const Interval& x) { return x.lower(); }
/// Upper bound (NaN for an empty interval).
inline double Upper(const Interval& x) { return x.upper(); }
/// A point inside x, near its middle (NaN for empty).
inline double Mid(const Interval& x) { return boost::numeric::median(x); }
/// An upper bound of Upper(x) - Lower(x) (0 for empty).
inline double Width(const Interval& x) { return boost::numeric::width(x); }
/// An upper bound of max(|t| : t in x) (NaN for empty).
inline double Magnitude(const Interval& x) { return boost::numeric::norm(x); }
/// True for the empty interval (NaN bounds).
inline bool IsEmpty(const Interval& x) { return boost::numeric::empty(x); }
/// The smallest interval containing a and b.
inline Interval Hull(const Interval& a, const Interval& b) { return boost::numeric::hull(a, b); }
/// The smallest interval containing the doubles a and b (in any order).
inline Interval Hull(double a, double b) { return a <= b ? Interval(a, b) : Interval(b, a); }
/// True when x contains the double t.
inline bool Contains(const Interval& x, double t) { return x.lower() <= t && t <= x.upper(); }
/// True when inner is a subset of outer (the empty set is a subset of all).
inline bool Contains(const Interval& outer, const Interval& inner) {
  return boost::numeric::subset(inner, outer);
}
/// True when the two intervals have the same bounds (bit-for-bit values;
/// empty equals empty). Boost's operator== is deleted, see below.
inline bool SameBounds(const Interval& a, const Interval& b) {
  if (IsEmpty(a) || IsEmpty(b)) return IsEmpty(a) && IsEmpty(b);
  return a.lower() == b.lower() && a.upper() == b.upper();
}
/// The two halves of x at its midpoint (both contain the midpoint).
inline void Bisect(const Interval& x, Interval* low, Interval* high) {
  const double m = Mid(x);
  *low = Interval(x.lower(), m);
  *high = Interval(m, x.upper());
}

// Boost's interval comparisons throw interval_lib::comparison_error when the
// answer depends on the points chosen; a throw in the guard's hot path would
// be a bug. These exact-match overloads win overload resolution (the Boost
// ones are members taking a converted holder), so any use fails to compile.
bool operator<(const Interval&, const Interval&) = delete;
bool operator<=(const Interval&, const Interval&) = delete;
bool operator>(const Interval&, const Interval&) = delete;
bool operator>=(const Interval&, const Interval&) = delete;
bool operator==(const Interval&, const Interval&) = delete;
bool operator!=(const Interval&, const Interval&) = delete;
bool operator<(const Interval&, double) = delete;
bool operator<=(const Interval&, double) = delete;
bool operator>(const Interval&, double) = delete;
bool operator>=(const Interval&, double) = delete;
bool operator==(const Interval&, double) = delete;
bool operator!=(const Interval&, double) = delete;
bool operator<(double, const Interval&) = delete;
bool operator<=(double, const Interval&) = delete;
bool operator>(double, const Interval&) = delete;
bool operator>=(double, const Interval&) = delete;
bool operator==(double, const Interval&) = delete;
bool operator!=(double, const Interval&) = delete;

}  // namespace armguard::multibody
