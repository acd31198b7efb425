// The arm plants: cost of one derivative (Simbody vs closed form), and 4 s
// of free swing with each plant and each of the framework's integrators,
// side by side with the same Simbody system integrated by Simbody's own
// integrators at the same accuracy.
//
//   ninja -C <build> plant_benchmark && <build>/benchmarks/plant_benchmark
//
// Counters: steps and derivative evaluations per run ("derivs"; Simbody's
// own integrators count state realizations), and "error", the largest
// difference of the final state (rad, rad/s) from a reference run at
// rtol 1e-13 (ARKODE Dormand-Prince on the analytic plant).
#include <algorithm>
#include <cmath>
#include <memory>

#include <benchmark/benchmark.h>

#include "armguard/multibody/analytic_arm_plant.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/simbody_arm.h"
#include "armguard/multibody/simbody_arm_plant.h"
#include "armguard/systems/analysis/simulator.h"

namespace armguard::multibody {
namespace {

using systems::IntegratorKind;

constexpr double kDuration = 4.0;
const Vec2<double> kQ0{0.2, 1.0}, kV0{3.0, -4.0};  // a violent free swing

ArmParameters Arm() {
  ArmParameters p;
  p.links[0] = {1.2, 0.6, -1.0, -1.0};
  p.links[1] = {0.8, 0.5, -1.0, -1.0};
  p.payload = 0.3;
  p.gravity = 0.0;
  return p;
}

ArmLimits WideLimits() {
  ArmLimits limits;
  limits.position_lower = {-1e3, -1e3};
  limits.position_upper = {1e3, 1e3};
  limits.velocity = {10.0, 10.0};
  limits.torque = {5.0, 5.0};
  return limits;
}

ArmPlantOptions NoStops() {
  ArmPlantOptions options;
  options.hard_stops = false;
  return options;
}

// ---- one derivative --------------------------------------------------------

// Alternates between two states so no cache can serve a repeated call.
template <class Plant>
void BM_PlantDerivative(benchmark::State& state) {
  const Plant plant(Arm(), WideLimits());
  auto context = plant.CreateDefaultContext();
  context->FixInputPort(0, Eigen::Vector2d(0.5, -0.3));
  Eigen::VectorXd xdot(4);
  double sink = 0;
  int k = 0;
  for (auto _ : state) {
    plant.SetState(context.get(), {0.2 + 1e-3 * (k & 1), 1.0}, {3.0, -4.0});
    plant.CalcTimeDerivatives(*context, xdot);
    sink += xdot[2];
    ++k;
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK_TEMPLATE(BM_PlantDerivative, AnalyticArmPlant)->Name("derivative/analytic_plant");
BENCHMARK_TEMPLATE(BM_PlantDerivative, SimbodyArmPlant)
    ->Name("derivative/simbody_plant")
    ->Unit(benchmark::kMicrosecond);

// The models alone, without the framework around them.
void BM_ClosedFormForwardDynamics(benchmark::State& state) {
  const ArmParameters p = Arm();
  const ArmModel<double> model = MakeArmModel<double>(p, p.payload);
  double sink = 0;
  int k = 0;
  for (auto _ : state) {
    const Vec2<double> a =
        ForwardDynamics(model, {0.2 + 1e-3 * (k & 1), 1.0}, {3.0, -4.0}, {0.5, -0.3});
    sink += a[0];
    ++k;
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_ClosedFormForwardDynamics)->Name("forward_dynamics/closed_form");

void BM_SimbodyForwardDynamics(benchmark::State& state) {
  const SimbodyArm arm(Arm());
  double sink = 0;
  int k = 0;
  for (auto _ : state) {
    const Vec2<double> a =
        arm.CalcForwardDynamics({0.2 + 1e-3 * (k & 1), 1.0}, {3.0, -4.0}, {0.5, -0.3});
    sink += a[0];
    ++k;
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_SimbodyForwardDynamics)
    ->Name("forward_dynamics/simbody")
    ->Unit(benchmark::kMicrosecond);

void BM_SimbodyMassMatrix(benchmark::State& state) {
  const SimbodyArm arm(Arm());
  double sink = 0;
  int k = 0;
  for (auto _ : state) {
    sink += arm.CalcMassMatrix({0.2, 1.0 + 1e-3 * (k & 1)})(0, 0);
    ++k;
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_SimbodyMassMatrix)->Name("mass_matrix/simbody")->Unit(benchmark::kMicrosecond);

// ---- 4 s of free swing -------------------------------------------------------

struct Final {
  Vec2<double> q, v;
};

double ErrorFrom(const Final& reference, const Vec2<double>& q, const Vec2<double>& v) {
  return std::max({std::abs(q[0] - reference.q[0]), std::abs(q[1] - reference.q[1]),
                   std::abs(v[0] - reference.v[0]), std::abs(v[1] - reference.v[1])});
}

template <class Plant>
Final RunFramework(const Plant& plant, IntegratorKind kind, double rtol,
                   systems::SimulatorStatistics* statistics) {
  systems::Simulator simulator(plant);
  systems::IntegratorSettings settings;
  settings.rtol = rtol;
  settings.atol = rtol / 100;
  simulator.set_integrator(kind, settings);
  systems::Context& context = simulator.get_mutable_context();
  plant.SetState(&context, kQ0, kV0);
  context.FixInputPort(0, Eigen::Vector2d(0.0, 0.0));
  simulator.AdvanceTo(kDuration);
  if (statistics != nullptr) *statistics = simulator.get_statistics();
  const auto x = simulator.get_context().get_continuous_state();
  return {{x[0], x[1]}, {x[2], x[3]}};
}

const Final& Reference() {
  static const Final reference = [] {
    const AnalyticArmPlant plant(Arm(), WideLimits(), NoStops());
    return RunFramework(plant, IntegratorKind::kArkodeDormandPrince, 1e-13, nullptr);
  }();
  return reference;
}

// Arg: -log10(rtol).
template <class Plant, IntegratorKind kKind>
void BM_FreeSwing(benchmark::State& state) {
  const double rtol = std::pow(10.0, -static_cast<double>(state.range(0)));
  const Plant plant(Arm(), WideLimits(), NoStops());
  systems::SimulatorStatistics statistics;
  Final final{};
  for (auto _ : state) final = RunFramework(plant, kKind, rtol, &statistics);
  state.counters["steps"] = static_cast<double>(statistics.steps);
  state.counters["derivs"] = static_cast<double>(statistics.derivative_evaluations);
  state.counters["error"] = ErrorFrom(Reference(), final.q, final.v);
}

template <SimbodyIntegratorKind kKind>
void BM_FreeSwingSimbodyOwn(benchmark::State& state) {
  const double accuracy = std::pow(10.0, -static_cast<double>(state.range(0)));
  const SimbodyArm arm(Arm());
  SimbodyRunResult run;
  for (auto _ : state)
    run = arm.SimulateWithSimbodyIntegrator(kQ0, kV0, {0, 0}, kDuration, accuracy, kKind);
  state.counters["steps"] = static_cast<double>(run.steps_taken);
  state.counters["derivs"] = static_cast<double>(run.realizations);
  state.counters["error"] = ErrorFrom(Reference(), run.q, run.v);
}

#define ARMGUARD_FREE_SWING(plant, kind, name)                  \
  BENCHMARK_TEMPLATE(BM_FreeSwing, plant, IntegratorKind::kind) \
      ->Name("free_swing_4s/" name)                             \
      ->ArgName("rtol_exp")                                     \
      ->Arg(8)                                                  \
      ->Arg(10)                                                 \
      ->Unit(benchmark::kMillisecond)
ARMGUARD_FREE_SWING(AnalyticArmPlant, kCvodeBdf, "analytic/cvode_bdf");
ARMGUARD_FREE_SWING(AnalyticArmPlant, kCvodeAdams, "analytic/cvode_adams");
ARMGUARD_FREE_SWING(AnalyticArmPlant, kArkodeDormandPrince, "analytic/arkode_dp5");
ARMGUARD_FREE_SWING(SimbodyArmPlant, kCvodeBdf, "simbody/cvode_bdf");
ARMGUARD_FREE_SWING(SimbodyArmPlant, kCvodeAdams, "simbody/cvode_adams");
ARMGUARD_FREE_SWING(SimbodyArmPlant, kArkodeDormandPrince, "simbody/arkode_dp5");
BENCHMARK_TEMPLATE(BM_FreeSwingSimbodyOwn, SimbodyIntegratorKind::kRungeKuttaMerson)
    ->Name("free_swing_4s/simbody/own_rk_merson")
    ->ArgName("rtol_exp")
    ->Arg(8)
    ->Arg(10)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_FreeSwingSimbodyOwn, SimbodyIntegratorKind::kCPodes)
    ->Name("free_swing_4s/simbody/own_cpodes_bdf")
    ->ArgName("rtol_exp")
    ->Arg(8)
    ->Arg(10)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace armguard::multibody

BENCHMARK_MAIN();
