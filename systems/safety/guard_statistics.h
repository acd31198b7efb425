#pragma once
/// @file
/// What one guard sample did, and the faults it reports.

namespace armguard::safety {

/// The guard's mode for a period, with stable codes (output port "mode").
enum class GuardMode : int {
  kTrack = 0,  ///< following the reference (or a smooth join back to it)
  kLimit = 1,  ///< following the optimised constant-acceleration step
  kBrake = 2,  ///< following the verified stop from the committed state
};

/// Fault flags (bits), reported in the statistics; 0 means none.
enum GuardFault : int {
  /// No fault.
  kFaultNone = 0,
  /// The reference or its preview holds a NaN or an infinity.
  kFaultNonFiniteReference = 1,
  /// The reference or its preview is finite but beyond kMaxReferenceMagnitude.
  kFaultReferenceOutOfRange = 2,
  /// The committed state is not finite or lies outside the limits (a bad
  /// initial state): the guard cannot verify anything from it.
  kFaultStateOutOfLimits = 4,
  /// BRAKE from a committed state that was never verified valid (an initial
  /// state that fails the stop check): that stop is not verified.
  kFaultUnverifiedStop = 8,
};

/// Largest |q|, |q'|, |q''| of a reference the guard accepts (rad, rad/s,
/// rad/s^2); beyond it the input is treated as unusable.
inline constexpr double kMaxReferenceMagnitude = 1e6;

/// Per-sample statistics (output port "statistics", in this order).
struct GuardStatistics {
  int boxes_evaluated = 0;             ///< F evaluations (boxes and points) in the search
  int undecided_boxes = 0;             ///< F answers 0
  long torque_enclosures = 0;          ///< interval evaluations of the dynamics
  double microseconds = 0.0;           ///< wall time of the sample
  int fault = kFaultNone;              ///< GuardFault bits
  double objective_gap = 0.0;          ///< LIMIT: objective minus the search's lower bound
  GuardMode mode = GuardMode::kTrack;  ///< mode of the period committed
  int join_periods = 0;  ///< TRACK: periods of the current join (1 = on the reference)
  /// A hard bound (GuardSettings::max_enclosures, or max_boxes in the
  /// search) stopped a check or the search: the sample's answer is the best
  /// verified one found within it (objective_gap says how far it may be
  /// from the optimum). The sample's work is torque_enclosures.
  bool budget_cut = false;
  /// With a controller-brake condition (GuardSettings::controller_brake):
  /// the state committed was not verified to keep it. TRACK and LIMIT
  /// commit only states that keep it; a BRAKE (nothing verified kept it, or
  /// no plan in time) follows the verified stop, whose states are not
  /// checked. Always false without a condition.
  bool brake_unverified = false;
};

/// Stable name of a mode ("TRACK", "LIMIT", "BRAKE").
inline const char* ToString(GuardMode mode) {
  switch (mode) {
    case GuardMode::kTrack:
      return "TRACK";
    case GuardMode::kLimit:
      return "LIMIT";
    case GuardMode::kBrake:
      return "BRAKE";
  }
  return "UNKNOWN";
}

}  // namespace armguard::safety
