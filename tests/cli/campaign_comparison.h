#pragma once
/// @file
/// What two runs of one campaign agree on, whether whole, resumed or
/// merged from shards: campaign.csv without the columns that time the runs,
/// campaign.json without what times the campaign or says how it was run.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "armguard/cli/campaign_record.h"

namespace armguard::cli::testing {

/// campaign.csv at `path` (read as `campaign --resume` and `merge` read it)
/// with guard_time_us_median, guard_time_us_max and wall_s emptied.
inline std::string CampaignCsvWithoutTimings(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  std::string kept = header + "\n";
  CampaignRow row;
  while (ReadCampaignCsvRecord(in, &row)) {
    const double none = std::numeric_limits<double>::quiet_NaN();
    row.result.guard.time_us_median = none;
    row.result.guard.time_us_max = none;
    row.result.simulation.wall_s = none;
    kept += CampaignCsvRecord(row);
  }
  return kept;
}

/// campaign.json at `path` without wall_s, runs_per_second, threads, the
/// merge's shards and the worst guard time.
inline nlohmann::ordered_json CampaignJsonWithoutTimings(const std::filesystem::path& path) {
  std::ifstream in(path);
  nlohmann::ordered_json json = nlohmann::ordered_json::parse(in);
  for (const char* key : {"wall_s", "runs_per_second", "threads", "shards"}) json.erase(key);
  json["totals"].erase("worst_guard_time_us");
  return json;
}

}  // namespace armguard::cli::testing
