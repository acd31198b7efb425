// The scripts of examples/campaigns/ (issue 12, docs/campaigns.md) run
// real campaigns: GNU parallel on this machine, and the Slurm job array
// through a stand-in `sbatch` that runs each array task and then the
// dependent merge job as Slurm would (its environment: SLURM_ARRAY_TASK_ID,
// SLURM_CPUS_PER_TASK). Each merged result is compared with the unsharded
// campaign, and a rerun after an interrupted shard resumes it.
#include <gtest/gtest.h>
#include <stdlib.h>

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
using testing::Outcome;
using testing::ReadFile;
using testing::WriteFile;

const std::string kScripts = std::string(ARMGUARD_SOURCE_DIR) + "/examples/campaigns/";

class CampaignScripts : public testing::CommandTest {
 protected:
  void SetUp() override {
    CommandTest::SetUp();
    // The scripts find armguard through ARMGUARD (else on PATH).
    setenv("ARMGUARD", ARMGUARD_EXECUTABLE, 1);
    base_ =
        Scenario("base.yaml",
                 "simulation: {plant: analytic, duration: 1.0}\nguard: {torque_reserve: 0.05}\n");
  }

  // The unsharded campaign of `count` runs with seed 5 into `name`.
  void RunWhole(int count, const std::string& name) {
    const Outcome whole = Run({"campaign", "--count", std::to_string(count), "--seed", "5",
                               "--threads", "2", "--base", base_, "--out", Path(name)});
    ASSERT_EQ(whole.status, 0) << whole.out << whole.err;
  }

  void ExpectSameCampaign(const fs::path& merged, const fs::path& whole) {
    EXPECT_EQ(CampaignCsvWithoutTimings(merged / "campaign.csv"),
              CampaignCsvWithoutTimings(whole / "campaign.csv"));
    EXPECT_EQ(CampaignJsonWithoutTimings(merged / "campaign.json"),
              CampaignJsonWithoutTimings(whole / "campaign.json"));
  }

  // Leaves shard `shard_dir` as a scheduler's SIGTERM would: interrupted
  // after its first run.
  void Interrupt(const fs::path& shard_dir) {
    std::ifstream full(shard_dir / "campaign.csv");
    std::string kept, line;
    for (int k = 0; k < 2 && std::getline(full, line); ++k) kept += line + "\n";
    full.close();
    WriteFile(shard_dir / "campaign.csv", kept);
    auto state = nlohmann::ordered_json::parse(ReadFile(shard_dir / "campaign.json"));
    state["interrupted"] = true;
    state["finished"] = 1;
    WriteFile(shard_dir / "campaign.json", state.dump(2));
  }

  std::string base_;
};

TEST_F(CampaignScripts, GnuParallelRunsTheShardsAndMergesThemIntoTheWholeCampaign) {
  const std::vector<std::string> args = {"--count", "24",     "--seed", "5",     "--shards",
                                         "6",       "--jobs", "2",      "--out", Path("p"),
                                         "--",      "--base", base_};
  const Outcome o = RunProgram(kScripts + "parallel.sh", args);
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  EXPECT_NE(o.out.find("armguard campaign merge: 24 runs (seed 5, 6 shards"), std::string::npos)
      << o.out;
  // GNU parallel ran one job per shard, each on one thread.
  EXPECT_EQ(testing::CountLines(dir_ / "p/parallel.log"), 7);
  for (int i = 0; i < 6; ++i) {
    const json shard =
        json::parse(ReadFile(dir_ / "p/shards" / std::to_string(i) / "campaign.json"));
    EXPECT_EQ(shard["shard"]["index"], i);
    EXPECT_EQ(shard["threads"], 1);
  }
  RunWhole(24, "whole");
  ExpectSameCampaign(dir_ / "p/merged", dir_ / "whole");

  // Run again after a shard was interrupted: the others are kept, that one
  // resumes, and the merge is the whole campaign again.
  Interrupt(dir_ / "p/shards/3");
  const Outcome again = RunProgram(kScripts + "parallel.sh", args);
  ASSERT_EQ(again.status, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("shard 0/6: finished before"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("4 runs (seed 5, shard 3/6: runs 12 to 15 of 24, 1 thread; 1 kept from "
                           "before --resume)"),
            std::string::npos)
      << again.out;
  ExpectSameCampaign(dir_ / "p/merged", dir_ / "whole");

  const Outcome usage = RunProgram(kScripts + "parallel.sh", {"--count", "24", "--out", Path("x")});
  EXPECT_EQ(usage.status, 2);
  EXPECT_NE(usage.err.find("--shards K (an integer >= 1) are required"), std::string::npos)
      << usage.err;
}

// A stand-in for Slurm's sbatch: logs its arguments; a job array runs each
// task in turn with SLURM_ARRAY_TASK_ID and SLURM_CPUS_PER_TASK set, from
// another directory (Slurm runs a copy of the script from its spool); a
// job with --dependency=afterok:ID runs only if job ID succeeded. Prints
// the job id, as --parsable does.
const char* const kFakeSbatch = R"sh(#!/usr/bin/env bash
set -u
log="$(dirname "$0")/sbatch.log"
echo "$*" >> "$log"
array="" dependency=""
while [ $# -gt 0 ]; do
  case "$1" in
    --array=*) array="${1#--array=}" ;;
    --dependency=*) dependency="${1#--dependency=afterok:}" ;;
    --*) ;;
    *) break ;;
  esac
  shift
done
script="$1"; shift
id=$(( $(ls "$(dirname "$0")"/job.* 2> /dev/null | wc -l) + 1001 ))
spool=$(mktemp -d); cp "$script" "$spool/slurm_script"
status=0
if [ -n "$dependency" ] && [ "$(cat "$(dirname "$0")/job.$dependency")" != 0 ]; then
  status=never-ran
elif [ -n "$array" ]; then
  for ((task = ${array%-*}; task <= ${array#*-}; ++task)); do
    (cd "$spool" && SLURM_ARRAY_TASK_ID=$task SLURM_CPUS_PER_TASK=1 bash slurm_script "$@") \
      >> "$(dirname "$0")/tasks.out" 2>&1 || status=1
  done
else
  (cd "$spool" && bash slurm_script "$@") >> "$(dirname "$0")/tasks.out" 2>&1 || status=$?
fi
echo "$status" > "$(dirname "$0")/job.$id"
echo "$id"
)sh";

TEST_F(CampaignScripts, SlurmJobArrayRunsEveryShardThenTheMerge) {
  for (const char* script : {"slurm-submit.sh", "slurm-shard.sbatch", "slurm-merge.sbatch",
                             "run-shard.sh", "parallel.sh", "campaign-options.sh"}) {
    const Outcome syntax = RunProgram("/bin/bash", {"-n", kScripts + script});
    EXPECT_EQ(syntax.status, 0) << script << ": " << syntax.err;
  }
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  WriteFile(bin / "sbatch", kFakeSbatch);
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  const std::string path = getenv("PATH") ? getenv("PATH") : "/usr/bin:/bin";
  setenv("PATH", (bin.string() + ":" + path).c_str(), 1);
  const Outcome o = RunProgram(
      kScripts + "slurm-submit.sh",
      {"--count", "20", "--seed", "5", "--shards", "4", "--out", Path("s"), "--", "--base", base_});
  setenv("PATH", path.c_str(), 1);
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  EXPECT_NE(o.out.find("shards job array 1001 (tasks 0-3), merge job 1002"), std::string::npos)
      << o.out;
  const std::string log = ReadFile(bin / "sbatch.log");
  EXPECT_NE(log.find("--array=0-3"), std::string::npos) << log;
  EXPECT_NE(log.find("--dependency=afterok:1001"), std::string::npos) << log;
  EXPECT_EQ(ReadFile(bin / "job.1001"), "0\n") << ReadFile(bin / "tasks.out");
  EXPECT_EQ(ReadFile(bin / "job.1002"), "0\n") << ReadFile(bin / "tasks.out");
  // Task I ran shard I/4, on the task's one CPU.
  for (int i = 0; i < 4; ++i) {
    const json shard =
        json::parse(ReadFile(dir_ / "s/shards" / std::to_string(i) / "campaign.json"));
    EXPECT_EQ(shard["shard"]["index"], i);
    EXPECT_EQ(shard["shard"]["of"], 4);
    EXPECT_EQ(shard["threads"], 1);
  }
  RunWhole(20, "whole");
  ExpectSameCampaign(dir_ / "s/merged", dir_ / "whole");

  // Outside a job array the task script says how it is run.
  const Outcome alone = RunProgram(kScripts + "slurm-shard.sbatch", {Path("s"), "4"});
  EXPECT_EQ(alone.status, 2);
  EXPECT_NE(alone.err.find("run as a task of a job array"), std::string::npos) << alone.err;
}

}  // namespace
}  // namespace armguard::cli
