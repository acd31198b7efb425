// Framework overhead and realtime pacing.
//
//   ninja -C build benchmarks && build/benchmarks/simulator_benchmark
//
// BM_RealtimePacing runs a 1 kHz discrete update for 1 s at realtime rate 1.0
// and reports how late each update ran against its wall-clock schedule
// (median, p99, max, in microseconds) and the achieved rate.
#include <algorithm>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/leaf_system.h"

namespace armguard::systems {
namespace {

using Clock = std::chrono::steady_clock;

/// A 1-state discrete counter that stamps the wall clock at each update.
class StampingCounter final : public LeafSystem {
 public:
  explicit StampingCounter(double period) {
    DeclareDiscreteState(Eigen::VectorXd::Zero(1));
    stamps_ = DeclareRecord(std::vector<Clock::time_point>{});
    DeclarePeriodicDiscreteUpdateEvent(
        period, 0.0, [this](const Context& c, Eigen::Ref<Eigen::VectorXd> next) {
          next[0] += 1.0;
          c.get_mutable_record<std::vector<Clock::time_point>>(stamps_).push_back(Clock::now());
        });
  }
  const std::vector<Clock::time_point>& stamps(const Context& c) const {
    return c.get_record<std::vector<Clock::time_point>>(stamps_);
  }

 private:
  int stamps_ = 0;
};

void BM_DiscreteEventThroughput(benchmark::State& state) {
  StampingCounter counter(1e-3);
  for (auto _ : state) {
    Simulator simulator(counter);
    simulator.AdvanceTo(10.0);
    benchmark::DoNotOptimize(simulator.get_context().get_discrete_state()[0]);
  }
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_DiscreteEventThroughput)->Unit(benchmark::kMillisecond);

void BM_RealtimePacing(benchmark::State& state) {
  const double period = 1e-3;
  StampingCounter counter(period);
  for (auto _ : state) {
    Simulator simulator(counter);
    simulator.set_target_realtime_rate(1.0);
    simulator.Initialize();
    const Clock::time_point start = Clock::now();
    simulator.AdvanceTo(1.0);
    const auto& stamps = counter.stamps(simulator.get_context());
    std::vector<double> lateness_us;
    for (std::size_t k = 0; k < stamps.size(); ++k) {
      const double scheduled = k * period;
      lateness_us.push_back(std::chrono::duration<double, std::micro>(stamps[k] - start).count() -
                            scheduled * 1e6);
    }
    std::sort(lateness_us.begin(), lateness_us.end());
    state.counters["late_median_us"] = lateness_us[lateness_us.size() / 2];
    state.counters["late_p99_us"] = lateness_us[lateness_us.size() * 99 / 100];
    state.counters["late_max_us"] = lateness_us.back();
    state.counters["achieved_rate"] = simulator.get_statistics().achieved_realtime_rate();
  }
}
BENCHMARK(BM_RealtimePacing)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace armguard::systems

BENCHMARK_MAIN();
