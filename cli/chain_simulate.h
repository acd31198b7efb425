#pragma once
/// @file
/// `armguard simulate` and `armguard check` for a chain scenario
/// (chain_scenario.h): one run of the N-joint diagram
/// (diagrams/chain_simulation.h) into one output folder, with
///   log.csv       one row per guard period, flushed row by row:
///                 t, q1..qN, v1..vN, qd1..qdN (raw reference), qr1..qrN,
///                 vr1..vrN, ar1..arN (the guard's plan), tau1..tauN
///                 (the controller's command), mode
///   summary.json  status, the plant's collisions, per-joint limit
///                 distances and torque ratios, the guard's modes and work,
///                 the simulation's wall time
///   scenario.yaml the resolved scenario (replayable)
///   run_angles.png one panel per joint.

#include <ostream>
#include <string>

#include "armguard/cli/chain_scenario.h"

namespace armguard::cli {

/// The header row of a chain run's log.csv for N joints (no line end).
std::string ChainLogHeader(int joints);

/// Reads and validates the chain scenario file at `path` (ScenarioError).
ChainScenario LoadChainScenarioFile(const std::string& path);

/// One row of a chain log.csv (ChainLogHeader's columns) for `sample`,
/// flushed (an interrupted or killed run keeps its log to there).
void WriteChainLogRow(std::ostream& log, const diagrams::ChainSample& sample, int joints,
                      bool guarded);

/// Runs `scenario` into a RunFolder for `dir` (run_folder.h), prints a
/// short report to `out`; returns the exit status (0 safe, 1 collision or
/// torque excess, 3 failed, 4 interrupted). Throws OutputFolderError when
/// `dir` cannot be used.
int SimulateChainToDirectory(const ChainScenario& scenario, const std::string& source,
                             const std::string& dir, std::ostream& out, std::ostream& err);

}  // namespace armguard::cli
