#include "armguard/diagrams/limit_crossing_record.h"

#include <cmath>
#include <utility>

namespace armguard::diagrams {

LimitCrossingRecord::LimitCrossingRecord(std::vector<double> lower, std::vector<double> upper)
    : lower_(std::move(lower)), upper_(std::move(upper)), outside_(lower_.size(), 0) {}

void LimitCrossingRecord::Add(double time, const double* q, const double* v,
                              std::vector<multibody::CollisionEvent>* crossings) {
  for (std::size_t j = 0; j < lower_.size(); ++j) {
    const bool below = q[j] < lower_[j];
    const bool above = q[j] > upper_[j];
    if ((below || above) && outside_[j] == 0) {
      multibody::CollisionEvent event;
      event.joint = static_cast<int>(j);
      event.limit = below ? multibody::JointLimitSide::kLower : multibody::JointLimitSide::kUpper;
      event.time = time;
      event.speed = std::abs(v[j]);
      event.position = q[j];
      crossings->push_back(event);
    }
    outside_[j] = below || above ? 1 : 0;
  }
}

}  // namespace armguard::diagrams
