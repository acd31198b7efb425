#include "armguard/cli/chain_campaign.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>
#include <vector>

#include "armguard/cli/campaign.h"
#include "armguard/cli/campaign_record.h"
#include "armguard/cli/chain_campaign_record.h"
#include "armguard/cli/chain_mismatch_estimate.h"
#include "armguard/cli/chain_run.h"
#include "armguard/cli/commands.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/run_random.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/stop_signals.h"
#include "armguard/cli/summary.h"
#include "armguard/cli/version.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

double R(double x) { return RunRandom::Round(x); }

// A margin that is at least `error` after R()'s rounding to 6 digits
// (which moves it by at most 5e-6 of itself).
double NextUpMargin(double error) { return error * (1.0 + 1e-5) + 1e-9; }

ChainCampaignRow RunOne(const ChainCampaignOptions& options, const std::string& writing,
                        long long index, std::mutex& files) {
  ChainCampaignRow row;
  row.index = index;
  ChainScenario scenario;
  ChainRunSummary summary;
  try {
    scenario = ChainCampaignScenario(options.base, options.arms, options.seed, index, &row.kind);
    row.period = scenario.guard.period;
    row.payload = scenario.chain.payload;
    row.controller_payload = scenario.controller_payload;
    row.margin = scenario.guard.margin;
    summary = RunChainScenario(scenario, {}, {});
  } catch (const std::exception& e) {
    summary.status = RunStatus::kFailed;
    row.error = e.what();
  }
  row.status = summary.status;
  row.collisions = static_cast<long>(summary.result.collisions.size());
  for (std::size_t i = 0; i < summary.result.peak_torque.size(); ++i) {
    row.min_limit_distance = std::min(row.min_limit_distance, summary.min_limit_distance[i]);
    row.max_torque_ratio = std::max(row.max_torque_ratio, summary.max_torque_ratio[i]);
  }
  row.track = summary.track;
  row.limit = summary.limit;
  row.brake = summary.brake;
  row.enclosures_max = summary.enclosures_max;
  row.budget_cut_samples = summary.budget_cut_samples;
  row.wall_s = summary.wall_s;
  if (row.status != RunStatus::kSafe && !row.kind.empty()) {
    std::lock_guard lock(files);
    std::error_code ignored;
    fs::create_directories(writing + "/failing", ignored);
    std::ofstream file(writing + "/failing/" + ChainFailingName(index));
    file << ChainScenarioToYaml(scenario, "chain campaign seed " + std::to_string(options.seed) +
                                              ", run " + std::to_string(index) + ": " +
                                              ToString(row.status) +
                                              "\nreplay: armguard simulate " + "failing/" +
                                              ChainFailingName(index) + " --out DIR");
  }
  return row;
}

// What campaign.json says of the campaign `options` describes (before it
// ran: nothing finished).
CampaignState StateOf(const ChainCampaignOptions& options) {
  CampaignState state;
  state.seed = options.seed;
  state.count = options.count;
  state.shard = options.shard;
  state.version = ArmguardVersion();
  state.base = options.base_path;
  state.base_scenario = ChainBaseScenarioJson(options.base, options.arms);
  return state;
}

}  // namespace

ChainScenario ChainCampaignScenario(const ChainScenario& base, ChainCampaignArms arms,
                                    std::uint64_t seed, long long index, std::string* kind) {
  RunRandom rng(seed, index);
  ChainScenario s = base;
  if (arms != ChainCampaignArms::kBase) {
    s.chain = DrawCampaignArm(rng, arms, base.guard.payload_upper);
    s.preset.clear();
    s.kv.assign(s.chain.size(), base.kv.empty() ? 20.0 : base.kv[0]);
  }
  s.guard.period = R(rng.LogUniform(0.005, 0.05));
  s.chain.payload = R(rng.Uniform(base.guard.payload_lower, base.guard.payload_upper));
  s.chain.payload = std::clamp(s.chain.payload, base.guard.payload_lower, base.guard.payload_upper);
  s.reference = ChainReferenceSpec{};
  s.reference.sinusoid = true;
  int leaving = 0;
  for (int i = 0; i < s.chain.size(); ++i) {
    const multibody::ChainJointLimits& l = s.chain.limits[i];
    const double middle = 0.5 * (l.position_lower + l.position_upper);
    const double half = 0.5 * (l.position_upper - l.position_lower);
    const double offset = R(middle + rng.Uniform(-0.25, 0.25) * half);
    const double amplitude = R(rng.Uniform(0.3, 1.3) * half);
    const double speed = rng.Uniform(0.3, 1.2) * l.velocity;
    s.reference.offset.push_back(offset);
    s.reference.amplitude.push_back(amplitude);
    s.reference.frequency.push_back(R(speed / (2.0 * std::numbers::pi * amplitude)));
    s.reference.phase.push_back(R(rng.Uniform(0.0, 2.0 * std::numbers::pi)));
    leaving += offset + amplitude > l.position_upper || offset - amplitude < l.position_lower;
  }
  s.initial_state = ChainInitialState{};
  // The controller's model assumes a payload of its own in the guard's
  // interval, and the margin is kMismatchMarginFactor times the tracking
  // error that mismatch can cause (chain_mismatch_estimate.h). Where that
  // would take more than kMismatchRangeFraction of a joint's range, the
  // model assumes the interval's middle, the least mismatch it can have;
  // where even that would, the arm's own payload (the run has no mismatch
  // and keeps the base's margin).
  double shortest_range = INFINITY;
  for (const multibody::ChainJointLimits& l : s.chain.limits) {
    shortest_range = std::min(shortest_range, l.position_upper - l.position_lower);
  }
  // The margin a model payload needs (it sets s.controller_payload).
  const auto margin_for = [&](double model_payload) {
    s.controller_payload = model_payload;
    return kMismatchMarginFactor * EstimateChainMismatch(s).largest_tracking_error;
  };
  const double widest = kMismatchRangeFraction * shortest_range;
  double margin =
      margin_for(std::clamp(R(rng.Uniform(base.guard.payload_lower, base.guard.payload_upper)),
                            base.guard.payload_lower, base.guard.payload_upper));
  if (margin > widest) {
    margin = margin_for(R(0.5 * (base.guard.payload_lower + base.guard.payload_upper)));
  }
  if (margin <= widest) {
    s.guard.margin = std::max(base.guard.margin, R(NextUpMargin(margin)));
  } else {
    s.controller_payload = s.chain.payload;
  }
  if (kind != nullptr) {
    *kind = s.chain.name + " sinusoid, " + std::to_string(leaving) + " of " +
            std::to_string(s.chain.size()) + " joints leaving";
  }
  ValidateChainScenario(s);
  return s;
}

int RunChainCampaign(const ChainCampaignOptions& options, std::ostream& out, std::ostream& err) {
  if (options.count < 1 || options.count > kMaxCampaignRuns) {
    throw std::invalid_argument("campaign: count = " + std::to_string(options.count) +
                                " is not accepted; accepted: an integer from 1 to 10^9");
  }
  const RunRange runs = ShardRuns(options.count, options.shard);
  // A generator bug shows at once.
  ChainCampaignScenario(options.base, options.arms, options.seed, runs.first);
  const int threads =
      static_cast<int>(std::clamp<long long>(options.threads, 1, std::max(1LL, runs.size())));
  RunFolder folder("campaign", options.out_dir);
  const std::string& writing = folder.writing();
  std::ofstream csv(writing + "/campaign.csv");
  csv << ChainCampaignCsvHeader() << std::flush;
  ChainCampaignTotals totals;
  long long next_to_write = runs.first;
  const auto write = [&](ChainCampaignRow&& row) {
    csv << ChainCampaignCsvRecord(row) << std::flush;
    totals.Add(row);
    ++next_to_write;
  };
  const double earlier_wall =
      options.resume ? TakeOverInterruptedCampaign(StateOf(options), options.out_dir, writing,
                                                   [&](const std::string& path) {
                                                     ReadChainCampaignCsv(path, runs.first, write);
                                                   })
                     : 0.0;
  const long long resumed = next_to_write;
  // Rows finish out of order; they are written in index order, each as
  // soon as every run before it has finished.
  std::map<long long, ChainCampaignRow> pending;
  std::mutex mutex, files;
  std::atomic<long long> next{resumed};
  const StopSignals signals(kCampaignStopMessages);
  const auto start = std::chrono::steady_clock::now();
  long long reported = totals.finished;
  auto worker = [&] {
    while (StopSignals::count() == 0) {
      const long long index = next.fetch_add(1);
      if (index >= runs.end) break;
      ChainCampaignRow row = RunOne(options, writing, index, files);
      std::lock_guard lock(mutex);
      pending.emplace(index, std::move(row));
      while (!pending.empty() && pending.begin()->first == next_to_write) {
        write(std::move(pending.begin()->second));
        pending.erase(pending.begin());
      }
      if (totals.finished >= reported + std::max(1LL, runs.size() / 10)) {
        reported = totals.finished;
        err << "armguard campaign: " << totals.finished << " of " << runs.size() << " runs, "
            << totals.unsafe() << " unsafe, " << totals.failed << " failed\n";
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  for (std::thread& thread : pool) thread.join();
  CampaignState state = StateOf(options);
  state.finished = totals.finished;
  state.interrupted = next_to_write < runs.end;
  state.threads = threads;
  state.wall_s = earlier_wall +
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + writing + "/campaign.csv");
  WriteJsonFile(writing + "/campaign.json", ChainCampaignJson(state, totals));
  folder.Commit();
  std::ostringstream what;
  what << "armguard campaign: " << totals.finished << " runs of "
       << (options.arms == ChainCampaignArms::kBase
               ? options.base.chain.name
               : std::string("random ") + ToString(options.arms) + " arms")
       << " (seed " << options.seed
       << HowTheCampaignRan(options.count, options.shard, runs, threads, resumed) << ")";
  const int status =
      ReportChainCampaign(what.str(), totals, state.wall_s, folder.final(), state.interrupted, out);
  if (state.interrupted) {
    out << "interrupted after " << totals.finished << " of " << runs.size()
        << " runs; continue with: armguard campaign --count " << options.count << " --seed "
        << options.seed << (options.shard.whole() ? "" : " --shard " + ShardName(options.shard))
        << " --base " << options.base_path
        << (options.arms == ChainCampaignArms::kBase
                ? ""
                : std::string(" --chains ") + ToString(options.arms))
        << " --out " << folder.final() << " --resume\n";
  }
  return status;
}

int MergeChainCampaignShards(const std::vector<CampaignShardFolder>& shards,
                             const std::string& out_dir, std::ostream& out) {
  const std::string command = "armguard campaign merge: ";
  RunFolder folder("campaign merge", out_dir);
  const std::string csv_path = folder.writing() + "/campaign.csv";
  std::ofstream csv(csv_path);
  csv << ChainCampaignCsvHeader();
  CampaignState merged = shards.front().state;
  merged.shard = CampaignShard{};
  merged.finished = merged.count;
  merged.threads = 0;
  merged.wall_s = 0.0;
  ChainCampaignTotals totals;
  json folders = json::array();
  for (const CampaignShardFolder& shard : shards) {
    long long records = 0;
    const fs::path failing = fs::path(shard.dir) / "failing";
    try {
      ReadChainCampaignCsv(
          shard.dir + "/campaign.csv", shard.runs.first, [&](ChainCampaignRow&& row) {
            csv << ChainCampaignCsvRecord(row);
            totals.Add(row);
            ++records;
            if (row.status == RunStatus::kSafe || row.kind.empty()) return;
            // The scenario of a run that was not safe, as the whole campaign
            // keeps it.
            const std::string name = ChainFailingName(row.index);
            std::error_code error;
            fs::create_directories(fs::path(folder.writing()) / "failing", error);
            fs::copy_file(failing / name, fs::path(folder.writing()) / "failing" / name, error);
            if (error) {
              throw std::invalid_argument("run " + std::to_string(row.index) + "'s scenario " +
                                          (failing / name).string() +
                                          " cannot be copied: " + error.message());
            }
          });
    } catch (const std::invalid_argument& e) {
      throw ShardMergeError(command + shard.dir + ": " + e.what());
    }
    if (records != shard.runs.size()) {
      throw ShardMergeError(command + shard.dir + "/campaign.csv holds " + std::to_string(records) +
                            " runs, its campaign.json " + std::to_string(shard.runs.size()) +
                            "; accepted: a finished shard");
    }
    merged.threads += shard.state.threads;
    merged.wall_s += shard.state.wall_s;
    folders.push_back(shard.dir);
  }
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + csv_path);
  const json shards_json = {{"of", shards.size()}, {"folders", folders}};
  WriteJsonFile(folder.writing() + "/campaign.json",
                ChainCampaignJson(merged, totals, shards_json));
  folder.Commit();
  const std::string what = command + std::to_string(merged.count) + " runs (seed " +
                           std::to_string(merged.seed) + ", " + std::to_string(shards.size()) +
                           " shards, their wall times summed)";
  return ReportChainCampaign(what, totals, merged.wall_s, folder.final(), false, out);
}

int ReportChainCampaign(const std::string& what, const ChainCampaignTotals& totals, double wall_s,
                        const std::string& folder, bool interrupted, std::ostream& out) {
  out << what << " in " << FormatNumber(std::round(wall_s * 10) / 10) << " s ("
      << FormatNumber(wall_s > 0 ? std::round(totals.finished / wall_s * 10) / 10 : 0.0)
      << " runs/s): " << totals.safe << " safe, " << totals.unsafe() << " unsafe ("
      << totals.collision << " collision, " << totals.torque_exceeded << " torque excess), "
      << totals.failed << " failed; worst limit distance "
      << FormatNumber(std::round(totals.worst_limit_distance * 1e6) / 1e6)
      << " rad, worst torque ratio "
      << FormatNumber(std::round(totals.worst_torque_ratio * 1e4) / 1e4) << "\n"
      << "wrote " << folder << "/campaign.csv, campaign.json"
      << (totals.failing.empty() ? "" : ", failing/") << "\n";
  if (totals.unsafe() > 0) return kExitUnsafe;
  if (totals.failed > 0) return kExitFailure;
  if (interrupted) return kExitInterrupted;
  return kExitSafe;
}

}  // namespace armguard::cli
