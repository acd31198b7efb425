#include "armguard/cli/paper_runs.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "armguard/cli/commands.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/run_options.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/simulate.h"
#include "armguard/cli/summary.h"
#include "armguard/diagrams/paper_scenario.h"
#include "armguard/diagrams/plots.h"
#include "armguard/diagrams/run_report.h"

namespace armguard::cli {
namespace {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

// Runs overlaid in the manner of the paper's figures.
struct Comparison {
  std::string name, title;
  std::vector<std::pair<std::string, std::string>> runs;  // run name, label
};

const std::vector<Comparison>& Comparisons() {
  static const std::vector<Comparison> comparisons = {
      {"fig6_T0.2",
       "T = 0.2 s, lambda = 0: high vs low capacity (Figs. 6-9, 11)",
       {{"high_T0.2_lambda0", "high capacity"}, {"low_T0.2_lambda0", "low capacity"}}},
      {"fig10_T0.01",
       "T = 0.01 s, lambda = 0: high vs low capacity (Fig. 10)",
       {{"high_T0.01_lambda0", "high capacity"}, {"low_T0.01_lambda0", "low capacity"}}},
      {"penalty_T0.2_high",
       "high capacity, T = 0.2 s: lambda = 0 vs 0.5 (53)",
       {{"high_T0.2_lambda0", "lambda = 0"}, {"high_T0.2_lambda0.5", "lambda = 0.5"}}},
      {"penalty_T0.01_low",
       "low capacity, T = 0.01 s: lambda = 0 vs 0.5 (53)",
       {{"low_T0.01_lambda0", "lambda = 0"}, {"low_T0.01_lambda0.5", "lambda = 0.5"}}},
      {"fig12_payload",
       "payloads 0.8 and 1.3 kg, robust gains (Fig. 12)",
       {{"payload0.8_high_T0.01_lambda0.5", "0.8 kg"},
        {"payload1.3_high_T0.01_lambda0.5", "1.3 kg"}}},
      {"guard_on_off_high",
       "high capacity: guard on (T = 0.01 s) vs off",
       {{"high_T0.01_lambda0", "guard on"}, {"guard_off_high", "guard off"}}},
  };
  return comparisons;
}

}  // namespace

int RunPaperSet(const std::string& dir, const std::string& plant, std::ostream& out,
                std::ostream& err) {
  namespace fs = std::filesystem;
  std::vector<diagrams::PaperRun> runs = diagrams::PaperRuns();
  // Every run as a scenario first: a run the scenario files cannot express
  // shows before anything is written.
  std::vector<Scenario> scenarios;
  for (diagrams::PaperRun& run : runs) {
    run.options.log_period = 0.002;  // smooth curves; the metrics are per step
    if (!plant.empty()) run.options.plant = diagrams::PlantKindFromString(plant);
    scenarios.push_back(ScenarioOf(run.options));
    ValidateScenario(scenarios.back());
  }
  // Written into the folder's incomplete copy, moved into `dir` when the
  // set is done (run_folder.h).
  RunFolder folder("paper", dir);
  const std::string& writing = folder.writing();
  std::vector<diagrams::RunSummary> rows;
  int status = kExitSafe;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    diagrams::PaperRun& run = runs[k];
    const Scenario& scenario = scenarios[k];
    const std::string run_dir = writing + "/" + run.name;
    fs::create_directories(run_dir);
    const SimulateFiles files = SimulateFilesIn(run_dir);
    run.options.csv_path = files.log_csv;
    WriteText(files.scenario_yaml,
              ScenarioToYaml(scenario, "paper run " + run.name + ": " + run.description +
                                           "\nreplay: armguard simulate " + folder.final() + "/" +
                                           run.name + "/scenario.yaml" + " --out DIR"));
    diagrams::SimulationResult detail;
    const RunResult result = RunSimulationOptions(run.options, &detail);
    WriteJsonFile(files.summary_json, SummaryJson(scenario, result));
    rows.push_back(diagrams::Summarize(run.name, run.description, run.figure, run.options, detail));
    out << run.name << ": " << ToString(result.status);
    if (!result.error.empty()) out << " (" << result.error << ")";
    out << " -- " << run.description << "\n" << std::flush;
    try {
      PlotScenarioRun(scenario, files.log_csv, run_dir + "/run", run.description);
    } catch (const std::exception& e) {
      err << "armguard paper: " << run.name << ": " << e.what() << "\n";
      status = kExitFailure;
    }
    if (result.status == RunStatus::kFailed) {
      status = kExitFailure;
    } else if (run.options.guard_enabled && result.status != RunStatus::kSafe &&
               status == kExitSafe) {
      status = kExitUnsafe;
    }
  }
  WriteText(writing + "/results.csv", diagrams::ReportCsv(rows));
  WriteText(writing + "/results.md", diagrams::ReportMarkdown(rows));

  // The comparison figures, with enlarged views of the deceleration and of
  // the return (Figs. 7, 8).
  fs::create_directories(writing + "/comparisons");
  for (const Comparison& comparison : Comparisons()) {
    std::vector<diagrams::PlotSeries> series;
    const Scenario* first = nullptr;
    for (const auto& [name, label] : comparison.runs) {
      for (std::size_t k = 0; k < runs.size(); ++k) {
        if (runs[k].name != name) continue;
        series.push_back({runs[k].options.csv_path, label});
        if (first == nullptr) first = &scenarios[k];
      }
    }
    if (series.size() != comparison.runs.size()) {
      throw std::logic_error("armguard paper: comparison " + comparison.name +
                             " names a run that is not in PaperRuns()");
    }
    diagrams::PlotSettings settings = PlotSettingsOf(*first, comparison.title);
    settings.zoom_windows = {{0.8, 1.8}, {2.6, 4.0}};
    try {
      diagrams::PlotComparison(series, writing + "/comparisons/" + comparison.name, settings);
    } catch (const std::exception& e) {
      err << "armguard paper: comparison " << comparison.name << ": " << e.what() << "\n";
      status = kExitFailure;
    }
  }
  folder.Commit();
  const std::string& named = folder.final();
  out << "wrote " << named << "/results.csv, " << named << "/results.md, one directory per run and "
      << named << "/comparisons/\n";
  return status;
}

}  // namespace armguard::cli
