#pragma once
/// @file
/// The N-joint guard's state (ChainGuardState and the last sample's
/// ChainGuardStatistics) as a vector of doubles, the discrete state of
/// ChainIntervalGuard: everything that changes lives in the Context.

#include "armguard/systems/safety/chain_guard_step.h"

namespace armguard::safety {

/// Doubles the packed state of an N-joint guard takes.
constexpr int ChainGuardStateVectorSize(int joints) { return 24 * joints + 30; }

/// Writes `state` and `statistics` of an N-joint guard to x[0 ..
/// ChainGuardStateVectorSize(joints) - 1].
void PackChainGuardState(int joints, const ChainGuardState& state,
                         const ChainGuardStatistics& statistics, double* x);

/// Reads what PackChainGuardState wrote.
void UnpackChainGuardState(int joints, const double* x, ChainGuardState* state,
                           ChainGuardStatistics* statistics);

}  // namespace armguard::safety
