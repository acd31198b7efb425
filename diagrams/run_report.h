#pragma once
/// @file
/// The results table of closed-loop runs (`armguard paper`, cli/paper_runs.h,
/// and the CLI's summaries): one row per run with collisions, minimum distance to
/// each limit, max |tau_i| / tau_max_i commanded, RMS tracking error while
/// the reference is inside the allowed region, when each joint starts to
/// slow and is back on the reference, total variation of the velocities,
/// and the guard's time per sample. As CSV (full precision, one column per
/// number) and as Markdown (rounded, for reading).

#include <string>
#include <vector>

#include "armguard/diagrams/simulation_diagram.h"

namespace armguard::diagrams {

/// One row: what was run and what it gave.
struct RunSummary {
  std::string name;                      ///< the run's name (first column)
  std::string description;               ///< one line for the table
  std::string figure;                    ///< the paper's figures, or "-"
  bool guard_enabled = true;             ///< the guard was on
  std::array<double, 2> torque_limit{};  ///< tau_max per joint, Nm
  double period = 0.0;                   ///< the guard's period T, s; 0 when the guard is off
  double lambda = 0.0;                   ///< the guard's lambda of (53) (as set, even if off)
  double payload = 0.0;                  ///< the payload the plant carries, kg
  double nominal_payload = 0.0;          ///< the payload the controller assumes, kg
  std::string plant;                     ///< PlantKind name ("simbody", "analytic")
  long collisions = 0;                   ///< collision events in the plant's record
  RunMetrics metrics;                    ///< the run monitor's metrics
  double wall_seconds = 0.0;             ///< wall time of the simulation, s
};

/// The row of a run.
RunSummary Summarize(const std::string& name, const std::string& description,
                     const std::string& figure, const SimulationOptions& options,
                     const SimulationResult& result);

/// Header and rows as CSV (NaN written as "nan").
std::string ReportCsv(const std::vector<RunSummary>& rows);

/// A Markdown table (distances and errors in mrad, times in s).
std::string ReportMarkdown(const std::vector<RunSummary>& rows);

}  // namespace armguard::diagrams
