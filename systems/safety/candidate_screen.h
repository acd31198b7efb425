#pragma once
/// @file
/// The candidate screen (docs/method.md section 4, "Screening"): a look in
/// doubles at a point candidate before, or while, the interval checks spend
/// work on it. It samples the candidate's step and the stop from its end and
/// evaluates the torque (1) at each sample for both ends of the payload
/// interval (the torque is affine in the payload, so its extremes over the
/// interval are at the ends). A candidate is ruled out when one sample
/// exceeds a torque limit by more than kScreenTolerance (relative), or
/// leaves the checked positions or the speed limits.
///
/// The screen can only withhold verification, never grant it: a candidate
/// it rules out is reported undecided (not verified), one it passes still
/// goes through the interval checks. Every sample is a point of the very
/// motion the interval checks enclose (the same StopPlan, the same cubic
/// Hermite segment), so a candidate it rules out is invalid up to the
/// rounding of a double evaluation, far below the tolerance: the screen
/// costs no valid candidate, only the interval work that could not have
/// verified an invalid one. Near the boundary of the valid set that work is
/// large (an invalid state whose torque exceeds the limit by 1e-6 cannot be
/// proven invalid by bisection within any piece budget), and before the
/// screen it was most of a LIMIT sample's work.

#include "armguard/systems/safety/committed_segment.h"
#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/stop_check.h"

namespace armguard::safety {

/// Relative excess of a sampled torque over its limit that rules a
/// candidate out (a double evaluation of (1) is within about 1e-15 of the
/// exact torque at the sampled state).
inline constexpr double kScreenTolerance = 1e-9;

/// Samples of the stop (in its path parameter r = rho of the fastest joint,
/// r = 1, 7/8, ..., 1/8, 0) and of a step (s = 0, T/4, ..., T).
inline constexpr int kScreenStopSamples = 9;
inline constexpr int kScreenStepSamples = 5;

/// True unless a sample of the stop `plan` exceeds a torque limit (the
/// stop's positions lie between its start and its margin-limits and its
/// speeds fall, so its start state carries the position and speed test).
bool StopPasses(const GuardModel& model, const StopPlan& plan);

/// True unless a sample of the Hermite segment `step` (EvaluateSegment(),
/// the committed form) exceeds a torque limit or leaves the checked
/// positions or the speed limits.
bool StepPasses(const GuardModel& model, const CommittedSegment& step);

}  // namespace armguard::safety
