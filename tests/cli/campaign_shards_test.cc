// `armguard campaign --shard I/K` and `armguard campaign merge` (issue 12):
// the shards of a campaign, merged in any order, give the whole campaign's
// campaign.csv, campaign.json and failing scenarios; a missing, duplicated,
// unfinished or foreign shard is refused (exit 2) by name and nothing is
// written; an interrupted shard resumes to the same result.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "armguard/tests/cli/campaign_comparison.h"
#include "armguard/tests/cli/command_runner.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CampaignCsvWithoutTimings;
using testing::CampaignJsonWithoutTimings;
using testing::CountLines;
using testing::Outcome;
using testing::ReadFile;
using testing::WriteFile;

class CampaignShards : public testing::CommandTest {
 protected:
  void SetUp() override {
    CommandTest::SetUp();
    base_ =
        Scenario("base.yaml",
                 "simulation: {plant: analytic, duration: 1.0}\nguard: {torque_reserve: 0.05}\n");
  }

  // Shard `shard` ("I/K") of the campaign of `count` runs with `seed`, into
  // `name`.
  Outcome Shard(const std::string& shard, const std::string& name, int count = 14,
                const std::string& seed = "11", const std::string& base = "") {
    return Run({"campaign", "--count", std::to_string(count), "--seed", seed, "--shard", shard,
                "--threads", "2", "--base", base.empty() ? base_ : base, "--out", Path(name)});
  }

  Outcome Merge(const std::vector<std::string>& names, const std::string& out = "merged") {
    std::vector<std::string> args = {"campaign", "merge"};
    for (const auto& name : names) args.push_back(Path(name));
    args.insert(args.end(), {"--out", Path(out)});
    return Run(args);
  }

  // Expects the merge of `names` refused with exit 2, its message holding
  // `what`, and no --out written.
  void ExpectRefused(const std::vector<std::string>& names, const std::string& what) {
    const Outcome o = Merge(names, "refused");
    EXPECT_EQ(o.status, 2) << o.out << o.err;
    EXPECT_NE(o.err.find(what), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "refused"));
  }

  std::string base_;
};

TEST_F(CampaignShards, MergedShardsAreTheWholeCampaignRowForRow) {
  // 14 runs in 3 shards: runs 0-3, 4-8, 9-13.
  const std::vector<std::pair<std::string, std::string>> shards = {
      {"0/3", "s0"}, {"1/3", "s1"}, {"2/3", "s2"}};
  const std::vector<std::pair<long long, long long>> ranges = {{0, 4}, {4, 9}, {9, 14}};
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const Outcome o = Shard(shards[k].first, shards[k].second);
    ASSERT_EQ(o.status, 0) << o.out << o.err;
    EXPECT_NE(o.out.find("shard " + shards[k].first + ": runs " + std::to_string(ranges[k].first) +
                         " to " + std::to_string(ranges[k].second - 1) + " of 14"),
              std::string::npos)
        << o.out;
    // The shard's rows are its runs, in order.
    std::ifstream csv(dir_ / shards[k].second / "campaign.csv");
    std::string line;
    std::getline(csv, line);
    for (long long i = ranges[k].first; i < ranges[k].second; ++i) {
      ASSERT_TRUE(std::getline(csv, line));
      EXPECT_EQ(line.rfind(std::to_string(i) + ",", 0), 0u) << line;
    }
    EXPECT_FALSE(std::getline(csv, line)) << line;
    const json state = json::parse(ReadFile(dir_ / shards[k].second / "campaign.json"));
    EXPECT_EQ(state["shard"]["index"], k);
    EXPECT_EQ(state["shard"]["of"], 3);
    EXPECT_EQ(state["finished"], ranges[k].second - ranges[k].first);
  }
  // In any order.
  const Outcome merged = Merge({"s2", "s0", "s1"});
  EXPECT_EQ(merged.status, 0) << merged.out << merged.err;
  EXPECT_NE(merged.out.find("14 runs (seed 11, 3 shards"), std::string::npos) << merged.out;
  const Outcome whole = Run({"campaign", "--count", "14", "--seed", "11", "--threads", "2",
                             "--base", base_, "--out", Path("whole")});
  ASSERT_EQ(whole.status, 0) << whole.err;
  EXPECT_EQ(CampaignCsvWithoutTimings(dir_ / "merged/campaign.csv"),
            CampaignCsvWithoutTimings(dir_ / "whole/campaign.csv"));
  EXPECT_EQ(CountLines(dir_ / "merged/campaign.csv"), 15);
  EXPECT_EQ(CampaignJsonWithoutTimings(dir_ / "merged/campaign.json"),
            CampaignJsonWithoutTimings(dir_ / "whole/campaign.json"));
  const json summary = json::parse(ReadFile(dir_ / "merged/campaign.json"));
  EXPECT_FALSE(summary.contains("shard"));
  EXPECT_EQ(summary["shards"]["of"], 3);
  EXPECT_EQ(summary["shards"]["folders"][0], Path("s0"));
  EXPECT_EQ(summary["threads"], 6);
  double shard_walls = 0.0;
  for (const char* name : {"s0", "s1", "s2"}) {
    shard_walls += json::parse(ReadFile(dir_ / name / "campaign.json"))["wall_s"].get<double>();
  }
  EXPECT_DOUBLE_EQ(summary["wall_s"].get<double>(), shard_walls);

  // What merge refuses, naming the folder; nothing is written.
  ExpectRefused({"s0", "s2"}, "1 of the campaign's 3 shards is missing: 1/3");
  fs::copy(dir_ / "s1", dir_ / "s1_again", fs::copy_options::recursive);
  ExpectRefused({"s0", "s1", "s1_again", "s2"},
                Path("s1") + " and " + Path("s1_again") + " are both shard 1/3");
  ASSERT_EQ(Shard("1/3", "foreign", 14, "12").status, 0);
  ExpectRefused(
      {"s0", "foreign", "s2"},
      Path("foreign") + " is a shard of another campaign: its seed = 12, " + Path("s0") + "'s 11");
  ASSERT_EQ(Shard("1/2", "halves", 14).status, 0);
  ExpectRefused({"s0", "halves", "s2"}, Path("halves") + " is a shard of another campaign: its " +
                                            "shard count K = 2, " + Path("s0") + "'s 3");
  const std::string other_base =
      Scenario("other.yaml",
               "simulation: {plant: analytic, duration: 1.0}\nguard: {torque_reserve: 0.06}\n");
  ASSERT_EQ(Shard("1/3", "other_base", 14, "11", other_base).status, 0);
  ExpectRefused({"s0", "other_base", "s2"},
                Path("other_base") + " is a shard of another campaign: its base scenario differs " +
                    "from " + Path("s0") + "'s (guard.torque_reserve = 0.06 against 0.05)");
  ExpectRefused({"s0", "nowhere", "s2"}, Path("nowhere") + " is not a campaign's shard: " +
                                             Path("nowhere") + "/campaign.json cannot be read");
  ExpectRefused({"s0", "s1", "s2", "s0"}, "are both shard 0/3");
  const Outcome into_shard = Merge({"s0", "s1", "s2"}, "s1");
  EXPECT_EQ(into_shard.status, 2) << into_shard.err;
  EXPECT_NE(into_shard.err.find("is both a shard and --out"), std::string::npos) << into_shard.err;
  // A shard whose campaign.csv lost its last record.
  fs::copy(dir_ / "s2", dir_ / "s2_short", fs::copy_options::recursive);
  const std::string csv = ReadFile(dir_ / "s2_short/campaign.csv");
  WriteFile(dir_ / "s2_short/campaign.csv", csv.substr(0, csv.rfind('\n', csv.size() - 2) + 1));
  ExpectRefused({"s0", "s1", "s2_short"},
                Path("s2_short") + "/campaign.csv holds 4 runs, its campaign.json 5");
}

// A shard interrupted after some of its runs (as a SIGTERM from a
// scheduler leaves it: interrupted, a prefix of its rows) is refused by
// merge as unfinished, and --resume completes it to the same result.
TEST_F(CampaignShards, AnInterruptedShardIsRefusedThenResumesToTheSameResult) {
  for (const char* name : {"s0", "s1"}) {
    ASSERT_EQ(Shard(std::string(name) == "s0" ? "0/2" : "1/2", name, 12).status, 0);
  }
  fs::copy(dir_ / "s1", dir_ / "cut", fs::copy_options::recursive);
  // Keep the header and runs 6 and 7 of runs 6-11.
  std::ifstream full(dir_ / "s1/campaign.csv");
  std::string kept, line;
  for (int k = 0; k < 3 && std::getline(full, line); ++k) kept += line + "\n";
  WriteFile(dir_ / "cut/campaign.csv", kept);
  auto state = nlohmann::ordered_json::parse(ReadFile(dir_ / "s1/campaign.json"));
  state["interrupted"] = true;
  state["finished"] = 2;
  WriteFile(dir_ / "cut/campaign.json", state.dump(2));
  ExpectRefused({"s0", "cut"}, Path("cut") + " is unfinished: 2 of its 6 runs finished");

  const Outcome wrong_shard = Run({"campaign", "--count", "12", "--seed", "11", "--shard", "0/2",
                                   "--base", base_, "--out", Path("cut"), "--resume"});
  EXPECT_EQ(wrong_shard.status, 2) << wrong_shard.err;
  EXPECT_NE(wrong_shard.err.find("has shard = \"1/2\", this command \"0/2\""), std::string::npos)
      << wrong_shard.err;
  const Outcome resumed = Run({"campaign", "--count", "12", "--seed", "11", "--shard", "1/2",
                               "--base", base_, "--out", Path("cut"), "--resume"});
  ASSERT_EQ(resumed.status, 0) << resumed.out << resumed.err;
  EXPECT_EQ(CampaignCsvWithoutTimings(dir_ / "cut/campaign.csv"),
            CampaignCsvWithoutTimings(dir_ / "s1/campaign.csv"));
  EXPECT_EQ(CampaignJsonWithoutTimings(dir_ / "cut/campaign.json"),
            CampaignJsonWithoutTimings(dir_ / "s1/campaign.json"));
  EXPECT_EQ(Merge({"s0", "cut"}).status, 0);
}

// Unsafe runs (the guard off): each shard keeps the scenarios of its
// failing runs; the merge gathers them, byte for byte the whole
// campaign's, with campaign.json naming them as the whole does, and exits
// 1 as the whole does.
TEST_F(CampaignShards, MergedShardsKeepTheFailingScenarios) {
  const std::string off = Scenario(
      "off.yaml", "simulation: {plant: analytic, duration: 1.0}\nguard: {enabled: false}\n");
  EXPECT_EQ(Shard("0/2", "s0", 6, "3", off).status, 1);
  EXPECT_EQ(Shard("1/2", "s1", 6, "3", off).status, 1);
  const Outcome merged = Merge({"s0", "s1"});
  EXPECT_EQ(merged.status, 1) << merged.out << merged.err;
  const Outcome whole =
      Run({"campaign", "--count", "6", "--seed", "3", "--base", off, "--out", Path("whole")});
  EXPECT_EQ(whole.status, 1) << whole.err;
  EXPECT_EQ(CampaignJsonWithoutTimings(dir_ / "merged/campaign.json"),
            CampaignJsonWithoutTimings(dir_ / "whole/campaign.json"));
  const json summary = json::parse(ReadFile(dir_ / "whole/campaign.json"));
  ASSERT_GE(summary["failing"].size(), 2u);
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "whole/failing")) {
    const fs::path name = entry.path().filename();
    EXPECT_EQ(ReadFile(dir_ / "merged/failing" / name), ReadFile(entry.path())) << name;
    ++files;
  }
  EXPECT_EQ(files, static_cast<int>(summary["failing"].size()));
  EXPECT_EQ(
      std::distance(fs::directory_iterator(dir_ / "merged/failing"), fs::directory_iterator()),
      files);
  // Its replay works from the merged folder.
  const std::string first = summary["failing"][0]["scenario"];
  const Outcome replay =
      Run({"simulate", (dir_ / "merged" / first).string(), "--out", Path("replay")});
  EXPECT_EQ(replay.status, 1) << replay.err;
}

TEST_F(CampaignShards, BadShardOptionsAreRefusedWithWhatIsAccepted) {
  for (const char* bad : {"3/3", "1/x", "4/15", "-1/3"}) {
    const Outcome o = Shard(bad, "bad");
    EXPECT_EQ(o.status, 2) << bad << ": " << o.out;
    EXPECT_NE(o.err.find("--shard = '" + std::string(bad) + "' is not accepted; accepted: I/K"),
              std::string::npos)
        << o.err;
  }
  const Outcome none = Run({"campaign", "merge", "--out", Path("m")});
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("no shard folders given"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace armguard::cli
