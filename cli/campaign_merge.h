#pragma once
/// @file
/// `armguard campaign merge DIR... --out DIR`: the shards of one campaign
/// (`armguard campaign --shard I/K`, run anywhere) put back together into
/// the campaign.csv, campaign.json and failing/ the whole campaign writes,
/// row for row (the runs' timings aside). docs/campaigns.md shows it at the
/// end of a Slurm job array and of GNU parallel.

#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "armguard/cli/campaign_record.h"

namespace armguard::cli {

/// One shard's folder, as merge read it: its campaign.json's state and
/// the runs it holds.
struct CampaignShardFolder {
  std::string dir;
  CampaignState state;
  RunRange runs;
};

/// The folders given to merge are not the finished shards of one campaign:
/// one is missing, duplicated, unfinished, unreadable or from another
/// campaign. Bad input (exit 2); the message names the folder.
class ShardMergeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Checks that `shard_dirs` are every shard of one campaign, each once and
/// finished (same count, seed, K, base scenario and armguard version), and
/// writes the merged campaign into `out_dir` (a RunFolder). Returns the
/// exit status a whole campaign would (0 all safe, 1 any unsafe, 3 a run
/// failed and none was unsafe). Throws ShardMergeError for shards that do
/// not make one finished campaign and OutputFolderError when out_dir cannot
/// be used. Two-joint and chain campaigns (chain_campaign.h) alike: the
/// shards' campaign.json says which.
int MergeCampaignShards(const std::vector<std::string>& shard_dirs, const std::string& out_dir,
                        std::ostream& out);

}  // namespace armguard::cli
