#include "armguard/systems/safety/interval_linear_system.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace armguard::safety {
namespace {

using multibody::Interval;
using multibody::JointMatrix;
using multibody::JointVector;

// Gauss-Seidel sweeps after the first box: each narrows it; two are enough
// for the narrow boxes of the brake check's delay.
constexpr int kSweeps = 2;

}  // namespace

bool InvertMidpoint(int n, const AffineLinearSystem& system, JointMatrix<double>* inverse) {
  JointMatrix<double> m{};
  const double p = multibody::Mid(system.p);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      m[i][j] = multibody::Mid(system.a0[i][j]) + p * multibody::Mid(system.a1[i][j]);
      (*inverse)[i][j] = i == j ? 1.0 : 0.0;
    }
  }
  for (int column = 0; column < n; ++column) {
    int pivot = column;
    for (int i = column + 1; i < n; ++i) {
      if (std::abs(m[i][column]) > std::abs(m[pivot][column])) pivot = i;
    }
    if (!(std::abs(m[pivot][column]) > 0.0) || !std::isfinite(m[pivot][column])) return false;
    std::swap(m[pivot], m[column]);
    std::swap((*inverse)[pivot], (*inverse)[column]);
    const double scale = 1.0 / m[column][column];
    for (int j = 0; j < n; ++j) {
      m[column][j] *= scale;
      (*inverse)[column][j] *= scale;
    }
    for (int i = 0; i < n; ++i) {
      if (i == column) continue;
      const double factor = m[i][column];
      for (int j = 0; j < n; ++j) {
        m[i][j] -= factor * m[column][j];
        (*inverse)[i][j] -= factor * (*inverse)[column][j];
      }
    }
  }
  return true;
}

bool EncloseLinearSolutions(int n, const AffineLinearSystem& system, JointVector<Interval>* x) {
  JointMatrix<double> c{};
  if (!InvertMidpoint(n, system, &c)) return false;
  // The preconditioned system (C A0 + p C A1) x = C b0 + p C b1, in
  // intervals.
  JointMatrix<Interval> ca{};
  JointVector<Interval> cb{};
  for (int i = 0; i < n; ++i) {
    Interval b0(0.0), b1(0.0);
    for (int k = 0; k < n; ++k) {
      b0 = b0 + Interval(c[i][k]) * system.b0[k];
      b1 = b1 + Interval(c[i][k]) * system.b1[k];
    }
    cb[i] = b0 + system.p * b1;
    for (int j = 0; j < n; ++j) {
      Interval a0(0.0), a1(0.0);
      for (int k = 0; k < n; ++k) {
        a0 = a0 + Interval(c[i][k]) * system.a0[k][j];
        a1 = a1 + Interval(c[i][k]) * system.a1[k][j];
      }
      ca[i][j] = a0 + system.p * a1;
    }
  }
  return EnclosePreconditionedSolutions(n, ca, cb, x);
}

bool EnclosePreconditionedSolutions(int n, const JointMatrix<Interval>& ca,
                                    const JointVector<Interval>& cb, JointVector<Interval>* x) {
  // beta = ||I - C [A]||_inf and ||C [b]||_inf, both rounded up.
  double beta = 0.0, right = 0.0;
  for (int i = 0; i < n; ++i) {
    Interval row(0.0);
    for (int j = 0; j < n; ++j) {
      const Interval entry = i == j ? Interval(1.0) - ca[i][j] : ca[i][j];
      row = row + Interval(multibody::Magnitude(entry));
    }
    beta = std::max(beta, multibody::Upper(row));
    right = std::max(right, multibody::Magnitude(cb[i]));
  }
  if (!(beta < 1.0) || !std::isfinite(right)) return false;
  const double radius = multibody::Upper(Interval(right) / (Interval(1.0) - Interval(beta)));
  JointVector<Interval> box{};
  for (int i = 0; i < n; ++i) box[i] = Interval(-radius, radius);
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    for (int i = 0; i < n; ++i) {
      // beta < 1 keeps every diagonal entry of C [A] within (0, 2).
      Interval rest = cb[i];
      for (int j = 0; j < n; ++j) {
        if (j != i) rest = rest - ca[i][j] * box[j];
      }
      const Interval narrowed = rest / ca[i][i];
      const double lower = std::max(multibody::Lower(box[i]), multibody::Lower(narrowed));
      const double upper = std::min(multibody::Upper(box[i]), multibody::Upper(narrowed));
      // Rounding alone cannot empty the intersection of two enclosures of
      // the solutions; if it looks empty keep the box (sound either way).
      if (lower <= upper) box[i] = Interval(lower, upper);
    }
  }
  *x = box;
  return true;
}

}  // namespace armguard::safety
