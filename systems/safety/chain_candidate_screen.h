#pragma once
/// @file
/// The candidate screen for N joints (docs/method.md sections 4 and 8, as
/// candidate_screen.h for two): before a candidate's interval checks, its
/// step and the stop from its end are sampled in doubles at both ends of
/// the payload interval (the torque is affine in the payload, so its
/// extremes over the interval are there). A sample beyond a limit by more
/// than kScreenTolerance rules the candidate out at the cost of a few
/// double evaluations instead of hundreds of interval enclosures. It
/// samples the very motion the checks enclose, so it never costs a valid
/// candidate, and it never grants validity.

#include "armguard/systems/safety/candidate_screen.h"
#include "armguard/systems/safety/chain_segment.h"

namespace armguard::safety {

/// False when a sample of the Hermite step `step` (kScreenStepSamples
/// times) leaves a position, speed or torque limit. With `headroom` > 0
/// (a fraction of each limit, [0, 1)) a sampled torque must also stay
/// within (1 - headroom) of its limit: the LIMIT search's look at a
/// candidate in doubles (chain_guard_step.h), which picks candidates the
/// checks can verify in few pieces. That look can rule out valid
/// candidates; the screen before the checks runs with headroom 0.
bool ChainStepPasses(const ChainGuardModel& model, const ChainSegment& step, double headroom = 0.0);

/// False when a sample of the stop `plan` (kScreenStopSamples values of its
/// path parameter, from its start to rest) needs more torque than the
/// limits, or than (1 - headroom) of them (as ChainStepPasses()).
bool ChainStopPasses(const ChainGuardModel& model, const ChainStopPlan& plan,
                     double headroom = 0.0);

}  // namespace armguard::safety
