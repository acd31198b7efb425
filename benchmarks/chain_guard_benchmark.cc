// The N-joint guard's cost per sample (issue 13): planar3 and the PUMA 560
// along references whose first two joints leave both limits
// (testing/chain_sinusoid.h), 20 s at T = 10 ms and 5 s at 1 ms, each sample planned
// from the committed state (the arm follows the plan exactly: the guard
// never reads the plant, so these are the closed loop's plans).
//
// BM_ChainGuardRun/<preset>/<period in ms>/<stop horizon in ms>: horizon 0
// is +inf, the stop to the margin-limit (the baseline, as before the
// horizon: docs/method.md section 8), 500 the default H = 0.5 s, so that
// each run has its baseline in the same process. Counters (per-sample
// distributions, nearest rank):
//   <mode>_{median,p99,max}_us   wall time of ChainGuardStep(), per mode
//   <mode>_samples               samples in that mode
//   <mode>_enclosures_{median,p99} torque enclosures per sample in that mode
//   enclosures_{median,p99,max}  torque enclosures per sample
//   candidates_max               candidates checked in one sample
//   cut_samples                  samples the work bound (max_enclosures) cut
//   TRACK_boxed_samples          TRACK samples the verified boxes answered
//                                whole (no enclosure: chain_boxes_ahead.h)
//   rms_plan_error_mrad          RMS over the samples whose reference at
//                                t + T is inside every joint's limits of
//                                q_r(t + T) - q_ref(t + T), joints pooled
//   us_per_enclosure             wall time over enclosures, all samples
// BM_ChainGuardWithoutBoxes: the same runs without the verified boxes ahead,
// the point checks on every candidate (the baseline of the boxes).
// BM_ChainGuardBudget: the same runs under smaller work bounds (below).
// And BM_ChainDynamics/<preset>: one Newton-Euler pass in doubles, in
// intervals (split payload) and on Dual<Interval>, the unit of the guard's
// work.
//
// Run: ninja -C build chain_guard_benchmark && build/benchmarks/chain_guard_benchmark
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "armguard/multibody/chain_presets.h"
#include "armguard/multibody/dual.h"
#include "armguard/systems/safety/chain_guard_step.h"
#include "armguard/testing/chain_sinusoid.h"

namespace armguard::safety {
namespace {

double Percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t rank = static_cast<size_t>(std::ceil(fraction * static_cast<double>(values.size())));
  return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

multibody::SerialChain Preset(int index) {
  return index == 0 ? multibody::Planar3Chain() : multibody::Puma560Chain();
}

// The benchmark's settings for `chain` at a period of `period_ms`.
ChainGuardSettings SettingsFor(const multibody::SerialChain& chain, std::int64_t period_ms) {
  ChainGuardSettings settings;
  settings.period = 1e-3 * static_cast<double>(period_ms);
  settings.payload_lower = chain.name == "planar3" ? 0.0 : 0.5;
  settings.payload_upper = chain.name == "planar3" ? 0.5 : 1.5;
  return settings;
}

// The run of the file comment with `settings`, its counters into `bench`.
void RunGuard(benchmark::State& bench, const multibody::SerialChain& chain,
              const ChainGuardSettings& settings) {
  const ChainGuardModel model = MakeChainGuardModel(chain, settings);
  const int n = chain.size();
  std::vector<double> times[3], mode_enclosures[3], enclosures;
  long candidates_max = 0, cut = 0, total_enclosures = 0, boxed = 0;
  double total_us = 0.0, squared_error = 0.0;
  long error_samples = 0;
  for (auto _ : bench) {
    for (auto& t : times) t.clear();
    for (auto& e : mode_enclosures) e.clear();
    enclosures.clear();
    std::mt19937_64 rng(20261223);
    const testing::ChainSinusoid reference = testing::MakeChainSinusoid(chain, rng);
    ChainReferenceState now, next;
    reference.Evaluate(0.0, &now.q, &now.v);
    JointVector<double> q0 = now.q, v0{};
    for (int i = 0; i < n; ++i)
      q0[i] = std::clamp(q0[i], model.stop_lower[i] + 0.1, model.stop_upper[i] - 0.1);
    ChainGuardState state = MakeInitialChainGuardState(model, q0, v0, 0.0);
    const double duration = settings.period < 0.005 ? 5.0 : 20.0;
    const long samples = std::lround(duration / settings.period);
    for (long k = 0; k < samples; ++k) {
      const double t = k * settings.period;
      reference.Evaluate(t, &now.q, &now.v);
      reference.Evaluate(t + settings.period, &next.q, &next.v);
      ChainGuardStatistics statistics;
      const auto start = std::chrono::steady_clock::now();
      ChainGuardStep(model, t, now, next, &state, &statistics);
      const double us =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
              .count();
      times[static_cast<int>(statistics.mode)].push_back(us);
      enclosures.push_back(static_cast<double>(statistics.torque_enclosures));
      mode_enclosures[static_cast<int>(statistics.mode)].push_back(
          static_cast<double>(statistics.torque_enclosures));
      candidates_max = std::max<long>(candidates_max, statistics.candidates);
      cut += statistics.budget_cut;
      boxed += statistics.mode == GuardMode::kTrack && statistics.torque_enclosures == 0;
      total_enclosures += statistics.torque_enclosures;
      total_us += us;
      bool inside = true;
      for (int i = 0; i < n; ++i) {
        inside = inside && next.q[i] >= chain.limits[i].position_lower &&
                 next.q[i] <= chain.limits[i].position_upper;
      }
      if (inside) {
        for (int i = 0; i < n; ++i)
          squared_error += (state.q[i] - next.q[i]) * (state.q[i] - next.q[i]);
        error_samples += n;
      }
    }
  }
  const char* names[3] = {"TRACK", "LIMIT", "BRAKE"};
  for (int m = 0; m < 3; ++m) {
    const std::string name = names[m];
    bench.counters[name + "_median_us"] = Percentile(times[m], 0.5);
    bench.counters[name + "_p99_us"] = Percentile(times[m], 0.99);
    bench.counters[name + "_max_us"] = Percentile(times[m], 1.0);
    bench.counters[name + "_samples"] = static_cast<double>(times[m].size());
    bench.counters[name + "_enclosures_median"] = Percentile(mode_enclosures[m], 0.5);
    bench.counters[name + "_enclosures_p99"] = Percentile(mode_enclosures[m], 0.99);
  }
  bench.counters["enclosures_median"] = Percentile(enclosures, 0.5);
  bench.counters["enclosures_p99"] = Percentile(enclosures, 0.99);
  bench.counters["enclosures_max"] = Percentile(enclosures, 1.0);
  bench.counters["candidates_max"] = static_cast<double>(candidates_max);
  bench.counters["cut_samples"] = static_cast<double>(cut);
  bench.counters["TRACK_boxed_samples"] = static_cast<double>(boxed);
  bench.counters["rms_plan_error_mrad"] =
      error_samples > 0 ? 1e3 * std::sqrt(squared_error / static_cast<double>(error_samples)) : 0.0;
  bench.counters["us_per_enclosure"] =
      total_enclosures > 0 ? total_us / static_cast<double>(total_enclosures) : 0.0;
}

void BM_ChainGuardRun(benchmark::State& bench) {
  const multibody::SerialChain chain = Preset(static_cast<int>(bench.range(0)));
  ChainGuardSettings settings = SettingsFor(chain, bench.range(1));
  settings.stop_horizon =
      bench.range(2) == 0 ? INFINITY : 1e-3 * static_cast<double>(bench.range(2));
  RunGuard(bench, chain, settings);
  bench.SetLabel(
      chain.name + " T = " + std::to_string(bench.range(1)) + " ms, H = " +
      (bench.range(2) == 0 ? std::string("inf") : std::to_string(bench.range(2)) + " ms"));
}
BENCHMARK(BM_ChainGuardRun)
    ->ArgsProduct({{0, 1}, {10, 1}, {0, 500}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// BM_ChainGuardWithoutBoxes/<preset>/<period in ms>: H = 0.5 s and
// boxes_ahead false, in the same process as BM_ChainGuardRun's H = 0.5 s.
void BM_ChainGuardWithoutBoxes(benchmark::State& bench) {
  const multibody::SerialChain chain = Preset(static_cast<int>(bench.range(0)));
  ChainGuardSettings settings = SettingsFor(chain, bench.range(1));
  settings.boxes_ahead = false;
  RunGuard(bench, chain, settings);
  bench.SetLabel(chain.name + " T = " + std::to_string(bench.range(1)) + " ms, no boxes");
}
BENCHMARK(BM_ChainGuardWithoutBoxes)
    ->ArgsProduct({{0, 1}, {10, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// BM_ChainGuardBudget/<preset>/<period in ms>/<max_enclosures>: the same
// runs (H = 0.5 s) with the work bound of a planner thread that must finish
// each plan within the period (docs/method.md section 8, "The work bound
// and the period"): 3000 is the default, the others smaller bounds in the
// same process, so that tracking (BRAKE samples, RMS plan error) and the
// worst sample's time can be set against each other.
void BM_ChainGuardBudget(benchmark::State& bench) {
  const multibody::SerialChain chain = Preset(static_cast<int>(bench.range(0)));
  ChainGuardSettings settings = SettingsFor(chain, bench.range(1));
  settings.max_enclosures = bench.range(2);
  RunGuard(bench, chain, settings);
  bench.SetLabel(chain.name + " T = " + std::to_string(bench.range(1)) +
                 " ms, max_enclosures = " + std::to_string(bench.range(2)));
}
BENCHMARK(BM_ChainGuardBudget)
    ->ArgsProduct({{0, 1}, {10, 1}, {3000, 1000, 300, 100, 40}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

template <typename T>
void FillState(int n, JointVector<T>* q, JointVector<T>* v, JointVector<T>* a) {
  for (int i = 0; i < n; ++i) {
    (*q)[i] = T(0.3 + 0.1 * i);
    (*v)[i] = T(0.5 - 0.1 * i);
    (*a)[i] = T(1.0 + 0.2 * i);
  }
}

void BM_ChainDynamicsDouble(benchmark::State& bench) {
  const multibody::SerialChain chain = Preset(static_cast<int>(bench.range(0)));
  const multibody::ChainModel<double> arm = multibody::MakeChainModel<double>(chain, 1.0);
  JointVector<double> q, v, a;
  FillState(chain.size(), &q, &v, &a);
  for (auto _ : bench) benchmark::DoNotOptimize(multibody::InverseDynamics(arm, q, v, a));
  bench.SetLabel(chain.name);
}
BENCHMARK(BM_ChainDynamicsDouble)->Arg(0)->Arg(1);

void BM_ChainDynamicsInterval(benchmark::State& bench) {
  const multibody::SerialChain chain = Preset(static_cast<int>(bench.range(0)));
  const auto arm = multibody::MakeChainSplitModel<Interval>(chain, Interval(0.5, 1.5));
  JointVector<Interval> q, v, a;
  FillState(chain.size(), &q, &v, &a);
  for (auto _ : bench) benchmark::DoNotOptimize(multibody::InverseDynamics(arm, q, v, a));
  bench.SetLabel(chain.name + ", split payload");
}
BENCHMARK(BM_ChainDynamicsInterval)->Arg(0)->Arg(1);

void BM_ChainDynamicsDual(benchmark::State& bench) {
  using multibody::Dual;
  const multibody::SerialChain chain = Preset(static_cast<int>(bench.range(0)));
  const multibody::ChainModel<double> arm = multibody::MakeChainModel<double>(chain, 0.0);
  JointVector<Dual<Interval>> q, v, a;
  for (int i = 0; i < chain.size(); ++i) {
    q[i] = Dual<Interval>(Interval(0.3 + 0.1 * i), Interval(0.1));
    v[i] = Dual<Interval>(Interval(0.5 - 0.1 * i), Interval(0.2));
    a[i] = Dual<Interval>(Interval(1.0 + 0.2 * i), Interval(0.3));
  }
  for (auto _ : bench) benchmark::DoNotOptimize(multibody::InverseDynamics(arm, q, v, a));
  bench.SetLabel(chain.name + ", one pass (the split form runs two)");
}
BENCHMARK(BM_ChainDynamicsDual)->Arg(0)->Arg(1);

}  // namespace
}  // namespace armguard::safety

BENCHMARK_MAIN();
