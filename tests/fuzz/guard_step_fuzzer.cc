// Fuzz target: the guard's entry point, GuardStep(), fed arbitrary committed
// states and references (NaN, infinities, huge and plausible values) for a
// few consecutive samples. The guard's contract, checked on every sample:
//   - the mode is TRACK, LIMIT or BRAKE;
//   - the committed segment evaluates to finite q, q', q'' over its period;
//   - a non-finite reference gives BRAKE with the non-finite fault;
//   - from a verified state (no fault), the committed segment keeps every
//     joint inside its limits and below its speed limit, and its torque,
//     evaluated densely in double for both ends of the payload interval (the
//     torque is affine in the payload), never exceeds the torque limits.
// Any violation aborts (a crash for libFuzzer).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/systems/safety/guard_step.h"

namespace {

namespace ag = armguard;
using ag::safety::Vec2;

/// Reads the input as a stream of doubles; `plausible` scales raw bits into
/// a range around the limits so that most samples are usable.
class Decoder {
 public:
  Decoder(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t Byte() { return offset_ < size_ ? data_[offset_++] : 0; }
  double Double(double scale) {
    const std::uint8_t control = Byte();
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = (bits << 8) | Byte();
    if (control % 4 == 0) {  // raw: NaN, inf, subnormal, huge, anything
      double value;
      std::memcpy(&value, &bits, sizeof value);
      return value;
    }
    // Plausible: uniform in [-scale, scale].
    return scale * (2.0 * static_cast<double>(bits >> 11) / 9007199254740992.0 - 1.0);
  }
  bool exhausted() const { return offset_ >= size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
};

void Require(bool condition, const char* what, double time) {
  if (!condition) {
    std::fprintf(stderr, "guard contract broken at t = %.17g: %s\n", time, what);
    std::abort();
  }
}

bool Finite(const Vec2<double>& x) { return std::isfinite(x[0]) && std::isfinite(x[1]); }

struct Setup {
  ag::multibody::ArmParameters arm;
  ag::safety::GuardSettings settings;
};

Setup MakeSetup(std::uint8_t choice) {
  Setup setup;
  const bool vertical = choice & 1;
  setup.arm =
      vertical ? ag::multibody::VerticalArmParameters() : ag::multibody::PaperArmParameters();
  setup.settings.limits =
      vertical ? ag::multibody::VerticalArmLimits()
               : ag::multibody::PaperArmLimits((choice & 2) ? ag::multibody::Capacity::kLow
                                                            : ag::multibody::Capacity::kHigh);
  setup.settings.period = (choice & 4) ? 0.2 : 0.01;
  setup.settings.check_method =
      (choice & 8) ? ag::safety::CheckMethod::kPaperBox : ag::safety::CheckMethod::kPath;
  setup.settings.lambda = (choice & 16) ? 0.5 : 0.0;
  if (choice & 32) {
    setup.settings.payload_lower = 0.8;
    setup.settings.payload_upper = 1.3;
  }
  return setup;
}

/// The committed segment, checked densely against the exact double model.
void CheckSegment(const ag::safety::GuardModel& model, const Setup& setup,
                  const ag::safety::CommittedSegment& segment, double time) {
  const auto& limits = setup.settings.limits;
  const ag::multibody::ArmModel<double> low =
      ag::multibody::MakeArmModel<double>(setup.arm, setup.settings.payload_lower);
  const ag::multibody::ArmModel<double> high =
      ag::multibody::MakeArmModel<double>(setup.arm, setup.settings.payload_upper);
  constexpr int kSamples = 64;
  for (int k = 0; k <= kSamples; ++k) {
    const double s = time + segment.period * k / kSamples;
    Vec2<double> q, v, a;
    ag::safety::EvaluateSegment(segment, s, &q, &v, &a);
    Require(Finite(q) && Finite(v) && Finite(a), "segment not finite", s);
    for (int i = 0; i < 2; ++i) {
      Require(q[i] >= limits.position_lower[i] && q[i] <= limits.position_upper[i],
              "segment leaves the joint limits", s);
      Require(std::abs(v[i]) <= limits.velocity[i] * (1.0 + 1e-9),
              "segment exceeds the speed limit", s);
    }
    for (const auto* arm : {&low, &high}) {
      const Vec2<double> tau = ag::multibody::InverseDynamics(*arm, q, v, a);
      for (int i = 0; i < 2; ++i) {
        Require(std::abs(tau[i]) <= model.torque_limit[i] * (1.0 + 1e-9) + 1e-12,
                "committed segment needs more torque than the limit", s);
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Decoder in(data, size);
  const Setup setup = MakeSetup(in.Byte());
  const ag::safety::GuardModel model = ag::safety::MakeGuardModel(setup.arm, setup.settings);
  ag::safety::VelocitySearch search(model);

  const double range = 2.5;
  const Vec2<double> q0{in.Double(range), in.Double(range)};
  const Vec2<double> v0{in.Double(3.0), in.Double(3.0)};
  double time = 0.0;
  ag::safety::GuardState state = ag::safety::MakeInitialGuardState(model, q0, v0, time);
  ag::safety::ReferenceSample now{q0, v0, {0.0, 0.0}};
  for (int sample = 0; sample < 6 && !in.exhausted(); ++sample) {
    ag::safety::ReferenceSample next;
    next.q = {in.Double(range), in.Double(range)};
    next.v = {in.Double(3.0), in.Double(3.0)};
    next.a = {in.Double(10.0), in.Double(10.0)};
    ag::safety::GuardStatistics statistics;
    ag::safety::GuardStep(model, &search, time, now, next, &state, &statistics);

    const int mode = static_cast<int>(statistics.mode);
    Require(mode >= 0 && mode <= 2, "mode is not TRACK, LIMIT or BRAKE", time);
    Require(Finite(state.q) && Finite(state.v), "committed state not finite", time);
    const bool bad_reference = !(Finite(now.q) && Finite(now.v) && Finite(now.a) &&
                                 Finite(next.q) && Finite(next.v) && Finite(next.a));
    if (bad_reference) {
      Require(statistics.mode == ag::safety::GuardMode::kBrake, "non-finite input without BRAKE",
              time);
      Require(statistics.fault & ag::safety::kFaultNonFiniteReference,
              "non-finite input without its fault", time);
    }
    if (statistics.fault == ag::safety::kFaultNone) {
      CheckSegment(model, setup, state.segment, time);
    } else {
      Vec2<double> q, v, a;
      ag::safety::EvaluateSegment(state.segment, time + 0.5 * setup.settings.period, &q, &v, &a);
      Require(Finite(q) && Finite(v) && Finite(a), "faulted segment not finite", time);
    }
    now = next;
    time += setup.settings.period;
  }
  return 0;
}
