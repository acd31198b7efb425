#include "armguard/cli/campaign.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "armguard/cli/commands.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/stop_signals.h"
#include "armguard/cli/summary.h"
#include "armguard/cli/version.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;

std::string Duration(double seconds) {
  std::ostringstream text;
  if (seconds < 120) {
    text << std::fixed << std::setprecision(1) << seconds << " s";
  } else {
    const long s = std::lround(seconds);
    text << s / 60 << " min " << std::setw(2) << std::setfill('0') << s % 60 << " s";
  }
  return text.str();
}

// Draws and runs run `index`; a run that is not safe has its scenario
// written to `writing`/failing/ at once, so an interrupted campaign keeps
// its findings (`files` serialises the writes). The file says how to replay
// it from the campaign's folder, so that a shard's file is the whole
// campaign's.
CampaignRow RunOne(const CampaignOptions& options, const std::string& writing, long long index,
                   std::mutex& files) {
  CampaignRow row;
  row.index = index;
  Scenario scenario;
  try {
    scenario = CampaignScenario(options.base, options.seed, index, &row.kind);
    row.drawn = DrawnFigures{scenario.arm.gravity > 0,
                             scenario.guard.period,
                             scenario.arm.payload,
                             {scenario.guard.payload_lower, scenario.guard.payload_upper},
                             scenario.controller.payload};
    row.result = RunScenario(scenario, RunOutputs{});
  } catch (const std::exception& e) {
    row.result.status = RunStatus::kFailed;
    row.result.error =
        std::string(row.drawn ? "the run failed: " : "drawing the scenario failed: ") + e.what();
  }
  if (row.result.status != RunStatus::kSafe && row.drawn) {
    const std::string failing_dir = writing + "/failing";
    std::lock_guard lock(files);
    std::error_code ignored;
    fs::create_directories(failing_dir, ignored);
    std::ofstream file(failing_dir + "/" + FailingName(index));
    std::ostringstream comment;
    comment << "campaign seed " << options.seed << ", run " << index << " (" << row.kind
            << "): " << ToString(row.result.status);
    if (!row.result.error.empty()) comment << ": " << row.result.error;
    comment << "\nreplay (in the campaign's folder): armguard simulate failing/"
            << FailingName(index) << " --out DIR";
    file << ScenarioToYaml(scenario, comment.str());
  }
  return row;
}

// The finished runs so far, shared by the workers and the progress report.
struct CampaignProgress {
  std::mutex mutex;
  std::condition_variable changed;
  long long finished = 0;
  long long unsafe = 0;
  long long failed = 0;
  int workers_left = 0;  // the report ends when none is left
};

// Progress on `err` until every worker is done: a bar redrawn every 200
// ms, or a line every 10 % or every 30 s, whichever comes first.
void ReportProgress(const CampaignOptions& options, long long count,
                    std::chrono::steady_clock::time_point start, CampaignProgress& progress,
                    std::ostream& err) {
  std::unique_lock lock(progress.mutex);
  auto last_line = std::chrono::steady_clock::now();
  long long last_reported = -1;
  while (progress.workers_left > 0) {
    progress.changed.wait_for(lock, std::chrono::milliseconds(options.progress_bar ? 200 : 1000));
    const long long finished = progress.finished;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const double eta = finished > 0 ? elapsed * (count - finished) / finished : 0.0;
    if (options.progress_bar) {
      const int width = 30;
      const int filled = static_cast<int>(width * finished / count);
      err << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
          << finished << "/" << count << "  unsafe " << progress.unsafe << "  failed "
          << progress.failed << "  " << Duration(elapsed) << " (eta " << Duration(eta) << ")   "
          << std::flush;
    } else {
      const long long step = std::max<long long>(1, count / 10);
      const bool milestone = finished / step != last_reported / step;
      if (finished != last_reported && (milestone || now - last_line > std::chrono::seconds(30) ||
                                        finished == count || progress.workers_left == 0)) {
        err << "campaign: " << finished << "/" << count << " runs, unsafe " << progress.unsafe
            << ", failed " << progress.failed << ", " << Duration(elapsed) << " elapsed\n"
            << std::flush;
        last_line = now;
        last_reported = finished;
      }
    }
  }
  if (options.progress_bar) err << "\n";
}

// campaign.csv, written one record at a time in index order as the runs
// finish (in any order), flushed each time: an interrupted campaign keeps a
// prefix of its runs, and the totals follow the same order.
class CampaignWriter {
 public:
  // The records from run `first` on.
  CampaignWriter(const std::string& path, long long first, CampaignTotals* totals)
      : path_(path), csv_(path), totals_(totals), next_(first) {
    csv_ << CampaignCsvHeader() << std::flush;
    if (!csv_) throw std::runtime_error("cannot write " + path_);
  }
  void Finished(CampaignRow row) {
    pending_.emplace(row.index, std::move(row));
    while (!pending_.empty() && pending_.begin()->first == next_) {
      const CampaignRow& ready = pending_.begin()->second;
      csv_ << CampaignCsvRecord(ready) << std::flush;
      if (!csv_) throw std::runtime_error("cannot write " + path_);
      totals_->Add(ready);
      pending_.erase(pending_.begin());
      ++next_;
    }
  }
  // The next run to be written: every run before it (from `first`) is.
  long long next() const { return next_; }

 private:
  std::string path_;
  std::ofstream csv_;
  CampaignTotals* totals_;
  std::map<long long, CampaignRow> pending_;
  long long next_;
};

// What campaign.json says of the campaign `options` describes (before it
// ran: nothing finished).
CampaignState StateOf(const CampaignOptions& options) {
  CampaignState state;
  state.seed = options.seed;
  state.count = options.count;
  state.shard = options.shard;
  state.version = ArmguardVersion();
  state.base = options.base_path.empty() ? "(default campaign base)" : options.base_path;
  state.base_scenario = ScenarioJson(options.base);
  return state;
}

}  // namespace

int RunCampaign(const CampaignOptions& options, std::ostream& out, std::ostream& err) {
  if (options.count < 1 || options.count > kMaxCampaignRuns) {
    throw std::invalid_argument("campaign: count = " + std::to_string(options.count) +
                                " is not accepted; accepted: an integer from 1 to 10^9");
  }
  const RunRange runs = ShardRuns(options.count, options.shard);
  const int threads = static_cast<int>(
      std::min<long long>(std::max(1, options.threads), std::max(1LL, runs.size())));
  // Draw the shard's first scenario before any run: a bug in the generator
  // shows at once.
  CampaignScenario(options.base, options.seed, runs.first);
  // Written into the folder's incomplete copy, moved into out_dir when the
  // campaign is done or interrupted (run_folder.h).
  RunFolder folder("campaign", options.out_dir);
  const std::string& writing = folder.writing();
  CampaignTotals totals(options.seed);
  CampaignWriter writer(writing + "/campaign.csv", runs.first, &totals);
  const double earlier_wall =
      options.resume
          ? TakeOverInterruptedCampaign(StateOf(options), options.out_dir, writing,
                                        [&](const std::string& csv) {
                                          ReadCampaignCsv(csv, runs.first, [&](CampaignRow&& row) {
                                            writer.Finished(std::move(row));
                                          });
                                        })
          : 0.0;
  const long long resumed = writer.next();

  // Running: workers take the next index until none is left, or until a
  // SIGINT / SIGTERM, after which the runs in progress finish (so that the
  // finished runs are exactly first .. next - 1).
  const StopSignals signals(kCampaignStopMessages);
  std::atomic<long long> next{resumed};
  std::mutex files;
  CampaignProgress progress;
  progress.finished = resumed - runs.first;
  progress.workers_left = threads;
  std::exception_ptr write_error;
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    while (StopSignals::count() == 0) {
      const long long index = next.fetch_add(1);
      if (index >= runs.end) break;
      CampaignRow row = RunOne(options, writing, index, files);
      const RunStatus status = row.result.status;
      std::lock_guard lock(progress.mutex);
      try {
        writer.Finished(std::move(row));
      } catch (...) {
        if (!write_error) write_error = std::current_exception();
      }
      ++progress.finished;
      if (status != RunStatus::kSafe) {
        ++(status == RunStatus::kFailed ? progress.failed : progress.unsafe);
      }
      progress.changed.notify_all();
    }
    std::lock_guard lock(progress.mutex);
    --progress.workers_left;
    progress.changed.notify_all();
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  ReportProgress(options, runs.size(), start, progress, err);
  for (auto& thread : pool) thread.join();
  if (write_error) std::rethrow_exception(write_error);

  CampaignState state = StateOf(options);
  state.finished = writer.next() - runs.first;
  state.interrupted = writer.next() < runs.end;
  state.threads = threads;
  state.wall_s = earlier_wall +
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteJsonFile(writing + "/campaign.json", CampaignJson(state, totals));
  folder.Commit();

  std::ostringstream what;
  what << "armguard campaign: " << state.finished << " runs (seed " << options.seed
       << HowTheCampaignRan(options.count, options.shard, runs, threads, resumed) << ")";
  const int status =
      ReportCampaign(what.str(), totals, state.wall_s, folder.final(), state.interrupted, out);
  if (state.interrupted) {
    out << "interrupted (" << SignalName(StopSignals::first_signal()) << ") after "
        << state.finished << " of " << runs.size() << " runs; continue with: armguard campaign "
        << "--count " << options.count << " --seed " << options.seed
        << (options.shard.whole() ? "" : " --shard " + ShardName(options.shard)) << " --out "
        << folder.final() << (options.base_path.empty() ? "" : " --base " + options.base_path)
        << " --resume\n";
  }
  return status;
}

double TakeOverInterruptedCampaign(const CampaignState& now, const std::string& out_dir,
                                   const std::string& writing,
                                   const std::function<void(const std::string&)>& read_rows) {
  const std::string flag = "armguard campaign: --resume: ";
  const fs::path dir = out_dir;
  CampaignState previous;
  try {
    previous = ReadCampaignState(dir.string());
  } catch (const std::invalid_argument& e) {
    throw OutputFolderError(flag + e.what() +
                            "; accepted: the --out of a campaign that was interrupted");
  }
  const auto differs = [&](const char* key, const auto& was, const auto& is) {
    if (was != is) {
      throw OutputFolderError(flag + "the campaign in " + dir.string() + " has " + key + " = " +
                              nlohmann::ordered_json(was).dump() + ", this command " +
                              nlohmann::ordered_json(is).dump() +
                              "; accepted: the same --count, --seed, --shard and --base (and "
                              "--chains) as the interrupted campaign, and the same armguard "
                              "version");
    }
  };
  differs("seed", previous.seed, now.seed);
  differs("count", previous.count, now.count);
  differs("shard", ShardName(previous.shard), ShardName(now.shard));
  differs("armguard_version", previous.version, now.version);
  if (const std::string d = BaseScenarioDifference(previous.base_scenario, now.base_scenario);
      !d.empty()) {
    throw OutputFolderError(flag + "the campaign in " + dir.string() + " has another base " +
                            "scenario (" + d + " in this command's); accepted: the same --base " +
                            "(and --chains) as the interrupted campaign");
  }
  if (!previous.interrupted) {
    throw OutputFolderError(flag + "the campaign in " + dir.string() + " finished; accepted: " +
                            "the --out of a campaign that was interrupted");
  }
  try {
    read_rows((dir / "campaign.csv").string());
  } catch (const std::invalid_argument& e) {
    throw OutputFolderError(flag + e.what());
  }
  std::error_code error;
  if (fs::exists(dir / "failing", error)) {
    fs::copy(dir / "failing", fs::path(writing) / "failing", fs::copy_options::recursive, error);
    if (error) {
      throw OutputFolderError(flag + "cannot copy " + (dir / "failing").string() + ": " +
                              error.message());
    }
  }
  return previous.wall_s;
}

std::string HowTheCampaignRan(long long count, const CampaignShard& shard, const RunRange& runs,
                              int threads, long long resumed) {
  std::ostringstream how;
  if (!shard.whole()) {
    how << ", shard " << ShardName(shard) << ": runs " << runs.first << " to " << runs.end - 1
        << " of " << count;
  }
  how << ", " << threads << (threads == 1 ? " thread" : " threads");
  if (resumed > runs.first) how << "; " << resumed - runs.first << " kept from before --resume";
  return how.str();
}

int ReportCampaign(const std::string& what, const CampaignTotals& totals, double wall_s,
                   const std::string& folder, bool interrupted, std::ostream& out) {
  out << what << " in " << Duration(wall_s) << ": " << totals.safe() << " safe, "
      << totals.collision() << " collision, " << totals.torque_exceeded() << " torque_exceeded, "
      << totals.failed() << " failed\n";
  out << totals.WorstCases() << "\n";
  out << "wrote " << folder << "/campaign.csv, " << folder << "/campaign.json";
  if (totals.failing_files() > 0) {
    out << ", " << totals.failing_files() << " scenarios in " << folder << "/failing";
  }
  out << "\n";
  if (totals.collision() + totals.torque_exceeded() > 0) return kExitUnsafe;
  if (totals.failed() > 0) return kExitFailure;
  if (interrupted) return kExitInterrupted;
  return kExitSafe;
}

}  // namespace armguard::cli
