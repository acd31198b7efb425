#pragma once
/// @file
/// A recorded reference in a CSV file (reference type csv): the header
/// `t,q1,q2` or `t,q1,q2,v1,v2`, then one row per sample, times strictly
/// increasing from t >= 0 (s, rad, rad/s). Without velocities the reference
/// runs straight between the rows, as knots do; with them, a cubic through
/// each row's position and velocity. Long references belong here rather
/// than in the scenario file (run_bounds.h: at most kMostCsvRows rows).

#include <string>

#include "armguard/cli/scenario.h"

namespace armguard::cli {

/// Reads `path` into `reference` (knots, and velocities when the file has
/// them). Throws ScenarioError naming the CSV file, its line, the column,
/// the value and what is accepted; `key` is the scenario key that named the
/// file (reference.file), for a file that cannot be read at all.
void ReadReferenceCsv(const std::string& path, const std::string& key, ReferenceSpec* reference);

}  // namespace armguard::cli
