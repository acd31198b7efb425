// The interval guard's cost per sample (docs/method.md section 6 scenario) and
// the paper-style stop check against the path check.
//
// BM_PaperScenario/<T ms>/<capacity>: the guard alone along the reference
// (51)-(52) for 4 s, the "plant" following the guard's committed segments
// (what the guard plans from anyway). Each sample's wall time is the one
// GuardStep() measures itself; the counters give, over every sample of
// every iteration, the median / p99 / max in microseconds for TRACK and for
// LIMIT, both wall time (*_us, what GuardStep() reports) and this thread's
// CPU time (*_cpu_us, without the preemption a shared machine adds), the F
// evaluations (boxes and points) and torque enclosures per LIMIT sample, and
// the number of samples of each mode per run.
//
// BM_TrackOnReference: one TRACK sample with the committed state on the
// reference (the steady-state cost).
//
// BM_StopCheck/<method>/<capacity>: one stop check of a random state (3000
// states, uniform in the limits and the speed limits); counters: the
// fraction accepted and, from a dense simulation done once, the fraction of
// truly valid states accepted.
//
// Run: ninja -C build benchmarks && build/benchmarks/guard_benchmark

#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "armguard/systems/safety/guard_step.h"
#include "armguard/systems/safety/stop_check.h"
#include "armguard/testing/paper_arm.h"
#include "armguard/testing/stop_oracle.h"

namespace armguard::safety {
namespace {

using V2 = Vec2<double>;

using test::PaperReference;

// CPU time of this thread, microseconds: unlike the wall time GuardStep()
// reports, it leaves out the time other processes on this shared machine
// take. A call costs about 0.1-0.3 us, included in the figures.
double ThreadMicroseconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

double Percentile(std::vector<double> x, double p) {
  if (x.empty()) return 0.0;
  std::sort(x.begin(), x.end());
  const std::size_t k = std::min(x.size() - 1, static_cast<std::size_t>(p * (x.size() - 1) + 0.5));
  return x[k];
}

void BM_PaperScenario(benchmark::State& state) {
  const double period = state.range(0) / 1000.0;
  const auto capacity = state.range(1) == 0 ? test::kHighCapacity : test::kLowCapacity;
  GuardSettings settings = test::PaperSettings(capacity, period);
  const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
  VelocitySearch search(model);
  const int samples = static_cast<int>(std::lround(4.0 / period));
  std::vector<double> track_us, limit_us, limit_boxes, limit_enclosures;
  std::vector<double> track_cpu_us, limit_cpu_us;
  int modes[3] = {0, 0, 0};
  long runs = 0;
  for (auto _ : state) {
    GuardState guard =
        MakeInitialGuardState(model, PaperReference(0.0).q, PaperReference(0.0).v, 0.0);
    for (int k = 0; k < samples; ++k) {
      const double t = k * period;
      GuardStatistics statistics;
      const double cpu_start = ThreadMicroseconds();
      GuardStep(model, &search, t, PaperReference(t), PaperReference(t + period), &guard,
                &statistics);
      const double cpu = ThreadMicroseconds() - cpu_start;
      ++modes[static_cast<int>(statistics.mode)];
      if (statistics.mode == GuardMode::kTrack) {
        // The very first sample pays for cold caches and checks the initial
        // state; keep it out.
        if (k > 0) {
          track_us.push_back(statistics.microseconds);
          track_cpu_us.push_back(cpu);
        }
      } else if (statistics.mode == GuardMode::kLimit) {
        limit_us.push_back(statistics.microseconds);
        limit_cpu_us.push_back(cpu);
        limit_boxes.push_back(statistics.boxes_evaluated);
        limit_enclosures.push_back(static_cast<double>(statistics.torque_enclosures));
      }
    }
    ++runs;
  }
  state.counters["track_median_us"] = Percentile(track_us, 0.5);
  state.counters["track_p99_us"] = Percentile(track_us, 0.99);
  state.counters["track_max_us"] = Percentile(track_us, 1.0);
  state.counters["limit_median_us"] = Percentile(limit_us, 0.5);
  state.counters["limit_p99_us"] = Percentile(limit_us, 0.99);
  state.counters["limit_max_us"] = Percentile(limit_us, 1.0);
  state.counters["track_cpu_median_us"] = Percentile(track_cpu_us, 0.5);
  state.counters["track_cpu_p99_us"] = Percentile(track_cpu_us, 0.99);
  state.counters["track_cpu_max_us"] = Percentile(track_cpu_us, 1.0);
  state.counters["limit_cpu_median_us"] = Percentile(limit_cpu_us, 0.5);
  state.counters["limit_cpu_p99_us"] = Percentile(limit_cpu_us, 0.99);
  state.counters["limit_cpu_max_us"] = Percentile(limit_cpu_us, 1.0);
  state.counters["limit_boxes_median"] = Percentile(limit_boxes, 0.5);
  state.counters["limit_boxes_max"] = Percentile(limit_boxes, 1.0);
  state.counters["limit_enclosures_median"] = Percentile(limit_enclosures, 0.5);
  state.counters["limit_enclosures_p99"] = Percentile(limit_enclosures, 0.99);
  state.counters["track_per_run"] = static_cast<double>(modes[0]) / runs;
  state.counters["limit_per_run"] = static_cast<double>(modes[1]) / runs;
  state.counters["brake_per_run"] = static_cast<double>(modes[2]) / runs;
}
BENCHMARK(BM_PaperScenario)
    ->ArgNames({"T_ms", "low_capacity"})
    ->Args({10, 0})
    ->Args({10, 1})
    ->Args({200, 0})
    ->Args({200, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

void BM_TrackOnReference(benchmark::State& state) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  VelocitySearch search(model);
  const double t = 0.5;
  GuardState on_reference =
      MakeInitialGuardState(model, PaperReference(t).q, PaperReference(t).v, t);
  on_reference.verified = true;  // as in steady state: the end of a TRACK join
  GuardStatistics statistics;
  for (auto _ : state) {
    GuardState guard = on_reference;
    GuardStep(model, &search, t, PaperReference(t), PaperReference(t + 0.01), &guard, &statistics);
    benchmark::DoNotOptimize(guard);
  }
  state.counters["enclosures"] = static_cast<double>(statistics.torque_enclosures);
  state.counters["track"] = statistics.mode == GuardMode::kTrack;
}
BENCHMARK(BM_TrackOnReference);

struct RandomStates {
  std::vector<V2> q, v;
  std::vector<bool> truly_valid;
};

const RandomStates& StatesFor(const GuardModel& model, int key) {
  static RandomStates cache[2];
  RandomStates& states = cache[key];
  if (!states.q.empty()) return states;
  std::mt19937_64 rng(3000 + key);
  const double limit = 2.0 * M_PI / 3.0;
  std::uniform_real_distribution<double> position(-limit, limit), speed(-3.0, 3.0);
  const auto arm = multibody::MakeArmModel<double>(model.parameters, 0.0);
  for (int k = 0; k < 3000; ++k) {
    const V2 q{position(rng), position(rng)}, v{speed(rng), speed(rng)};
    bool valid = true;
    V2 target;
    for (int i = 0; i < 2; ++i) {
      valid = valid && q[i] > model.stop_lower[i] && q[i] < model.stop_upper[i];
      target[i] = v[i] > 0 ? model.stop_upper[i] : model.stop_lower[i];
    }
    if (valid) {
      const test::StopTruth truth = test::SimulateStop(arm, q, v, target);
      valid = truth.max_torque[0] <= model.torque_limit[0] &&
              truth.max_torque[1] <= model.torque_limit[1];
    }
    states.q.push_back(q);
    states.v.push_back(v);
    states.truly_valid.push_back(valid);
  }
  return states;
}

void BM_StopCheck(benchmark::State& state) {
  const CheckMethod method = state.range(0) == 0 ? CheckMethod::kPaperBox : CheckMethod::kPath;
  const int key = static_cast<int>(state.range(1));
  const GuardModel model = MakeGuardModel(
      test::PaperArm(), test::PaperSettings(key == 0 ? test::kHighCapacity : test::kLowCapacity));
  const RandomStates& states = StatesFor(model, key);
  const int pieces = model.settings.max_stop_pieces;
  CheckCounters counters;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        CheckStopPoint(model, states.q[i], states.v[i], method, pieces, &counters));
    i = (i + 1) % states.q.size();
  }
  const double timed_enclosures = static_cast<double>(counters.torque_enclosures);
  long accepted = 0, truly = 0, accepted_truly = 0, accepted_false = 0;
  for (std::size_t k = 0; k < states.q.size(); ++k) {
    const bool ok = CheckStopPoint(model, states.q[k], states.v[k], method, pieces, &counters) ==
                    Verdict::kValid;
    accepted += ok;
    truly += states.truly_valid[k];
    accepted_truly += ok && states.truly_valid[k];
    accepted_false += ok && !states.truly_valid[k];
  }
  state.counters["accepted"] = static_cast<double>(accepted);
  state.counters["truly_valid"] = static_cast<double>(truly);
  state.counters["accepted_of_truly_valid"] = static_cast<double>(accepted_truly);
  state.counters["accepted_invalid"] = static_cast<double>(accepted_false);
  state.counters["enclosures_per_check"] =
      benchmark::Counter(timed_enclosures, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_StopCheck)
    ->ArgNames({"path", "low_capacity"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1});

}  // namespace
}  // namespace armguard::safety

BENCHMARK_MAIN();
