// The guard's cost and quality over sets of scenarios (issue 15): the
// paper's guarded runs (diagrams::PaperRuns()), the same runs with the
// guard at the servo rate (T = 1 ms), a fixed sample of the campaign
// generator's scenarios (cli::CampaignScenario(), seed kCampaignSeed,
// indices 0 .. kCampaignCount - 1, the default campaign base) and the hard
// scenario cli/scenarios/hard_hardware.yaml.
//
// Each run is the guard alone along the run's reference, each sample
// planned from the committed state: the closed loop feeds the guard the
// same reference samples and the guard never reads the plant, so its plans
// (modes, segments, work) are those of the closed-loop run, bit for bit.
//
// Counters of BM_GuardSet/<set> (per-sample distributions over every
// sample of the set, nearest rank):
//   <mode>_{median,p99,max}_us   wall time GuardStep() reports, per mode
//   <mode>_cpu_{...}_us          this thread's CPU time around GuardStep()
//                                (without the preemption a shared machine
//                                adds)
//   <mode>_samples               samples in that mode
//   rms_plan_error_mrad          RMS over the samples whose raw reference
//                                at t + T lies inside the joint's limits
//                                of q_r(t + T) - qd(t + T) (the committed
//                                end against the raw reference), both
//                                joints pooled, mrad: the tracking the plan
//                                gives (the plant adds the controller's
//                                error)
//   enclosures_{median,p99,max}  torque enclosures per sample (every mode)
//   evaluations_{median,max}     search evaluations F per sample
//   cut_samples                  samples a hard work bound cut
//                                (GuardStatistics::budget_cut)
//   stop_samples                 samples that commit the verified stop:
//                                every BRAKE sample, and the LIMIT samples
//                                whose stop beat the search's step (the
//                                same motion under either label)
//   cpu_us_per_enclosure         CPU time over torque enclosures, all
//                                samples: the time one unit of work costs
//   gap_max                      largest objective gap of a LIMIT sample,
//                                (rad/s)^2
//   runs, samples
// A table of the same figures is printed to stdout after each set.
// ARMGUARD_MAX_ENCLOSURES=N, ARMGUARD_FIRST_CANDIDATE_ENCLOSURES=N and
// ARMGUARD_BISECTION_STOP_PIECES=N replace those settings of every run;
// ARMGUARD_CAMPAIGN_RUNS=N takes the first N scenarios of the campaign
// generator instead of kCampaignCount (a larger sample for figures, such as
// BRAKE counts, that move with the trajectory). ARMGUARD_EPSILON=X replaces
// every run's GuardSettings::epsilon: the campaign's RMS and BRAKE figures
// are chaotic (a plan a few ulps different moves the trajectory,
// docs/safety.md "Work bound"), and runs with epsilon perturbed by a
// percent give their spread.
//
// Run: ninja -C build guard_sets_benchmark &&
//      build/benchmarks/guard_sets_benchmark

#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "armguard/cli/campaign_scenario.h"
#include "armguard/cli/run_options.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/diagrams/paper_scenario.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/safety/guard_step.h"
#include "armguard/testing/trajectory_sample.h"

namespace armguard::safety {
namespace {

constexpr unsigned long long kCampaignSeed = 20261217;  // the campaign
constexpr int kCampaignCount = 100;

double ThreadMicroseconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// Nearest rank, as the run monitor's.
double Quantile(std::vector<double> x, double q) {
  if (x.empty()) return 0.0;
  std::sort(x.begin(), x.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(x.size())));
  return x[std::min(x.size() - 1, rank == 0 ? 0 : rank - 1)];
}

// What a set's samples add up to.
struct SetFigures {
  std::vector<double> wall[3], cpu[3];
  std::vector<double> enclosures, evaluations;
  double error_squared = 0.0;
  long error_count = 0;
  long cut = 0;
  long stop_commits = 0;
  double gap_max = 0.0;
  long runs = 0;
  double cpu_total = 0.0;
  double enclosures_total = 0.0;
};

// ARMGUARD_MAX_ENCLOSURES, ARMGUARD_FIRST_CANDIDATE_ENCLOSURES and
// ARMGUARD_BISECTION_STOP_PIECES, when set, replace every run's
// GuardSettings::max_enclosures, first_candidate_enclosures and
// bisection_stop_pieces: the trade-off between work, time and tracking,
// measured on the same scenarios.
int EnvironmentCount(const char* name) {
  const char* text = std::getenv(name);
  return text != nullptr ? std::atoi(text) : 0;
}

void RunGuardAlone(const diagrams::SimulationOptions& options, SetFigures* figures) {
  GuardSettings settings = options.guard;
  settings.limits = options.limits;
  if (const int n = EnvironmentCount("ARMGUARD_MAX_ENCLOSURES"); n > 0) {
    settings.max_enclosures = n;
  }
  if (const int n = EnvironmentCount("ARMGUARD_BISECTION_STOP_PIECES"); n > 0) {
    settings.bisection_stop_pieces = n;
  }
  if (const int n = EnvironmentCount("ARMGUARD_FIRST_CANDIDATE_ENCLOSURES"); n > 0) {
    settings.first_candidate_enclosures = n;
  }
  if (const char* epsilon = std::getenv("ARMGUARD_EPSILON"); epsilon != nullptr) {
    settings.epsilon = std::atof(epsilon);
  }
  const GuardModel model = MakeGuardModel(options.arm, settings);
  VelocitySearch search(model);
  const std::shared_ptr<const systems::Trajectory> reference =
      options.reference
          ? options.reference
          : std::make_shared<systems::PiecewisePolynomial>(systems::MakePaperReference());
  const ReferenceSample start = test::SampleOf(*reference, 0.0);
  Vec2<double> q0 = start.q, v0 = start.v;
  if (!options.initial_state_from_reference) {
    q0 = {options.initial_position[0], options.initial_position[1]};
    v0 = {options.initial_velocity[0], options.initial_velocity[1]};
  }
  GuardState guard = MakeInitialGuardState(model, q0, v0, 0.0);
  const double period = settings.period;
  const long samples = std::lround(std::floor(options.duration / period + 1e-9)) + 1;
  ReferenceSample now = start;
  for (long k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) * period;
    const ReferenceSample next = test::SampleOf(*reference, t + period);
    GuardStatistics statistics;
    const double cpu_start = ThreadMicroseconds();
    GuardStep(model, &search, t, now, next, &guard, &statistics);
    const double cpu = ThreadMicroseconds() - cpu_start;
    const int mode = static_cast<int>(statistics.mode);
    figures->cpu_total += cpu;
    figures->enclosures_total += static_cast<double>(statistics.torque_enclosures);
    // The first sample checks the initial state with cold caches.
    if (k > 0) {
      figures->wall[mode].push_back(statistics.microseconds);
      figures->cpu[mode].push_back(cpu);
    }
    figures->enclosures.push_back(static_cast<double>(statistics.torque_enclosures));
    figures->evaluations.push_back(statistics.boxes_evaluated);
    if (statistics.budget_cut) ++figures->cut;
    if (statistics.mode != GuardMode::kTrack && guard.segment.kind == SegmentKind::kStop) {
      ++figures->stop_commits;
    }
    if (statistics.mode == GuardMode::kLimit) {
      figures->gap_max = std::max(figures->gap_max, statistics.objective_gap);
    }
    for (int i = 0; i < 2; ++i) {
      if (next.q[i] >= options.limits.position_lower[i] &&
          next.q[i] <= options.limits.position_upper[i]) {
        const double e = guard.q[i] - next.q[i];
        figures->error_squared += e * e;
        ++figures->error_count;
      }
    }
    now = next;
  }
  ++figures->runs;
}

std::string SourcePath(const std::string& relative) {
  return std::string(ARMGUARD_SOURCE_DIR) + "/" + relative;
}

std::vector<diagrams::SimulationOptions> SetOptions(int set) {
  std::vector<diagrams::SimulationOptions> runs;
  if (set == 0 || set == 1) {
    for (const diagrams::PaperRun& run : diagrams::PaperRuns()) {
      if (!run.options.guard_enabled) continue;
      runs.push_back(run.options);
      if (set == 1) runs.back().guard.period = 0.001;
    }
  } else if (set == 2) {
    const cli::Scenario base = cli::DefaultCampaignBase();
    const int requested = EnvironmentCount("ARMGUARD_CAMPAIGN_RUNS");
    const int count = requested > 0 ? requested : kCampaignCount;
    for (int index = 0; index < count; ++index) {
      const cli::Scenario scenario = cli::CampaignScenario(base, kCampaignSeed, index);
      if (!scenario.guard.enabled) continue;
      runs.push_back(cli::SimulationOptionsOf(scenario, cli::RunOutputs{}));
    }
  } else {
    const cli::Scenario scenario =
        cli::ParseScenarioFile(SourcePath("cli/scenarios/hard_hardware.yaml"));
    runs.push_back(cli::SimulationOptionsOf(scenario, cli::RunOutputs{}));
  }
  return runs;
}

const char* SetName(int set) {
  static const char* const kNames[] = {"paper", "paper_T1ms", "campaign", "hard"};
  return kNames[set];
}

void BM_GuardSet(benchmark::State& state) {
  const int set = static_cast<int>(state.range(0));
  const std::vector<diagrams::SimulationOptions> runs = SetOptions(set);
  SetFigures figures;
  for (auto _ : state) {
    for (const diagrams::SimulationOptions& options : runs) RunGuardAlone(options, &figures);
  }
  static const char* const kModes[] = {"track", "limit", "brake"};
  std::printf("\n%-10s %5s %7s | %8s %8s %8s | %8s %8s %8s\n", SetName(set), "mode", "samples",
              "med_us", "p99_us", "max_us", "cpu_med", "cpu_p99", "cpu_max");
  for (int m = 0; m < 3; ++m) {
    const std::string mode = kModes[m];
    const double values[6] = {Quantile(figures.wall[m], 0.5), Quantile(figures.wall[m], 0.99),
                              Quantile(figures.wall[m], 1.0), Quantile(figures.cpu[m], 0.5),
                              Quantile(figures.cpu[m], 0.99), Quantile(figures.cpu[m], 1.0)};
    state.counters[mode + "_median_us"] = values[0];
    state.counters[mode + "_p99_us"] = values[1];
    state.counters[mode + "_max_us"] = values[2];
    state.counters[mode + "_cpu_median_us"] = values[3];
    state.counters[mode + "_cpu_p99_us"] = values[4];
    state.counters[mode + "_cpu_max_us"] = values[5];
    state.counters[mode + "_samples"] = static_cast<double>(figures.wall[m].size());
    std::printf("%-10s %5s %7zu | %8.1f %8.1f %8.1f | %8.1f %8.1f %8.1f\n", "", kModes[m],
                figures.wall[m].size(), values[0], values[1], values[2], values[3], values[4],
                values[5]);
  }
  const double rms_mrad =
      figures.error_count > 0
          ? 1e3 * std::sqrt(figures.error_squared / static_cast<double>(figures.error_count))
          : 0.0;
  state.counters["rms_plan_error_mrad"] = rms_mrad;
  state.counters["enclosures_median"] = Quantile(figures.enclosures, 0.5);
  state.counters["enclosures_p99"] = Quantile(figures.enclosures, 0.99);
  state.counters["enclosures_max"] = Quantile(figures.enclosures, 1.0);
  state.counters["evaluations_median"] = Quantile(figures.evaluations, 0.5);
  state.counters["evaluations_max"] = Quantile(figures.evaluations, 1.0);
  state.counters["cut_samples"] = static_cast<double>(figures.cut);
  state.counters["stop_samples"] = static_cast<double>(figures.stop_commits);
  state.counters["gap_max"] = figures.gap_max;
  const double us_per_enclosure =
      figures.enclosures_total > 0.0 ? figures.cpu_total / figures.enclosures_total : 0.0;
  state.counters["cpu_us_per_enclosure"] = us_per_enclosure;
  state.counters["runs"] = static_cast<double>(figures.runs);
  state.counters["samples"] = static_cast<double>(figures.enclosures.size());
  std::printf(
      "%-10s runs %ld samples %zu | rms plan error %.4f mrad | enclosures median %.0f p99 %.0f "
      "max %.0f | evaluations median %.0f max %.0f | cut %ld | stop commits %ld | gap max %.3g | "
      "cpu us per enclosure %.3f\n",
      "", figures.runs, figures.enclosures.size(), rms_mrad, Quantile(figures.enclosures, 0.5),
      Quantile(figures.enclosures, 0.99), Quantile(figures.enclosures, 1.0),
      Quantile(figures.evaluations, 0.5), Quantile(figures.evaluations, 1.0), figures.cut,
      figures.stop_commits, figures.gap_max, us_per_enclosure);
  std::fflush(stdout);
}
BENCHMARK(BM_GuardSet)
    ->ArgName("set")
    ->DenseRange(0, 3)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace armguard::safety

BENCHMARK_MAIN();
