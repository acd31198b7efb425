#include "armguard/cli/chain_campaign_record.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>

#include "armguard/cli/scenario_parser.h"

namespace armguard::cli {
namespace {

using json = nlohmann::ordered_json;

constexpr const char* kColumns[] = {"index",
                                    "kind",
                                    "period",
                                    "payload",
                                    "controller_payload",
                                    "margin",
                                    "status",
                                    "collisions",
                                    "min_limit_distance",
                                    "max_torque_ratio",
                                    "track",
                                    "limit",
                                    "brake",
                                    "enclosures_max",
                                    "budget_cut_samples",
                                    "wall_s",
                                    "error"};
constexpr std::size_t kColumnCount = std::size(kColumns);

std::string Number(double x) { return std::isfinite(x) ? FormatNumber(x) : std::string(); }

// A YAML document as JSON, scalars that read as numbers as numbers.
json YamlToJson(const YAML::Node& node) {
  if (node.IsMap()) {
    json object = json::object();
    for (const auto& entry : node) object[entry.first.as<std::string>()] = YamlToJson(entry.second);
    return object;
  }
  if (node.IsSequence()) {
    json array = json::array();
    for (const auto& element : node) array.push_back(YamlToJson(element));
    return array;
  }
  if (!node.IsScalar()) return nullptr;
  const std::string& text = node.Scalar();
  double x = 0.0;
  const auto end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, x);
  if (!text.empty() && result.ec == std::errc() && result.ptr == end) return x;
  return text;
}

}  // namespace

std::string ChainCampaignCsvHeader() {
  std::string header;
  for (const char* column : kColumns) header += std::string(header.empty() ? "" : ",") + column;
  return header + "\n";
}

std::string ChainCampaignCsvRecord(const ChainCampaignRow& row) {
  const std::string fields[] = {std::to_string(row.index),
                                CsvQuoted(row.kind),
                                Number(row.period),
                                Number(row.payload),
                                Number(row.controller_payload),
                                Number(row.margin),
                                ToString(row.status),
                                std::to_string(row.collisions),
                                Number(row.min_limit_distance),
                                Number(row.max_torque_ratio),
                                std::to_string(row.track),
                                std::to_string(row.limit),
                                std::to_string(row.brake),
                                std::to_string(row.enclosures_max),
                                std::to_string(row.budget_cut_samples),
                                Number(row.wall_s),
                                CsvQuoted(row.error)};
  std::string record;
  for (const std::string& field : fields) record += (record.empty() ? "" : ",") + field;
  return record + "\n";
}

bool ReadChainCampaignCsvRecord(std::istream& in, ChainCampaignRow* row) {
  std::vector<std::string> f;
  if (!ReadCsvFields(in, &f)) return false;
  const std::string where = "campaign.csv record " + (f.empty() ? std::string("?") : f[0]);
  if (f.size() != kColumnCount) {
    throw std::invalid_argument(where + " has " + std::to_string(f.size()) +
                                " fields; accepted: " + std::to_string(kColumnCount) + " (" +
                                ChainCampaignCsvHeader() + ")");
  }
  std::size_t column = 0;
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument(where + ": " + kColumns[column] + " = '" + f[column] + "' " + why);
  };
  // An empty number is what Number() writes for one that is not finite.
  const auto number = [&](std::size_t k, double empty) {
    column = k;
    if (f[k].empty()) return empty;
    double x = 0.0;
    const auto end = f[k].data() + f[k].size();
    const auto result = std::from_chars(f[k].data(), end, x);
    if (result.ec != std::errc() || result.ptr != end) fail("is not a number");
    return x;
  };
  const auto count = [&](std::size_t k) {
    column = k;
    long long c = 0;
    const auto end = f[k].data() + f[k].size();
    const auto result = std::from_chars(f[k].data(), end, c);
    if (f[k].empty() || result.ec != std::errc() || result.ptr != end || c < 0) {
      fail("is not a count");
    }
    return c;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ChainCampaignRow r;
  r.index = count(0);
  r.kind = f[1];
  r.period = number(2, nan);
  r.payload = number(3, nan);
  r.controller_payload = number(4, nan);
  r.margin = number(5, nan);
  column = 6;
  try {
    r.status = RunStatusNamed(f[6]);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  r.collisions = static_cast<long>(count(7));
  r.min_limit_distance = number(8, INFINITY);
  r.max_torque_ratio = number(9, nan);
  r.track = static_cast<long>(count(10));
  r.limit = static_cast<long>(count(11));
  r.brake = static_cast<long>(count(12));
  r.enclosures_max = static_cast<long>(count(13));
  r.budget_cut_samples = static_cast<long>(count(14));
  r.wall_s = number(15, nan);
  r.error = f[16];
  *row = std::move(r);
  return true;
}

void ReadChainCampaignCsv(const std::string& path, long long first,
                          const std::function<void(ChainCampaignRow&&)>& each) {
  ReadCampaignCsvInOrder<ChainCampaignRow>(path, first, ChainCampaignCsvHeader(),
                                           "a chain campaign's campaign.csv",
                                           &ReadChainCampaignCsvRecord, each);
}

std::string ChainFailingName(long long index) { return "run_" + std::to_string(index) + ".yaml"; }

void ChainCampaignTotals::Add(const ChainCampaignRow& row) {
  ++finished;
  switch (row.status) {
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
  if (row.status != RunStatus::kSafe && row.status != RunStatus::kInterrupted) {
    failing.push_back(row.index);
  }
  if (row.status == RunStatus::kFailed) return;
  if (row.min_limit_distance < worst_limit_distance) {
    worst_limit_distance = row.min_limit_distance;
    worst_distance_run = row.index;
  }
  if (row.max_torque_ratio > worst_torque_ratio) {
    worst_torque_ratio = row.max_torque_ratio;
    worst_ratio_run = row.index;
  }
}

json ChainBaseScenarioJson(const ChainScenario& base, ChainCampaignArms arms) {
  json scenario = YamlToJson(YAML::Load(ChainScenarioToYaml(base)));
  scenario["campaign_arms"] = ToString(arms);
  return scenario;
}

bool IsChainCampaign(const CampaignState& state) {
  return state.base_scenario.is_object() && state.base_scenario.contains("chain");
}

json ChainCampaignJson(const CampaignState& state, const ChainCampaignTotals& totals,
                       const json& shards) {
  json campaign = {{"seed", state.seed}, {"count", state.count}};
  if (!state.shard.whole()) {
    campaign["shard"] = {{"index", state.shard.index}, {"of", state.shard.of}};
  }
  campaign["finished"] = state.finished;
  campaign["interrupted"] = state.interrupted;
  campaign["armguard_version"] = state.version;
  campaign["threads"] = state.threads;
  if (!shards.is_null()) campaign["shards"] = shards;
  campaign["base"] = state.base;
  campaign["wall_s"] = state.wall_s;
  campaign["runs_per_second"] =
      state.wall_s > 0 ? static_cast<double>(state.finished) / state.wall_s : 0.0;
  // The base's arm (random arms: each run's is in campaign.csv's kind).
  const json& chain = state.base_scenario.at("chain");
  campaign["chain"] = chain.contains("name") ? chain["name"] : json(nullptr);
  campaign["joints"] = chain.contains("joints") ? json(chain["joints"].size()) : json(nullptr);
  campaign["arms"] = state.base_scenario.at("campaign_arms");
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
  campaign["failing"] = json::array();
  for (const long long index : totals.failing) {
    campaign["failing"].push_back("failing/" + ChainFailingName(index));
  }
  campaign["base_scenario"] = state.base_scenario;
  return campaign;
}

}  // namespace armguard::cli
