#include "armguard/systems/safety/guard_state_vector.h"

#include <cstdlib>

namespace armguard::safety {
namespace {

// One layout, walked by both directions: each call moves one field.
class Walker {
 public:
  Walker(double* x, bool write) : x_(x), write_(write) {}
  void Field(double& value) {
    if (write_) {
      x_[index_] = value;
    } else {
      value = x_[index_];
    }
    ++index_;
  }
  void Field(int& value) {
    double d = value;
    Field(d);
    if (!write_) value = static_cast<int>(d);
  }
  void Field(long& value) {
    double d = static_cast<double>(value);
    Field(d);
    if (!write_) value = static_cast<long>(d);
  }
  void Field(bool& value) {
    double d = value ? 1.0 : 0.0;
    Field(d);
    if (!write_) value = d != 0.0;
  }
  template <typename E>
  void Enum(E& value) {
    int i = static_cast<int>(value);
    Field(i);
    if (!write_) value = static_cast<E>(i);
  }
  template <typename T>
  void Pair(Vec2<T>& value) {
    Field(value[0]);
    Field(value[1]);
  }
  int count() const { return index_; }

 private:
  double* x_;
  bool write_;
  int index_ = 0;
};

// The committed segment: what CalcDesired() reads at every evaluation.
void WalkSegment(Walker* w, CommittedSegment* segment) {
  w->Enum(segment->kind);
  w->Field(segment->start_time);
  w->Field(segment->period);
  w->Pair(segment->q0);
  w->Pair(segment->v0);
  w->Pair(segment->q1);
  w->Pair(segment->v1);
  StopPlan& stop = segment->stop;
  w->Pair(stop.direction);
  w->Pair(stop.target);
  w->Pair(stop.position);
  w->Pair(stop.distance);
  w->Pair(stop.speed);
  w->Pair(stop.gain);
  w->Field(segment->stop_elapsed);
}

// Where the segment and the mode start: after q and v.
constexpr int kSegmentOffset = 4;
constexpr int kSegmentSize = 24;
constexpr int kModeIndex = kSegmentOffset + kSegmentSize;

void Walk(Walker* w, GuardState* state, GuardStatistics* statistics) {
  w->Pair(state->q);
  w->Pair(state->v);
  if (w->count() != kSegmentOffset) std::abort();  // layout out of date
  WalkSegment(w, &state->segment);
  if (w->count() != kModeIndex) std::abort();
  w->Enum(state->mode);
  w->Field(state->join_periods);
  w->Field(state->has_previous_acceleration);
  w->Pair(state->previous_acceleration);
  w->Field(state->verified);
  w->Field(state->stopping);
  w->Field(state->controlled_stop.start_time);
  w->Pair(state->controlled_stop.q);
  w->Pair(state->controlled_stop.v);
  w->Field(state->controlled_stop.time_constant);
  w->Field(statistics->boxes_evaluated);
  w->Field(statistics->undecided_boxes);
  w->Field(statistics->torque_enclosures);
  w->Field(statistics->microseconds);
  w->Field(statistics->fault);
  w->Field(statistics->objective_gap);
  w->Enum(statistics->mode);
  w->Field(statistics->join_periods);
  w->Field(statistics->budget_cut);  // appended: the indexes above are stable
  w->Field(statistics->brake_unverified);
}

}  // namespace

void PackGuardState(const GuardState& state, const GuardStatistics& statistics, double* x) {
  GuardState s = state;
  GuardStatistics t = statistics;
  Walker walker(x, true);
  Walk(&walker, &s, &t);
  if (walker.count() != kGuardStateVectorSize) std::abort();  // layout out of date
}

void UnpackGuardState(const double* x, GuardState* state, GuardStatistics* statistics) {
  Walker walker(const_cast<double*>(x), false);  // read only in this direction
  Walk(&walker, state, statistics);
  if (walker.count() != kGuardStateVectorSize) std::abort();  // layout out of date
}

void UnpackCommittedSegment(const double* x, CommittedSegment* segment) {
  Walker walker(const_cast<double*>(x + kSegmentOffset), false);  // read only
  WalkSegment(&walker, segment);
}

GuardMode UnpackGuardMode(const double* x) {
  return static_cast<GuardMode>(static_cast<int>(x[kModeIndex]));
}

}  // namespace armguard::safety
