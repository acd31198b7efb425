#pragma once
/// @file
/// `armguard campaign --base CHAIN.yaml`: N randomised runs of a chain
/// scenario (chain_scenario.h) on K threads, summarised in DIR/campaign.csv
/// (one row per run, in index order, written as runs finish) and
/// DIR/campaign.json (totals and the worst cases), with the scenario of
/// every unsafe or failed run in DIR/failing/run_<i>.yaml. Run i's scenario
/// depends only on (base, S, i) (ChainCampaignScenario).
///
/// What a run randomises (the rest is the base's: the chain and its limits
/// unless --chains draws them, the guard's margin, payload interval, torque
/// reserve, horizon and work bound, the controller's gains, the plant, the
/// duration):
///   - with --chains planar | spatial, the arm and its limits
///     (chain_campaign_arms.h);
///   - the guard's period, log-uniform in [0.005, 0.05] s;
///   - the payload the arm carries, and the payload the controller's model
///     assumes, each uniform in the guard's payload interval; the guard's
///     margin is then at least kMismatchMarginFactor times the tracking
///     error that mismatch can cause (EstimateChainMismatch,
///     chain_mismatch_estimate.h). Where that
///     estimate exceeds kMismatchRangeFraction of the shortest joint range
///     the model assumes the interval's middle instead, and where even that
///     estimate does, the arm's own payload (no mismatch, the base's
///     margin: some random arms have joints whose inertia is small against
///     the payload's lever);
///   - the reference: one sinusoid per joint about a point within a
///     quarter of the range of the middle, with an amplitude of 0.3 to 1.3
///     times half the range (most runs leave the limits) and a peak speed of
///     0.3 to 1.2 times the speed limit, at a random phase.
/// As the two-joint campaign (campaign.h), a chain campaign runs in shards
/// (`--shard I/K`, put back together by `armguard campaign merge`,
/// MergeChainCampaignShards) and an interrupted one continues with
/// --resume; rows and totals are chain_campaign_record.h's.

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "armguard/cli/campaign_merge.h"
#include "armguard/cli/campaign_record.h"
#include "armguard/cli/chain_campaign_arms.h"
#include "armguard/cli/chain_campaign_record.h"
#include "armguard/cli/chain_scenario.h"

namespace armguard::cli {

/// The largest share of the shortest joint range a chain campaign's margin
/// may take for a payload mismatch (ChainCampaignScenario).
inline constexpr double kMismatchRangeFraction = 0.1;
/// The margin of a run with a payload mismatch over the estimate of the
/// tracking error it can cause (EstimateChainMismatch): the estimate is not
/// a bound. In 300 random spatial arms (seed 3) with the margin at the
/// estimate, one 2-joint arm went 0.98 of it into its margin.
inline constexpr double kMismatchMarginFactor = 1.5;

/// The options of a chain campaign.
struct ChainCampaignOptions {
  long long count = 0;                                ///< runs 0 .. count - 1, 1 to 10^9
  std::uint64_t seed = 0;                             ///< with the index, determines every run
  std::string out_dir;                                ///< DIR
  int threads = 1;                                    ///< worker threads
  ChainScenario base;                                 ///< what every run keeps
  std::string base_path;                              ///< where `base` came from
  ChainCampaignArms arms = ChainCampaignArms::kBase;  ///< the base's arm, or random ones
  /// The runs this process runs (ShardRuns); shard 0 of 1 is the whole campaign.
  CampaignShard shard;
  /// Continue the interrupted campaign (or shard) in out_dir (same count,
  /// seed, shard, base and arms): its finished runs are kept, the others run.
  bool resume = false;
};

/// Run `index` of the campaign with seed `seed`; `kind` (if given) receives
/// a short description.
ChainScenario ChainCampaignScenario(const ChainScenario& base, ChainCampaignArms arms,
                                    std::uint64_t seed, long long index,
                                    std::string* kind = nullptr);

/// Runs the campaign into a RunFolder (run_folder.h) for out_dir; prints a
/// report to `out` and progress to `err`; returns the exit status (0 all
/// safe, 1 any unsafe, 3 a run failed and none was unsafe, 4 interrupted
/// with none unsafe or failed). A SIGINT or SIGTERM takes no new run: the
/// runs in progress finish, and the files of the finished runs
/// ("interrupted": true) are moved into place for --resume. Throws
/// OutputFolderError when --resume finds no interrupted campaign like this
/// one in out_dir.
int RunChainCampaign(const ChainCampaignOptions& options, std::ostream& out, std::ostream& err);

/// `armguard campaign merge` for a chain campaign's shards, which
/// MergeCampaignShards (campaign_merge.h) has checked are every shard of
/// one campaign, each once and finished: campaign.csv (the shards' rows in
/// order), campaign.json and failing/ into `out_dir` (a RunFolder), as the
/// whole campaign writes them (the runs' timings aside: wall_s is the
/// shards' sum). Returns the whole campaign's exit status. Throws
/// ShardMergeError naming a shard whose files do not hold its runs.
int MergeChainCampaignShards(const std::vector<CampaignShardFolder>& shards,
                             const std::string& out_dir, std::ostream& out);

/// The end of a chain campaign, a shard or a merge: prints `what`, the
/// counts, the worst cases and the files; returns the exit status.
int ReportChainCampaign(const std::string& what, const ChainCampaignTotals& totals, double wall_s,
                        const std::string& folder, bool interrupted, std::ostream& out);

}  // namespace armguard::cli
