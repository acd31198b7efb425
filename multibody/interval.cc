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
};

// With EnclosePoint below, the only places that call the library, so the
// guard and the oracle test run the same calls. glibc's sincos shares sin's
// and cos's code paths (and their accuracy) in one call.
PointSinCos EncloseSinCos(double t) {
  double s = 0.0, c = 0.0;
  ::sincos(t, &s, &c);
  return {Enclose(s), Enclose(c)};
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
void RangesOfSinCos(double a, double b, Interval* sin_range, Interval* cos_range) {
  *sin_range = *cos_range = Interval(-1.0, 1.0);
  if (!(std::isfinite(a) && std::isfinite(b))) return;
  const double width_lower = NextDown(b - a);
  const double width_upper = NextUp(b - a);
  if (width_upper >= kTwoPiLower) return;
  const PointSinCos at_a = EncloseSinCos(a);
  const PointSinCos at_b = EncloseSinCos(b);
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
    *sin_x = Interval(at.sin.lower, at.sin.upper);
    *cos_x = Interval(at.cos.lower, at.cos.upper);
  } else {
    RangesOfSinCos(x.lower(), x.upper(), sin_x, cos_x);
  }
}

}  // namespace armguard::multibody
