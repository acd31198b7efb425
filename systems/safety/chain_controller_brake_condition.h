#pragma once
/// @file
/// The condition the N-joint guard keeps for the controller's brake
/// (docs/method.md section 8, "The controller's brake, kept by the guard";
/// section 7 for two links): while the arm follows a committed segment the
/// link may be lost at any instant; the controller then holds the last
/// command through its reaction delay and brakes. So every segment
/// committed must be one from whose every state, with every torque the
/// controller may command along it held, the brake stops the arm short of
/// its limits: CheckChainControllerBrake() on the box of the segment's
/// states widened by the condition's allowances, the held torque the
/// controller's computed torque over that box (its model, the segment's
/// accelerations plus what its feedback adds at the allowances).

#include "armguard/systems/safety/chain_guard_model.h"
#include "armguard/systems/safety/chain_segment.h"
#include "armguard/systems/safety/chain_step_check.h"
#include "armguard/systems/safety/interval_tools.h"

namespace armguard::safety {

/// Work one condition check may spend, in torque enclosures (the check's
/// units, CheckChainControllerBrake()): on the PUMA 560 a check that
/// covers its box with one region of Jacobians takes about 45, one that
/// needs a second about 75.
inline constexpr long kMaxBrakeConditionWork = 256;

/// The segment's states over its period, a box (q, q', q''). A Hermite
/// step: the hulls of its Bezier control points (the curve lies in their
/// convex hull), in intervals. A piece of a stop: each joint's position,
/// speed and acceleration along the stop is its distance to rest times
/// exp(-kv s / 2) (chain_stop_check.h), so monotone, and the hull of the
/// piece's two ends (and 0 for the acceleration) holds the whole period.
ChainMotionEnclosure StatesOf(const ChainSegment& segment);

/// The condition's screen, in doubles (no enclosure, a few microseconds):
/// the box's middle state and acceleration, held at that acceleration
/// through the reaction delay (the drift's own change ignored), then braked
/// as the program brakes: within the targets, no more than AMX needed, the
/// computed torque at the brake's start within each axis's. A candidate
/// that fails it is not checked (as the guard's candidate screens: it may
/// cost a candidate the check would verify, never safety).
bool ChainBrakeScreenPasses(const ChainGuardModel& model, const ChainMotionEnclosure& states);

/// The screen's shortest distance to a target, rad: the program's 1 mm.
inline constexpr double kBrakeScreenShortDistance = 0.001;

/// True when the model has no controller-brake condition, or when the
/// brake covers `states` (file comment). Its work counts in `counters`
/// (the sample's work bound), at most kMaxBrakeConditionWork; once a bound
/// is spent the answer is false (not verified). Does not allocate.
bool KeepsChainControllerBrake(const ChainGuardModel& model, const ChainMotionEnclosure& states,
                               CheckCounters* counters);

}  // namespace armguard::safety
