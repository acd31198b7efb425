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
///   - the payload the arm carries, uniform in the guard's payload
///     interval (the controller's model carries the same: no mismatch);
///   - the reference: one sinusoid per joint about a point within a
///     quarter of the range of the middle, with an amplitude of 0.3 to 1.3
///     times half the range (most runs leave the limits) and a peak speed of
///     0.3 to 1.2 times the speed limit, at a random phase.
/// Sharding, merging and --resume are the two-joint campaign's only
/// (campaign.h); a chain campaign refuses them.

#include <cstdint>
#include <ostream>
#include <string>

#include "armguard/cli/chain_campaign_arms.h"
#include "armguard/cli/chain_scenario.h"

namespace armguard::cli {

/// The options of a chain campaign.
struct ChainCampaignOptions {
  long long count = 0;                                ///< runs 0 .. count - 1, 1 to 10^9
  std::uint64_t seed = 0;                             ///< with the index, determines every run
  std::string out_dir;                                ///< DIR
  int threads = 1;                                    ///< worker threads
  ChainScenario base;                                 ///< what every run keeps
  std::string base_path;                              ///< where `base` came from
  ChainCampaignArms arms = ChainCampaignArms::kBase;  ///< the base's arm, or random ones
};

/// Run `index` of the campaign with seed `seed`; `kind` (if given) receives
/// a short description.
ChainScenario ChainCampaignScenario(const ChainScenario& base, ChainCampaignArms arms,
                                    std::uint64_t seed, long long index,
                                    std::string* kind = nullptr);

/// The header of a chain campaign's campaign.csv, with its newline.
std::string ChainCampaignCsvHeader();

/// Runs the campaign into a RunFolder (run_folder.h) for out_dir; prints a
/// report to `out` and progress to `err`; returns the exit status (0 all
/// safe, 1 any unsafe, 3 a run failed and none was unsafe, 4 interrupted
/// with none unsafe or failed). A SIGINT or SIGTERM takes no new run: the
/// runs in progress finish, and the files of the finished runs
/// ("interrupted": true) are moved into place.
int RunChainCampaign(const ChainCampaignOptions& options, std::ostream& out, std::ostream& err);

}  // namespace armguard::cli
