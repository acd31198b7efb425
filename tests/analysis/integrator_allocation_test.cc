// What the integrators allocate after start-up, with one atol and with one
// per state: Step() and Reinitialize() are on the real-time path (a restart
// every controller period). SUNDIALS allocates with malloc, so the count is
// of malloc itself (tests/common/malloc_counter.h).

#include <gtest/gtest.h>

#include <array>
#include <cstdio>

#include "armguard/systems/analysis/integrator.h"
#include "armguard/tests/common/malloc_counter.h"

namespace armguard::systems {
namespace {

// x'' = -x and a second, smaller oscillator, as four states.
class TwoOscillators final : public OdeSystem {
 public:
  int state_size() const override { return 4; }
  void CalcDerivatives(double, const double* x, double* xdot) override {
    xdot[0] = x[1];
    xdot[1] = -x[0];
    xdot[2] = x[3];
    xdot[3] = -9.0 * x[2];
  }
};

class IntegratorAllocationTest : public testing::TestWithParam<IntegratorKind> {};

INSTANTIATE_TEST_SUITE_P(AllIntegrators, IntegratorAllocationTest,
                         testing::Values(IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                                         IntegratorKind::kArkodeDormandPrince),
                         [](const testing::TestParamInfo<IntegratorKind>& info) {
                           return ToString(info.param);
                         });

struct Mallocs {
  long at_start_up = 0;  // in Initialize() and the first Step()
  long after = 0;        // in the Step() and Reinitialize() calls after those
};

// Start-up is Initialize() and the first Step(): ARKODE makes its stage
// vectors in its first ERKStepEvolve. Then twenty 10 ms periods, each ended
// by a restart, as a servo loop runs.
Mallocs CountMallocs(IntegratorKind kind, const IntegratorSettings& settings) {
  auto integrator = MakeIntegrator(kind, settings);
  TwoOscillators problem;
  std::array<double, 4> x = {1.0, 0.0, 1e-6, 0.0};
  Mallocs count;
  g_mallocs = 0;
  g_malloc_counting = true;
  integrator->Initialize(&problem, 0.0, x.data());
  integrator->Step(0.01, x.data());
  g_malloc_counting = false;
  count.at_start_up = g_mallocs.load();
  g_mallocs = 0;
  g_malloc_counting = true;
  for (int period = 1; period <= 20; ++period) {
    const double stop = 0.01 * period;
    while (!integrator->Step(stop, x.data()).reached_stop) {
    }
    integrator->Reinitialize(stop, x.data());
  }
  g_malloc_counting = false;
  count.after = g_mallocs.load();
  return count;
}

TEST_P(IntegratorAllocationTest, StepAndReinitializeDoNotAllocate) {
  if (!kMallocCounted) GTEST_SKIP() << "AddressSanitizer owns malloc in this build";
  IntegratorSettings scalar;
  IntegratorSettings per_state;
  per_state.atol_per_state = {1e-10, 1e-10, 1e-16, 1e-16};
  const Mallocs with_scalar = CountMallocs(GetParam(), scalar);
  const Mallocs with_vector = CountMallocs(GetParam(), per_state);
  std::printf("[measure] %s mallocs at start-up %ld / %ld, after %ld / %ld (scalar / per-state)\n",
              ToString(GetParam()).c_str(), with_scalar.at_start_up, with_vector.at_start_up,
              with_scalar.after, with_vector.after);
  // The counter sees SUNDIALS: Initialize() makes its vectors with malloc,
  // one more with a per-state atol.
  EXPECT_GT(with_scalar.at_start_up, 0);
  EXPECT_GT(with_vector.at_start_up, with_scalar.at_start_up);
  // The per-state vector adds nothing after start-up.
  EXPECT_EQ(with_vector.after, with_scalar.after);
  // CVODE's difference-quotient Jacobian (BDF) wraps the matrix columns in
  // new vector headers at every Jacobian evaluation, 3 mallocs each
  // (docs/platform.md item 8); the others allocate nothing.
  if (GetParam() != IntegratorKind::kCvodeBdf) {
    EXPECT_EQ(with_scalar.after, 0);
    EXPECT_EQ(with_vector.after, 0);
  }
}

}  // namespace
}  // namespace armguard::systems
