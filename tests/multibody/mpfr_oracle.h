#pragma once
/// @file
/// Small wrappers over MPFR for the interval oracle tests (Mpfr: one number
/// of any precision; Real: a fixed 192-bit number with arithmetic operators,
/// stack storage, for writing closed forms legibly), and the random suites'
/// test count (testing/random_count.h).

#include <mpfr.h>

#include <string>

#include "armguard/testing/random_count.h"

namespace armguard::multibody::test {

/// One MPFR number of fixed precision (bits), initialised to 0.
class Mpfr {
 public:
  explicit Mpfr(mpfr_prec_t precision = 256) {
    mpfr_init2(value_, precision);
    mpfr_set_zero(value_, 1);
  }
  Mpfr(double x, mpfr_prec_t precision) : Mpfr(precision) {
    mpfr_set_d(value_, x, MPFR_RNDN);  // exact: precision >= 53
  }
  Mpfr(const Mpfr&) = delete;
  Mpfr& operator=(const Mpfr&) = delete;
  ~Mpfr() { mpfr_clear(value_); }

  mpfr_ptr get() { return value_; }
  mpfr_srcptr get() const { return value_; }
  operator mpfr_ptr() { return value_; }
  operator mpfr_srcptr() const { return value_; }

  /// Nearest double (for messages and tightness checks).
  double ToDouble() const { return mpfr_get_d(value_, MPFR_RNDN); }
  std::string ToString() const {
    char buffer[128];
    mpfr_snprintf(buffer, sizeof(buffer), "%.25Rg", value_);
    return buffer;
  }

 private:
  mpfr_t value_;
};

/// A 192-bit real with value semantics and round-to-nearest operators. The
/// limbs live inside the object (MPFR's custom interface), so temporaries
/// do not allocate.
class Real {
 public:
  static constexpr mpfr_prec_t kPrecision = 192;

  Real() {
    Init();
    mpfr_set_zero(value_, 1);
  }
  Real(double x) {
    Init();
    mpfr_set_d(value_, x, MPFR_RNDN);
  }  // exact
  Real(const Real& other) {
    Init();
    mpfr_set(value_, other.value_, MPFR_RNDN);
  }
  Real& operator=(const Real& other) {
    mpfr_set(value_, other.value_, MPFR_RNDN);
    return *this;
  }

  mpfr_srcptr get() const { return value_; }
  double ToDouble() const { return mpfr_get_d(value_, MPFR_RNDN); }

  friend Real operator+(const Real& a, const Real& b) { return Apply(mpfr_add, a, b); }
  friend Real operator-(const Real& a, const Real& b) { return Apply(mpfr_sub, a, b); }
  friend Real operator*(const Real& a, const Real& b) { return Apply(mpfr_mul, a, b); }
  friend Real operator/(const Real& a, const Real& b) { return Apply(mpfr_div, a, b); }
  friend Real operator-(const Real& a) {
    Real r;
    mpfr_neg(r.value_, a.value_, MPFR_RNDN);
    return r;
  }
  friend Real sin(const Real& a) { return Apply(mpfr_sin, a); }
  /// x^2, the customisation point the templated dynamics call (arm_model.h).
  friend Real Square(const Real& a) { return Apply(mpfr_sqr, a); }
  friend Real cos(const Real& a) { return Apply(mpfr_cos, a); }

 private:
  static constexpr int kLimbs = (kPrecision + GMP_NUMB_BITS - 1) / GMP_NUMB_BITS;

  void Init() {
    mpfr_custom_init(limbs_, kPrecision);
    mpfr_custom_init_set(value_, MPFR_ZERO_KIND, 0, kPrecision, limbs_);
  }
  template <typename Op>
  static Real Apply(Op op, const Real& a, const Real& b) {
    Real r;
    op(r.value_, a.value_, b.value_, MPFR_RNDN);
    return r;
  }
  template <typename Op>
  static Real Apply(Op op, const Real& a) {
    Real r;
    op(r.value_, a.value_, MPFR_RNDN);
    return r;
  }

  mp_limb_t limbs_[kLimbs];
  mpfr_t value_;
};

/// True when the double `lower` <= the number `exact_or_below` (so, when the
/// oracle value was rounded down, a sufficient condition for lower <= exact).
inline bool AtOrBelow(double lower, mpfr_srcptr value) { return mpfr_cmp_d(value, lower) >= 0; }
/// True when the double `upper` >= `value`.
inline bool AtOrAbove(double upper, mpfr_srcptr value) { return mpfr_cmp_d(value, upper) <= 0; }

using armguard::test::RandomCount;

}  // namespace armguard::multibody::test
