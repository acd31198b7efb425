#pragma once
/// @file
/// A box of joint states (q, q', q'') whose torques are verified within
/// the limits at once (docs/method.md section 8, "Verified boxes ahead"):
/// a step whose whole-period enclosure (EncloseChainStep()) lies inside it
/// passes the step check without an enclosure of its own. The box is
/// verified as a step check's piece is, over every combination of its
/// joints' ranges, so holding an enclosure is enough.

#include "armguard/systems/safety/chain_step_check.h"

namespace armguard::safety {

/// A box of joint states.
struct ChainMotionBox {
  bool verified = false;     ///< VerifyChainMotionBox() found the whole box valid
  ChainMotionEnclosure box;  ///< [q_i], [q_i'], [q_i'']
};

/// True when `box` is verified and holds every range of `motion`: then the
/// motion is within the position, speed and torque limits throughout.
bool MotionBoxHolds(const ChainMotionBox& box, int joints, const ChainMotionEnclosure& motion);

/// Checks the box's positions against the check limits, its speeds against
/// the speed limits and the torque over the whole box (one enclosure,
/// counted in `counters`; none once they are out of work), and sets
/// `box->verified` to the answer.
bool VerifyChainMotionBox(const ChainGuardModel& model, ChainMotionBox* box,
                          CheckCounters* counters);

}  // namespace armguard::safety
