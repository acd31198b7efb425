// Whole runs per core (issue 12 item 3): where the wall time of a run goes
// besides the guard and the plant's derivatives.
//
//   ninja -C build run_benchmark && build/benchmarks/run_benchmark
//
// BM_PaperRun: the paper's 4 s run (high capacity, T = 0.01 s,
// cli/scenarios/paper_high_T0.01.yaml) on the analytic plant, as
// `armguard campaign` runs it (no outputs), also with the guard off and
// with log.csv written. Counters per run: wall_ms, realtime (simulated
// seconds per wall second), steps, derivative evaluations, the guard's
// time (guard_ms, the sum of its samples), the plant's (plant_ms: the
// derivative evaluations times the cost of one, measured here), and what
// is left per integrator step (framework_us_per_step: simulator, events,
// ports, caches, controller, monitor, log).
// BM_CampaignRuns: the first 40 runs of `armguard campaign --seed
// 20261217` with the default base, on one thread: runs_per_s; with
// bdf:1 the same runs integrated by CVODE BDF, as the default base did
// before 2026-12-25 (docs/campaigns.md, "The default base's integrator").
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "armguard/cli/campaign_scenario.h"
#include "armguard/cli/run_options.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/multibody/arm_model.h"

namespace armguard {
namespace {

cli::Scenario PaperOnAnalyticPlant() {
  cli::Scenario s = cli::ParseScenarioFile(std::string(ARMGUARD_SOURCE_DIR) +
                                           "/cli/scenarios/paper_high_T0.01.yaml");
  s.simulation.plant = diagrams::PlantKind::kAnalytic;
  return s;
}

// Seconds per evaluation of the closed-form forward dynamics the analytic
// plant integrates (the model alone: reading its ports and writing x' is
// the framework's share).
double PlantDerivativeSeconds(const cli::Scenario& s) {
  const auto model = multibody::MakeArmModel<double>(s.arm, s.arm.payload);
  const int repeats = 200000;
  double sink = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < repeats; ++k) {
    // A new state each time, so that nothing is computed once.
    const auto a =
        multibody::ForwardDynamics(model, {0.3 + 1e-9 * k, -0.4}, {0.5, 0.2}, {0.5, -0.2});
    sink += a[0];
  }
  benchmark::DoNotOptimize(sink);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / repeats;
}

void BM_PaperRun(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));  // 0 guard, 1 guard off, 2 guard + log
  cli::Scenario scenario = PaperOnAnalyticPlant();
  if (variant == 1) scenario.guard.enabled = false;
  cli::RunOutputs outputs;
  if (variant == 2) outputs.log_csv = "/tmp/armguard_run_benchmark_log.csv";
  const double derivative_s = PlantDerivativeSeconds(scenario);
  std::vector<double> walls;
  cli::RunResult result;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    result = cli::RunScenario(scenario, outputs);
    walls.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (result.status == cli::RunStatus::kFailed) state.SkipWithError(result.error.c_str());
  }
  std::sort(walls.begin(), walls.end());
  const double wall = walls[walls.size() / 2];
  const double guard = 1e-6 * result.guard.time_us_total;
  const double plant = derivative_s * static_cast<double>(result.simulation.derivative_evaluations);
  const double steps = static_cast<double>(result.simulation.steps);
  state.counters["wall_ms"] = 1e3 * wall;
  state.counters["realtime"] = result.simulated_s / wall;
  state.counters["steps"] = steps;
  state.counters["derivatives"] = static_cast<double>(result.simulation.derivative_evaluations);
  state.counters["guard_ms"] = 1e3 * guard;
  state.counters["plant_ms"] = 1e3 * plant;
  state.counters["framework_us_per_step"] = 1e6 * (wall - guard - plant) / steps;
}
BENCHMARK(BM_PaperRun)->ArgName("guard_off_log")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_CampaignRuns(benchmark::State& state) {
  cli::Scenario base = cli::DefaultCampaignBase();
  if (state.range(0) == 1) base.simulation.integrator = systems::IntegratorKind::kCvodeBdf;
  std::vector<cli::Scenario> runs;
  for (int index = 0; index < 40; ++index) {
    runs.push_back(cli::CampaignScenario(base, 20261217, index));
  }
  double wall = 0.0;
  long count = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    for (const cli::Scenario& scenario : runs) {
      benchmark::DoNotOptimize(cli::RunScenario(scenario, cli::RunOutputs{}).status);
    }
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    count += static_cast<long>(runs.size());
  }
  state.counters["runs_per_s"] = static_cast<double>(count) / wall;
}
BENCHMARK(BM_CampaignRuns)
    ->ArgName("bdf")
    ->DenseRange(0, 1)
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace armguard

BENCHMARK_MAIN();
