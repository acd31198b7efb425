#include "armguard/systems/primitives/trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace armguard::systems {

namespace {

void CheckTimes(const std::vector<double>& times, long columns, const char* what) {
  if (times.size() < 2) {
    throw std::invalid_argument(std::string(what) + ": needs at least 2 knot times, got " +
                                std::to_string(times.size()));
  }
  if (static_cast<long>(times.size()) != columns) {
    std::ostringstream message;
    message << what << ": " << times.size() << " knot times but " << columns
            << " value columns; give one column per time";
    throw std::invalid_argument(message.str());
  }
}

}  // namespace

PiecewisePolynomial::PiecewisePolynomial(std::vector<double> breaks,
                                         std::vector<Eigen::MatrixXd> coefficients)
    : breaks_(std::move(breaks)) {
  if (coefficients.empty() || breaks_.size() != coefficients.size() + 1) {
    std::ostringstream message;
    message << "PiecewisePolynomial: " << breaks_.size() << " breaks for " << coefficients.size()
            << " segments; need segments + 1 breaks and >= 1 segment";
    throw std::invalid_argument(message.str());
  }
  Check();  // the breaks first: equal breaks make coefficients that are not finite
  rows_ = static_cast<int>(coefficients.front().rows());
  for (const Eigen::MatrixXd& c : coefficients) {
    columns_ = std::max(columns_, static_cast<int>(c.cols()));
  }
  for (std::size_t k = 0; k < coefficients.size(); ++k) {
    const Eigen::MatrixXd& c = coefficients[k];
    if (c.rows() != rows_ || c.cols() < 1 || !c.allFinite()) {
      std::ostringstream message;
      message << "PiecewisePolynomial: segment " << k << " has " << c.rows() << "x" << c.cols()
              << " coefficients; need " << rows_ << " rows, >= 1 column, all finite";
      throw std::invalid_argument(message.str());
    }
  }
  coefficients_.assign(coefficients.size() * static_cast<std::size_t>(rows_ * columns_), 0.0);
  for (std::size_t k = 0; k < coefficients.size(); ++k) {
    for (int row = 0; row < rows_; ++row) {
      for (int j = 0; j < coefficients[k].cols(); ++j) {
        coefficients_[(k * rows_ + row) * columns_ + j] = coefficients[k](row, j);
      }
    }
  }
}

PiecewisePolynomial::PiecewisePolynomial(std::vector<double> breaks, int rows, int columns,
                                         std::vector<double> coefficients)
    : breaks_(std::move(breaks)),
      rows_(rows),
      columns_(columns),
      coefficients_(std::move(coefficients)) {
  if (rows < 1 || columns < 1 || breaks_.size() < 2 ||
      coefficients_.size() != (breaks_.size() - 1) * static_cast<std::size_t>(rows * columns)) {
    std::ostringstream message;
    message << "PiecewisePolynomial: " << breaks_.size() << " breaks, " << rows << " rows, "
            << columns << " columns and " << coefficients_.size()
            << " coefficients; need >= 2 breaks, >= 1 row and column, and (breaks - 1) x rows x "
               "columns coefficients";
    throw std::invalid_argument(message.str());
  }
  Check();
  for (std::size_t i = 0; i < coefficients_.size(); ++i) {
    if (!std::isfinite(coefficients_[i])) {
      std::ostringstream message;
      message << "PiecewisePolynomial: segment " << i / static_cast<std::size_t>(rows * columns)
              << " has a coefficient that is not finite";
      throw std::invalid_argument(message.str());
    }
  }
}

void PiecewisePolynomial::Check() const {
  for (std::size_t k = 0; k < breaks_.size(); ++k) {
    if (!std::isfinite(breaks_[k]) || (k > 0 && !(breaks_[k] > breaks_[k - 1]))) {
      std::ostringstream message;
      message << "PiecewisePolynomial: break " << k << " = " << breaks_[k]
              << " must be finite and greater than the previous break";
      throw std::invalid_argument(message.str());
    }
  }
}

std::array<double, 4> CubicHermiteCoefficients(double p0, double p1, double v0, double v1,
                                               double h) {
  return {p0, v0, (3.0 * (p1 - p0) / h - 2.0 * v0 - v1) / h,
          (2.0 * (p0 - p1) / h + v0 + v1) / (h * h)};
}

PiecewisePolynomial PiecewisePolynomial::FirstOrderHold(const std::vector<double>& times,
                                                        const Eigen::MatrixXd& values) {
  CheckTimes(times, values.cols(), "FirstOrderHold");
  std::vector<Eigen::MatrixXd> coefficients;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) {
    Eigen::MatrixXd c(values.rows(), 2);
    c.col(0) = values.col(k);
    c.col(1) = (values.col(k + 1) - values.col(k)) / (times[k + 1] - times[k]);
    coefficients.push_back(c);
  }
  return PiecewisePolynomial(times, std::move(coefficients));
}

PiecewisePolynomial PiecewisePolynomial::ZeroOrderHold(const std::vector<double>& times,
                                                       const Eigen::MatrixXd& values) {
  CheckTimes(times, values.cols(), "ZeroOrderHold");
  std::vector<Eigen::MatrixXd> coefficients;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) coefficients.push_back(values.col(k));
  return PiecewisePolynomial(times, std::move(coefficients));
}

PiecewisePolynomial PiecewisePolynomial::CubicHermite(const std::vector<double>& times,
                                                      const Eigen::MatrixXd& values,
                                                      const Eigen::MatrixXd& derivatives) {
  CheckTimes(times, values.cols(), "CubicHermite");
  if (derivatives.rows() != values.rows() || derivatives.cols() != values.cols()) {
    throw std::invalid_argument("CubicHermite: derivatives must have the shape of values");
  }
  std::vector<Eigen::MatrixXd> coefficients;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) {
    const double h = times[k + 1] - times[k];
    Eigen::MatrixXd c(values.rows(), 4);
    for (Eigen::Index row = 0; row < values.rows(); ++row) {
      const auto segment = CubicHermiteCoefficients(
          values(row, k), values(row, k + 1), derivatives(row, k), derivatives(row, k + 1), h);
      for (int j = 0; j < 4; ++j) c(row, j) = segment[j];
    }
    coefficients.push_back(c);
  }
  return PiecewisePolynomial(times, std::move(coefficients));
}

int PiecewisePolynomial::SegmentIndex(double t) const {
  // upper_bound finds the first break > t; the segment starts one before.
  const auto it = std::upper_bound(breaks_.begin(), breaks_.end(), t);
  const int index = static_cast<int>(it - breaks_.begin()) - 1;
  return std::clamp(index, 0, num_segments() - 1);
}

void PiecewisePolynomial::Eval(double t, int order, Eigen::Ref<Eigen::VectorXd> out) const {
  const int k = SegmentIndex(t);
  const double s = t - breaks_[k];
  for (int row = 0; row < rows_; ++row) {
    const double* c = &coefficients_[(static_cast<std::size_t>(k) * rows_ + row) * columns_];
    // Horner's rule on the order-th derivative's coefficients.
    double value = 0.0;
    for (int j = columns_ - 1; j >= order; --j) {
      double factor = 1.0;
      for (int m = 0; m < order; ++m) factor *= static_cast<double>(j - m);
      value = value * s + factor * c[j];
    }
    out[row] = value;
  }
}

}  // namespace armguard::systems
