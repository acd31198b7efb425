#include "armguard/systems/safety/chain_motion_box.h"

#include "armguard/systems/safety/chain_stop_check.h"

namespace armguard::safety {
namespace {

bool Inside(const Interval& inner, const Interval& outer) {
  return inner.lower() >= outer.lower() && inner.upper() <= outer.upper();
}

}  // namespace

bool MotionBoxHolds(const ChainMotionBox& box, int joints, const ChainMotionEnclosure& motion) {
  if (!box.verified) return false;
  for (int i = 0; i < joints; ++i) {
    // An empty (NaN) range compares false: never held.
    if (!(Inside(motion.q[i], box.box.q[i]) && Inside(motion.v[i], box.box.v[i]) &&
          Inside(motion.a[i], box.box.a[i]))) {
      return false;
    }
  }
  return true;
}

bool VerifyChainMotionBox(const ChainGuardModel& model, ChainMotionBox* box,
                          CheckCounters* counters) {
  box->verified = false;
  const ChainMotionEnclosure& b = box->box;
  for (int i = 0; i < model.joints; ++i) {
    if (RangeVerdict(b.q[i], model.check_lower[i], model.check_upper[i]) != Verdict::kValid ||
        RangeVerdict(b.v[i], -model.velocity_limit[i], model.velocity_limit[i]) !=
            Verdict::kValid) {
      return false;
    }
  }
  if (counters->OutOfWork()) return false;
  ++counters->torque_enclosures;
  box->verified =
      ChainTorqueVerdict(model.joints, multibody::InverseDynamics(model.arm, b.q, b.v, b.a),
                         model.torque_limit) == Verdict::kValid;
  return box->verified;
}

}  // namespace armguard::safety
