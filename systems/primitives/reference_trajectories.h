#pragma once
/// @file
/// Reference trajectories for the arm's joints, as PiecewisePolynomials (use
/// them with TrajectorySource, which adds the one-period preview):
///
/// * MakePiecewiseLinearTrajectory: straight segments through knots
///   [t, q_1, ..., q_n];
/// * MakeCubicHermiteTrajectory: cubics through knots with velocities
///   [t, q_1, ..., q_n, v_1, ..., v_n];
/// * MakeStepTrajectory: piecewise constant values (a step at each knot);
/// * MakePaperReference: the paper's reference (51)-(52) (docs/method.md
///   section 6).
///
/// Sinusoids are SinusoidTrajectory (sinusoid_trajectory.h).

#include <Eigen/Core>

#include "armguard/systems/primitives/trajectory.h"

namespace armguard::systems {

/// What a piecewise-linear trajectory does outside its knots.
enum class KnotEnds {
  kHold,         ///< constant: the first knot's value before, the last one's after
  kExtrapolate,  ///< the first / last segment continues with its slope
};

/// Straight segments through `knots`, one knot per row [t, q_1, ..., q_n]
/// (at least 2 rows and 2 columns, strictly increasing finite times, finite
/// values). Throws std::invalid_argument naming the row and column.
PiecewisePolynomial MakePiecewiseLinearTrajectory(const Eigen::MatrixXd& knots,
                                                  KnotEnds ends = KnotEnds::kHold);

/// Cubic segments through knots with given velocities, one knot per row
/// [t, q_1, ..., q_n, v_1, ..., v_n] (at least 2 rows, an odd number >= 3
/// of columns; a recorded trajectory): position and velocity continuous,
/// each segment the cubic Hermite polynomial of its ends. Outside the
/// knots, kHold keeps the first / last position (at rest), kExtrapolate
/// continues the first / last cubic. Throws std::invalid_argument naming
/// the row and column.
PiecewisePolynomial MakeCubicHermiteTrajectory(const Eigen::MatrixXd& knots,
                                               KnotEnds ends = KnotEnds::kHold);

/// Piecewise constant: row k [t_k, q_1, ..., q_n] of `knots` holds from t_k
/// to t_{k+1}; the first row's value also holds before t_0, the last row's
/// after the last time. At least 1 row and 2 columns; times strictly
/// increasing. Throws std::invalid_argument naming the row and column.
PiecewisePolynomial MakeStepTrajectory(const Eigen::MatrixXd& knots);

/// The paper's reference (51)-(52):
///   q1d = -0.5 + 2 t,            q2d = 0.4 + 1.4 t             for t < 1.6,
///   q1d = 2.7 - (t - 1.6) / 2,   q2d = 2.64 - (t - 1.6) / 3    for t >= 1.6,
/// continuous in position, with a velocity kink at t = 1.6 s (breaks 0 and
/// 1.6; the second segment continues for ever, the first one before 0).
PiecewisePolynomial MakePaperReference();

}  // namespace armguard::systems
