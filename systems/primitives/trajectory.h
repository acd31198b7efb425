#pragma once
/// @file
/// Trajectory: a vector function of time with first and second derivatives,
/// evaluated without allocation. PiecewisePolynomial is the general one;
/// other shapes (sinusoids, the paper's reference) derive from Trajectory.

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>

namespace armguard::systems {

/// A vector-valued function of time with two derivatives, sampled by
/// TrajectorySource. Immutable: one trajectory may feed several diagrams.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  /// Number of elements of the value.
  virtual int size() const = 0;
  /// Writes the `order`-th time derivative (0, 1 or 2) at time t into `out`
  /// (of size()). Must not allocate.
  virtual void Eval(double t, int order, Eigen::Ref<Eigen::VectorXd> out) const = 0;
  /// Times where the trajectory or its derivatives may be discontinuous
  /// (knots), in increasing order; empty for a smooth trajectory.
  virtual std::vector<double> breaks() const { return {}; }
};

/// Piecewise polynomial: on [t_k, t_{k+1}) each element is a polynomial in
/// (t - t_k). Before the first break the first segment is extended, after
/// the last break the last segment.
class PiecewisePolynomial final : public Trajectory {
 public:
  /// `breaks` has n+1 strictly increasing finite times; `coefficients[k]` is a
  /// size() x (degree+1) matrix for segment k, column j multiplying
  /// (t - t_k)^j. Throws naming the segment / break that is wrong.
  PiecewisePolynomial(std::vector<double> breaks, std::vector<Eigen::MatrixXd> coefficients);
  /// The same from one array: segment k's coefficients are
  /// coefficients[(k * rows + row) * columns + j] (column j multiplying
  /// (t - t_k)^j), so that a trajectory of a million segments is one
  /// allocation. Throws as the other constructor.
  PiecewisePolynomial(std::vector<double> breaks, int rows, int columns,
                      std::vector<double> coefficients);

  /// Linear interpolation through (times[k], values.col(k)).
  static PiecewisePolynomial FirstOrderHold(const std::vector<double>& times,
                                            const Eigen::MatrixXd& values);
  /// Piecewise constant: values.col(k) on [times[k], times[k+1]).
  static PiecewisePolynomial ZeroOrderHold(const std::vector<double>& times,
                                           const Eigen::MatrixXd& values);
  /// Cubic Hermite through values with the given derivatives at the knots.
  static PiecewisePolynomial CubicHermite(const std::vector<double>& times,
                                          const Eigen::MatrixXd& values,
                                          const Eigen::MatrixXd& derivatives);

  int size() const override { return rows_; }
  void Eval(double t, int order, Eigen::Ref<Eigen::VectorXd> out) const override;
  std::vector<double> breaks() const override { return breaks_; }
  /// Number of polynomial pieces (breaks().size() - 1).
  int num_segments() const { return static_cast<int>(breaks_.size()) - 1; }

 private:
  void Check() const;
  int SegmentIndex(double t) const;

  std::vector<double> breaks_;
  int rows_ = 0;
  int columns_ = 0;                   // of every segment (shorter ones padded with zeros)
  std::vector<double> coefficients_;  // segment-major, then row, then column
};

/// The coefficients [c0, c1, c2, c3] of the cubic on [0, h] with value p0
/// and slope v0 at 0, p1 and v1 at h (cubic Hermite): c0 + c1 s + c2 s^2 +
/// c3 s^3.
std::array<double, 4> CubicHermiteCoefficients(double p0, double p1, double v0, double v1,
                                               double h);

}  // namespace armguard::systems
