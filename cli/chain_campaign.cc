#include "armguard/cli/chain_campaign.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>
#include <vector>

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

// One finished run, as its campaign.csv row and what the totals need.
struct ChainCampaignRow {
  long long index = 0;
  std::string kind;
  double period = 0.0, payload = 0.0;
  ChainRunSummary summary;
  std::string error;  // the run failed (summary.status kFailed)
};

std::string CsvNumber(double x) { return std::isfinite(x) ? FormatNumber(x) : std::string(); }

std::string CsvRecord(const ChainCampaignRow& row) {
  const ChainRunSummary& s = row.summary;
  const int n = static_cast<int>(s.result.peak_torque.size());
  double distance = INFINITY, ratio = 0.0;
  for (int i = 0; i < n; ++i) {
    distance = std::min(distance, s.min_limit_distance[i]);
    ratio = std::max(ratio, s.max_torque_ratio[i]);
  }
  std::ostringstream line;
  // The kind and the error are quoted; neither holds a quote.
  line << row.index << ",\"" << row.kind << "\"," << CsvNumber(row.period) << ','
       << CsvNumber(row.payload) << ',' << ToString(s.status) << ',' << s.result.collisions.size()
       << ',' << CsvNumber(distance) << ',' << CsvNumber(ratio) << ',' << s.track << ',' << s.limit
       << ',' << s.brake << ',' << s.enclosures_max << ',' << s.budget_cut_samples << ','
       << CsvNumber(s.wall_s) << ",\"" << row.error << "\"\n";
  return line.str();
}

// The totals over the finished runs.
struct ChainCampaignTotals {
  long long finished = 0, safe = 0, collision = 0, torque_exceeded = 0, failed = 0;
  double worst_limit_distance = INFINITY, worst_torque_ratio = 0.0;
  long long worst_distance_run = -1, worst_ratio_run = -1;
  std::vector<long long> failing;
  void Add(const ChainCampaignRow& row) {
    ++finished;
    const ChainRunSummary& s = row.summary;
    switch (s.status) {
      case RunStatus::kSafe:
      case RunStatus::kInterrupted:
        ++safe;
        break;
      case RunStatus::kCollision:
        ++collision;
        break;
      case RunStatus::kTorqueExceeded:
        ++torque_exceeded;
        break;
      case RunStatus::kFailed:
        ++failed;
        break;
    }
    if (s.status != RunStatus::kSafe && s.status != RunStatus::kInterrupted) {
      failing.push_back(row.index);
    }
    if (s.status == RunStatus::kFailed) return;
    for (std::size_t i = 0; i < s.result.peak_torque.size(); ++i) {
      if (s.min_limit_distance[i] < worst_limit_distance) {
        worst_limit_distance = s.min_limit_distance[i];
        worst_distance_run = row.index;
      }
      if (s.max_torque_ratio[i] > worst_torque_ratio) {
        worst_torque_ratio = s.max_torque_ratio[i];
        worst_ratio_run = row.index;
      }
    }
  }
  long long unsafe() const { return collision + torque_exceeded; }
};

ChainCampaignRow RunOne(const ChainCampaignOptions& options, const std::string& writing,
                        long long index, std::mutex& files) {
  ChainCampaignRow row;
  row.index = index;
  ChainScenario scenario;
  try {
    scenario = ChainCampaignScenario(options.base, options.arms, options.seed, index, &row.kind);
    row.period = scenario.guard.period;
    row.payload = scenario.chain.payload;
    row.summary = RunChainScenario(scenario, {}, {});
  } catch (const std::exception& e) {
    row.summary.status = RunStatus::kFailed;
    row.error = e.what();
    std::replace(row.error.begin(), row.error.end(), '"', '\'');
  }
  const RunStatus status = row.summary.status;
  if (status != RunStatus::kSafe && !row.kind.empty()) {
    std::lock_guard lock(files);
    std::error_code ignored;
    fs::create_directories(writing + "/failing", ignored);
    std::ostringstream name;
    name << writing << "/failing/run_" << index << ".yaml";
    std::ofstream file(name.str());
    file << ChainScenarioToYaml(scenario, "chain campaign seed " + std::to_string(options.seed) +
                                              ", run " + std::to_string(index) + ": " +
                                              ToString(status) + "\nreplay: armguard simulate " +
                                              "failing/run_" + std::to_string(index) +
                                              ".yaml --out DIR");
  }
  return row;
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
  if (kind != nullptr) {
    *kind = s.chain.name + " sinusoid, " + std::to_string(leaving) + " of " +
            std::to_string(s.chain.size()) + " joints leaving";
  }
  ValidateChainScenario(s);
  return s;
}

std::string ChainCampaignCsvHeader() {
  return "index,kind,period,payload,status,collisions,min_limit_distance,max_torque_ratio,"
         "track,limit,brake,enclosures_max,budget_cut_samples,wall_s,error\n";
}

int RunChainCampaign(const ChainCampaignOptions& options, std::ostream& out, std::ostream& err) {
  if (options.count < 1 || options.count > 1000000000LL) {
    throw std::invalid_argument("campaign: count = " + std::to_string(options.count) +
                                " is not accepted; accepted: an integer from 1 to 10^9");
  }
  // A generator bug shows at once.
  ChainCampaignScenario(options.base, options.arms, options.seed, 0);
  const int threads = static_cast<int>(std::clamp<long long>(options.threads, 1, options.count));
  RunFolder folder("campaign", options.out_dir);
  const std::string& writing = folder.writing();
  std::ofstream csv(writing + "/campaign.csv");
  csv << ChainCampaignCsvHeader() << std::flush;
  ChainCampaignTotals totals;
  // Rows finish out of order; they are written in index order, each as
  // soon as every run before it has finished.
  std::map<long long, ChainCampaignRow> pending;
  long long next_to_write = 0;
  std::mutex mutex, files;
  std::atomic<long long> next{0};
  const StopSignals signals;
  const auto start = std::chrono::steady_clock::now();
  long long reported = 0;
  auto worker = [&] {
    while (StopSignals::count() == 0) {
      const long long index = next.fetch_add(1);
      if (index >= options.count) break;
      ChainCampaignRow row = RunOne(options, writing, index, files);
      std::lock_guard lock(mutex);
      pending.emplace(index, std::move(row));
      while (!pending.empty() && pending.begin()->first == next_to_write) {
        const ChainCampaignRow& done = pending.begin()->second;
        csv << CsvRecord(done) << std::flush;
        totals.Add(done);
        pending.erase(pending.begin());
        ++next_to_write;
      }
      if (totals.finished >= reported + std::max(1LL, options.count / 10)) {
        reported = totals.finished;
        err << "armguard campaign: " << totals.finished << " of " << options.count << " runs, "
            << totals.unsafe() << " unsafe, " << totals.failed << " failed\n";
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  for (std::thread& thread : pool) thread.join();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const bool interrupted = totals.finished < options.count;
  json campaign;
  campaign["armguard_version"] = ArmguardVersion();
  // The base's arm (random arms: each run's is in campaign.csv's kind).
  campaign["chain"] = options.base.chain.name;
  campaign["joints"] = options.base.chain.size();
  campaign["count"] = options.count;
  campaign["seed"] = options.seed;
  campaign["base"] = options.base_path;
  campaign["arms"] = options.arms == ChainCampaignArms::kBase     ? "base"
                     : options.arms == ChainCampaignArms::kPlanar ? "planar"
                                                                  : "spatial";
  campaign["threads"] = threads;
  campaign["finished"] = totals.finished;
  campaign["interrupted"] = interrupted;
  campaign["safe"] = totals.safe;
  campaign["unsafe"] = totals.unsafe();
  campaign["collision"] = totals.collision;
  campaign["torque_exceeded"] = totals.torque_exceeded;
  campaign["failed"] = totals.failed;
  campaign["worst_min_limit_distance"] = {
      {"value", std::isfinite(totals.worst_limit_distance) ? json(totals.worst_limit_distance)
                                                           : json(nullptr)},
      {"run", totals.worst_distance_run}};
  campaign["worst_max_torque_ratio"] = {{"value", totals.worst_torque_ratio},
                                        {"run", totals.worst_ratio_run}};
  campaign["wall_s"] = wall_s;
  campaign["runs_per_s"] = totals.finished / wall_s;
  campaign["failing"] = json::array();
  for (const long long index : totals.failing) {
    campaign["failing"].push_back("failing/run_" + std::to_string(index) + ".yaml");
  }
  csv.close();
  WriteJsonFile(writing + "/campaign.json", campaign);
  folder.Commit();
  const std::string arms =
      options.arms == ChainCampaignArms::kBase
          ? options.base.chain.name
          : std::string("random ") + campaign["arms"].get<std::string>() + " arms";
  out << "armguard campaign: " << totals.finished << " runs of " << arms << " (seed "
      << options.seed << ", " << threads << (threads == 1 ? " thread" : " threads") << ") in "
      << FormatNumber(std::round(wall_s * 10) / 10) << " s ("
      << FormatNumber(std::round(totals.finished / wall_s * 10) / 10) << " runs/s): " << totals.safe
      << " safe, " << totals.unsafe() << " unsafe (" << totals.collision << " collision, "
      << totals.torque_exceeded << " torque excess), " << totals.failed
      << " failed; worst limit distance "
      << FormatNumber(std::round(totals.worst_limit_distance * 1e6) / 1e6)
      << " rad, worst torque ratio "
      << FormatNumber(std::round(totals.worst_torque_ratio * 1e4) / 1e4) << "\n"
      << "wrote " << folder.final() << "/campaign.csv, campaign.json"
      << (totals.failing.empty() ? "" : ", failing/") << "\n";
  if (totals.unsafe() > 0) return kExitUnsafe;
  if (totals.failed > 0) return kExitFailure;
  if (interrupted) {
    out << "interrupted after " << totals.finished << " of " << options.count << " runs\n";
    return kExitInterrupted;
  }
  return kExitSafe;
}

}  // namespace armguard::cli
