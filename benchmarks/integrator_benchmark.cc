// Steps, derivative evaluations and wall time per integrator on the harmonic
// oscillator x'' = -x over 10 s (about 1.6 periods), at rtol = atol = 1e-6
// and 1e-10 (tol_exp). Counters per run: steps, f_evals, error (max of
// |x - cos t|, |x' + sin t| at the end), time_per_step (wall time / steps).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "armguard/systems/analysis/integrator.h"

namespace armguard::systems {
namespace {

class Oscillator final : public OdeSystem {
 public:
  int state_size() const override { return 2; }
  void CalcDerivatives(double, const double* x, double* xdot) override {
    xdot[0] = x[1];
    xdot[1] = -x[0];
  }
};

void BM_HarmonicOscillator(benchmark::State& state) {
  const auto kind = static_cast<IntegratorKind>(state.range(0));
  IntegratorSettings settings;
  settings.rtol = std::pow(10.0, -static_cast<double>(state.range(1)));
  settings.atol = settings.rtol;
  auto integrator = MakeIntegrator(kind, settings);
  Oscillator oscillator;
  constexpr double kEnd = 10.0;
  std::array<double, 2> x = {1.0, 0.0};
  integrator->Initialize(&oscillator, 0.0, x.data());
  long runs = 0;
  for (auto _ : state) {
    // Each run restarts the solver as the Simulator does after an event.
    x = {1.0, 0.0};
    integrator->Reinitialize(0.0, x.data());
    while (!integrator->Step(kEnd, x.data()).reached_stop) {
    }
    benchmark::DoNotOptimize(x);
    ++runs;
  }
  // Statistics are cumulative over the Reinitialize()s: per run = total / runs.
  const IntegratorStatistics stats = integrator->statistics();
  const double per_run = 1.0 / static_cast<double>(std::max(runs, 1L));
  state.SetLabel(integrator->name());
  state.counters["steps"] = static_cast<double>(stats.steps) * per_run;
  state.counters["f_evals"] = static_cast<double>(stats.derivative_evaluations) * per_run;
  state.counters["error"] =
      std::max(std::abs(x[0] - std::cos(kEnd)), std::abs(x[1] + std::sin(kEnd)));
  state.counters["time_per_step"] = benchmark::Counter(
      static_cast<double>(stats.steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// A Simulator-like pattern: the oscillator with a Reinitialize() at every
// 1 ms "controller period" for 0.1 s, rtol 1e-8 / atol 1e-10. CVODE restarts
// at order 1 each time and needs several steps per period; ERKStepReset keeps
// its step size. error: |x - cos t| at the end.
void BM_PeriodicReinitialize(benchmark::State& state) {
  const auto kind = static_cast<IntegratorKind>(state.range(0));
  auto integrator = MakeIntegrator(kind, IntegratorSettings{});
  Oscillator oscillator;
  constexpr double kPeriod = 1e-3;
  constexpr int kPeriods = 100;
  std::array<double, 2> x = {1.0, 0.0};
  integrator->Initialize(&oscillator, 0.0, x.data());
  long runs = 0;
  for (auto _ : state) {
    x = {1.0, 0.0};
    integrator->Reinitialize(0.0, x.data());
    for (int k = 1; k <= kPeriods; ++k) {
      const double t_stop = k * kPeriod;
      while (!integrator->Step(t_stop, x.data()).reached_stop) {
      }
      integrator->Reinitialize(t_stop, x.data());
    }
    benchmark::DoNotOptimize(x);
    ++runs;
  }
  const IntegratorStatistics stats = integrator->statistics();
  const double per_period = 1.0 / (static_cast<double>(std::max(runs, 1L)) * kPeriods);
  state.SetLabel(integrator->name());
  state.counters["steps_per_period"] = static_cast<double>(stats.steps) * per_period;
  state.counters["f_evals_per_period"] =
      static_cast<double>(stats.derivative_evaluations) * per_period;
  state.counters["error"] = std::abs(x[0] - std::cos(kPeriods * kPeriod));
}

// The one-off cost of Initialize(): SUNContext, vectors, solver memory and
// (BDF) the dense matrix and linear solver.
void BM_Initialize(benchmark::State& state) {
  const auto kind = static_cast<IntegratorKind>(state.range(0));
  auto integrator = MakeIntegrator(kind, IntegratorSettings{});
  Oscillator oscillator;
  std::array<double, 2> x = {1.0, 0.0};
  for (auto _ : state) {
    integrator->Initialize(&oscillator, 0.0, x.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(integrator->name());
}

BENCHMARK(BM_HarmonicOscillator)
    ->ArgNames({"kind", "tol_exp"})
    ->ArgsProduct({{static_cast<int>(IntegratorKind::kCvodeBdf),
                    static_cast<int>(IntegratorKind::kCvodeAdams),
                    static_cast<int>(IntegratorKind::kArkodeDormandPrince)},
                   {6, 10}})
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_PeriodicReinitialize)
    ->ArgName("kind")
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_Initialize)->ArgName("kind")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace armguard::systems

BENCHMARK_MAIN();
