#include "armguard/systems/primitives/reference_trajectories.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::systems {
namespace {

/// Checks the knot table: sizes, finite entries, increasing times.
void CheckKnots(const Eigen::MatrixXd& knots, int min_rows, const char* what) {
  if (knots.rows() < min_rows || knots.cols() < 2) {
    std::ostringstream message;
    message << what << ": knots is " << knots.rows() << "x" << knots.cols() << "; need at least "
            << min_rows << " rows [t, q_1, ..., q_n] and 2 columns";
    throw std::invalid_argument(message.str());
  }
  for (Eigen::Index k = 0; k < knots.rows(); ++k) {
    for (Eigen::Index j = 0; j < knots.cols(); ++j) {
      if (!std::isfinite(knots(k, j))) {
        RejectValue(what, "knots(" + std::to_string(k) + ", " + std::to_string(j) + ")",
                    knots(k, j), "a finite number");
      }
    }
    if (k > 0 && !(knots(k, 0) > knots(k - 1, 0))) {
      RejectValue(what, "knots(" + std::to_string(k) + ", 0)", knots(k, 0),
                  "a knot time greater than the previous one, " + FormatValue(knots(k - 1, 0)));
    }
  }
}

/// A constant segment of `value` (column vector).
Eigen::MatrixXd Constant(const Eigen::VectorXd& value) { return value; }

/// The segments through the knots [t, q_1, ..., q_n, ...] in one array of
/// `columns` coefficients per element (trajectory.h: a recorded reference
/// has a million segments), between the constant segments that kHold puts
/// before the first knot and after the last (PiecewisePolynomial extends
/// its first and last segment).
class HeldSegments {
 public:
  HeldSegments(const Eigen::MatrixXd& knots, Eigen::Index n, int columns, KnotEnds ends)
      : knots_(knots), n_(n), columns_(columns), hold_(ends == KnotEnds::kHold) {
    const auto count = static_cast<std::size_t>(knots.rows() - 1 + (hold_ ? 2 : 0));
    breaks_.reserve(count + 1);
    coefficients_.assign(count * static_cast<std::size_t>(n * columns), 0.0);
    if (hold_) Constant(0, knots(0, 0) - Span());
  }
  /// The next segment, from `start`: its n x columns coefficients, row-major.
  double* Next(double start) {
    breaks_.push_back(start);
    return &coefficients_[(breaks_.size() - 1) * static_cast<std::size_t>(n_ * columns_)];
  }
  PiecewisePolynomial Finish() {
    const Eigen::Index last = knots_.rows() - 1;
    if (hold_) Constant(last, knots_(last, 0));
    breaks_.push_back(hold_ ? knots_(last, 0) + Span() : knots_(last, 0));
    return PiecewisePolynomial(std::move(breaks_), static_cast<int>(n_), columns_,
                               std::move(coefficients_));
  }

 private:
  double Span() const { return knots_(knots_.rows() - 1, 0) - knots_(0, 0); }
  void Constant(Eigen::Index k, double start) {
    double* c = Next(start);
    for (Eigen::Index row = 0; row < n_; ++row) c[row * columns_] = knots_(k, 1 + row);
  }

  const Eigen::MatrixXd& knots_;
  Eigen::Index n_;
  int columns_;
  bool hold_;
  std::vector<double> breaks_;
  std::vector<double> coefficients_;
};

}  // namespace

PiecewisePolynomial MakePiecewiseLinearTrajectory(const Eigen::MatrixXd& knots, KnotEnds ends) {
  CheckKnots(knots, 2, "MakePiecewiseLinearTrajectory");
  const Eigen::Index n = knots.cols() - 1;
  const Eigen::Index last = knots.rows() - 1;
  HeldSegments segments(knots, n, 2, ends);
  for (Eigen::Index k = 0; k < last; ++k) {
    double* c = segments.Next(knots(k, 0));
    for (Eigen::Index row = 0; row < n; ++row) {
      c[row * 2] = knots(k, 1 + row);
      c[row * 2 + 1] =
          (knots(k + 1, 1 + row) - knots(k, 1 + row)) / (knots(k + 1, 0) - knots(k, 0));
    }
  }
  return segments.Finish();
}

PiecewisePolynomial MakeCubicHermiteTrajectory(const Eigen::MatrixXd& knots, KnotEnds ends) {
  CheckKnots(knots, 2, "MakeCubicHermiteTrajectory");
  if (knots.cols() < 3 || knots.cols() % 2 == 0) {
    throw std::invalid_argument("MakeCubicHermiteTrajectory: knots has " +
                                std::to_string(knots.cols()) +
                                " columns; need [t, q_1, ..., q_n, v_1, ..., v_n]");
  }
  const Eigen::Index n = (knots.cols() - 1) / 2;
  const Eigen::Index last = knots.rows() - 1;
  HeldSegments segments(knots, n, 4, ends);
  for (Eigen::Index k = 0; k < last; ++k) {
    const double h = knots(k + 1, 0) - knots(k, 0);
    double* c = segments.Next(knots(k, 0));
    for (Eigen::Index row = 0; row < n; ++row) {
      const auto cubic =
          CubicHermiteCoefficients(knots(k, 1 + row), knots(k + 1, 1 + row), knots(k, 1 + n + row),
                                   knots(k + 1, 1 + n + row), h);
      std::copy(cubic.begin(), cubic.end(), c + row * 4);
    }
  }
  return segments.Finish();
}

PiecewisePolynomial MakeStepTrajectory(const Eigen::MatrixXd& knots) {
  CheckKnots(knots, 1, "MakeStepTrajectory");
  const Eigen::Index n = knots.cols() - 1;
  const Eigen::Index rows = knots.rows();
  std::vector<double> breaks;
  std::vector<Eigen::MatrixXd> coefficients;
  for (Eigen::Index k = 0; k < rows; ++k) {
    breaks.push_back(knots(k, 0));
    coefficients.push_back(Constant(knots.row(k).tail(n).transpose()));
  }
  // The last value holds after the last knot: its segment ends one unit (or
  // the knots' span) later and is extended beyond.
  const double span = rows > 1 ? knots(rows - 1, 0) - knots(0, 0) : 1.0;
  breaks.push_back(knots(rows - 1, 0) + span);
  return PiecewisePolynomial(std::move(breaks), std::move(coefficients));
}

PiecewisePolynomial MakePaperReference() {
  Eigen::MatrixXd first(2, 2), second(2, 2);
  first << -0.5, 2.0,    //
      0.4, 1.4;          // (51)
  second << 2.7, -0.5,   //
      2.64, -1.0 / 3.0;  // (52)
  // The second segment is extended past its nominal end (4 s of motion).
  return PiecewisePolynomial({0.0, 1.6, 4.0}, {first, second});
}

}  // namespace armguard::systems
