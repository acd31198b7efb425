#pragma once
/// @file
/// What a chain campaign (chain_campaign.h) records of each run, and the
/// totals over the runs: the rows of its campaign.csv (written one at a
/// time in index order, and read back by `campaign --resume` and
/// `campaign merge`) and campaign.json. The campaign's identity (seed,
/// count, shard, version, base) is the two-joint campaign's CampaignState
/// (campaign_record.h), so that shards of both are checked alike; the base
/// scenario is recorded as ChainBaseScenarioJson().

#include <cstdint>
#include <functional>
#include <istream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "armguard/cli/campaign_record.h"
#include "armguard/cli/chain_campaign_arms.h"
#include "armguard/cli/chain_scenario.h"

namespace armguard::cli {

/// One run of a chain campaign, as its campaign.csv row says it.
struct ChainCampaignRow {
  long long index = 0;
  std::string kind;  ///< "puma560 sinusoid, 2 of 6 joints leaving"; empty when the draw failed
  double period = 0.0, payload = 0.0;  ///< the draw's guard period (s) and payload (kg)
  double controller_payload = 0.0;     ///< the payload the controller's model assumes, kg
  double margin = 0.0;  ///< the guard's margin, rad (the base's, or wider for a mismatch)
  RunStatus status = RunStatus::kFailed;
  long collisions = 0;  ///< the plant's contact records
  /// The smallest distance to a limit over the joints, rad (+inf: none
  /// measured, an empty field).
  double min_limit_distance = INFINITY;
  double max_torque_ratio = 0.0;         ///< the largest |tau| / tau_max over the joints
  long track = 0, limit = 0, brake = 0;  ///< guard samples per mode
  long enclosures_max = 0;               ///< the most work of one sample
  long budget_cut_samples = 0;           ///< samples the work bound cut
  double wall_s = 0.0;                   ///< the run's wall time, s (NaN: an empty field)
  std::string error;                     ///< why the run failed
};

/// campaign.csv's first line, with its newline.
std::string ChainCampaignCsvHeader();

/// `row` as one campaign.csv record, with its newline.
std::string ChainCampaignCsvRecord(const ChainCampaignRow& row);

/// Reads the next record from `in` into `row`; false at the end. Throws
/// std::invalid_argument naming the record and column when it is not one
/// ChainCampaignCsvRecord() writes.
bool ReadChainCampaignCsvRecord(std::istream& in, ChainCampaignRow* row);

/// Reads campaign.csv at `path` (its header, then records in index order
/// from `first`), calling `each` for every record. Throws
/// std::invalid_argument naming the file and the record that is not what
/// ChainCampaignCsvRecord() writes or breaks the order.
void ReadChainCampaignCsv(const std::string& path, long long first,
                          const std::function<void(ChainCampaignRow&&)>& each);

/// The name of run `index`'s scenario in failing/: run_<index>.yaml.
std::string ChainFailingName(long long index);

/// Totals and worst cases over the runs (Add() them in index order).
struct ChainCampaignTotals {
  long long finished = 0, safe = 0, collision = 0, torque_exceeded = 0, failed = 0;
  double worst_limit_distance = INFINITY, worst_torque_ratio = 0.0;
  long long worst_distance_run = -1, worst_ratio_run = -1;
  std::vector<long long> failing;  ///< runs not safe, in index order
  void Add(const ChainCampaignRow& row);
  long long unsafe() const { return collision + torque_exceeded; }
};

/// The base scenario as CampaignState::base_scenario records it: the
/// scenario's resolved YAML (ChainScenarioToYaml) as JSON, and the arms
/// option, so that BaseScenarioDifference() names a differing field
/// ("chain.joints[1].mass = ...").
nlohmann::ordered_json ChainBaseScenarioJson(const ChainScenario& base, ChainCampaignArms arms);

/// Whether campaign.json's state is a chain campaign's (its base scenario
/// is ChainBaseScenarioJson()).
bool IsChainCampaign(const CampaignState& state);

/// campaign.json: the state's fields as CampaignJson() writes them (read
/// back by ReadCampaignState()), the totals, the failing scenarios, and
/// `shards` when a merge wrote it.
nlohmann::ordered_json ChainCampaignJson(const CampaignState& state,
                                         const ChainCampaignTotals& totals,
                                         const nlohmann::ordered_json& shards = nullptr);

}  // namespace armguard::cli
