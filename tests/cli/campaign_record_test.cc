// campaign.csv's records (cli/campaign_record.h): what is written reads
// back to the same record, text for text (quoted kinds and errors with
// commas, quotes and newlines; undefined figures as empty fields, never nan
// or inf), a malformed record names its column, and the totals of
// campaign.json leave undefined worst cases null.
#include "armguard/cli/campaign_record.h"

#include <gtest/gtest.h>

#include <cmath>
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
  CampaignTotals none(1, "c/failing");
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

  CampaignTotals some(1, "c/failing");
  some.Add(SafeRow(0));
  EXPECT_EQ(some.TotalsJson()["worst_min_limit_distance"].get<double>(), 0.1);
  EXPECT_EQ(some.TotalsJson()["worst_guard_time_us"].get<double>(), 281.197);
}

}  // namespace
}  // namespace armguard::cli
