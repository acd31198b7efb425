// Chain campaigns (cli/chain_campaign.h): run i's scenario depends only on
// (base, seed, i), the draws are valid and varied, and the command writes
// its files, finds unsafe runs through the plant's own collision record and
// leaves replayable scenarios for them; shards merge to the whole campaign
// and an interrupted one resumes.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "armguard/cli/chain_campaign.h"
#include "armguard/cli/chain_campaign_record.h"
#include "armguard/cli/chain_mismatch_estimate.h"
#include "armguard/tests/cli/command_runner.h"

namespace armguard::cli {
namespace {

using json = nlohmann::json;
using testing::CommandTest;
using testing::Outcome;
using testing::ReadFile;
using testing::WriteFile;
namespace fs = std::filesystem;

ChainScenario Base(const std::string& extra = "") {
  return ParseChainScenarioText(
      "chain: {preset: planar3}\nguard: {margin: 0.02, payload: [0.1, "
      "0.5]}\nsimulation: {plant: analytic, duration: 1}\n" +
          extra,
      "base.yaml");
}

TEST(ChainCampaignScenario, DependsOnlyOnSeedAndIndexAndStaysInItsRanges) {
  const ChainScenario base = Base();
  std::set<std::string> distinct;
  int leaving = 0, mismatched = 0;
  for (long long i = 0; i < 200; ++i) {
    std::string kind;
    const ChainScenario s = ChainCampaignScenario(base, ChainCampaignArms::kBase, 7, i, &kind);
    EXPECT_EQ(ChainScenarioToYaml(s),
              ChainScenarioToYaml(ChainCampaignScenario(base, ChainCampaignArms::kBase, 7, i)));
    distinct.insert(ChainScenarioToYaml(s));
    EXPECT_GE(s.guard.period, 0.005);
    EXPECT_LE(s.guard.period, 0.05);
    EXPECT_GE(s.chain.payload, base.guard.payload_lower);
    EXPECT_LE(s.chain.payload, base.guard.payload_upper);
    // The controller's model has a payload of its own in the interval, and
    // the margin covers the mismatch it can cause (chain_campaign.h).
    EXPECT_GE(s.controller_payload, base.guard.payload_lower);
    EXPECT_LE(s.controller_payload, base.guard.payload_upper);
    EXPECT_EQ(s.guard.payload_lower, base.guard.payload_lower);  // the base's guard
    EXPECT_GE(s.guard.margin, base.guard.margin);
    if (s.controller_payload != s.chain.payload) {
      ++mismatched;
      EXPECT_GE(s.guard.margin,
                kMismatchMarginFactor * EstimateChainMismatch(s).largest_tracking_error);
    }
    EXPECT_EQ(s.duration, base.duration);
    bool leaves = false;
    for (int j = 0; j < 3; ++j) {
      const auto& l = s.chain.limits[j];
      leaves = leaves || s.reference.offset[j] + s.reference.amplitude[j] > l.position_upper ||
               s.reference.offset[j] - s.reference.amplitude[j] < l.position_lower;
    }
    leaving += leaves;
  }
  EXPECT_EQ(distinct.size(), 200u);
  EXPECT_GT(leaving, 100) << "most runs' references leave the limits";
  // planar3's light distal links: a payload error of 0.2 kg could move them
  // by more than a tenth of their range, so its runs keep the arm's payload.
  EXPECT_EQ(mismatched, 0);
  // The PUMA 560's campaign base draws the model's payload apart in every
  // run, and sizes the margin for it.
  const ChainScenario puma = ParseChainScenarioText(
      "chain: {preset: puma560}\nguard: {margin: 0.02, payload: [0.5, 1.5]}\n", "puma.yaml");
  for (long long i = 0; i < 50; ++i) {
    const ChainScenario s = ChainCampaignScenario(puma, ChainCampaignArms::kBase, 7, i);
    EXPECT_NE(s.controller_payload, s.chain.payload);
    EXPECT_GE(s.guard.margin, std::max(0.02, kMismatchMarginFactor *
                                                 EstimateChainMismatch(s).largest_tracking_error));
    EXPECT_LE(s.guard.margin, 0.1 * 2 * 100 * std::numbers::pi / 180);  // joint 5: +-100 deg
  }
  EXPECT_NE(ChainScenarioToYaml(ChainCampaignScenario(base, ChainCampaignArms::kBase, 8, 0)),
            ChainScenarioToYaml(ChainCampaignScenario(base, ChainCampaignArms::kBase, 7, 0)));
}

// Random arms (chain_campaign_arms.h): valid chains of 2 to 7 joints in
// the stated ranges, planar ones in both planes, the same for the same draw.
TEST(ChainCampaignScenario, RandomArmsAreValidAndInTheirRanges) {
  const ChainScenario base = Base();
  for (const ChainCampaignArms arms : {ChainCampaignArms::kPlanar, ChainCampaignArms::kSpatial}) {
    std::set<int> sizes;
    int vertical = 0, mismatched = 0;
    for (long long i = 0; i < 100; ++i) {
      // Valid: ChainCampaignScenario() reads its own written form back.
      const ChainScenario s = ChainCampaignScenario(base, arms, 11, i);
      EXPECT_EQ(ChainScenarioToYaml(s),
                ChainScenarioToYaml(ChainCampaignScenario(base, arms, 11, i)));
      const int n = s.chain.size();
      sizes.insert(n);
      EXPECT_EQ(s.kv.size(), static_cast<std::size_t>(n));
      vertical += s.chain.gravity.norm() > 0.0;
      // A mismatched model comes with the margin for it (chain_campaign.h).
      if (s.controller_payload != s.chain.payload) {
        ++mismatched;
        EXPECT_GE(s.guard.margin,
                  kMismatchMarginFactor * EstimateChainMismatch(s).largest_tracking_error);
      }
      for (int j = 0; j < n; ++j) {
        const auto& l = s.chain.limits[j];
        const double half = 0.5 * (l.position_upper - l.position_lower);
        EXPECT_GE(half, 1.5 - 1e-9);
        EXPECT_LE(half, 3.0 + 1e-9);
        EXPECT_GE(l.velocity, 1.0);
        EXPECT_LE(l.velocity, 4.0);
        EXPECT_GT(l.torque, 0.0);
      }
    }
    EXPECT_EQ(*sizes.begin(), 2);
    EXPECT_EQ(*sizes.rbegin(), 7);
    std::printf("%s arms: %d of 100 with a mismatched model\n", ToString(arms), mismatched);
    EXPECT_GT(mismatched, 0);
    if (arms == ChainCampaignArms::kPlanar) {
      EXPECT_GT(vertical, 20);
      EXPECT_LT(vertical, 80);
    } else {
      EXPECT_EQ(vertical, 100);
    }
  }
}

class ChainCampaign : public CommandTest {
 protected:
  Outcome Campaign(const std::string& base_text, int count, const std::string& out) {
    WriteFile(dir_ / "base.yaml", base_text);
    return Run({"campaign", "--count", std::to_string(count), "--seed", "3", "--threads", "2",
                "--base", (dir_ / "base.yaml").string(), "--out", (dir_ / out).string()});
  }
};

TEST_F(ChainCampaign, GuardedRunsAreSafeAndEveryRunIsARow) {
  const Outcome o = Campaign(
      "chain: {preset: planar3}\nguard: {margin: 0.02}\nsimulation: {plant: analytic, "
      "duration: 1}\n",
      6, "out");
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  EXPECT_EQ(testing::CountLines(dir_ / "out/campaign.csv"), 7);
  const json campaign = json::parse(ReadFile(dir_ / "out/campaign.json"));
  EXPECT_EQ(campaign["finished"], 6);
  EXPECT_EQ(campaign["safe"], 6);
  EXPECT_EQ(campaign["unsafe"], 0);
  EXPECT_EQ(campaign["chain"], "planar3");
  EXPECT_FALSE(fs::exists(dir_ / "out/failing"));
}

TEST_F(ChainCampaign, UnguardedRunsCollideAndLeaveReplayableScenarios) {
  const Outcome o = Campaign(
      "chain: {preset: planar3}\nguard: {enabled: false}\nsimulation: {plant: analytic, "
      "duration: 2}\n",
      6, "out");
  EXPECT_EQ(o.status, 1) << o.out << o.err;
  const json campaign = json::parse(ReadFile(dir_ / "out/campaign.json"));
  ASSERT_GT(campaign["unsafe"].get<int>(), 0);
  const std::string failing = campaign["failing"][0].get<std::string>();
  ASSERT_TRUE(fs::exists(dir_ / "out" / failing)) << failing;
  // The failing run replays to the same verdict.
  const Outcome replay =
      Run({"simulate", (dir_ / "out" / failing).string(), "--out", (dir_ / "replay").string()});
  EXPECT_EQ(replay.status, 1) << replay.out << replay.err;
  EXPECT_EQ(json::parse(ReadFile(dir_ / "replay/summary.json"))["status"], "collision");
}

// campaign.csv without the column that times the runs (wall_s): what two
// runs of one campaign agree on, whole, merged from shards or resumed.
std::string CsvWithoutTimings(const fs::path& path) {
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  std::string kept = header + "\n";
  ChainCampaignRow row;
  while (ReadChainCampaignCsvRecord(in, &row)) {
    row.wall_s = std::numeric_limits<double>::quiet_NaN();
    kept += ChainCampaignCsvRecord(row);
  }
  return kept;
}

// campaign.json without what times the campaign or says how it was run.
json JsonWithoutTimings(const fs::path& path) {
  json campaign = json::parse(ReadFile(path));
  for (const char* key : {"wall_s", "runs_per_second", "threads", "shards"}) campaign.erase(key);
  return campaign;
}

// Shards of a chain campaign, run apart and merged in any order, are the
// whole campaign row for row (random arms, so that the draws differ in
// joints too); merge refuses a missing, duplicated or foreign shard by
// name; an interrupted shard resumes to the same result.
TEST_F(ChainCampaign, MergedShardsAreTheWholeCampaignAndAnInterruptedShardResumes) {
  WriteFile(dir_ / "base.yaml",
            "chain: {preset: planar3}\nguard: {margin: 0.02}\nsimulation: {plant: analytic, "
            "duration: 0.5}\n");
  const std::string base = (dir_ / "base.yaml").string();
  const auto shard = [&](const std::string& which, const std::string& name,
                         const std::string& seed = "5") {
    return Run({"campaign", "--count", "7", "--seed", seed, "--shard", which, "--chains", "planar",
                "--threads", "2", "--base", base, "--out", (dir_ / name).string()});
  };
  for (const auto& [which, name] :
       std::vector<std::pair<std::string, std::string>>{{"0/2", "s0"}, {"1/2", "s1"}}) {
    const Outcome o = shard(which, name);
    ASSERT_EQ(o.status, 0) << o.out << o.err;
    EXPECT_NE(o.out.find("shard " + which), std::string::npos) << o.out;
  }
  EXPECT_EQ(json::parse(ReadFile(dir_ / "s1/campaign.json"))["shard"]["index"], 1);
  EXPECT_EQ(testing::CountLines(dir_ / "s0/campaign.csv"), 4);  // runs 0-2
  EXPECT_EQ(testing::CountLines(dir_ / "s1/campaign.csv"), 5);  // runs 3-6
  const auto merge = [&](const std::vector<std::string>& names, const std::string& out) {
    std::vector<std::string> args = {"campaign", "merge"};
    for (const std::string& name : names) args.push_back((dir_ / name).string());
    args.insert(args.end(), {"--out", (dir_ / out).string()});
    return Run(args);
  };
  const Outcome merged = merge({"s1", "s0"}, "merged");
  ASSERT_EQ(merged.status, 0) << merged.out << merged.err;
  const Outcome whole = Run({"campaign", "--count", "7", "--seed", "5", "--chains", "planar",
                             "--threads", "2", "--base", base, "--out", (dir_ / "whole").string()});
  ASSERT_EQ(whole.status, 0) << whole.out << whole.err;
  EXPECT_EQ(CsvWithoutTimings(dir_ / "merged/campaign.csv"),
            CsvWithoutTimings(dir_ / "whole/campaign.csv"));
  EXPECT_EQ(JsonWithoutTimings(dir_ / "merged/campaign.json"),
            JsonWithoutTimings(dir_ / "whole/campaign.json"));
  EXPECT_EQ(json::parse(ReadFile(dir_ / "merged/campaign.json"))["shards"]["of"], 2);

  // Refused by name, nothing written.
  const auto refused = [&](const std::vector<std::string>& names, const std::string& what) {
    const Outcome o = merge(names, "refused");
    EXPECT_EQ(o.status, 2) << o.out << o.err;
    EXPECT_NE(o.err.find(what), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "refused"));
  };
  refused({"s0"}, "1 of the campaign's 2 shards is missing: 1/2");
  fs::copy(dir_ / "s1", dir_ / "s1_again", fs::copy_options::recursive);
  refused({"s0", "s1", "s1_again"}, "are both shard 1/2");
  ASSERT_EQ(shard("1/2", "foreign", "6").status, 0);
  refused({"s0", "foreign"},
          (dir_ / "foreign").string() + " is a shard of another campaign: its seed = 6");
  WriteFile(dir_ / "two_joint.yaml", "simulation: {plant: analytic, duration: 0.5}\n");
  ASSERT_EQ(Run({"campaign", "--count", "7", "--seed", "5", "--shard", "1/2", "--base",
                 (dir_ / "two_joint.yaml").string(), "--out", (dir_ / "two_joint").string()})
                .status,
            0);
  refused({"s0", "two_joint"}, "its base scenario differs");

  // An interrupted shard (as a scheduler's SIGTERM leaves it: a prefix of
  // its rows, interrupted) is refused, and --resume completes it.
  fs::copy(dir_ / "s1", dir_ / "cut", fs::copy_options::recursive);
  std::ifstream full(dir_ / "s1/campaign.csv");
  std::string kept, line;
  for (int k = 0; k < 2 && std::getline(full, line); ++k) kept += line + "\n";  // header, run 3
  WriteFile(dir_ / "cut/campaign.csv", kept);
  auto state = nlohmann::ordered_json::parse(ReadFile(dir_ / "s1/campaign.json"));
  state["interrupted"] = true;
  state["finished"] = 1;
  WriteFile(dir_ / "cut/campaign.json", state.dump(2));
  refused({"s0", "cut"}, "is unfinished: 1 of its 4 runs finished");
  const Outcome other_arms = Run({"campaign", "--count", "7", "--seed", "5", "--shard", "1/2",
                                  "--base", base, "--out", (dir_ / "cut").string(), "--resume"});
  EXPECT_EQ(other_arms.status, 2) << other_arms.err;
  EXPECT_NE(other_arms.err.find("campaign_arms"), std::string::npos) << other_arms.err;
  const Outcome resumed =
      Run({"campaign", "--count", "7", "--seed", "5", "--shard", "1/2", "--chains", "planar",
           "--base", base, "--out", (dir_ / "cut").string(), "--resume"});
  ASSERT_EQ(resumed.status, 0) << resumed.out << resumed.err;
  EXPECT_NE(resumed.out.find("1 kept from before --resume"), std::string::npos) << resumed.out;
  EXPECT_EQ(CsvWithoutTimings(dir_ / "cut/campaign.csv"),
            CsvWithoutTimings(dir_ / "s1/campaign.csv"));
  EXPECT_EQ(JsonWithoutTimings(dir_ / "cut/campaign.json"),
            JsonWithoutTimings(dir_ / "s1/campaign.json"));
  EXPECT_EQ(merge({"s0", "cut"}, "merged_again").status, 0);
}

// Unsafe runs: each shard keeps its failing scenarios, and the merge
// gathers them as the whole campaign names them, exiting 1 as it does.
TEST_F(ChainCampaign, MergedShardsKeepTheFailingScenarios) {
  WriteFile(dir_ / "off.yaml",
            "chain: {preset: planar3}\nguard: {enabled: false}\nsimulation: {plant: analytic, "
            "duration: 2}\n");
  const std::string base = (dir_ / "off.yaml").string();
  for (const auto& [which, name] :
       std::vector<std::pair<std::string, std::string>>{{"0/2", "s0"}, {"1/2", "s1"}}) {
    EXPECT_EQ(Run({"campaign", "--count", "6", "--seed", "3", "--shard", which, "--base", base,
                   "--out", (dir_ / name).string()})
                  .status,
              1);
  }
  const Outcome merged = Run({"campaign", "merge", (dir_ / "s0").string(), (dir_ / "s1").string(),
                              "--out", (dir_ / "merged").string()});
  EXPECT_EQ(merged.status, 1) << merged.out << merged.err;
  ASSERT_EQ(Run({"campaign", "--count", "6", "--seed", "3", "--base", base, "--out",
                 (dir_ / "whole").string()})
                .status,
            1);
  EXPECT_EQ(JsonWithoutTimings(dir_ / "merged/campaign.json"),
            JsonWithoutTimings(dir_ / "whole/campaign.json"));
  const json whole = json::parse(ReadFile(dir_ / "whole/campaign.json"));
  ASSERT_GE(whole["failing"].size(), 2u);
  for (const auto& name : whole["failing"]) {
    EXPECT_EQ(ReadFile(dir_ / "merged" / name.get<std::string>()),
              ReadFile(dir_ / "whole" / name.get<std::string>()))
        << name;
  }
}

}  // namespace
}  // namespace armguard::cli
