#include "armguard/cli/campaign_merge.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "armguard/cli/campaign.h"
#include "armguard/cli/campaign_record.h"
#include "armguard/cli/chain_campaign.h"
#include "armguard/cli/chain_campaign_record.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/summary.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;

const char* const kCommand = "armguard campaign merge: ";

using Shard = CampaignShardFolder;

// The shard in `dir`, finished: throws ShardMergeError naming it otherwise.
Shard ReadShard(const std::string& dir) {
  Shard shard{dir, {}, {}};
  try {
    shard.state = ReadCampaignState(dir);
    shard.runs = ShardRuns(shard.state.count, shard.state.shard);
  } catch (const std::invalid_argument& e) {
    throw ShardMergeError(kCommand + dir + " is not a campaign's shard: " + e.what());
  }
  if (shard.state.interrupted || shard.state.finished != shard.runs.size()) {
    throw ShardMergeError(kCommand + dir +
                          " is unfinished: " + std::to_string(shard.state.finished) + " of its " +
                          std::to_string(shard.runs.size()) +
                          " runs finished; accepted: finished shards (continue this one with "
                          "'armguard campaign ... --shard " +
                          ShardName(shard.state.shard) + " --out " + dir + " --resume')");
  }
  return shard;
}

// Throws ShardMergeError unless `shard` belongs to the campaign `first` does.
void CheckSameCampaign(const Shard& first, const Shard& shard) {
  const auto same = [&](const char* field, const auto& mine, const auto& theirs) {
    if (mine == theirs) return;
    throw ShardMergeError(kCommand + shard.dir + " is a shard of another campaign: its " + field +
                          " = " + nlohmann::ordered_json(mine).dump() + ", " + first.dir + "'s " +
                          nlohmann::ordered_json(theirs).dump() +
                          "; accepted: shards of one campaign (the same --count, --seed, K of "
                          "--shard I/K, --base, and armguard version)");
  };
  same("seed", shard.state.seed, first.state.seed);
  same("count", shard.state.count, first.state.count);
  same("shard count K", shard.state.shard.of, first.state.shard.of);
  same("armguard_version", shard.state.version, first.state.version);
  if (const std::string d =
          BaseScenarioDifference(shard.state.base_scenario, first.state.base_scenario);
      !d.empty()) {
    throw ShardMergeError(kCommand + shard.dir + " is a shard of another campaign: its base " +
                          "scenario differs from " + first.dir + "'s (" + d +
                          "); accepted: " + "shards of one campaign (the same --base)");
  }
}

// The shards in order, each once, none missing.
std::vector<Shard> ReadShards(const std::vector<std::string>& dirs, const std::string& out_dir) {
  if (dirs.empty()) {
    throw ShardMergeError(std::string(kCommand) + "no shard folders given; accepted: the --out " +
                          "folders of every 'armguard campaign --shard I/K' of one campaign");
  }
  std::map<long long, Shard> by_index;
  std::error_code ignored;
  const fs::path out = fs::weakly_canonical(out_dir, ignored);
  for (const std::string& dir : dirs) {
    if (fs::weakly_canonical(dir, ignored) == out) {
      throw ShardMergeError(kCommand + dir + " is both a shard and --out; accepted: an --out " +
                            "that is none of the shards");
    }
    Shard shard = ReadShard(dir);
    if (!by_index.empty()) CheckSameCampaign(by_index.begin()->second, shard);
    const long long index = shard.state.shard.index;
    if (const auto twin = by_index.find(index); twin != by_index.end()) {
      throw ShardMergeError(kCommand + twin->second.dir + " and " + dir + " are both shard " +
                            ShardName(shard.state.shard) + "; accepted: each shard once");
    }
    by_index.emplace(index, std::move(shard));
  }
  const long long of = by_index.begin()->second.state.shard.of;
  std::string missing;
  long long missing_count = 0;
  for (long long i = 0; i < of; ++i) {
    if (by_index.count(i)) continue;
    if (++missing_count <= 10) missing += (missing.empty() ? "" : ", ") + ShardName({i, of});
  }
  if (missing_count > 0) {
    if (missing_count > 10) missing += " and " + std::to_string(missing_count - 10) + " more";
    throw ShardMergeError(kCommand + std::to_string(missing_count) + " of the campaign's " +
                          std::to_string(of) + " shards " + (missing_count == 1 ? "is" : "are") +
                          " missing: " + missing + "; accepted: every shard 0/" +
                          std::to_string(of) + " to " + ShardName({of - 1, of}) + " once");
  }
  std::vector<Shard> shards;
  shards.reserve(by_index.size());
  for (auto& [index, shard] : by_index) shards.push_back(std::move(shard));
  return shards;
}

}  // namespace

int MergeCampaignShards(const std::vector<std::string>& shard_dirs, const std::string& out_dir,
                        std::ostream& out) {
  const std::vector<Shard> shards = ReadShards(shard_dirs, out_dir);
  if (IsChainCampaign(shards.front().state)) return MergeChainCampaignShards(shards, out_dir, out);
  RunFolder folder("campaign merge", out_dir);
  const std::string csv_path = folder.writing() + "/campaign.csv";
  std::ofstream csv(csv_path);
  csv << CampaignCsvHeader();
  CampaignState merged = shards.front().state;
  merged.shard = CampaignShard{};
  merged.finished = merged.count;
  merged.threads = 0;
  merged.wall_s = 0.0;
  CampaignTotals totals(merged.seed);
  nlohmann::ordered_json folders = nlohmann::ordered_json::array();
  for (const Shard& shard : shards) {
    long long records = 0;
    const fs::path failing = fs::path(shard.dir) / "failing";
    try {
      ReadCampaignCsv(shard.dir + "/campaign.csv", shard.runs.first, [&](CampaignRow&& row) {
        csv << CampaignCsvRecord(row);
        totals.Add(row);
        ++records;
        if (row.result.status == RunStatus::kSafe || !row.drawn) return;
        // The scenario of a run that was not safe, as the whole campaign keeps it.
        std::error_code error;
        fs::create_directories(fs::path(folder.writing()) / "failing", error);
        fs::copy_file(failing / FailingName(row.index),
                      fs::path(folder.writing()) / "failing" / FailingName(row.index), error);
        if (error) {
          throw std::invalid_argument("run " + std::to_string(row.index) + "'s scenario " +
                                      (failing / FailingName(row.index)).string() +
                                      " cannot be copied: " + error.message());
        }
      });
    } catch (const std::invalid_argument& e) {
      throw ShardMergeError(kCommand + shard.dir + ": " + e.what());
    }
    if (records != shard.runs.size()) {
      throw ShardMergeError(kCommand + shard.dir + "/campaign.csv holds " +
                            std::to_string(records) + " runs, its campaign.json " +
                            std::to_string(shard.runs.size()) + "; accepted: a finished shard");
    }
    if (!csv) throw std::runtime_error("cannot write " + csv_path);
    merged.threads += shard.state.threads;
    merged.wall_s += shard.state.wall_s;
    folders.push_back(shard.dir);
  }
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + csv_path);
  const nlohmann::ordered_json shards_json = {{"of", shards.size()}, {"folders", folders}};
  WriteJsonFile(folder.writing() + "/campaign.json", CampaignJson(merged, totals, shards_json));
  folder.Commit();
  const std::string what = std::string(kCommand) + std::to_string(merged.count) + " runs (seed " +
                           std::to_string(merged.seed) + ", " + std::to_string(shards.size()) +
                           " shards, their wall times summed)";
  return ReportCampaign(what, totals, merged.wall_s, folder.final(), false, out);
}

}  // namespace armguard::cli
