#pragma once
/// @file
/// The guard's per-sample state (GuardState and the last GuardStatistics) as
/// a flat vector of doubles: the IntervalGuard's discrete state, so that it
/// can be read, logged and set like any other state. Stable layout.

#include "armguard/systems/safety/guard_statistics.h"
#include "armguard/systems/safety/guard_step.h"

namespace armguard::safety {

/// Number of doubles in the packed state.
inline constexpr int kGuardStateVectorSize = 51;

/// Writes `state` and `statistics` into x[0 .. kGuardStateVectorSize).
void PackGuardState(const GuardState& state, const GuardStatistics& statistics, double* x);

/// Reads them back (exact round trip).
void UnpackGuardState(const double* x, GuardState* state, GuardStatistics* statistics);

/// Reads only state.segment, or only state.mode, of a packed state: the
/// guard's outputs are evaluated at every derivative and step, and the
/// whole state is 51 fields.
void UnpackCommittedSegment(const double* x, CommittedSegment* segment);
GuardMode UnpackGuardMode(const double* x);

}  // namespace armguard::safety
