#pragma once
/// @file
/// `armguard simulate`: one scenario into one output directory.

#include <ostream>
#include <string>
#include <vector>

#include "armguard/cli/run_scenario.h"
#include "armguard/cli/scenario.h"

namespace armguard::cli {

/// Reads and validates the scenario file, including the checks the
/// libraries make when the run is built (ValidateForRun); throws
/// ScenarioError on any bad input.
Scenario LoadScenarioForRun(const std::string& path);

/// What simulate writes into its directory.
struct SimulateFiles {
  std::string log_csv;             ///< DIR/log.csv (log_csv.h columns)
  std::string summary_json;        ///< DIR/summary.json (the RunResult)
  std::string scenario_yaml;       ///< the resolved scenario (replayable)
  std::vector<std::string> plots;  ///< PNG files written (run_angles.png, ...)
};

/// The files of a run in `dir`.
SimulateFiles SimulateFilesIn(const std::string& dir);

/// Runs `scenario` with log.csv streamed into the existing folder `dir`,
/// writes summary.json, scenario.yaml (whose replay command names
/// `final_dir`, where the files will be) and (when `plots`) the PNG plots.
/// Throws std::runtime_error when a file cannot be written or plotting
/// fails (the run's result is in `result` by then).
SimulateFiles SimulateInto(const Scenario& scenario, const std::string& dir,
                           const std::string& final_dir, bool plots, RunResult* result);

/// The simulate subcommand after validation: runs into a RunFolder for
/// `dir` (run_folder.h: one run per folder, moved into place when done),
/// prints a short report to `out`; returns the exit status (0 safe, 1
/// unsafe, 3 failed). Throws OutputFolderError when `dir` cannot be used.
int SimulateToDirectory(const Scenario& scenario, const std::string& source, const std::string& dir,
                        std::ostream& out, std::ostream& err);

/// "wrote A, B, ..." for those of `files` that exist, named in `final_dir`
/// (the files were written in another folder and moved there); empty when
/// none does.
std::string DescribeWritten(const std::vector<std::string>& files, const std::string& final_dir);

/// One line per metric group, for the terminal.
std::string DescribeResult(const RunResult& result);

}  // namespace armguard::cli
