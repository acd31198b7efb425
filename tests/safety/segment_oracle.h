#pragma once
/// @file
/// Dense double-precision re-check of the segments the guard commits: the
/// torque the segment needs at many instants (exact model, several payloads),
/// its positions and speeds. Written independently of the guard's interval
/// code; the segment's own evaluation (EvaluateSegment, what the controller
/// receives) is compared with an independent one.

#include <algorithm>
#include <cmath>
#include <string>

#include "armguard/multibody/arm_model.h"
#include "armguard/systems/safety/committed_segment.h"
#include "armguard/systems/safety/guard_model.h"
#include "armguard/testing/stop_oracle.h"

namespace armguard::safety::test {

/// The desired state of a segment at time s after its start, computed here
/// from the segment's data: power-basis cubic for Hermite segments, the
/// closed-form stop for stop segments.
inline void IndependentEvaluation(const CommittedSegment& segment, double s, V2* q, V2* v, V2* a) {
  for (int i = 0; i < 2; ++i) {
    if (segment.kind == SegmentKind::kHermite) {
      const double T = segment.period;
      const double p0 = segment.q0[i], m0 = segment.v0[i], p1 = segment.q1[i], m1 = segment.v1[i];
      // q(s) = c0 + c1 s + c2 s^2 + c3 s^3 with q(0)=p0, q'(0)=m0, q(T)=p1, q'(T)=m1.
      const double c2 = (3.0 * (p1 - p0) / T - 2.0 * m0 - m1) / T;
      const double c3 = (m0 + m1 - 2.0 * (p1 - p0) / T) / (T * T);
      (*q)[i] = p0 + s * (m0 + s * (c2 + s * c3));
      (*v)[i] = m0 + s * (2.0 * c2 + 3.0 * c3 * s);
      (*a)[i] = 2.0 * c2 + 6.0 * c3 * s;
    } else {
      const StopPlan& plan = segment.stop;
      const int d = plan.direction[i];
      if (d == 0 || !(plan.distance[i] > 0.0)) {
        (*q)[i] = d == 0 ? plan.position[i] : plan.target[i];
        (*v)[i] = 0.0;
        (*a)[i] = 0.0;
        continue;
      }
      const double elapsed = segment.stop_elapsed + s;
      const double rho = std::exp(-plan.speed[i] / plan.distance[i] * elapsed);  // kv/2 = w/e
      (*q)[i] = plan.target[i] - d * plan.distance[i] * rho;
      (*v)[i] = d * plan.speed[i] * rho;
      (*a)[i] = -d * plan.speed[i] * plan.speed[i] / plan.distance[i] * rho;
    }
  }
}

/// What the dense re-check of one segment saw.
struct SegmentReport {
  double torque_ratio = 0.0;         ///< max |tau_j| / limit_j
  double position_excess = 0.0;      ///< max distance beyond the checked range, rad
  double speed_ratio = 0.0;          ///< max |q_i'| / v_max_i
  double evaluation_mismatch = 0.0;  ///< max |EvaluateSegment - independent| (q, v, a)
  bool finite = true;
};

/// Samples `samples` + 1 instants over [0, T] of the segment. Torques with
/// the double model at each payload of `payloads`.
inline SegmentReport DenseSegmentCheck(const GuardModel& model, const CommittedSegment& segment,
                                       const double* payloads, int payload_count,
                                       int samples = 200) {
  SegmentReport report;
  for (int p = 0; p < payload_count; ++p) {
    const auto arm = multibody::MakeArmModel<double>(model.parameters, payloads[p]);
    for (int k = 0; k <= samples; ++k) {
      const double s = segment.period * k / samples;
      V2 q, v, a, qe, ve, ae;
      IndependentEvaluation(segment, s, &q, &v, &a);
      EvaluateSegment(segment, segment.start_time + s, &qe, &ve, &ae);
      const V2 tau = multibody::InverseDynamics(arm, q, v, a);
      for (int i = 0; i < 2; ++i) {
        report.finite = report.finite && std::isfinite(q[i]) && std::isfinite(v[i]) &&
                        std::isfinite(a[i]) && std::isfinite(qe[i]) && std::isfinite(ve[i]) &&
                        std::isfinite(ae[i]) && std::isfinite(tau[i]);
        report.torque_ratio =
            std::max(report.torque_ratio, std::fabs(tau[i]) / model.torque_limit[i]);
        report.position_excess = std::max(
            {report.position_excess, q[i] - model.check_upper[i], model.check_lower[i] - q[i]});
        report.speed_ratio =
            std::max(report.speed_ratio, std::fabs(v[i]) / model.velocity_limit[i]);
        const double scale_a = 1.0 + std::fabs(a[i]);
        report.evaluation_mismatch =
            std::max({report.evaluation_mismatch, std::fabs(q[i] - qe[i]), std::fabs(v[i] - ve[i]),
                      std::fabs(a[i] - ae[i]) / scale_a});
      }
    }
  }
  return report;
}

/// True when the stop from (q, v) is truly valid for each payload (dense
/// RK4 simulation, stop_oracle.h), with relative torque tolerance `tolerance`
/// and position tolerance `tolerance` rad.
inline bool StopTrulyValid(const GuardModel& model, const V2& q, const V2& v,
                           const double* payloads, int payload_count, double tolerance,
                           std::string* why = nullptr) {
  V2 target;
  for (int i = 0; i < 2; ++i) {
    if (!(std::fabs(v[i]) <= model.velocity_limit[i])) {
      if (why) *why = "speed";
      return false;
    }
    if (!(q[i] >= model.check_lower[i] - tolerance && q[i] <= model.check_upper[i] + tolerance)) {
      if (why) *why = "position";
      return false;
    }
    target[i] = v[i] > 0 ? model.stop_upper[i] : model.stop_lower[i];
    if (v[i] != 0.0 && !((v[i] > 0 ? target[i] - q[i] : q[i] - target[i]) > 0.0)) {
      if (why) *why = "moving out of the margin-limit";
      return false;
    }
  }
  for (int p = 0; p < payload_count; ++p) {
    const auto arm = multibody::MakeArmModel<double>(model.parameters, payloads[p]);
    const StopTruth truth = SimulateStop(arm, q, v, target);
    for (int j = 0; j < 2; ++j) {
      if (!(truth.max_torque[j] <= model.torque_limit[j] * (1.0 + tolerance))) {
        if (why)
          *why = "stop torque " + std::to_string(truth.max_torque[j] / model.torque_limit[j]);
        return false;
      }
      if (!(truth.min_position[j] >= model.check_lower[j] - tolerance &&
            truth.max_position[j] <= model.check_upper[j] + tolerance)) {
        if (why) *why = "stop position";
        return false;
      }
    }
  }
  return true;
}

}  // namespace armguard::safety::test
