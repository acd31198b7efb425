#include "armguard/multibody/interval.h"

#include <math.h>  // sincos (GNU)

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace armguard::multibody {
namespace {

// Enclosure of a point value of sin or cos: glibc's round-to-nearest result
// (error <= 0.514 ulp observed, docs/platform.md item 3) widened by 2 ulps each
// way, clamped to [-1, 1].
struct PointEnclosure {
  double lower;
  double upper;
  bool Positive() const { return lower > 0.0; }
  bool Negative() const { return upper < 0.0; }
};

PointEnclosure Enclose(double r) {
  if (std::abs(r) >= 0x1p-1000) {
    // Two doubles each way in one integer step: for a normal r the bit
    // patterns of one sign are ordered like the values, and |r| <= 1 keeps
    // the step away from 0 and from infinity. (The hot case; four chained
    // NextUp/NextDown calls cost about as much as the sincos.)
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(r);
    const std::uint64_t toward_zero = bits - 2, away_from_zero = bits + 2;
    const double lower = std::bit_cast<double>(r > 0.0 ? toward_zero : away_from_zero);
    const double upper = std::bit_cast<double>(r > 0.0 ? away_from_zero : toward_zero);
    return {std::max(-1.0, lower), std::min(1.0, upper)};
  }
  return {NextDown(NextDown(r)), NextUp(NextUp(r))};
}

struct PointSinCos {
  PointEnclosure sin;
  PointEnclosure cos;
  double sin_value;  ///< the value the enclosure was made from
  double cos_value;
};

// With EnclosePoint below, the only places that call the library, so the
// guard and the oracle test run the same calls. glibc's sincos shares sin's
// and cos's code paths (and their accuracy) in one call.
PointSinCos EncloseSinCos(double t) {
  double s = 0.0, c = 0.0;
  ::sincos(t, &s, &c);
  return {Enclose(s), Enclose(c), s, c};
}

// The angle t on the unit circle, by quadrant: 0 = (0, pi/2), 1 = (pi/2, pi),
// 2 = (pi, 3 pi/2), 3 = (3 pi/2, 2 pi), modulo 2 pi. The axes between them,
// axis k at k pi/2, are where sin and cos have their extrema:
//   axis 0: cos = 1, axis 1: sin = 1, axis 2: cos = -1, axis 3: sin = -1.
// The quadrant follows from the signs of sin t and cos t. When one of them
// is not certain (its enclosure contains 0), t lies within a few subnormals
// of an axis, whose index the other sign gives; the lower end of an interval
// is then placed just before that axis and the upper end just after it, so
// the axis counts as crossed and its extremum is included (the function is
// within a few ulps of it at t anyway). Returns -1 when neither sign is
// known, which sin^2 + cos^2 = 1 rules out.
int Quadrant(const PointSinCos& at, bool lower_end) {
  const bool sin_known = at.sin.Positive() || at.sin.Negative();
  const bool cos_known = at.cos.Positive() || at.cos.Negative();
  if (sin_known && cos_known) {
    if (at.sin.Positive()) return at.cos.Positive() ? 0 : 1;
    return at.cos.Negative() ? 2 : 3;
  }
  int axis = 0;
  if (sin_known) {
    axis = at.sin.Positive() ? 1 : 3;
  } else if (cos_known) {
    axis = at.cos.Positive() ? 0 : 2;
  } else {
    return -1;
  }
  return lower_end ? (axis + 3) % 4 : axis;
}

// Bounds of 2 pi and pi that are safely on one side.
constexpr double kTwoPiLower = 6.283185307179586;  // < 2 pi
constexpr double kWrapThreshold = 3.0;             // between pi/2 and 3 pi/2

// Ranges of sin and cos over x without a range reduction of our own: the
// endpoints' quadrants (from point evaluations, which glibc reduces exactly
// for every double) say which axes the angle crosses on its way from
// Lower(x) to Upper(x), and so which extrema lie inside.
//
// Moving from a to b the angle crosses n axes with quadrant(b) =
// quadrant(a) + n mod 4. Crossing n axes needs a width above (n - 1) pi/2,
// and below 2 pi at most 4 axes are crossed, so n mod 4 decides n except
// for 0 versus 4, which the width separates (n = 0 needs width < pi/2,
// n = 4 needs width > 3 pi/2). From 2 pi on, both ranges are [-1, 1].
// Point intervals are handled by the callers (one library call).
//
// This function applies the rule to the two endpoints' enclosures and an
// enclosure [width_lower, width_upper] of the width b - a; every caller has
// width_upper < 2 pi.
void RangesFromEndpoints(const PointSinCos& at_a, const PointSinCos& at_b, double width_lower,
                         double width_upper, Interval* sin_range, Interval* cos_range) {
  *sin_range = *cos_range = Interval(-1.0, 1.0);
  const int quadrant_a = Quadrant(at_a, true);
  const int quadrant_b = Quadrant(at_b, false);
  if (quadrant_a < 0 || quadrant_b < 0) return;
  int crossings = (quadrant_b - quadrant_a + 4) % 4;
  if (crossings == 0 && width_lower > kWrapThreshold) {
    crossings = 4;
  } else if (crossings == 0 && !(width_upper <= kWrapThreshold)) {
    return;  // unreachable: 0 crossings need width < pi/2, 4 need > 3 pi/2
  }
  double sin_lower = std::min(at_a.sin.lower, at_b.sin.lower);
  double sin_upper = std::max(at_a.sin.upper, at_b.sin.upper);
  double cos_lower = std::min(at_a.cos.lower, at_b.cos.lower);
  double cos_upper = std::max(at_a.cos.upper, at_b.cos.upper);
  for (int k = 1; k <= crossings; ++k) {
    switch ((quadrant_a + k) % 4) {
      case 0:
        cos_upper = 1.0;
        break;
      case 1:
        sin_upper = 1.0;
        break;
      case 2:
        cos_lower = -1.0;
        break;
      default:
        sin_lower = -1.0;
        break;
    }
  }
  *sin_range = Interval(sin_lower, sin_upper);
  *cos_range = Interval(cos_lower, cos_upper);
}

// The ranges over [a, b] (a < b, finite) from its endpoints' enclosures.
void RangesOfSinCos(double a, double b, const PointSinCos& at_a, const PointSinCos& at_b,
                    Interval* sin_range, Interval* cos_range) {
  const double width_lower = NextDown(b - a);
  const double width_upper = NextUp(b - a);
  if (width_upper >= kTwoPiLower) {
    *sin_range = *cos_range = Interval(-1.0, 1.0);
    return;
  }
  RangesFromEndpoints(at_a, at_b, width_lower, width_upper, sin_range, cos_range);
}

void RangesOfSinCos(double a, double b, Interval* sin_range, Interval* cos_range) {
  if (!(std::isfinite(a) && std::isfinite(b))) {
    *sin_range = *cos_range = Interval(-1.0, 1.0);
    return;
  }
  RangesOfSinCos(a, b, EncloseSinCos(a), EncloseSinCos(b), sin_range, cos_range);
}

// An error bound of SinCosOfSum's values: each library value v of an angle
// is within d = 2^-51 of the exact one (the 2 ulps of Enclose(), for
// |v| <= 1), so each product of two is within 2 d of the exact product and
// the sum or difference of two products within 4 d = 2^-49; the two
// products' and the sum's roundings add at most 2^-53 + 2^-53 + 2^-52
// (2^-50 under a directed rounding). 2^-49 + 2^-50 < 2^-48.
constexpr double kSumError = 0x1p-48;

PointEnclosure EncloseWithin(double value, double error) {
  return {std::max(-1.0, NextDown(value - error)), std::min(1.0, NextUp(value + error))};
}

// Enclosures of sin(s + t) and cos(s + t) for the exact real sum of two
// doubles, by the angle-addition formulas from the library's values at s
// and at t (no library call).
PointSinCos SinCosOfSum(const PointSinCos& at_s, const PointSinCos& at_t) {
  const double sin_sum = at_s.sin_value * at_t.cos_value + at_s.cos_value * at_t.sin_value;
  const double cos_sum = at_s.cos_value * at_t.cos_value - at_s.sin_value * at_t.sin_value;
  return {EncloseWithin(sin_sum, kSumError), EncloseWithin(cos_sum, kSumError), sin_sum, cos_sum};
}

// The interval [lower, upper] of an enclosure.
Interval IntervalOf(const PointEnclosure& e) { return Interval(e.lower, e.upper, true); }

// The sum's own ranges without a library call are used only below this
// width: below pi/2 an angle crosses at most one axis, so even with both
// ends' quadrants read one axis wide (an uncertain sign, which the
// addition formulas leave 2^-48 wide instead of glibc's subnormals)
// the crossings stay below 4 and their count modulo 4 is exact.
constexpr double kSumWidthLimit = 1.5;

Interval PointInterval(double value) {
  const PointEnclosure e = Enclose(value);
  return Interval(e.lower, e.upper);
}

}  // namespace

Interval sin(const Interval& x) {
  if (IsEmpty(x)) return Interval::empty();
  if (x.lower() == x.upper()) return PointInterval(std::sin(x.lower()));
  Interval s, c;
  RangesOfSinCos(x.lower(), x.upper(), &s, &c);
  return s;
}

Interval cos(const Interval& x) {
  if (IsEmpty(x)) return Interval::empty();
  if (x.lower() == x.upper()) return PointInterval(std::cos(x.lower()));
  Interval s, c;
  RangesOfSinCos(x.lower(), x.upper(), &s, &c);
  return c;
}

void SinCos(const Interval& x, Interval* sin_x, Interval* cos_x) {
  if (IsEmpty(x)) {
    *sin_x = *cos_x = Interval::empty();
  } else if (x.lower() == x.upper()) {
    const PointSinCos at = EncloseSinCos(x.lower());
    *sin_x = IntervalOf(at.sin);
    *cos_x = IntervalOf(at.cos);
  } else {
    RangesOfSinCos(x.lower(), x.upper(), sin_x, cos_x);
  }
}

TwoAngleSinCos SinCosOfTwoAngles(const Interval& x, const Interval& y) {
  TwoAngleSinCos r;
  const double xl = x.lower(), xu = x.upper(), yl = y.lower(), yu = y.upper();
  if (!(std::isfinite(xl) && std::isfinite(xu) && std::isfinite(yl) && std::isfinite(yu))) {
    // Empty or unbounded: the general functions' answers.
    SinCos(x, &r.sin_x, &r.cos_x);
    SinCos(y, &r.sin_y, &r.cos_y);
    SinCos(x + y, &r.sin_sum, &r.cos_sum);
    return r;
  }
  const PointSinCos at_xl = EncloseSinCos(xl);
  const PointSinCos at_xu = xl == xu ? at_xl : EncloseSinCos(xu);
  const PointSinCos at_yl = EncloseSinCos(yl);
  const PointSinCos at_yu = yl == yu ? at_yl : EncloseSinCos(yu);
  const auto ranges = [](double a, double b, const PointSinCos& at_a, const PointSinCos& at_b,
                         Interval* sin_range, Interval* cos_range) {
    if (a == b) {
      *sin_range = IntervalOf(at_a.sin);
      *cos_range = IntervalOf(at_a.cos);
    } else {
      RangesOfSinCos(a, b, at_a, at_b, sin_range, cos_range);
    }
  };
  ranges(xl, xu, at_xl, at_xu, &r.sin_x, &r.cos_x);
  ranges(yl, yu, at_yl, at_yu, &r.sin_y, &r.cos_y);
  // The sum's endpoints are the exact sums xl + yl and xu + yu, its width
  // (xu - xl) + (yu - yl), enclosed.
  const Interval width = (Interval(xu) - Interval(xl)) + (Interval(yu) - Interval(yl));
  if (width.upper() < kSumWidthLimit) {
    RangesFromEndpoints(SinCosOfSum(at_xl, at_yl), SinCosOfSum(at_xu, at_yu), width.lower(),
                        width.upper(), &r.sin_sum, &r.cos_sum);
  } else {
    SinCos(x + y, &r.sin_sum, &r.cos_sum);
  }
  return r;
}

}  // namespace armguard::multibody
