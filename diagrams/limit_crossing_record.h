#pragma once
/// @file
/// LimitCrossingRecord: each entry of a measured joint position into the
/// region outside its limits, sample by sample, for the hardware runs of
/// two joints (LimitCrossings, hardware_diagram.h) and of N
/// (chain_hardware.h). On hardware the measured positions are the only
/// record of a crossing: there is no plant to report a contact.

#include <vector>

#include "armguard/multibody/arm_plant_base.h"

namespace armguard::diagrams {

/// The crossings of the file comment, one joint's limits per entry.
class LimitCrossingRecord {
 public:
  /// Joint j's limits are [lower[j], upper[j]] (rad).
  LimitCrossingRecord(std::vector<double> lower, std::vector<double> upper);

  /// The measured positions `q` and speeds `v` (one per joint) at `time`:
  /// appends to *crossings a CollisionEvent for each joint outside its
  /// limits here and inside them (or not yet seen) at the sample before.
  void Add(double time, const double* q, const double* v,
           std::vector<multibody::CollisionEvent>* crossings);

 private:
  std::vector<double> lower_, upper_;
  std::vector<char> outside_;
};

}  // namespace armguard::diagrams
