#pragma once
/// @file
/// `armguard campaign`: N randomised scenarios (campaign_scenario.h), run on
/// K threads, summarised in DIR/campaign.csv and DIR/campaign.json, with the
/// scenario of every unsafe or failed run in DIR/failing/run_<i>.yaml. A
/// campaign can be split into shards (`--shard I/K`), each run anywhere, and
/// merged back (campaign_merge.h) into what the whole campaign writes.

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

#include "armguard/cli/campaign_record.h"
#include "armguard/cli/campaign_scenario.h"
#include "armguard/cli/scenario.h"

namespace armguard::cli {

/// The command's options.
struct CampaignOptions {
  long long count = 0;     ///< runs of the whole campaign, 0 .. count - 1 (1 to kMaxCampaignRuns)
  std::uint64_t seed = 0;  ///< with the index, determines every run's scenario
  /// The runs this process runs (ShardRuns); shard 0 of 1 is the whole campaign.
  CampaignShard shard;
  std::string out_dir;        ///< DIR: campaign.csv, campaign.json, failing/
  int threads = 1;            ///< worker threads (RunCampaign uses 1 to the shard's runs)
  Scenario base;              ///< settings every run keeps
  std::string base_path;      ///< where `base` came from ("" = the default base)
  bool progress_bar = false;  ///< redraw a bar (a terminal) instead of printing lines
  /// Continue the interrupted campaign (or shard) in out_dir (same count,
  /// seed, shard and base): its finished runs are kept, the others run.
  bool resume = false;
};

/// Runs the campaign's shard into a RunFolder (run_folder.h); returns the
/// exit status (0 all safe, 1 any unsafe, 3 a run failed and none was
/// unsafe, 4 interrupted with none unsafe or failed). campaign.csv is
/// streamed in index order. A SIGINT or SIGTERM takes no new run: the runs
/// in progress finish, and campaign.csv and campaign.json of the finished
/// runs ("interrupted": true) are moved into place for `resume`. Progress
/// goes to `err`: a bar when it is a terminal, a line every few percent
/// otherwise. Throws std::invalid_argument for a count or shard out of
/// range, and OutputFolderError when out_dir cannot be used or holds no
/// campaign to resume.
int RunCampaign(const CampaignOptions& options, std::ostream& out, std::ostream& err);

/// --resume, for two-joint and chain campaigns: takes over the
/// interrupted campaign in `out_dir`, which must be the campaign `now`
/// describes (same seed, count, shard, armguard version and base scenario):
/// `read_rows` gets its campaign.csv's path and keeps its rows, and its
/// failing/ is copied into `writing`. Returns its wall time. Throws
/// OutputFolderError (bad input) naming what differs, or that it finished.
double TakeOverInterruptedCampaign(const CampaignState& now, const std::string& out_dir,
                                   const std::string& writing,
                                   const std::function<void(const std::string&)>& read_rows);

/// What a campaign's report says of how it ran, after its seed:
/// ", shard I/K: runs a to b of N" (a shard only), ", J thread(s)", and
/// "; k kept from before --resume" when it resumed with k runs finished.
std::string HowTheCampaignRan(long long count, const CampaignShard& shard, const RunRange& runs,
                              int threads, long long resumed);

/// The end of a campaign, a shard or a merge: prints the counts, the worst
/// cases and where the files are (`folder`) on `out`, and returns the exit
/// status (0 all safe, 1 any unsafe, 3 a run failed and none was unsafe, 4
/// `interrupted` with none unsafe or failed).
int ReportCampaign(const std::string& what, const CampaignTotals& totals, double wall_s,
                   const std::string& folder, bool interrupted, std::ostream& out);

}  // namespace armguard::cli
