// The integrators on raw OdeSystems, against closed-form solutions and
// published reference values. The Simulator-level tests live elsewhere.

#include "armguard/systems/analysis/integrator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace armguard::systems {
namespace {

constexpr IntegratorKind kAllKinds[] = {IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                                        IntegratorKind::kArkodeDormandPrince};

// Global-error factor K: every integrator keeps the largest error over the
// whole trajectory below K * tol, where the run used rtol = atol = tol and the
// solution is of order 1. Local error control does not bound the global
// error. CVODE's variable-order multistep methods accumulate a phase error on
// the oscillator that does not shrink in proportion to tol (at tol 1e-10 it
// is of order 10^3 tol over three periods), hence K = 3000 for both CVODE
// variants; the explicit Dormand-Prince pair with local extrapolation stays
// within a few tol, K = 10. Each run prints "[measure] ... max_error/tol=".
double GlobalErrorFactor(IntegratorKind kind) {
  return kind == IntegratorKind::kArkodeDormandPrince ? 10.0 : 3000.0;
}

std::unique_ptr<Integrator> Make(IntegratorKind kind, double rtol, double atol,
                                 double max_step = 0.0) {
  IntegratorSettings settings;
  settings.rtol = rtol;
  settings.atol = atol;
  settings.max_step = max_step;
  return MakeIntegrator(kind, settings);
}

// x'' = -w^2 x, x(0) = 1, x'(0) = 0: x = cos(w t), x' = -w sin(w t).
class HarmonicOscillator final : public OdeSystem {
 public:
  static constexpr double kOmega = 2.0;
  int state_size() const override { return 2; }
  void CalcDerivatives(double, const double* x, double* xdot) override {
    xdot[0] = x[1];
    xdot[1] = -kOmega * kOmega * x[0];
  }
  static std::array<double, 2> Exact(double t) {
    return {std::cos(kOmega * t), -kOmega * std::sin(kOmega * t)};
  }
};

// x' = -x, x(0) = 1: x = exp(-t).
class ExponentialDecay final : public OdeSystem {
 public:
  int state_size() const override { return 1; }
  void CalcDerivatives(double, const double* x, double* xdot) override { xdot[0] = -x[0]; }
  static std::array<double, 1> Exact(double t) { return {std::exp(-t)}; }
};

// Robertson's chemical kinetics, the classic stiff test problem.
class Robertson final : public OdeSystem {
 public:
  int state_size() const override { return 3; }
  void CalcDerivatives(double, const double* y, double* ydot) override {
    ydot[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
    ydot[2] = 3e7 * y[1] * y[1];
    ydot[1] = -ydot[0] - ydot[2];
  }
};

// A ball dropped from height h: y = h - g t^2 / 2. Root functions are all
// g_i = y with the given directions.
class FallingBall final : public OdeSystem {
 public:
  static constexpr double kGravity = 9.81;
  static constexpr double kHeight = 1.0;
  explicit FallingBall(std::vector<int> directions) : directions_(std::move(directions)) {}
  int state_size() const override { return 2; }
  void CalcDerivatives(double, const double* x, double* xdot) override {
    xdot[0] = x[1];
    xdot[1] = -kGravity;
  }
  int num_roots() const override { return static_cast<int>(directions_.size()); }
  void CalcRoots(double, const double* x, double* g) override {
    for (size_t i = 0; i < directions_.size(); ++i) g[i] = x[0];
  }
  int root_direction(int i) const override { return directions_[i]; }
  static double ImpactTime() { return std::sqrt(2.0 * kHeight / kGravity); }

 private:
  std::vector<int> directions_;
};

// Runs from 0 to t_end and returns max over every returned step and every
// component of |x - exact| / tol.
template <typename Problem>
double MaxErrorOverTol(Integrator& integrator, Problem& problem, double t_end, double tol) {
  const auto x0 = Problem::Exact(0.0);
  std::vector<double> x(x0.begin(), x0.end());
  integrator.Initialize(&problem, 0.0, x.data());
  double worst = 0.0;
  double t = 0.0;
  while (t < t_end) {
    const IntegratorStep step = integrator.Step(t_end, x.data());
    EXPECT_GT(step.time, t);
    t = step.time;
    const auto exact = Problem::Exact(t);
    for (size_t i = 0; i < exact.size(); ++i) {
      worst = std::max(worst, std::abs(x[i] - exact[i]) / tol);
    }
  }
  EXPECT_EQ(t, t_end);
  return worst;
}

class PerKind : public ::testing::TestWithParam<IntegratorKind> {};

INSTANTIATE_TEST_SUITE_P(AllIntegrators, PerKind, ::testing::ValuesIn(kAllKinds),
                         [](const auto& info) { return ToString(info.param); });

TEST_P(PerKind, HarmonicOscillatorGlobalErrorWithinFactorOfTolerance) {
  for (double tol : {1e-6, 1e-10}) {
    auto integrator = Make(GetParam(), tol, tol);
    HarmonicOscillator problem;
    // 10 s: a little over three periods.
    const double ratio = MaxErrorOverTol(*integrator, problem, 10.0, tol);
    const IntegratorStatistics stats = integrator->statistics();
    std::printf(
        "[measure] %s harmonic tol=%g max_error/tol=%.3g steps=%ld "
        "f_evals=%ld\n",
        integrator->name().c_str(), tol, ratio, stats.steps, stats.derivative_evaluations);
    RecordProperty("max_error_over_tol_" + std::to_string(tol), std::to_string(ratio));
    EXPECT_LT(ratio, GlobalErrorFactor(GetParam())) << integrator->name() << " tol " << tol;
    EXPECT_GT(stats.steps, 0);
    EXPECT_GE(stats.derivative_evaluations, stats.steps);
  }
}

TEST_P(PerKind, ExponentialDecayGlobalErrorWithinFactorOfTolerance) {
  for (double tol : {1e-6, 1e-10}) {
    auto integrator = Make(GetParam(), tol, tol);
    ExponentialDecay problem;
    const double ratio = MaxErrorOverTol(*integrator, problem, 10.0, tol);
    const IntegratorStatistics stats = integrator->statistics();
    std::printf(
        "[measure] %s decay tol=%g max_error/tol=%.3g steps=%ld "
        "f_evals=%ld\n",
        integrator->name().c_str(), tol, ratio, stats.steps, stats.derivative_evaluations);
    RecordProperty("max_error_over_tol_" + std::to_string(tol), std::to_string(ratio));
    EXPECT_LT(ratio, GlobalErrorFactor(GetParam())) << integrator->name() << " tol " << tol;
  }
}

// Tighter tolerance must give a smaller error: guards against a solver that
// ignores its tolerances but happens to be accurate on one problem.
TEST_P(PerKind, TighterToleranceGivesSmallerError) {
  double previous = std::numeric_limits<double>::infinity();
  for (double tol : {1e-4, 1e-7, 1e-10}) {
    auto integrator = Make(GetParam(), tol, tol);
    HarmonicOscillator problem;
    const double error = tol * MaxErrorOverTol(*integrator, problem, 10.0, tol);
    EXPECT_LT(error, previous) << integrator->name() << " tol " << tol;
    previous = error;
  }
}

// Stop times that are not representable sums land exactly (bit for bit),
// and a Step() to the current time returns at once without work.
TEST_P(PerKind, StopTimeIsHitExactly) {
  auto integrator = Make(GetParam(), 1e-8, 1e-10);
  HarmonicOscillator problem;
  std::array<double, 2> x = HarmonicOscillator::Exact(0.0);
  integrator->Initialize(&problem, 0.0, x.data());
  double t = 0.0;
  int stops_reached = 0;
  for (int k = 1; k <= 60; ++k) {
    // Mix of period-like stops (k * 0.1) and awkward ones (k / 3 * 0.1).
    const double t_stop = (k % 2 == 0) ? k * 0.1 : (k / 3.0) * 0.1 + 0.05;
    if (t_stop <= t) continue;
    int calls = 0;
    while (true) {
      const IntegratorStep step = integrator->Step(t_stop, x.data());
      ++calls;
      ASSERT_LE(step.time, t_stop);
      ASSERT_GT(step.time, t);
      t = step.time;
      if (step.reached_stop) {
        ASSERT_EQ(step.time, t_stop) << "bitwise at k = " << k;
        ++stops_reached;
        break;
      }
      ASSERT_LT(calls, 100000);
    }
    const auto exact = HarmonicOscillator::Exact(t);
    EXPECT_NEAR(x[0], exact[0], 1e-6);

    // Step to the current time: immediate, no work, same state.
    const IntegratorStatistics before = integrator->statistics();
    std::array<double, 2> again{};
    const IntegratorStep same = integrator->Step(t_stop, again.data());
    const IntegratorStatistics after = integrator->statistics();
    EXPECT_EQ(same.time, t_stop);
    EXPECT_TRUE(same.reached_stop);
    EXPECT_FALSE(same.root_found);
    EXPECT_EQ(again, x);
    EXPECT_EQ(after.steps, before.steps);
    EXPECT_EQ(after.derivative_evaluations, before.derivative_evaluations);
  }
  EXPECT_GT(stops_reached, 30);
}

// A stop time a single ulp after the (re)initialization time is reached
// exactly: CVODE/ARKODE cannot start over such a gap (CV_TOO_CLOSE).
TEST_P(PerKind, StopTimeOneUlpAheadOfStart) {
  auto integrator = Make(GetParam(), 1e-8, 1e-10);
  ExponentialDecay problem;
  const double t0 = 1.0;
  std::array<double, 1> x = {std::exp(-t0)};
  integrator->Initialize(&problem, t0, x.data());
  const double t1 = std::nextafter(t0, 2.0);
  IntegratorStep step = integrator->Step(t1, x.data());
  EXPECT_EQ(step.time, t1);
  EXPECT_TRUE(step.reached_stop);
  EXPECT_NEAR(x[0], std::exp(-t1), 1e-15);
  // And it keeps going normally afterwards, also after a Reinitialize.
  while (!step.reached_stop || step.time < 2.0) step = integrator->Step(2.0, x.data());
  EXPECT_EQ(step.time, 2.0);
  EXPECT_NEAR(x[0], std::exp(-2.0), 1e-7);
  integrator->Reinitialize(2.0, x.data());
  const double t2 = std::nextafter(2.0, 3.0);
  step = integrator->Step(t2, x.data());
  EXPECT_EQ(step.time, t2);
}

// Stop times a few ulps to a few thousand ulps after a fresh start, at
// several magnitudes of t (near t = 0 down to denormal gaps): the time is
// hit exactly and the state stays within the tolerance (rtol 1e-8,
// atol 1e-10 here; the time grid itself is only resolved to ulp(t)).
TEST_P(PerKind, TinyStopGapsAfterStart) {
  struct Start {
    double t0;
    std::vector<double> gaps;
  };
  const double ulp1 = std::nextafter(1.0, 2.0) - 1.0;
  const double ulp1000 = std::nextafter(1000.0, 2000.0) - 1000.0;
  const std::vector<Start> starts = {
      {0.0, {5e-324, 1e-300, 1e-160, 1e-100, 1e-20}},
      {1.0, {ulp1, 2 * ulp1, 5 * ulp1, 100 * ulp1, 10000 * ulp1}},
      {1000.0, {ulp1000, 3 * ulp1000, 20 * ulp1000, 200 * ulp1000, 10000 * ulp1000}},
  };
  for (const Start& start : starts) {
    for (double gap : start.gaps) {
      auto integrator = Make(GetParam(), 1e-8, 1e-10);
      ExponentialDecay problem;
      std::array<double, 1> x = {1.0};
      integrator->Initialize(&problem, start.t0, x.data());
      const double t_stop = start.t0 + gap;
      IntegratorStep step;
      int calls = 0;
      do {
        step = integrator->Step(t_stop, x.data());
      } while (!step.reached_stop && ++calls < 100);
      EXPECT_EQ(step.time, t_stop) << "t0 " << start.t0 << " gap " << gap;
      EXPECT_NEAR(x[0], std::exp(-(t_stop - start.t0)), 1e-10)
          << "t0 " << start.t0 << " gap " << gap;
      do {
        step = integrator->Step(start.t0 + 1.0, x.data());
      } while (!step.reached_stop);
      EXPECT_NEAR(x[0], std::exp(-1.0), 1e-7) << "t0 " << start.t0 << " gap " << gap;
    }
  }
}

TEST_P(PerKind, StopTimeBeforeCurrentTimeIsRejected) {
  auto integrator = Make(GetParam(), 1e-8, 1e-10);
  ExponentialDecay problem;
  std::array<double, 1> x = {1.0};
  integrator->Initialize(&problem, 0.0, x.data());
  while (!integrator->Step(1.0, x.data()).reached_stop) {
  }
  try {
    integrator->Step(0.5, x.data());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(integrator->name()), std::string::npos) << message;
    EXPECT_NE(message.find("t_stop = 0.5"), std::string::npos) << message;
  }
}

TEST_P(PerKind, MaxStepIsRespected) {
  const double max_step = 0.01;
  auto integrator = Make(GetParam(), 1e-6, 1e-6, max_step);
  HarmonicOscillator problem;
  std::array<double, 2> x = HarmonicOscillator::Exact(0.0);
  integrator->Initialize(&problem, 0.0, x.data());
  double t = 0.0;
  double largest = 0.0;
  while (t < 5.0) {
    const IntegratorStep step = integrator->Step(5.0, x.data());
    largest = std::max(largest, step.time - t);
    t = step.time;
  }
  // The solver clamps h to max_step; t_{k+1} - t_k may differ by rounding.
  EXPECT_LE(largest, max_step * (1.0 + 1e-12));
  EXPECT_GE(integrator->statistics().steps, 500);
  // Without the limit the same run takes far fewer, larger steps.
  auto free_running = Make(GetParam(), 1e-6, 1e-6);
  HarmonicOscillator other;
  MaxErrorOverTol(*free_running, other, 5.0, 1e-6);
  EXPECT_LT(free_running->statistics().steps, 500);
}

// Root finding: the ball reaches y = 0 at sqrt(2h/g). Roots: falling-only,
// rising-only and either direction, all on the same function.
TEST_P(PerKind, FallingBallRootLocatedAndDirectionsRespected) {
  auto integrator = Make(GetParam(), 1e-10, 1e-12);
  FallingBall ball({-1, +1, 0});
  std::array<double, 2> x = {FallingBall::kHeight, 0.0};
  integrator->Initialize(&ball, 0.0, x.data());
  const double t_end = 1.0;
  std::vector<double> root_times;
  std::vector<std::array<int, 3>> root_flags;
  IntegratorStep step;
  do {
    step = integrator->Step(t_end, x.data());
    if (step.root_found) {
      root_times.push_back(step.time);
      std::array<int, 3> flags{};
      integrator->GetRootFlags(flags.data());
      root_flags.push_back(flags);
      EXPECT_NEAR(x[0], 0.0, 1e-9);
    }
  } while (!step.reached_stop);
  ASSERT_EQ(root_times.size(), 1u);
  const double error = std::abs(root_times[0] - FallingBall::ImpactTime());
  std::printf("[measure] %s falling-ball root time error = %.3g s\n", integrator->name().c_str(),
              error);
  EXPECT_LT(error, 1e-9);
  // Falling crossing: root 0 (falling) and root 2 (either) fire with -1;
  // root 1 (rising only) does not.
  EXPECT_EQ(root_flags[0], (std::array<int, 3>{-1, 0, -1}));
  EXPECT_GT(integrator->statistics().root_evaluations, 0);
  EXPECT_NEAR(x[0], FallingBall::kHeight - 0.5 * FallingBall::kGravity, 1e-8);
}

TEST_P(PerKind, RisingOnlyRootIgnoresFallingCrossing) {
  auto integrator = Make(GetParam(), 1e-10, 1e-12);
  FallingBall ball({+1});
  std::array<double, 2> x = {FallingBall::kHeight, 0.0};
  integrator->Initialize(&ball, 0.0, x.data());
  IntegratorStep step;
  do {
    step = integrator->Step(1.0, x.data());
    EXPECT_FALSE(step.root_found) << "at t = " << step.time;
  } while (!step.reached_stop);
  EXPECT_LT(x[0], 0.0);  // it did cross
}

// Right after a root the solver has usually stepped past it; a stop time
// between the root and the solver's internal time must still be reached
// exactly and accurately.
TEST_P(PerKind, StopTimeJustAfterRoot) {
  auto integrator = Make(GetParam(), 1e-10, 1e-12);
  FallingBall ball({-1});
  std::array<double, 2> x = {FallingBall::kHeight, 0.0};
  integrator->Initialize(&ball, 0.0, x.data());
  IntegratorStep step;
  do {
    step = integrator->Step(1.0, x.data());
  } while (!step.root_found && !step.reached_stop);
  ASSERT_TRUE(step.root_found);
  const double t_stop = step.time + 1e-6;
  do {
    step = integrator->Step(t_stop, x.data());
  } while (!step.reached_stop);
  EXPECT_EQ(step.time, t_stop);
  EXPECT_NEAR(x[0], FallingBall::kHeight - 0.5 * FallingBall::kGravity * t_stop * t_stop, 1e-9);
  do {
    step = integrator->Step(1.0, x.data());
  } while (!step.reached_stop);
  EXPECT_EQ(step.time, 1.0);
  EXPECT_NEAR(x[0], FallingBall::kHeight - 0.5 * FallingBall::kGravity, 1e-8);
}

// Bouncing ball, coefficient of restitution e: impacts at
// t_1 = sqrt(2h/g), t_{k+1} = t_k + 2 e^k v_1 / g with v_1 = g t_1.
// Each impact resets the velocity and Reinitialize()s the solver.
TEST_P(PerKind, BouncingBallReinitializeKeepsWorkingAndStatisticsCumulative) {
  constexpr double kRestitution = 0.8;
  constexpr int kBounces = 6;
  auto integrator = Make(GetParam(), 1e-10, 1e-12);
  FallingBall ball({-1});
  std::array<double, 2> x = {FallingBall::kHeight, 0.0};
  integrator->Initialize(&ball, 0.0, x.data());
  const double v1 = FallingBall::kGravity * FallingBall::ImpactTime();
  double expected_impact = FallingBall::ImpactTime();
  double worst_error = 0.0;
  long steps_so_far = 0;
  long roots_so_far = 0;
  for (int bounce = 0; bounce < kBounces; ++bounce) {
    IntegratorStep step;
    do {
      step = integrator->Step(10.0, x.data());
    } while (!step.root_found && !step.reached_stop);
    ASSERT_TRUE(step.root_found) << "bounce " << bounce;
    worst_error = std::max(worst_error, std::abs(step.time - expected_impact));
    EXPECT_NEAR(step.time, expected_impact, 1e-9) << "bounce " << bounce;

    const IntegratorStatistics before = integrator->statistics();
    EXPECT_GT(before.steps, steps_so_far);
    EXPECT_GT(before.root_evaluations, roots_so_far);
    x[0] = 0.0;
    x[1] = -kRestitution * x[1];
    integrator->Reinitialize(step.time, x.data());
    const IntegratorStatistics after = integrator->statistics();
    EXPECT_EQ(after.steps, before.steps) << "counters must survive the reset";
    EXPECT_EQ(after.derivative_evaluations, before.derivative_evaluations);
    EXPECT_EQ(after.root_evaluations, before.root_evaluations);
    EXPECT_EQ(after.reinitializations, bounce + 1);
    steps_so_far = after.steps;
    roots_so_far = after.root_evaluations;
    expected_impact += 2.0 * std::pow(kRestitution, bounce + 1) * v1 / FallingBall::kGravity;
  }
  std::printf(
      "[measure] %s bouncing ball worst impact-time error over %d "
      "impacts = %.3g s, steps = %ld\n",
      integrator->name().c_str(), kBounces, worst_error, integrator->statistics().steps);
}

// The interpolant inside the last step is the solution to the tolerance;
// outside the last step there is none.
TEST_P(PerKind, DenseStateInsideTheLastStep) {
  auto integrator = Make(GetParam(), 1e-9, 1e-9);
  HarmonicOscillator oscillator;
  std::array<double, 2> x = {1.0, 0.0};
  integrator->Initialize(&oscillator, 0.0, x.data());
  double start = 0.0, worst = 0.0;
  while (start < 2.0) {
    const IntegratorStep step = integrator->Step(2.0, x.data());
    for (int k = 0; k <= 8; ++k) {
      const double t = start + (step.time - start) * k / 8.0;
      std::array<double, 2> dense{};
      integrator->CalcDenseState(t, dense.data());
      const auto exact = HarmonicOscillator::Exact(t);
      worst = std::max({worst, std::abs(dense[0] - exact[0]), std::abs(dense[1] - exact[1])});
    }
    std::array<double, 2> end{};
    integrator->CalcDenseState(step.time, end.data());
    EXPECT_EQ(end, x);
    EXPECT_THROW(integrator->CalcDenseState(step.time + 1e-3, end.data()), std::invalid_argument);
    if (start > 0.0) {
      EXPECT_THROW(integrator->CalcDenseState(0.5 * start, end.data()), std::invalid_argument);
    }
    start = step.time;
  }
  std::printf("[measure] %s interpolant on the oscillator: max error %.3g at tol 1e-9\n",
              integrator->name().c_str(), worst);
  EXPECT_LT(worst, GlobalErrorFactor(GetParam()) * 1e-9);
}

// The statistics count every evaluation of f, also across restarts (CVODE
// BDF's difference-quotient Jacobian included): against the OdeSystem's own
// count of its calls.
class CountingDecay final : public OdeSystem {
 public:
  int state_size() const override { return 1; }
  void CalcDerivatives(double, const double* x, double* xdot) override {
    ++calls;
    xdot[0] = -x[0];
  }
  long calls = 0;
};

TEST_P(PerKind, DerivativeEvaluationsCountedAcrossRestarts) {
  auto integrator = Make(GetParam(), 1e-8, 1e-10);
  CountingDecay decay;
  std::array<double, 1> x = {1.0};
  integrator->Initialize(&decay, 0.0, x.data());
  for (int k = 1; k <= 50; ++k) {
    const double stop = 0.02 * k;
    while (!integrator->Step(stop, x.data()).reached_stop) {
    }
    integrator->Reinitialize(stop, x.data());
    ASSERT_EQ(integrator->statistics().derivative_evaluations, decay.calls) << "period " << k;
  }
  std::printf("[measure] %s: %ld evaluations of f over 50 restarts\n", integrator->name().c_str(),
              decay.calls);
}

// A controller sample restarts the solver every period (the simulator
// reinitializes after every discrete update). Where the step bound, not the
// error test, sets the step, a restart must not add steps: 10 per period of
// 10 ms at steps of at most 1 ms. (CVODE's own estimate of a first step
// after CVodeReInit is 1000 times smaller here; cvode_integrator.cc starts
// from the step chosen after the previous restart instead.)
TEST_P(PerKind, RestartEveryPeriodCostsNoExtraSteps) {
  constexpr double kPeriod = 0.01, kMaxStep = 1e-3;
  constexpr int kPeriods = 100;
  auto integrator = Make(GetParam(), 1e-4, 1e-10, kMaxStep);
  ExponentialDecay decay;
  std::array<double, 1> x = {1.0};
  integrator->Initialize(&decay, 0.0, x.data());
  long most_steps = 0;
  for (int k = 1; k <= kPeriods; ++k) {
    const long before = integrator->statistics().steps;
    const double stop = k * kPeriod;
    while (!integrator->Step(stop, x.data()).reached_stop) {
    }
    if (k > 1) most_steps = std::max(most_steps, integrator->statistics().steps - before);
    integrator->Reinitialize(stop, x.data());
  }
  std::printf(
      "[measure] %s restarted every %g s: at most %ld steps per period after the first, "
      "error at t = 1 %.3g\n",
      integrator->name().c_str(), kPeriod, most_steps,
      std::abs(x[0] - ExponentialDecay::Exact(1.0)[0]));
  EXPECT_EQ(most_steps, static_cast<long>(std::lround(kPeriod / kMaxStep)));
  // Each restart drops CVODE to order 1; 1000 such steps of local error
  // about h^2/2 |x''| add up to some 2e-4.
  EXPECT_NEAR(x[0], ExponentialDecay::Exact(1.0)[0], 1e-3);
}

// Robertson at t = 40 against the standard reference solution (e.g.
// Hindmarsh's CVODE documentation / Hairer-Wanner, 10 significant digits).
constexpr std::array<double, 3> kRobertsonAt40 = {0.7158270687, 9.185534764e-6, 0.2841637457};

struct RobertsonRun {
  std::array<double, 3> y{};
  IntegratorStatistics stats;
  double worst_relative_error = 0.0;
};

RobertsonRun RunRobertson(IntegratorKind kind, double rtol, double atol) {
  IntegratorSettings settings;
  settings.rtol = rtol;
  settings.atol = atol;
  auto integrator = MakeIntegrator(kind, settings);
  Robertson problem;
  RobertsonRun run;
  run.y = {1.0, 0.0, 0.0};
  integrator->Initialize(&problem, 0.0, run.y.data());
  while (!integrator->Step(40.0, run.y.data()).reached_stop) {
  }
  run.stats = integrator->statistics();
  for (int i = 0; i < 3; ++i) {
    run.worst_relative_error = std::max(run.worst_relative_error,
                                        std::abs(run.y[i] - kRobertsonAt40[i]) / kRobertsonAt40[i]);
  }
  return run;
}

TEST(RobertsonTest, BdfMatchesReferenceAtT40) {
  // Relative error per component below 1e-6; the reference carries 10 digits.
  const RobertsonRun run = RunRobertson(IntegratorKind::kCvodeBdf, 1e-8, 1e-14);
  std::printf(
      "[measure] cvode_bdf robertson rtol=1e-8 atol=1e-14: y = %.10g "
      "%.10g %.10g, worst relative error %.3g, steps %ld, f_evals %ld\n",
      run.y[0], run.y[1], run.y[2], run.worst_relative_error, run.stats.steps,
      run.stats.derivative_evaluations);
  EXPECT_LT(run.worst_relative_error, 1e-6);
  // A stiff solver needs few steps here; explicit methods need 10^4 or more.
  EXPECT_LT(run.stats.steps, 5000);
}

// Adams (fixed point) and Dormand-Prince are not meant for stiff problems;
// they must still either be right or fail with a clear error. Their step
// counts are recorded, not asserted.
TEST(RobertsonTest, NonStiffSolversAreCorrectOrFailClearly) {
  const RobertsonRun bdf = RunRobertson(IntegratorKind::kCvodeBdf, 1e-8, 1e-14);
  for (IntegratorKind kind : {IntegratorKind::kCvodeAdams, IntegratorKind::kArkodeDormandPrince}) {
    try {
      const RobertsonRun run = RunRobertson(kind, 1e-8, 1e-14);
      std::printf(
          "[measure] %s robertson: worst relative error %.3g, steps "
          "%ld (BDF: %ld), f_evals %ld (BDF: %ld)\n",
          ToString(kind).c_str(), run.worst_relative_error, run.stats.steps, bdf.stats.steps,
          run.stats.derivative_evaluations, bdf.stats.derivative_evaluations);
      RecordProperty(ToString(kind) + "_robertson_steps", std::to_string(run.stats.steps));
      EXPECT_LT(run.worst_relative_error, 1e-5) << ToString(kind);
    } catch (const std::runtime_error& e) {
      const std::string message = e.what();
      std::printf("[measure] %s robertson failed: %s\n", ToString(kind).c_str(), message.c_str());
      EXPECT_NE(message.find(ToString(kind)), std::string::npos) << message;
      EXPECT_NE(message.find("t = "), std::string::npos) << message;
    }
  }
}

TEST(IntegratorSettingsTest, BadSettingsNameTheSettingValueAndRange) {
  struct Case {
    const char* setting;
    IntegratorSettings settings;
    const char* value_text;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto with = [](auto edit) {
    IntegratorSettings s;
    edit(s);
    return s;
  };
  const std::vector<Case> cases = {
      {"rtol", with([](auto& s) { s.rtol = 0.0; }), "= 0 "},
      {"rtol", with([](auto& s) { s.rtol = -1e-6; }), "= -9.99"},
      {"rtol", with([&](auto& s) { s.rtol = nan; }), "nan"},
      {"rtol", with([&](auto& s) { s.rtol = inf; }), "inf"},
      {"atol", with([](auto& s) { s.atol = 0.0; }), "= 0 "},
      {"atol", with([](auto& s) { s.atol = -2.0; }), "= -2 "},
      {"atol", with([&](auto& s) { s.atol = nan; }), "nan"},
      {"max_step", with([](auto& s) { s.max_step = -0.5; }), "= -0.5 "},
      {"max_step", with([&](auto& s) { s.max_step = nan; }), "nan"},
      {"max_steps_per_call", with([](auto& s) { s.max_steps_per_call = 0; }), "= 0 "},
      {"max_steps_per_call", with([](auto& s) { s.max_steps_per_call = -3; }), "= -3 "},
  };
  for (IntegratorKind kind : kAllKinds) {
    for (const Case& c : cases) {
      try {
        MakeIntegrator(kind, c.settings);
        ADD_FAILURE() << c.setting << " " << c.value_text << " was accepted";
      } catch (const std::invalid_argument& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find(std::string(c.setting) + " ="), std::string::npos) << message;
        EXPECT_NE(message.find(c.value_text), std::string::npos) << message;
        EXPECT_NE(message.find("accepted"), std::string::npos) << message;
      }
    }
  }
  // The edges that are accepted.
  IntegratorSettings unlimited;
  unlimited.max_step = inf;
  EXPECT_NO_THROW(MakeIntegrator(IntegratorKind::kCvodeBdf, unlimited));
  unlimited.max_step = 0.0;
  unlimited.max_steps_per_call = 1;
  EXPECT_NO_THROW(MakeIntegrator(IntegratorKind::kArkodeDormandPrince, unlimited));
}

TEST(IntegratorKindTest, NamesRoundTripAndUnknownNameListsAccepted) {
  EXPECT_EQ(ToString(IntegratorKind::kCvodeBdf), "cvode_bdf");
  EXPECT_EQ(ToString(IntegratorKind::kCvodeAdams), "cvode_adams");
  EXPECT_EQ(ToString(IntegratorKind::kArkodeDormandPrince), "arkode_dp5");
  for (IntegratorKind kind : kAllKinds) {
    EXPECT_EQ(IntegratorKindFromString(ToString(kind)), kind);
    EXPECT_EQ(MakeIntegrator(kind, IntegratorSettings{})->name(), ToString(kind));
  }
  try {
    IntegratorKindFromString("rk4");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    for (const char* accepted : {"rk4", "cvode_bdf", "cvode_adams", "arkode_dp5"}) {
      EXPECT_NE(message.find(accepted), std::string::npos) << message;
    }
  }
}

// NaN derivatives from the start: the solver fails, and the error names the
// integrator, the time and the SUNDIALS flag, with SUNDIALS' own message.
class NanEverywhere final : public OdeSystem {
 public:
  int state_size() const override { return 1; }
  void CalcDerivatives(double, const double*, double* xdot) override {
    xdot[0] = std::numeric_limits<double>::quiet_NaN();
  }
};

TEST_P(PerKind, SolverFailureNamesIntegratorTimeAndFlag) {
  auto integrator = Make(GetParam(), 1e-8, 1e-10);
  NanEverywhere problem;
  std::array<double, 1> x = {0.0};
  integrator->Initialize(&problem, 0.0, x.data());
  try {
    for (int i = 0; i < 1000; ++i) {
      if (integrator->Step(1.0, x.data()).reached_stop) break;
    }
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    std::printf("[message] %s\n", message.c_str());
    EXPECT_EQ(message.rfind(integrator->name() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find("failed at t = "), std::string::npos) << message;
    const bool names_flag = message.find(" with CV_") != std::string::npos ||
                            message.find(" with ARK_") != std::string::npos;
    EXPECT_TRUE(names_flag) << message;
    // SUNDIALS' explanation follows the flag.
    EXPECT_NE(message.find("failed repeatedly"), std::string::npos) << message;
  }
}

// NaN beyond t = 0.5: the solvers shrink the step toward 0.5 until t + h == t
// and would go on forever; Step() reports the stall at once.
class NanAfterHalf final : public OdeSystem {
 public:
  int state_size() const override { return 1; }
  void CalcDerivatives(double t, const double*, double* xdot) override {
    xdot[0] = t < 0.5 ? 1.0 : std::numeric_limits<double>::quiet_NaN();
  }
};

TEST_P(PerKind, StalledStepReportsNoProgress) {
  auto integrator = Make(GetParam(), 1e-8, 1e-10);
  NanAfterHalf problem;
  std::array<double, 1> x = {0.0};
  integrator->Initialize(&problem, 0.0, x.data());
  try {
    for (int i = 0; i < 100000; ++i) {
      if (integrator->Step(1.0, x.data()).reached_stop) break;
    }
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    std::printf("[message] %s\n", message.c_str());
    EXPECT_EQ(message.rfind(integrator->name() + ": no progress at t = 0.4999", 0), 0u) << message;
    EXPECT_LT(integrator->statistics().steps, 1000);
  }
}

TEST_P(PerKind, TooMuchWorkNamesLimit) {
  IntegratorSettings settings;
  settings.max_steps_per_call = 20;
  auto integrator = MakeIntegrator(GetParam(), settings);
  HarmonicOscillator problem;
  std::array<double, 2> x = HarmonicOscillator::Exact(0.0);
  integrator->Initialize(&problem, 0.0, x.data());
  try {
    for (int i = 0; i < 1000; ++i) {
      if (integrator->Step(100.0, x.data()).reached_stop) break;
    }
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(integrator->name()), std::string::npos) << message;
    EXPECT_NE(message.find("max_steps_per_call = 20"), std::string::npos) << message;
    EXPECT_EQ(integrator->statistics().steps, 20);
  }
}

// An exception thrown by the OdeSystem crosses the C solver intact.
class ThrowsAfterHalf final : public OdeSystem {
 public:
  int state_size() const override { return 1; }
  void CalcDerivatives(double t, const double*, double* xdot) override {
    if (t > 0.5) throw std::domain_error("model left its domain");
    xdot[0] = 1.0;
  }
};

TEST_P(PerKind, CallbackExceptionPropagates) {
  auto integrator = Make(GetParam(), 1e-8, 1e-10);
  ThrowsAfterHalf problem;
  std::array<double, 1> x = {0.0};
  integrator->Initialize(&problem, 0.0, x.data());
  EXPECT_THROW(
      {
        for (int i = 0; i < 100000; ++i) {
          if (integrator->Step(1.0, x.data()).reached_stop) break;
        }
      },
      std::domain_error);
}

TEST_P(PerKind, BadOdeSystemRejectedAtInitialize) {
  auto integrator = MakeIntegrator(GetParam(), IntegratorSettings{});
  FallingBall bad_direction({-1, 2});
  std::array<double, 2> x = {1.0, 0.0};
  try {
    integrator->Initialize(&bad_direction, 0.0, x.data());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("root_direction(1) is 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(integrator->Initialize(nullptr, 0.0, x.data()), std::invalid_argument);
}

}  // namespace
}  // namespace armguard::systems
