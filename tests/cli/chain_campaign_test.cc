// Chain campaigns (cli/chain_campaign.h): run i's scenario depends only on
// (base, seed, i), the draws are valid and varied, and the command writes
// its files, finds unsafe runs through the plant's own collision record and
// leaves replayable scenarios for them.
#include <nlohmann/json.hpp>
#include <set>

#include "armguard/cli/chain_campaign.h"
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
  int leaving = 0;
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
    EXPECT_EQ(s.guard.payload_lower, base.guard.payload_lower);  // the base's guard
    EXPECT_EQ(s.guard.margin, base.guard.margin);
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
  EXPECT_NE(ChainScenarioToYaml(ChainCampaignScenario(base, ChainCampaignArms::kBase, 8, 0)),
            ChainScenarioToYaml(ChainCampaignScenario(base, ChainCampaignArms::kBase, 7, 0)));
}

// Random arms (chain_campaign_arms.h): valid chains of 2 to 7 joints in
// the stated ranges, planar ones in both planes, the same for the same draw.
TEST(ChainCampaignScenario, RandomArmsAreValidAndInTheirRanges) {
  const ChainScenario base = Base();
  for (const ChainCampaignArms arms : {ChainCampaignArms::kPlanar, ChainCampaignArms::kSpatial}) {
    std::set<int> sizes;
    int vertical = 0;
    for (long long i = 0; i < 100; ++i) {
      // Valid: ChainCampaignScenario() reads its own written form back.
      const ChainScenario s = ChainCampaignScenario(base, arms, 11, i);
      EXPECT_EQ(ChainScenarioToYaml(s),
                ChainScenarioToYaml(ChainCampaignScenario(base, arms, 11, i)));
      const int n = s.chain.size();
      sizes.insert(n);
      EXPECT_EQ(s.kv.size(), static_cast<std::size_t>(n));
      vertical += s.chain.gravity.norm() > 0.0;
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

TEST_F(ChainCampaign, ShardsAreRefusedByName) {
  WriteFile(dir_ / "base.yaml", "chain: {preset: planar3}\n");
  const Outcome o = Run({"campaign", "--count", "4", "--seed", "1", "--shard", "0/2", "--base",
                         (dir_ / "base.yaml").string(), "--out", (dir_ / "out").string()});
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("--shard"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace armguard::cli
