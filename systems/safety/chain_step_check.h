#pragma once
/// @file
/// The transition check for N joints (docs/method.md sections 4 and 8): is
/// the cubic Hermite step from (q0, v0) to (q1, v1) over one period inside
/// the position limits, the speed limits and the torque limits over the
/// whole period, not only at its ends?

#include "armguard/systems/safety/chain_guard_model.h"
#include "armguard/systems/safety/interval_tools.h"
#include "armguard/systems/safety/verdict.h"

namespace armguard::safety {

/// Positions, speeds and accelerations of every joint over a stretch of
/// motion, enclosed.
struct ChainMotionEnclosure {
  JointVector<Interval> q{}, v{}, a{};
};

/// The Hermite step from (q0, v0) to (q1, v1) over the whole period,
/// enclosed as CheckChainStep() encloses its first piece.
ChainMotionEnclosure EncloseChainStep(const ChainGuardModel& model, const JointVector<double>& q0,
                                      const JointVector<double>& v0, const JointVector<double>& q1,
                                      const JointVector<double>& v1);

/// The step's positions, speeds and torques over x = s / T in pieces of
/// [0, 1]: the whole period first, then a depth-first bisection until every
/// piece is decided, one piece is wholly outside a limit (invalid), or
/// `max_pieces` torque enclosures are spent (undecided). The cubic is
/// enclosed from its coefficients computed in intervals from the double
/// end states, so it contains the exact cubic through them.
Verdict CheckChainStep(const ChainGuardModel& model, const JointVector<double>& q0,
                       const JointVector<double>& v0, const JointVector<double>& q1,
                       const JointVector<double>& v1, int max_pieces, CheckCounters* counters);

}  // namespace armguard::safety
