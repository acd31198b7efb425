#pragma once
/// @file
/// A box of start states whose stops are verified all at once
/// (docs/method.md section 8, "Verified boxes ahead"). Along a smooth
/// reference the TRACK candidates of the next samples lie close together;
/// one check over a box that covers them replaces a stop check per sample
/// (86 % of a PUMA TRACK sample's enclosures), and a candidate inside the
/// box needs only an exact comparison in doubles.
///
/// The stop of horizon H from (q0, v0) (chain_stop_check.h) is, for a
/// joint whose margin-limit is farther than w H, the stop to q0 + v0 H with
/// the gain 2 / H whatever the speed:
///   q = q0 + v0 H (1 - rho),  q' = v0 rho,  q'' = -(v0 / H) rho,
///   rho = exp(-s / H),
/// linear in (q0, v0), so a box of (q0, v0) enters the enclosure of (31)
/// with each of q0 and v0 once: no dependency problem. A joint whose
/// margin-limit is nearer stops to it (gain 2 w / e, e and w enclosed over
/// the box); one whose box holds both kinds takes the hull of the two. The
/// enclosures hold the doubles MakeChainStopPlan() computes for every point
/// of the box, their roundings included, as CheckChainStopPoint()'s hold
/// one point's.

#include "armguard/systems/safety/chain_guard_model.h"
#include "armguard/systems/safety/interval_tools.h"
#include "armguard/systems/safety/verdict.h"

namespace armguard::safety {

/// A box of start states (q0, v0) and the stop horizon of its stops.
struct ChainStopBox {
  bool verified = false;           ///< VerifyChainStopBox() found every stop valid
  double horizon = 0.0;            ///< H, s (finite: the box is for the horizon's stops)
  JointVector<Interval> q{}, v{};  ///< [q0_i], [v0_i]
};

/// True when `box` is verified for `horizon` and holds (q, v): then the
/// stop of horizon `horizon` from (q, v) is valid (positions and speeds
/// within their limits at its start, torques all along it). Exact in
/// doubles.
bool StopBoxHolds(const ChainStopBox& box, int joints, double horizon, const JointVector<double>& q,
                  const JointVector<double>& v);

/// Checks every stop of `box->horizon` from the box and sets
/// `box->verified` to the answer (true: every stop valid): its positions
/// inside the check limits and speeds inside the speed limits, every
/// joint's stops of a form enclosed here (none from a point on its
/// margin-limit moving into it, none that crawls or moves each way where
/// its stop may go to the limit), then the torque along the common path r = u^c in
/// [0, 1] (u = exp(-s / 2), c the box's largest gain): the whole path, its
/// start, then a depth-first bisection, at most `max_pieces` enclosures
/// (each counted in `counters`; none once they are out of work). A joint
/// whose box of speeds comes within a crawl of 0 (where the plan's
/// rounding moves its gain away from 2 / H) is enclosed over its whole
/// stop at every piece.
bool VerifyChainStopBox(const ChainGuardModel& model, int max_pieces, ChainStopBox* box,
                        CheckCounters* counters);

}  // namespace armguard::safety
