// campaign.csv's records (cli/campaign_record.h): what is written reads
// back to the same record, text for text (quoted kinds and errors with
// commas, quotes and newlines; undefined figures as empty fields, never nan
// or inf), a malformed record names its column, and the totals of
// campaign.json leave undefined worst cases null. Shards cover a campaign's
// runs once; campaign.json's state reads back.
#include "armguard/cli/campaign_record.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace armguard::cli {
namespace {

CampaignRow SafeRow(long long index) {
  CampaignRow row;
  row.index = index;
  row.kind = "vertical sinusoid, mismatch";  // a comma: quoted
  row.drawn = DrawnFigures{true, 0.0125, 0.9, {0.8, 1.3}, 1.05};
  RunResult& r = row.result;
  r.status = RunStatus::kSafe;
  r.min_limit_distance = {0.1 + 1e-17 * static_cast<double>(index), 0.3};
  r.max_torque_ratio = {0.9899956971491786, 1.0 / 3.0};
  r.rms_tracking_error = 0.25;
  r.max_plan_error = {6.351157988415679e-08, 1e-300};
  r.guard.samples = 120;
  r.guard.track = 30;
  r.guard.limit = 88;
  r.guard.brake = 2;
  r.guard.faults = 0;
  r.guard.time_us_median = 21.861;
  r.guard.time_us_max = 281.197;
  r.guard.boxes_max = 52;
  r.simulation.steps = 3532;
  r.simulation.wall_s = 0.017533704;
  return row;
}

TEST(CampaignRecord, WhatIsWrittenReadsBackToTheSameRecord) {
  CampaignRow failed;
  failed.index = 7;
  failed.kind = "knots";
  failed.result.status = RunStatus::kFailed;
  failed.result.error = "drawing the scenario failed: \"x\", then\na second line";
  failed.result.min_limit_distance = {std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::quiet_NaN()};
  failed.result.guard.time_us_median = std::numeric_limits<double>::quiet_NaN();
  failed.result.guard.time_us_max = std::numeric_limits<double>::quiet_NaN();
  std::string text = CampaignCsvHeader();
  for (const CampaignRow& row : {SafeRow(0), failed, SafeRow(8)}) text += CampaignCsvRecord(row);
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  EXPECT_EQ(text.find("inf"), std::string::npos) << text;

  std::istringstream in(text);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header + "\n", CampaignCsvHeader());
  std::string again = CampaignCsvHeader();
  CampaignRow row;
  int records = 0;
  while (ReadCampaignCsvRecord(in, &row)) {
    again += CampaignCsvRecord(row);
    ++records;
  }
  EXPECT_EQ(records, 3);
  EXPECT_EQ(again, text);
  // The failed record: its error whole, its undefined figures undefined.
  std::istringstream second(CampaignCsvRecord(failed));
  ASSERT_TRUE(ReadCampaignCsvRecord(second, &row));
  EXPECT_EQ(row.result.error, failed.result.error);
  EXPECT_FALSE(row.drawn.has_value());
  EXPECT_TRUE(std::isnan(row.result.min_limit_distance[0]));
  EXPECT_EQ(row.result.status, RunStatus::kFailed);
}

TEST(CampaignRecord, AMalformedRecordNamesItsColumn) {
  std::string record = CampaignCsvRecord(SafeRow(3));
  record.replace(record.find(",safe,"), 6, ",fine,");
  std::istringstream in(record);
  CampaignRow row;
  try {
    ReadCampaignCsvRecord(in, &row);
    ADD_FAILURE() << "accepted " << record;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("campaign.csv record 3: status = 'fine' is not a run status"),
        std::string::npos)
        << e.what();
  }
  std::istringstream short_record("4,knots,horizontal\n");
  EXPECT_THROW(ReadCampaignCsvRecord(short_record, &row), std::invalid_argument);
}

TEST(CampaignRecord, TotalsLeaveUndefinedWorstCasesNull) {
  CampaignTotals none(1);
  CampaignRow failed;
  failed.result.status = RunStatus::kFailed;
  none.Add(failed);
  const auto json = none.TotalsJson();
  EXPECT_TRUE(json["worst_min_limit_distance"].is_null());
  EXPECT_TRUE(json["worst_guard_time_us"].is_null());
  EXPECT_EQ(json["failed"], 1);
  EXPECT_EQ(none.WorstCases(),
            "worst min limit distance n/a, worst torque ratio 0, worst guard "
            "time n/a");
  // A failed run that could not be drawn has no scenario to replay.
  EXPECT_TRUE(none.failing()[0]["scenario"].is_null());

  CampaignTotals some(1);
  some.Add(SafeRow(0));
  EXPECT_EQ(some.TotalsJson()["worst_min_limit_distance"].get<double>(), 0.1);
  EXPECT_EQ(some.TotalsJson()["worst_guard_time_us"].get<double>(), 281.197);
}

// Shards cover every run once, in order, adjacent, with sizes differing by
// at most one run, up to the largest campaign.
TEST(CampaignRecord, ShardsCoverEveryRunOnceInOrder) {
  for (long long count : {1LL, 2LL, 7LL, 100LL, 1001LL, 1000000000LL}) {
    for (long long of : {1LL, 2LL, 3LL, 7LL, 64LL, 1000LL, count}) {
      if (of > count) continue;
      long long next = 0, smallest = count, largest = 0;
      for (long long index = 0; index < of; ++index) {
        const RunRange runs = ShardRuns(count, {index, of});
        EXPECT_EQ(runs.first, next) << count << " runs, shard " << index << "/" << of;
        smallest = std::min(smallest, runs.size());
        largest = std::max(largest, runs.size());
        next = runs.end;
        if (of > 1000 && index == 2) {  // a billion shards: the first and last three
          index = of - 3;
          next = ShardRuns(count, {of - 2, of}).first;
        }
      }
      EXPECT_EQ(next, count) << count << " runs in " << of << " shards";
      EXPECT_LE(largest - smallest, 1) << count << " runs in " << of << " shards";
    }
  }
  EXPECT_EQ(ShardRuns(1000000000, {999999999, 1000000000}).end, 1000000000);
  EXPECT_THROW(ShardRuns(5, {0, 6}), std::invalid_argument);
  EXPECT_THROW(ShardRuns(5, {5, 5}), std::invalid_argument);
  EXPECT_THROW(ShardRuns(2000000000, {0, 2}), std::invalid_argument);
}

TEST(CampaignRecord, ShardOptionIsParsedOrRefusedWithWhatIsAccepted) {
  const CampaignShard shard = ParseShard("3/8", 100);
  EXPECT_EQ(shard.index, 3);
  EXPECT_EQ(shard.of, 8);
  EXPECT_EQ(ShardName(shard), "3/8");
  EXPECT_TRUE(ParseShard("0/1", 1).whole());
  for (const char* bad : {"8/8", "-1/8", "1/0", "3", "3/", "/8", "a/8", "3/8x", "3 /8", "1/101"}) {
    try {
      ParseShard(bad, 100);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--shard = '" + std::string(bad) + "'"),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("0 <= I < K <= the count (100)"), std::string::npos)
          << e.what();
    }
  }
}

// What CampaignJson() writes, ReadCampaignState() reads back; a shard says
// which it is, the whole campaign has no "shard".
TEST(CampaignRecord, CampaignJsonReadsBack) {
  CampaignState state;
  state.seed = 18446744073709551615ULL;
  state.count = 1000;
  state.shard = {3, 7};
  state.version = "9.8.7";
  state.base = "base.yaml";
  state.base_scenario = {{"guard", {{"margin", 0.01}}}};
  state.finished = 42;
  state.interrupted = true;
  state.threads = 3;
  state.wall_s = 1.5;
  CampaignTotals totals(state.seed);
  totals.Add(SafeRow(428));
  const auto json = CampaignJson(state, totals);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("campaign_json_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "campaign.json") << json.dump(2);
  const CampaignState read = ReadCampaignState(dir.string());
  EXPECT_EQ(read.seed, state.seed);
  EXPECT_EQ(read.count, 1000);
  EXPECT_EQ(ShardName(read.shard), "3/7");
  EXPECT_EQ(read.version, "9.8.7");
  EXPECT_EQ(read.base, "base.yaml");
  EXPECT_EQ(read.base_scenario, state.base_scenario);
  EXPECT_EQ(read.finished, 42);
  EXPECT_TRUE(read.interrupted);
  EXPECT_EQ(read.threads, 3);
  EXPECT_EQ(read.wall_s, 1.5);
  EXPECT_EQ(json["runs_per_second"].get<double>(), 28.0);
  EXPECT_EQ(json["totals"]["runs"], 1);

  state.shard = {};
  EXPECT_FALSE(CampaignJson(state, totals).contains("shard"));
  auto broken = json;
  broken.erase("armguard_version");
  std::ofstream(dir / "campaign.json") << broken.dump(2);
  try {
    ReadCampaignState(dir.string());
    ADD_FAILURE() << "a campaign.json without armguard_version was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"armguard_version\" is missing"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(CampaignRecord, BaseScenarioDifferenceNamesTheFirstDifferingField) {
  const auto a = nlohmann::ordered_json::parse(
      R"({"guard": {"margin": 0.01, "period": 0.1}, "simulation": {"plant": "analytic"}})");
  const auto reordered = nlohmann::ordered_json::parse(
      R"({"simulation": {"plant": "analytic"}, "guard": {"period": 0.1, "margin": 0.01}})");
  EXPECT_EQ(BaseScenarioDifference(a, reordered), "");
  auto b = reordered;
  b["guard"]["period"] = 0.2;
  EXPECT_EQ(BaseScenarioDifference(a, b), "guard.period = 0.1 against 0.2");
  b = reordered;
  b["guard"].erase("margin");
  EXPECT_EQ(BaseScenarioDifference(a, b), "guard.margin = 0.01 against none");
  b = reordered;
  b["arm"] = {{"gravity", 9.81}};
  EXPECT_EQ(BaseScenarioDifference(a, b), "arm = none against {\"gravity\":9.81}");
}

}  // namespace
}  // namespace armguard::cli
