#pragma once
/// @file
/// Where the command meets the diagrams: a Scenario as
/// diagrams::SimulationOptions and back, a run of options as a RunResult,
/// and a scenario's plots. Everything the scenario file does not name takes
/// the diagrams' defaults (e.g. the 1 ms check interval, the guard's piece
/// budgets).

#include <functional>
#include <string>
#include <vector>

#include "armguard/cli/run_scenario.h"
#include "armguard/cli/scenario.h"
#include "armguard/diagrams/plots.h"
#include "armguard/diagrams/simulation_diagram.h"

namespace armguard::cli {

/// The guard's settings of `scenario`: its guard section on its limits
/// (no controller brake: the hardware run adds it).
safety::GuardSettings GuardSettingsOf(const Scenario& scenario);

/// The run options of `scenario`; the log streams to outputs.log_csv.
diagrams::SimulationOptions SimulationOptionsOf(const Scenario& scenario,
                                                const RunOutputs& outputs);

/// The scenario of run options whose reference is the paper's (a null
/// reference): the inverse of SimulationOptionsOf for the paper's runs, so
/// their summaries carry a scenario file that replays them. Settings a
/// scenario file cannot express (the guard's piece budgets, the check
/// interval, ...) must be at their defaults for the replay to be exact
/// (tests/cli checks a paper run's replay). Throws std::invalid_argument
/// when the options use another reference.
Scenario ScenarioOf(const diagrams::SimulationOptions& options);

/// The command's view of a run (everything of RunResult but `error` and
/// `status`) from the monitor's metrics, the limit crossings (the plant's
/// record, or the measured ones on hardware) and the simulator's
/// statistics: one definition for simulated and hardware runs.
void CollectRunResult(const diagrams::RunMetrics& metrics,
                      const std::vector<multibody::CollisionEvent>& collisions,
                      const systems::SimulatorStatistics& simulator, RunResult* result);

/// Runs `options` (as RunScenario does: never throws, keeps what was
/// measured up to a failure); when `detail` is not null it receives the
/// diagrams' own result (metrics, collisions, simulator statistics; no log).
/// `stop_requested`, when not empty, is asked after every step and ends the
/// run there (RunOutputs::stop_requested).
RunResult RunSimulationOptions(const diagrams::SimulationOptions& options,
                               diagrams::SimulationResult* detail = nullptr,
                               const std::function<bool()>& stop_requested = {});

/// The figures' settings for `scenario`: its limits and link lengths, and
/// `title`.
diagrams::PlotSettings PlotSettingsOf(const Scenario& scenario, const std::string& title);

/// Renders the figures of a run logged in `log_csv` (diagrams/plots.h) as
/// <prefix>_angles.png, _rates.png, _xy.png, _torque.png (torques and the
/// guard's mode); returns the PNG paths. Throws std::runtime_error when
/// gnuplot fails.
std::vector<std::string> PlotScenarioRun(const Scenario& scenario, const std::string& log_csv,
                                         const std::string& prefix, const std::string& title);

}  // namespace armguard::cli
