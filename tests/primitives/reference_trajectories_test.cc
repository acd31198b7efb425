// The reference trajectories: values and derivatives against their
// definitions (and finite differences), ends, and validation messages.
#include "armguard/systems/primitives/reference_trajectories.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "armguard/systems/primitives/sinusoid_trajectory.h"
#include "armguard/systems/primitives/trajectory_source.h"

namespace armguard::systems {
namespace {

Eigen::VectorXd At(const Trajectory& trajectory, double t, int order) {
  Eigen::VectorXd out(trajectory.size());
  trajectory.Eval(t, order, out);
  return out;
}

TEST(PaperReferenceTest, MatchesEquations51And52) {
  const PiecewisePolynomial reference = MakePaperReference();
  ASSERT_EQ(reference.size(), 2);
  for (double t : {0.0, 0.3, 1.0, 1.59}) {
    const Eigen::VectorXd q = At(reference, t, 0);
    EXPECT_NEAR(q[0], -0.5 + 2.0 * t, 1e-14);  // (51)
    EXPECT_NEAR(q[1], 0.4 + 1.4 * t, 1e-14);
    const Eigen::VectorXd v = At(reference, t, 1);
    EXPECT_DOUBLE_EQ(v[0], 2.0);
    EXPECT_DOUBLE_EQ(v[1], 1.4);
    EXPECT_EQ(At(reference, t, 2).norm(), 0.0);
  }
  for (double t : {1.6, 2.0, 3.5, 4.0, 5.0}) {
    const Eigen::VectorXd q = At(reference, t, 0);
    EXPECT_NEAR(q[0], 2.7 - (t - 1.6) / 2.0, 1e-14);  // (52)
    EXPECT_NEAR(q[1], 2.64 - (t - 1.6) / 3.0, 1e-14);
    const Eigen::VectorXd v = At(reference, t, 1);
    EXPECT_DOUBLE_EQ(v[0], -0.5);
    EXPECT_NEAR(v[1], -1.0 / 3.0, 1e-15);
  }
  // Continuous at the kink; it leaves [-2 pi / 3, 2 pi / 3] and comes back
  // at t ~ 2.81 s (q1) and t ~ 3.24 s (q2) (docs/method.md section 6).
  EXPECT_NEAR(At(reference, 1.6 - 1e-12, 0)[0], 2.7, 1e-11);
  const double limit = 2.0 * std::numbers::pi / 3.0;
  EXPECT_NEAR(1.6 + 2.0 * (2.7 - limit), 2.81, 0.01);
  EXPECT_NEAR(1.6 + 3.0 * (2.64 - limit), 3.24, 0.01);
  EXPECT_GT(At(reference, 2.80, 0)[0], limit);
  EXPECT_LT(At(reference, 2.82, 0)[0], limit);
  EXPECT_GT(At(reference, 3.23, 0)[1], limit);
  EXPECT_LT(At(reference, 3.25, 0)[1], limit);
}

TEST(PiecewiseLinearTest, ThroughKnotsWithHeldOrExtrapolatedEnds) {
  Eigen::MatrixXd knots(3, 3);
  knots << 1.0, 0.0, 1.0,  //
      2.0, 1.0, 1.0,       //
      4.0, -1.0, 2.0;
  const PiecewisePolynomial held = MakePiecewiseLinearTrajectory(knots);
  EXPECT_NEAR(At(held, 1.5, 0)[0], 0.5, 1e-15);
  EXPECT_NEAR(At(held, 3.0, 0)[0], 0.0, 1e-15);
  EXPECT_NEAR(At(held, 3.0, 0)[1], 1.5, 1e-15);
  EXPECT_DOUBLE_EQ(At(held, 3.0, 1)[0], -1.0);
  // Held before the first and after the last knot, far beyond too.
  EXPECT_EQ(At(held, 0.0, 0)[0], 0.0);
  EXPECT_EQ(At(held, -100.0, 1)[0], 0.0);
  EXPECT_EQ(At(held, 100.0, 0)[0], -1.0);
  EXPECT_EQ(At(held, 100.0, 0)[1], 2.0);
  EXPECT_EQ(At(held, 100.0, 1)[1], 0.0);
  const PiecewisePolynomial extended = MakePiecewiseLinearTrajectory(knots, KnotEnds::kExtrapolate);
  EXPECT_NEAR(At(extended, 5.0, 0)[0], -2.0, 1e-14);
  EXPECT_NEAR(At(extended, 0.0, 0)[0], -1.0, 1e-14);
}

// Cubic Hermite through knots with velocities: each knot's position and
// velocity met, agreeing with PiecewisePolynomial::CubicHermite between the
// knots, a cubic reproduced exactly, held at rest outside.
TEST(CubicHermiteTest, MeetsEveryKnotsPositionAndVelocityAndHoldsOutside) {
  // q(t) = t^3 - t on one joint (a cubic: reproduced exactly), a line on
  // the other.
  const auto q = [](double t) { return t * t * t - t; };
  const auto v = [](double t) { return 3.0 * t * t - 1.0; };
  Eigen::MatrixXd knots(4, 5);
  const double times[] = {0.0, 0.3, 1.0, 1.6};
  for (int k = 0; k < 4; ++k) {
    const double t = times[k];
    knots.row(k) << t, q(t), 2.0 * t, v(t), 2.0;
  }
  const PiecewisePolynomial held = MakeCubicHermiteTrajectory(knots);
  for (double t = 0.0; t <= 1.6; t += 0.05) {
    EXPECT_NEAR(At(held, t, 0)[0], q(t), 1e-13) << t;
    EXPECT_NEAR(At(held, t, 1)[0], v(t), 1e-12) << t;
    EXPECT_NEAR(At(held, t, 2)[0], 6.0 * t, 1e-11) << t;
    EXPECT_NEAR(At(held, t, 0)[1], 2.0 * t, 1e-13) << t;
  }
  Eigen::MatrixXd values(2, 4), derivatives(2, 4);
  for (int k = 0; k < 4; ++k) {
    values.col(k) = knots.row(k).segment(1, 2).transpose();
    derivatives.col(k) = knots.row(k).segment(3, 2).transpose();
  }
  const PiecewisePolynomial reference = PiecewisePolynomial::CubicHermite(
      std::vector<double>(std::begin(times), std::end(times)), values, derivatives);
  for (double t = 0.01; t < 1.6; t += 0.07) {
    EXPECT_NEAR(At(held, t, 0)[0], At(reference, t, 0)[0], 1e-13) << t;
  }
  EXPECT_EQ(At(held, -5.0, 0)[0], q(0.0));
  EXPECT_EQ(At(held, -5.0, 1)[0], 0.0);
  EXPECT_EQ(At(held, 50.0, 0)[0], q(1.6));
  EXPECT_EQ(At(held, 50.0, 1)[1], 0.0);
  EXPECT_THROW(MakeCubicHermiteTrajectory(Eigen::MatrixXd::Zero(3, 4)), std::invalid_argument);
}

TEST(PiecewiseLinearTest, RejectsBadKnotsNamingTheEntry) {
  Eigen::MatrixXd knots(3, 2);
  knots << 0.0, 0.0,  //
      1.0, 1.0,       //
      1.0, 2.0;
  try {
    MakePiecewiseLinearTrajectory(knots);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("knots(2, 0) = 1"), std::string::npos) << error.what();
  }
  knots(2, 0) = 2.0;
  knots(1, 1) = std::nan("");
  EXPECT_THROW(MakePiecewiseLinearTrajectory(knots), std::invalid_argument);
  EXPECT_THROW(MakePiecewiseLinearTrajectory(Eigen::MatrixXd(1, 3)), std::invalid_argument);
}

TEST(StepTrajectoryTest, HoldsEachValueFromItsKnot) {
  Eigen::MatrixXd knots(3, 3);
  knots << 0.0, 0.0, 0.5,  //
      1.0, 2.0, -0.5,      //
      1.5, -1.0, 0.0;
  const PiecewisePolynomial steps = MakeStepTrajectory(knots);
  EXPECT_EQ(At(steps, -1.0, 0)[0], 0.0);
  EXPECT_EQ(At(steps, 0.99, 0)[1], 0.5);
  EXPECT_EQ(At(steps, 1.0, 0)[0], 2.0);
  EXPECT_EQ(At(steps, 1.2, 1)[0], 0.0);
  EXPECT_EQ(At(steps, 1.5, 0)[0], -1.0);
  EXPECT_EQ(At(steps, 50.0, 0)[0], -1.0);
  Eigen::MatrixXd single(1, 2);
  single << 3.0, 0.25;
  EXPECT_EQ(At(MakeStepTrajectory(single), 0.0, 0)[0], 0.25);
}

TEST(SinusoidTrajectoryTest, ValueAndDerivatives) {
  const SinusoidTrajectory sinusoid({{0.5, 0.8, 0.25, 0.3}, {-1.0, 0.2, 2.0, 0.0}});
  ASSERT_EQ(sinusoid.size(), 2);
  const double w0 = 2.0 * std::numbers::pi * 0.25;
  EXPECT_NEAR(At(sinusoid, 0.7, 0)[0], 0.5 + 0.8 * std::sin(w0 * 0.7 + 0.3), 1e-15);
  const double h = 1e-5;
  for (double t : {0.0, 0.4, 1.3}) {
    for (int order = 1; order <= 2; ++order) {
      const Eigen::VectorXd slope =
          (At(sinusoid, t + h, order - 1) - At(sinusoid, t - h, order - 1)) / (2.0 * h);
      const Eigen::VectorXd exact = At(sinusoid, t, order);
      EXPECT_NEAR(exact[0], slope[0], 1e-7 * (1.0 + std::abs(exact[0])));
      EXPECT_NEAR(exact[1], slope[1], 1e-6 * (1.0 + std::abs(exact[1])));
    }
  }
  EXPECT_THROW(SinusoidTrajectory({{0.0, -1.0, 1.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(SinusoidTrajectory({{0.0, 1.0, std::nan(""), 0.0}}), std::invalid_argument);
  EXPECT_THROW(SinusoidTrajectory({}), std::invalid_argument);
}

TEST(SinusoidTrajectoryTest, WorksWithTrajectorySourcePreview) {
  auto sinusoid = std::make_shared<SinusoidTrajectory>(
      std::vector<SinusoidComponent>{{0.0, 1.0, 1.0, 0.0}, {0.0, 1.0, 0.5, 0.0}});
  const TrajectorySource source(sinusoid, 0.01);
  auto context = source.CreateDefaultContext();
  context->SetTime(0.2);
  const Eigen::VectorXd& preview = source.EvalOutput(*context, source.get_preview_output());
  EXPECT_NEAR(preview[0], std::sin(2.0 * std::numbers::pi * 0.21), 1e-15);
  EXPECT_NEAR(preview[1], std::sin(std::numbers::pi * 0.21), 1e-15);
}

}  // namespace
}  // namespace armguard::systems
