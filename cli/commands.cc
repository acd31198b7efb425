#include "armguard/cli/commands.h"

#include <unistd.h>

#include <boost/program_options.hpp>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "armguard/cli/campaign.h"
#include "armguard/cli/campaign_merge.h"
#include "armguard/cli/chain_campaign.h"
#include "armguard/cli/chain_mismatch_estimate.h"
#include "armguard/cli/chain_simulate.h"
#include "armguard/cli/hardware.h"
#include "armguard/cli/paper_runs.h"
#include "armguard/cli/printable_text.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/run_scenario.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/scenario_reader.h"
#include "armguard/cli/simulate.h"
#include "armguard/cli/version.h"

namespace armguard::cli {
namespace {

namespace po = boost::program_options;

/// Bad usage of the command line (exit 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const char* const kTopUsage =
    "usage: armguard <subcommand> [options]\n"
    "\n"
    "Runs 2-DOF arm scenarios under the interval guard and reports whether the arm\n"
    "stayed safe; simulate, check, campaign and hardware also run arms of N joints\n"
    "(a scenario file with a 'chain' section, docs/chain_scenarios.md).\n"
    "\n"
    "subcommands:\n"
    "  simulate SCENARIO.yaml --out DIR   run one scenario: log.csv, summary.json, plots\n"
    "  paper --out DIR                    the paper's runs (section 5): table and plots\n"
    "  campaign --count N --seed S --out DIR [--shard I/K] [--threads J] [--base SCENARIO.yaml]\n"
    "                                     N randomised scenarios, replayable by seed\n"
    "  campaign merge SHARD_DIR... --out DIR\n"
    "                                     a campaign's shards put back together\n"
    "  check SCENARIO.yaml                validate a file, print it with every default\n"
    "  hardware SCENARIO.yaml --address HOST:PORT --out DIR\n"
    "                                     run it on a Galil controller (or its emulator)\n"
    "\n"
    "'armguard <subcommand> --help' describes each; 'armguard --version' prints the\n"
    "version. Exit status: 0 safe, 1 collision or torque excess, 2 bad input or usage,\n"
    "3 internal or driver failure, 4 interrupted.\n";

// Parses `args` against `options` (+ positionals); --help prints `usage`.
// Returns false when --help was given.
bool ParseArguments(const std::string& command, const std::vector<std::string>& args,
                    const po::options_description& options,
                    const po::positional_options_description& positional, const std::string& usage,
                    po::variables_map* values, std::ostream& out) {
  try {
    StoreArguments(args, options, positional, values);
    if (values->count("help")) {
      out << usage << "\n" << options << "\n";
      return false;
    }
    po::notify(*values);
  } catch (const po::error& e) {
    throw UsageError("armguard " + command + ": " + e.what() + " (see 'armguard " + command +
                     " --help')");
  }
  return true;
}

// Whole-string conversion of an integer option with a range check.
long long IntegerOption(const std::string& command, const std::string& name,
                        const std::string& text, long long lowest, long long highest) {
  long long value = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || value < lowest ||
      value > highest) {
    throw UsageError("armguard " + command + ": --" + name + " = '" + text +
                     "' is not accepted; accepted: an integer in [" + std::to_string(lowest) +
                     ", " + std::to_string(highest) + "]");
  }
  return value;
}

std::uint64_t SeedOption(const std::string& command, const std::string& text) {
  std::uint64_t value = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    throw UsageError("armguard " + command + ": --seed = '" + text +
                     "' is not accepted; accepted: an integer in [0, 2^64 - 1]");
  }
  return value;
}

// --out must name a directory or nothing yet.
void CheckOutputDirectory(const std::string& command, const std::string& dir) {
  if (dir.empty()) throw UsageError("armguard " + command + ": --out is empty");
  std::error_code error;
  const auto status = std::filesystem::status(dir, error);
  if (std::filesystem::exists(status) && !std::filesystem::is_directory(status)) {
    throw UsageError("armguard " + command + ": --out '" + dir +
                     "' exists and is not a directory; accepted: a directory (created if missing)");
  }
}

int Check(const std::vector<std::string>& args, std::ostream& out) {
  po::options_description options("options");
  options.add_options()("help,h", "print this help")(
      "scenario", po::value<std::string>()->required(), "scenario file (YAML)");
  po::positional_options_description positional;
  positional.add("scenario", 1);
  po::variables_map values;
  if (!ParseArguments(
          "check", args, options, positional,
          "usage: armguard check SCENARIO.yaml\n\n"
          "Validates SCENARIO.yaml and prints the resolved scenario (every default\n"
          "filled in) as YAML on standard output. Exit 0 when valid, 2 otherwise, with\n"
          "one message naming the file, line, key, value and what is accepted.",
          &values, out)) {
    return kExitSafe;
  }
  const std::string path = values["scenario"].as<std::string>();
  if (IsChainScenarioText(ReadScenarioFileText(path))) {
    const ChainScenario scenario = LoadChainScenarioFile(path);
    const std::string warning = ChainMismatchWarning(scenario);
    out << ChainScenarioToYaml(
        scenario, "resolved scenario of " + path + (warning.empty() ? "" : "\n" + warning));
    return kExitSafe;
  }
  const Scenario scenario = LoadScenarioForRun(path);
  out << ScenarioToYaml(scenario, "resolved scenario of " + path);
  return kExitSafe;
}

int Simulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  po::options_description options("options");
  options.add_options()("help,h", "print this help")("out,o", po::value<std::string>()->required(),
                                                     "output directory (created if missing)")(
      "scenario", po::value<std::string>()->required(), "scenario file (YAML)");
  po::positional_options_description positional;
  positional.add("scenario", 1);
  po::variables_map values;
  if (!ParseArguments(
          "simulate", args, options, positional,
          "usage: armguard simulate SCENARIO.yaml --out DIR\n\n"
          "Runs one scenario and writes into DIR: log.csv (one row per log period,\n"
          "flushed every 0.1 s as it goes), summary.json (status, collisions, limit\n"
          "distances, torque ratios, guard and simulator statistics, the resolved\n"
          "scenario) and PNG plots. Nothing is written when the scenario does not\n"
          "validate. Ctrl-C (SIGINT, SIGTERM) ends the run at the next step and writes\n"
          "all of it up to there (status interrupted). Exit 0 safe, 1 collision or\n"
          "torque excess, 2 bad input, 3 failure, 4 interrupted.",
          &values, out)) {
    return kExitSafe;
  }
  const std::string dir = values["out"].as<std::string>();
  CheckOutputDirectory("simulate", dir);
  const std::string path = values["scenario"].as<std::string>();
  if (IsChainScenarioText(ReadScenarioFileText(path))) {
    return SimulateChainToDirectory(LoadChainScenarioFile(path), path, dir, out, err);
  }
  const Scenario scenario = LoadScenarioForRun(path);
  return SimulateToDirectory(scenario, path, dir, out, err);
}

int Paper(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  po::options_description options("options");
  options.add_options()("help,h", "print this help")("out,o", po::value<std::string>()->required(),
                                                     "output directory (created if missing)")(
      "plant", po::value<std::string>(),
      "simbody | analytic: run every run on this plant (default: Simbody, as the paper set "
      "says)");
  po::positional_options_description positional;
  po::variables_map values;
  if (!ParseArguments(
          "paper", args, options, positional,
          "usage: armguard paper --out DIR\n\n"
          "Runs the paper's section 5 set (diagrams/paper_scenario.h): high and low\n"
          "actuator capacity, T = 0.2 s and 0.01 s, lambda = 0 and 0.5, payloads 0.8 and\n"
          "1.3 kg with robust gains, and the guard-off runs. Each run goes to DIR/<run>/\n"
          "as with 'simulate' (log.csv, summary.json, scenario.yaml, figures); the table\n"
          "is DIR/results.csv and DIR/results.md. Exit 0 when every guarded run is safe\n"
          "(the guard-off runs are expected to collide), 1 otherwise, 3 on a failure.",
          &values, out)) {
    return kExitSafe;
  }
  const std::string dir = values["out"].as<std::string>();
  CheckOutputDirectory("paper", dir);
  std::string plant;
  if (values.count("plant")) {
    plant = values["plant"].as<std::string>();
    if (plant != "simbody" && plant != "analytic") {
      throw UsageError("armguard paper: --plant = '" + plant +
                       "' is not accepted; accepted: simbody | analytic");
    }
  }
  return RunPaperSet(dir, plant, out, err);
}

int CampaignMerge(const std::vector<std::string>& args, std::ostream& out) {
  po::options_description options("options");
  options.add_options()("help,h", "print this help")("out,o", po::value<std::string>()->required(),
                                                     "output directory (created if missing)")(
      "shard-dir", po::value<std::vector<std::string>>(), "a shard's folder");
  po::positional_options_description positional;
  positional.add("shard-dir", -1);
  po::variables_map values;
  if (!ParseArguments(
          "campaign merge", args, options, positional,
          "usage: armguard campaign merge SHARD_DIR... --out DIR\n\n"
          "Puts the shards of one campaign (the --out folders of 'armguard campaign\n"
          "--shard I/K' for every I from 0 to K - 1) back together: DIR/campaign.csv,\n"
          "DIR/campaign.json and DIR/failing/ are what the whole campaign writes, row for\n"
          "row (the runs' timings aside; wall_s is the shards' sum). Refuses, with exit 2\n"
          "and the folder's name, a shard that is missing, given twice, unfinished or of\n"
          "another campaign (count, seed, K, base scenario or armguard version).\n"
          "Exit 0 when every run is safe, 1 when any is unsafe, 3 when a run failed.",
          &values, out)) {
    return kExitSafe;
  }
  const std::string out_dir = values["out"].as<std::string>();
  CheckOutputDirectory("campaign merge", out_dir);
  const std::vector<std::string> dirs = values.count("shard-dir")
                                            ? values["shard-dir"].as<std::vector<std::string>>()
                                            : std::vector<std::string>{};
  try {
    return MergeCampaignShards(dirs, out_dir, out);
  } catch (const ShardMergeError& e) {
    throw UsageError(e.what());
  }
}

int Campaign(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (!args.empty() && args.front() == "merge") {
    return CampaignMerge({args.begin() + 1, args.end()}, out);
  }
  po::options_description options("options");
  options.add_options()("help,h", "print this help")(
      "count,n", po::value<std::string>()->required(), "number of runs N (1 to 10^9)")(
      "seed,s", po::value<std::string>()->required(), "campaign seed S (unsigned 64-bit)")(
      "out,o", po::value<std::string>()->required(), "output directory (created if missing)")(
      "shard", po::value<std::string>(),
      "run only shard I of K (I/K, 0 <= I < K <= N): runs floor(I N/K) to floor((I+1) N/K) - 1")(
      "threads,j", po::value<std::string>(),
      "worker threads J (default: the number of hardware threads)")(
      "base,b", po::value<std::string>(),
      "scenario whose simulation settings and guard options every run keeps")(
      "resume", "continue the interrupted campaign in DIR (same --count, --seed, --shard, --base)")(
      "chains", po::value<std::string>(),
      "base | planar | spatial: with a chain scenario as --base, its arm in every run (base, "
      "the default) or a random arm per run");
  po::positional_options_description positional;
  po::variables_map values;
  if (!ParseArguments(
          "campaign", args, options, positional,
          "usage: armguard campaign --count N --seed S --out DIR [--shard I/K] [--threads J]\n"
          "                         [--base SCENARIO.yaml] [--resume]\n"
          "       armguard campaign merge SHARD_DIR... --out DIR   (see 'campaign merge "
          "--help')\n\n"
          "Runs N randomised scenarios: random references leaving the allowed region\n"
          "(sinusoids, steps, ramps, knots), arm parameters, torque and joint limits, guard\n"
          "periods, payload mismatch within the guard's interval, horizontal and vertical\n"
          "planes. Run i's scenario depends only on (S, i). Writes DIR/campaign.csv (one\n"
          "row per run), DIR/campaign.json (totals, wall time, failing runs) and\n"
          "DIR/failing/run_<i>.yaml for every unsafe or failed run (replay it with\n"
          "'armguard simulate'). With --shard I/K it runs only that shard's runs and\n"
          "writes the same files for them; 'armguard campaign merge' puts the K shards\n"
          "back together (docs/campaigns.md: Slurm, GNU parallel). campaign.csv is\n"
          "written row by row; Ctrl-C (SIGINT, SIGTERM) lets the runs in progress finish,\n"
          "keeps the finished ones and exits 4; --resume continues it to the result of an\n"
          "uninterrupted campaign. Exit 0 when every run is safe, 1 when any is unsafe,\n"
          "3 when a run failed, 4 when interrupted. With a chain scenario as --base (a\n"
          "'chain' section, docs/chain_scenarios.md) the runs randomise that arm's\n"
          "references, guard period and payload, and with --chains planar | spatial the\n"
          "arm itself.",
          &values, out)) {
    return kExitSafe;
  }
  CampaignOptions campaign;
  campaign.count =
      IntegerOption("campaign", "count", values["count"].as<std::string>(), 1, kMaxCampaignRuns);
  campaign.seed = SeedOption("campaign", values["seed"].as<std::string>());
  if (values.count("shard")) {
    try {
      campaign.shard = ParseShard(values["shard"].as<std::string>(), campaign.count);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("armguard campaign: ") + e.what());
    }
  }
  campaign.out_dir = values["out"].as<std::string>();
  campaign.resume = values.count("resume") > 0;
  CheckOutputDirectory("campaign", campaign.out_dir);
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  campaign.threads = values.count("threads")
                         ? static_cast<int>(IntegerOption(
                               "campaign", "threads", values["threads"].as<std::string>(), 1, 256))
                         : static_cast<int>(hardware);
  if (values.count("base") &&
      IsChainScenarioText(ReadScenarioFileText(values["base"].as<std::string>()))) {
    ChainCampaignOptions chain;
    if (values.count("chains")) {
      const std::string arms = values["chains"].as<std::string>();
      if (arms != "base" && arms != "planar" && arms != "spatial") {
        throw UsageError("armguard campaign: --chains = '" + arms +
                         "' is not accepted; accepted: base, planar, spatial");
      }
      chain.arms = arms == "planar"    ? ChainCampaignArms::kPlanar
                   : arms == "spatial" ? ChainCampaignArms::kSpatial
                                       : ChainCampaignArms::kBase;
    }
    chain.count = campaign.count;
    chain.seed = campaign.seed;
    chain.out_dir = campaign.out_dir;
    chain.threads = campaign.threads;
    chain.shard = campaign.shard;
    chain.resume = campaign.resume;
    chain.base_path = values["base"].as<std::string>();
    chain.base = LoadChainScenarioFile(chain.base_path);
    return RunChainCampaign(chain, out, err);
  }
  if (values.count("chains")) {
    throw UsageError(
        "armguard campaign: --chains is accepted with a chain scenario as --base only");
  }
  if (values.count("base")) {
    campaign.base_path = values["base"].as<std::string>();
    campaign.base = LoadScenarioForRun(campaign.base_path);
  } else {
    campaign.base = DefaultCampaignBase();
  }
  campaign.progress_bar = &err == &std::cerr && isatty(fileno(stderr));
  return RunCampaign(campaign, out, err);
}

}  // namespace

int ExitStatusOf(const RunResult& result, const std::string& command, std::ostream& err) {
  switch (result.status) {
    case RunStatus::kSafe:
      return kExitSafe;
    case RunStatus::kCollision:
    case RunStatus::kTorqueExceeded:
      return kExitUnsafe;
    case RunStatus::kInterrupted:
      return kExitInterrupted;
    case RunStatus::kFailed:
      break;
  }
  err << "armguard " << command << ": the run failed: " << result.error << "\n";
  return kExitFailure;
}

void StoreArguments(const std::vector<std::string>& args, const po::options_description& options,
                    const po::positional_options_description& positional,
                    po::variables_map* values) {
  po::store(
      po::command_line_parser(args)
          .options(options)
          .positional(positional)
          .style(po::command_line_style::default_style & ~po::command_line_style::allow_guessing)
          .run(),
      *values);
}

int RunCommandLine(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    if (argc < 2) {
      err << kTopUsage;
      return kExitBadInput;
    }
    const std::string command = argv[1];
    const std::vector<std::string> args(argv + 2, argv + argc);
    if (command == "--help" || command == "-h" || command == "help") {
      out << kTopUsage;
      return kExitSafe;
    }
    if (command == "--version") {
      out << "armguard " << ArmguardVersion() << "\n";
      return kExitSafe;
    }
    if (command == "check") return Check(args, out);
    if (command == "simulate") return Simulate(args, out, err);
    if (command == "paper") return Paper(args, out, err);
    if (command == "campaign") return Campaign(args, out, err);
    if (command == "hardware") return HardwareCommand(args, out, err);
    err << "armguard: unknown subcommand '" << PrintableText(command)
        << "'; accepted: simulate, paper, campaign, check, hardware (see 'armguard --help')\n";
    return kExitBadInput;
  } catch (const UsageError& e) {
    err << PrintableText(e.what()) << "\n";
    return kExitBadInput;
  } catch (const ScenarioError& e) {
    err << "armguard: " << e.what() << "\n";  // already printable
    return kExitBadInput;
  } catch (const OutputFolderError& e) {
    err << PrintableText(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "armguard: internal error: " << PrintableText(e.what()) << "\n";
    return kExitFailure;
  } catch (...) {
    err << "armguard: internal error: unknown exception\n";
    return kExitFailure;
  }
}

}  // namespace armguard::cli
