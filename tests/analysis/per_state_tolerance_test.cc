// IntegratorSettings::atol_per_state on every integrator: it reaches the
// error control (one state's tolerance changes that state's accuracy against
// a closed form, also across Reinitialize()), an all-equal vector is the
// scalar atol bit for bit, and bad vectors are refused with messages naming
// the entry, its value and what is accepted. That stepping with a vector
// allocates nothing is in integrator_allocation_test.cc.
//
// Each check here fails when the vector is ignored (the solvers given the
// scalar atol instead): the runs that use a vector set the scalar atol to a
// value the vector contradicts.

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

#include "armguard/systems/analysis/integrator.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/leaf_system.h"

namespace armguard::systems {
namespace {

// Two uncoupled oscillators of very different sizes: [x, x'] with amplitude
// 1 and frequency 1, [z, z'] with amplitude 1e-6 and frequency 3 (so that
// its steps are not those of the large one). With rtol = atol = 1e-6 the
// small oscillator is below the absolute tolerance everywhere: the solver
// may get it wrong by about its own size.
class LargeAndSmallOscillators final : public OdeSystem {
 public:
  static constexpr double kSmallAmplitude = 1e-6;
  static constexpr double kSmallOmega = 3.0;
  int state_size() const override { return 4; }
  void CalcDerivatives(double, const double* x, double* xdot) override {
    xdot[0] = x[1];
    xdot[1] = -x[0];
    xdot[2] = x[3];
    xdot[3] = -kSmallOmega * kSmallOmega * x[2];
  }
  static std::array<double, 4> Exact(double t) {
    return {std::cos(t), -std::sin(t), kSmallAmplitude * std::cos(kSmallOmega * t),
            -kSmallAmplitude * kSmallOmega * std::sin(kSmallOmega * t)};
  }
};

struct OscillatorRun {
  double large_error = 0.0;  // the largest error of x over the steps
  double small_error = 0.0;  // the largest error of z over the steps
  long steps = 0;
};

// Integrates to t = 10 with a restart at t = 5 from the state reached there
// (the tolerances must survive Reinitialize()).
OscillatorRun RunOscillators(IntegratorKind kind, const IntegratorSettings& settings) {
  auto integrator = MakeIntegrator(kind, settings);
  LargeAndSmallOscillators problem;
  std::array<double, 4> x = LargeAndSmallOscillators::Exact(0.0);
  integrator->Initialize(&problem, 0.0, x.data());
  OscillatorRun run;
  for (double stop : {5.0, 10.0}) {
    IntegratorStep step;
    do {
      step = integrator->Step(stop, x.data());
      const std::array<double, 4> exact = LargeAndSmallOscillators::Exact(step.time);
      run.large_error = std::max(run.large_error, std::abs(x[0] - exact[0]));
      run.small_error = std::max(run.small_error, std::abs(x[2] - exact[2]));
    } while (!step.reached_stop);
    if (stop == 5.0) integrator->Reinitialize(step.time, x.data());
  }
  run.steps = integrator->statistics().steps;
  return run;
}

class PerKind : public testing::TestWithParam<IntegratorKind> {};

INSTANTIATE_TEST_SUITE_P(AllIntegrators, PerKind,
                         testing::Values(IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                                         IntegratorKind::kArkodeDormandPrince),
                         [](const testing::TestParamInfo<IntegratorKind>& info) {
                           return ToString(info.param);
                         });

// The scalar atol 1e-6 suits the large oscillator and not the small one; a
// vector that tightens the small one's entries to 1e-12 must make it
// accurate relative to its size and cost more steps, while the large one
// stays within what rtol = atol = 1e-6 gives it.
TEST_P(PerKind, TighterEntryMakesThatStateAccurate) {
  IntegratorSettings scalar;
  scalar.rtol = 1e-6;
  scalar.atol = 1e-6;
  IntegratorSettings per_state = scalar;  // atol stays 1e-6: only the vector differs
  per_state.atol_per_state = {1e-6, 1e-6, 1e-12, 1e-12};
  const OscillatorRun loose = RunOscillators(GetParam(), scalar);
  const OscillatorRun tight = RunOscillators(GetParam(), per_state);
  const double amplitude = LargeAndSmallOscillators::kSmallAmplitude;
  std::printf(
      "[measure] %s small-oscillator error / amplitude: scalar atol %.3g, per-state %.3g; "
      "large error %.3g / %.3g; steps %ld / %ld\n",
      ToString(GetParam()).c_str(), loose.small_error / amplitude, tight.small_error / amplitude,
      loose.large_error, tight.large_error, loose.steps, tight.steps);
  // With the vector, the small state is controlled to about rtol of its size
  // (1e-12 absolute is 1e-6 of 1e-6), as the large one is of its own.
  EXPECT_LT(tight.small_error / amplitude, 1e-3);
  // Measured: the scalar run leaves the small state 70 (BDF) to 2e4 (Adams)
  // times less accurate; asserting 10x leaves room for other versions.
  EXPECT_LT(tight.small_error * 10.0, loose.small_error);
  EXPECT_GT(tight.steps, loose.steps);
  EXPECT_LT(tight.large_error, 1e-3);
}

// The other direction: loosening the small state's entries (1e-12 -> 1e-6)
// under a tight scalar atol saves steps and costs that state's accuracy.
TEST_P(PerKind, LooserEntrySavesStepsAndCostsThatStatesAccuracy) {
  IntegratorSettings scalar;
  scalar.rtol = 1e-6;
  scalar.atol = 1e-12;
  IntegratorSettings per_state = scalar;
  per_state.atol_per_state = {1e-12, 1e-12, 1e-6, 1e-6};
  const OscillatorRun tight = RunOscillators(GetParam(), scalar);
  const OscillatorRun loose = RunOscillators(GetParam(), per_state);
  std::printf("[measure] %s loosened small oscillator: error %.3g -> %.3g, steps %ld -> %ld\n",
              ToString(GetParam()).c_str(), tight.small_error, loose.small_error, tight.steps,
              loose.steps);
  EXPECT_LT(loose.steps, tight.steps);
  EXPECT_GT(loose.small_error, 10.0 * tight.small_error);
}

// An all-equal vector is the scalar: the same error weights, so the same
// steps, bit for bit. The vector run's scalar atol is set far off, so a
// vector that did not reach the solver would show.
TEST_P(PerKind, AllEqualVectorIsTheScalarBitForBit) {
  IntegratorSettings scalar;
  scalar.rtol = 1e-7;
  scalar.atol = 1e-9;
  IntegratorSettings vector = scalar;
  vector.atol = 1e-3;
  vector.atol_per_state.assign(4, 1e-9);
  auto a = MakeIntegrator(GetParam(), scalar);
  auto b = MakeIntegrator(GetParam(), vector);
  LargeAndSmallOscillators problem_a;
  LargeAndSmallOscillators problem_b;
  std::array<double, 4> xa = LargeAndSmallOscillators::Exact(0.0);
  std::array<double, 4> xb = xa;
  a->Initialize(&problem_a, 0.0, xa.data());
  b->Initialize(&problem_b, 0.0, xb.data());
  int steps = 0;
  for (double stop : {2.5, 6.0}) {
    IntegratorStep step_a;
    do {
      step_a = a->Step(stop, xa.data());
      const IntegratorStep step_b = b->Step(stop, xb.data());
      ASSERT_EQ(step_a.time, step_b.time) << "step " << steps;
      ASSERT_EQ(xa, xb) << "step " << steps;
      ++steps;
    } while (!step_a.reached_stop);
    a->Reinitialize(step_a.time, xa.data());
    b->Reinitialize(step_a.time, xb.data());
  }
  EXPECT_GT(steps, 20);
  EXPECT_EQ(a->statistics().steps, b->statistics().steps);
  EXPECT_EQ(a->statistics().derivative_evaluations, b->statistics().derivative_evaluations);
  EXPECT_EQ(a->statistics().error_test_failures, b->statistics().error_test_failures);
}

// Bad entries are refused when the integrator is made (their number is
// checked at Initialize()), naming the entry, its value and what is accepted.
TEST(AtolPerStateValidationTest, BadEntryNamesIndexValueAndAccepted) {
  struct Case {
    std::vector<double> atol_per_state;
    const char* expected;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Case> cases = {
      {{1e-8, 0.0, 1e-6}, "IntegratorSettings.atol_per_state[1] = 0 is invalid"},
      {{1e-8, 1e-14, -1e-6}, "IntegratorSettings.atol_per_state[2] = -9.9999999999999995e-07 is"},
      {{nan, 1e-14, 1e-6}, "IntegratorSettings.atol_per_state[0] = nan is invalid"},
      {{1e-8, inf, 1e-6}, "IntegratorSettings.atol_per_state[1] = inf is invalid"},
  };
  for (IntegratorKind kind : {IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                              IntegratorKind::kArkodeDormandPrince}) {
    for (const Case& c : cases) {
      IntegratorSettings settings;
      settings.atol_per_state = c.atol_per_state;
      try {
        MakeIntegrator(kind, settings);
        ADD_FAILURE() << ToString(kind) << " accepted " << c.expected;
      } catch (const std::invalid_argument& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find(c.expected), std::string::npos) << message;
        EXPECT_NE(message.find("accepted is a finite value > 0"), std::string::npos) << message;
      }
    }
  }
}

TEST(AtolPerStateValidationTest, WrongSizeRefusedAtInitialize) {
  for (IntegratorKind kind : {IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                              IntegratorKind::kArkodeDormandPrince}) {
    for (const std::vector<double>& wrong : {std::vector<double>{1e-8, 1e-8, 1e-8},
                                             std::vector<double>{1e-8, 1e-8, 1e-8, 1e-8, 1e-8}}) {
      IntegratorSettings settings;
      settings.atol_per_state = wrong;
      auto integrator = MakeIntegrator(kind, settings);  // the size is not known yet
      LargeAndSmallOscillators problem;
      std::array<double, 4> x = LargeAndSmallOscillators::Exact(0.0);
      try {
        integrator->Initialize(&problem, 0.0, x.data());
        ADD_FAILURE() << ToString(kind) << " accepted " << wrong.size() << " entries";
      } catch (const std::invalid_argument& e) {
        const std::string message = e.what();
        EXPECT_NE(
            message.find("IntegratorSettings.atol_per_state has " + std::to_string(wrong.size()) +
                         " entries for a system of 4 "
                         "continuous states"),
            std::string::npos)
            << message;
        EXPECT_NE(message.find("accepted is one entry per state"), std::string::npos) << message;
      }
      // Nothing half-made is left: stepping still refuses as before Initialize().
      EXPECT_THROW(integrator->Step(1.0, x.data()), std::logic_error);
    }
  }
}

// A block with three continuous states, for the Simulator's early check.
class ThreeStates final : public LeafSystem {
 public:
  ThreeStates() { DeclareContinuousState(Eigen::Vector3d(1.0, 0.0, 0.0)); }

 private:
  void DoCalcTimeDerivatives(const Context&, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    xdot.setZero();
  }
};

TEST(AtolPerStateValidationTest, SimulatorRefusesWrongSizeWhenSet) {
  ThreeStates system;
  Simulator simulator(system);
  IntegratorSettings settings;
  settings.atol_per_state = {1e-8, 1e-14};
  try {
    simulator.set_integrator(IntegratorKind::kCvodeBdf, settings);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has 2 entries for a system of 3 continuous states"),
              std::string::npos)
        << e.what();
  }
  settings.atol_per_state = {1e-8, 1e-14, 1e-6};
  EXPECT_NO_THROW(simulator.set_integrator(IntegratorKind::kCvodeBdf, settings));
  EXPECT_NO_THROW(simulator.AdvanceTo(1.0));
}

}  // namespace
}  // namespace armguard::systems
