#pragma once
/// @file
/// The joint-angle figure of a serial-chain run (chain_simulation.h): one
/// panel per joint with the raw reference, the guard's plan, the arm and
/// the joint's limits; optionally the same run without the guard overlaid.
/// Rendered with gnuplot (RenderPlotScript, plots.h).

#include <string>

#include "armguard/diagrams/chain_simulation.h"

namespace armguard::diagrams {

/// Writes `prefix`_angles.csv, `prefix`_angles.gp and renders
/// `prefix`_angles.png; returns the PNG's path. `unguarded` may be null.
/// Throws std::runtime_error when a file cannot be written or gnuplot fails.
std::string PlotChainAngles(const multibody::SerialChain& chain,
                            const ChainSimulationResult& guarded,
                            const ChainSimulationResult* unguarded, const std::string& prefix);

/// The same figure from a run's log.csv (cli/chain_log.h columns: t, then
/// q, v, qd, qr, vr, ar, tau per joint, mode), read by gnuplot in place, so
/// that a run of any length is drawn in bounded memory: writes
/// `prefix`_angles.gp and renders `prefix`_angles.png (returned). The log
/// must be in the folder of `prefix` (the script names it relative to its
/// folder, which can then move).
std::string PlotChainLog(const multibody::SerialChain& chain, const std::string& log_csv,
                         const std::string& prefix, const std::string& title);

}  // namespace armguard::diagrams
