#include "armguard/systems/safety/chain_guard_state_vector.h"

namespace armguard::safety {
namespace {

// One layout for both directions: Field(x, value) writes on packing and
// reads on unpacking, in the same order.
class Packer {
 public:
  explicit Packer(double* x) : x_(x) {}
  void Field(double* value) { x_[next_++] = *value; }
  void Field(int* value) { x_[next_++] = static_cast<double>(*value); }
  void Field(bool* value) { x_[next_++] = *value ? 1.0 : 0.0; }
  void Field(long* value) { x_[next_++] = static_cast<double>(*value); }
  void Field(Interval* value) {
    x_[next_++] = value->lower();
    x_[next_++] = value->upper();
  }
  template <typename Enum>
  void Enumeration(Enum* value) {
    x_[next_++] = static_cast<double>(static_cast<int>(*value));
  }

 private:
  double* x_;
  int next_ = 0;
};

class Unpacker {
 public:
  explicit Unpacker(const double* x) : x_(x) {}
  void Field(double* value) { *value = x_[next_++]; }
  void Field(int* value) { *value = static_cast<int>(x_[next_++]); }
  void Field(bool* value) { *value = x_[next_++] != 0.0; }
  void Field(long* value) { *value = static_cast<long>(x_[next_++]); }
  void Field(Interval* value) {
    const double lower = x_[next_++];
    *value = Interval(lower, x_[next_++]);
  }
  template <typename Enum>
  void Enumeration(Enum* value) {
    *value = static_cast<Enum>(static_cast<int>(x_[next_++]));
  }

 private:
  const double* x_;
  int next_ = 0;
};

template <typename Visitor, typename T>
void Joints(Visitor* visitor, int joints, JointVector<T>* values) {
  for (int i = 0; i < joints; ++i) visitor->Field(&(*values)[i]);
}

template <typename Visitor>
void Lookahead(Visitor* v, ChainLookahead* lookahead) {
  v->Field(&lookahead->periods);
  v->Field(&lookahead->rest);
}

// 10 N + 7 fields.
template <typename Visitor>
void Boxes(Visitor* v, int n, ChainBoxesAhead* boxes) {
  v->Field(&boxes->stop.verified);
  v->Field(&boxes->stop.horizon);
  Joints(v, n, &boxes->stop.q);
  Joints(v, n, &boxes->stop.v);
  v->Field(&boxes->motion.verified);
  Joints(v, n, &boxes->motion.box.q);
  Joints(v, n, &boxes->motion.box.v);
  Joints(v, n, &boxes->motion.box.a);
  Lookahead(v, &boxes->stop_lookahead);
  Lookahead(v, &boxes->motion_lookahead);
}

// 24 N + 30 fields (ChainGuardStateVectorSize).
template <typename Visitor>
void Visit(Visitor* v, int n, ChainGuardState* state, ChainGuardStatistics* statistics) {
  Joints(v, n, &state->q);
  Joints(v, n, &state->v);
  v->Enumeration(&state->mode);
  v->Field(&state->verified);
  v->Field(&state->stop_horizon);
  ChainSegment& segment = state->segment;
  v->Enumeration(&segment.kind);
  v->Field(&segment.start_time);
  v->Field(&segment.period);
  Joints(v, n, &segment.q0);
  Joints(v, n, &segment.v0);
  Joints(v, n, &segment.q1);
  Joints(v, n, &segment.v1);
  ChainStopPlan& stop = segment.stop;
  Joints(v, n, &stop.direction);
  Joints(v, n, &stop.target);
  Joints(v, n, &stop.position);
  Joints(v, n, &stop.distance);
  Joints(v, n, &stop.speed);
  Joints(v, n, &stop.gain);
  v->Field(&segment.stop_elapsed);
  v->Field(&state->stopping);
  ChainControlledStop& controlled = state->controlled_stop;
  v->Field(&controlled.start_time);
  Joints(v, n, &controlled.q);
  Joints(v, n, &controlled.v);
  v->Field(&controlled.time_constant);
  Boxes(v, n, &state->boxes);
  v->Enumeration(&statistics->mode);
  v->Field(&statistics->torque_enclosures);
  v->Field(&statistics->candidates);
  v->Field(&statistics->screened);
  v->Field(&statistics->box_answers);
  v->Field(&statistics->probes);
  v->Field(&statistics->brake_checks);
  v->Field(&statistics->brake_unverified);
  v->Field(&statistics->budget_cut);
  v->Field(&statistics->alpha);
  v->Field(&statistics->objective);
  v->Field(&statistics->fault);
  v->Field(&statistics->join_periods);
}

}  // namespace

void PackChainGuardState(int joints, const ChainGuardState& state,
                         const ChainGuardStatistics& statistics, double* x) {
  ChainGuardState s = state;
  ChainGuardStatistics t = statistics;
  Packer packer(x);
  Visit(&packer, joints, &s, &t);
}

void UnpackChainGuardState(int joints, const double* x, ChainGuardState* state,
                           ChainGuardStatistics* statistics) {
  Unpacker unpacker(x);
  Visit(&unpacker, joints, state, statistics);
  state->segment.joints = joints;
  state->segment.stop.joints = joints;
}

}  // namespace armguard::safety
