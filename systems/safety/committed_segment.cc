#include "armguard/systems/safety/committed_segment.h"

#include <algorithm>

namespace armguard::safety {

void EvaluateSegment(const CommittedSegment& segment, double time, Vec2<double>* q, Vec2<double>* v,
                     Vec2<double>* a) {
  if (segment.kind == SegmentKind::kStop) {
    EvaluateStop(segment.stop, segment.stop_elapsed + std::max(0.0, time - segment.start_time), q,
                 v, a);
    return;
  }
  const double period = segment.period;
  const double s = std::clamp((time - segment.start_time) / period, 0.0, 1.0);
  const double s2 = s * s, s3 = s2 * s;
  // Hermite basis, written with q1 - q0 for accuracy.
  const double h01 = 3.0 * s2 - 2.0 * s3;  // weight of q1 - q0
  const double h10 = s3 - 2.0 * s2 + s;    // of T v0
  const double h11 = s3 - s2;              // of T v1
  const double d01 = 6.0 * s - 6.0 * s2;   // derivatives (per unit s)
  const double d10 = 3.0 * s2 - 4.0 * s + 1.0;
  const double d11 = 3.0 * s2 - 2.0 * s;
  const double a01 = 6.0 - 12.0 * s;  // second derivatives
  const double a10 = 6.0 * s - 4.0;
  const double a11 = 6.0 * s - 2.0;
  for (int i = 0; i < 2; ++i) {
    const double delta = segment.q1[i] - segment.q0[i];
    (*q)[i] = segment.q0[i] + h01 * delta + period * (h10 * segment.v0[i] + h11 * segment.v1[i]);
    (*v)[i] = d01 * delta / period + d10 * segment.v0[i] + d11 * segment.v1[i];
    (*a)[i] =
        a01 * delta / (period * period) + (a10 * segment.v0[i] + a11 * segment.v1[i]) / period;
  }
}

CommittedSegment HermiteSegment(const Vec2<double>& q0, const Vec2<double>& v0,
                                const Vec2<double>& q1, const Vec2<double>& v1, double start_time,
                                double period) {
  CommittedSegment segment;
  segment.kind = SegmentKind::kHermite;
  segment.start_time = start_time;
  segment.period = period;
  segment.q0 = q0;
  segment.v0 = v0;
  segment.q1 = q1;
  segment.v1 = v1;
  return segment;
}

CommittedSegment HoldingSegment(const Vec2<double>& q, const Vec2<double>& v, double time,
                                double period) {
  return HermiteSegment({q[0] - v[0] * period, q[1] - v[1] * period}, v, q, v, time - period,
                        period);
}

}  // namespace armguard::safety
