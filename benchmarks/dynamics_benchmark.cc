// Cost of the closed-form arm dynamics (arm_model.h) per call: on double
// (controller, analytic plant) and on Interval (the guard), over point boxes,
// narrow boxes (1e-3 rad, the guard's bisection scale) and wide boxes, and,
// for comparison, on Boost.Interval policies that switch the FPU rounding
// mode (per operation, or once per evaluation). The switching variants use
// glibc's sin/cos under directed rounding, which is not rigorous on this
// platform (docs/platform.md item 3): they are here for timing only.
//
//   ninja -C build benchmarks && build/benchmarks/dynamics_benchmark
#include <benchmark/benchmark.h>

#include <array>
#include <random>
#include <vector>

#include <boost/numeric/interval.hpp>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/multibody/interval.h"

// Square() customisation point for the Boost comparison types (found by
// argument-dependent lookup from arm_model.h).
namespace boost::numeric {
template <typename Policies>
interval<double, Policies> Square(const interval<double, Policies>& x) {
  return square(x);
}
}  // namespace boost::numeric

namespace armguard::multibody {
namespace {

namespace bi = boost::numeric::interval_lib;
// Every operation saves the mode, switches to the direction each bound
// needs and restores it (Boost's rounded_transc_std under save_state).
using SwitchingInterval =
    boost::numeric::interval<double, bi::policies<bi::save_state<bi::rounded_transc_std<double>>,
                                                  bi::checking_base<double>>>;
// The "opposite" trick (round up only, negate for down) with the mode set
// once by a scope object around a whole evaluation.
using ScopedRounding = bi::save_state<bi::rounded_transc_opp<double>>;
using ScopedInterval =
    boost::numeric::interval<double,
                             bi::policies<bi::save_state_nothing<bi::rounded_transc_opp<double>>,
                                          bi::checking_base<double>>>;

constexpr int kStates = 1024;

struct States {
  std::vector<Vec2<double>> q, v, a;
};

const States& RandomStates() {
  static const States states = [] {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> angle(-2.0, 2.0), speed(-3.0, 3.0), accel(-20.0, 20.0);
    States s;
    for (int i = 0; i < kStates; ++i) {
      s.q.push_back({angle(rng), angle(rng)});
      s.v.push_back({speed(rng), speed(rng)});
      s.a.push_back({accel(rng), accel(rng)});
    }
    return s;
  }();
  return states;
}

template <typename T>
Vec2<T> Box(const Vec2<double>& centre, double half_width) {
  return {T(centre[0] - half_width, centre[0] + half_width),
          T(centre[1] - half_width, centre[1] + half_width)};
}

template <typename T>
struct Inputs {
  std::vector<Vec2<T>> q, v, a;
};

template <typename T>
Inputs<T> MakeInputs(double half_width) {
  const States& s = RandomStates();
  Inputs<T> in;
  for (int i = 0; i < kStates; ++i) {
    if constexpr (std::is_same_v<T, double>) {
      in.q.push_back(s.q[i]);
      in.v.push_back(s.v[i]);
      in.a.push_back(s.a[i]);
    } else {
      in.q.push_back(Box<T>(s.q[i], half_width));
      in.v.push_back(Box<T>(s.v[i], half_width));
      in.a.push_back(Box<T>(s.a[i], half_width));
    }
  }
  return in;
}

// The vertical arm (gravity on) carrying 1 kg, or [0.8, 1.3] kg on intervals.
template <typename T>
ArmModel<T> Model() {
  const ArmParameters p = VerticalArmParameters();
  if constexpr (std::is_same_v<T, double>) {
    return MakeArmModel<double>(p, 1.0);
  } else {
    return MakeArmModel<T>(p, T(0.8, 1.3));
  }
}

enum class Quantity { kMass, kBias, kGravity, kInverseDynamics, kForwardDynamics };

template <typename T, Quantity kQuantity>
void Evaluate(const ArmModel<T>& model, const Inputs<T>& in, int i) {
  if constexpr (kQuantity == Quantity::kMass) {
    benchmark::DoNotOptimize(MassMatrix(model, in.q[i]));
  } else if constexpr (kQuantity == Quantity::kBias) {
    benchmark::DoNotOptimize(CoriolisTimesVelocity(model, in.q[i], in.v[i]));
  } else if constexpr (kQuantity == Quantity::kGravity) {
    benchmark::DoNotOptimize(Gravity(model, in.q[i]));
  } else if constexpr (kQuantity == Quantity::kInverseDynamics) {
    benchmark::DoNotOptimize(InverseDynamics(model, in.q[i], in.v[i], in.a[i]));
  } else {
    benchmark::DoNotOptimize(ForwardDynamics(model, in.q[i], in.v[i], in.a[i]));
  }
}

// state.range(0): box half width in 1e-6 rad (0: point boxes).
template <typename T, Quantity kQuantity>
void BM_Dynamics(benchmark::State& state) {
  const ArmModel<T> model = Model<T>();
  const Inputs<T> in = MakeInputs<T>(state.range(0) * 1e-6);
  int i = 0;
  for (auto _ : state) {
    if constexpr (std::is_same_v<T, ScopedInterval>) {
      ScopedRounding rounding;  // one mode switch (and restore) per evaluation
      Evaluate<T, kQuantity>(model, in, i);
    } else {
      Evaluate<T, kQuantity>(model, in, i);
    }
    i = (i + 1) % kStates;
  }
}

#define ARMGUARD_DOUBLE(quantity) BENCHMARK(BM_Dynamics<double, Quantity::quantity>)->Arg(0)
// Point boxes, the guard's narrow boxes (1e-3) and wide boxes (0.5 rad).
#define ARMGUARD_INTERVAL(type, quantity) \
  BENCHMARK(BM_Dynamics<type, Quantity::quantity>)->Arg(0)->Arg(1000)->Arg(500000)

ARMGUARD_DOUBLE(kMass);
ARMGUARD_INTERVAL(Interval, kMass);
ARMGUARD_DOUBLE(kBias);
ARMGUARD_INTERVAL(Interval, kBias);
ARMGUARD_DOUBLE(kGravity);
ARMGUARD_INTERVAL(Interval, kGravity);
ARMGUARD_DOUBLE(kInverseDynamics);
ARMGUARD_INTERVAL(Interval, kInverseDynamics);
ARMGUARD_DOUBLE(kForwardDynamics);
ARMGUARD_INTERVAL(Interval, kForwardDynamics);

// Inverse dynamics on the payload-split model (payload [0.8, 1.3] kg used
// once per torque): two evaluations and a combination.
void BM_SplitInverseDynamics(benchmark::State& state) {
  const PayloadSplitModel<Interval> model =
      MakePayloadSplitModel<Interval>(VerticalArmParameters(), Interval(0.8, 1.3));
  const Inputs<Interval> in = MakeInputs<Interval>(state.range(0) * 1e-6);
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(InverseDynamics(model, in.q[i], in.v[i], in.a[i]));
    i = (i + 1) % kStates;
  }
}
BENCHMARK(BM_SplitInverseDynamics)->Arg(0)->Arg(1000)->Arg(500000);

// Rounding-mode switching, for comparison (not rigorous for sin/cos here).
BENCHMARK(BM_Dynamics<SwitchingInterval, Quantity::kMass>)->Arg(1000);
BENCHMARK(BM_Dynamics<ScopedInterval, Quantity::kMass>)->Arg(1000);
BENCHMARK(BM_Dynamics<SwitchingInterval, Quantity::kInverseDynamics>)->Arg(1000);
BENCHMARK(BM_Dynamics<ScopedInterval, Quantity::kInverseDynamics>)->Arg(1000);

// The primitive operations on a narrow interval.
void BM_IntervalMultiply(benchmark::State& state) {
  Interval x(1.0, 1.001), y(-0.5, 2.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(x * y);
  }
}
BENCHMARK(BM_IntervalMultiply);

void BM_IntervalCos(benchmark::State& state) {
  const States& s = RandomStates();
  int i = 0;
  const double half_width = state.range(0) * 1e-6;
  for (auto _ : state) {
    const double c = s.q[i][0];
    benchmark::DoNotOptimize(cos(Interval(c - half_width, c + half_width)));
    i = (i + 1) % kStates;
  }
}
BENCHMARK(BM_IntervalCos)->Arg(0)->Arg(1000);

void BM_DoubleCos(benchmark::State& state) {
  const States& s = RandomStates();
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(std::cos(s.q[i][0]));
    i = (i + 1) % kStates;
  }
}
BENCHMARK(BM_DoubleCos);

}  // namespace
}  // namespace armguard::multibody

BENCHMARK_MAIN();
