// The Simulator with each integrator, against closed-form answers.
//
// Error factor: rtol and atol bound the *local* error per step; the global
// error over many steps is larger by a problem- and method-dependent factor.
// With rtol = atol = tol these smooth problems stay below ErrorFactor() * tol:
// 100 for Adams and Dormand-Prince, 1000 for BDF, whose phase error on an
// undamped oscillator accumulates over the 3 periods simulated (measured
// worst ratios are printed by each test).
#include "armguard/systems/analysis/simulator.h"

#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/recorder.h"
#include "armguard/tests/framework/test_systems.h"

namespace armguard::systems {
namespace {

double ErrorFactor(IntegratorKind kind) {
  return kind == IntegratorKind::kCvodeBdf ? 1000.0 : 100.0;
}

/// x'' = -w^2 x as [x, v] from (1, 0); with `record`, (t, x, v) at every
/// per-step publish.
class HarmonicOscillator final : public LeafSystem {
 public:
  explicit HarmonicOscillator(double omega, bool record = false) : omega_(omega) {
    DeclareContinuousState(Eigen::Vector2d(1.0, 0.0));
    samples_ = DeclareRecord(std::vector<std::array<double, 3>>{});
    if (!record) return;
    DeclarePerStepPublishEvent([this](const Context& c) {
      const auto x = c.get_continuous_state();
      c.get_mutable_record<std::vector<std::array<double, 3>>>(samples_).push_back(
          {c.get_time(), x[0], x[1]});
    });
  }
  const std::vector<std::array<double, 3>>& samples(const Context& c) const {
    return c.get_record<std::vector<std::array<double, 3>>>(samples_);
  }

 private:
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    const auto x = c.get_continuous_state();
    xdot[0] = x[1];
    xdot[1] = -omega_ * omega_ * x[0];
  }
  double omega_;
  int samples_ = 0;
};

/// x' = -k x.
class ExponentialDecay final : public LeafSystem {
 public:
  explicit ExponentialDecay(double rate) : rate_(rate) {
    DeclareContinuousState(Eigen::VectorXd::Constant(1, 1.0));
  }

 private:
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    xdot[0] = -rate_ * c.get_continuous_state()[0];
  }
  double rate_;
};

/// Robertson's stiff chemical kinetics.
class Robertson final : public LeafSystem {
 public:
  Robertson() { DeclareContinuousState(Eigen::Vector3d(1.0, 0.0, 0.0)); }

 private:
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    const auto y = c.get_continuous_state();
    xdot[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
    xdot[2] = 3e7 * y[1] * y[1];
    xdot[1] = -xdot[0] - xdot[2];
  }
};

/// A ball falling under gravity; a witness on its height reverses (and
/// scales by the restitution) its velocity at each impact.
class BouncingBall final : public LeafSystem {
 public:
  BouncingBall(double height, double gravity, double restitution)
      : gravity_(gravity), restitution_(restitution) {
    DeclareContinuousState(Eigen::Vector2d(height, 0.0));
    impacts_ = DeclareRecord(std::vector<double>{});
    DeclareWitnessFunction(
        "ground", WitnessDirection::kPositiveToNonPositive,
        [](const Context& c) { return c.get_continuous_state()[0]; },
        EventHandler::UnrestrictedUpdate([this](Context* c) {
          c->get_mutable_record<std::vector<double>>(impacts_).push_back(c->get_time());
          auto x = c->get_mutable_continuous_state();
          x[0] = 0.0;
          x[1] = -restitution_ * x[1];
        }));
  }
  const std::vector<double>& impacts(const Context& c) const {
    return c.get_record<std::vector<double>>(impacts_);
  }

 private:
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    xdot[0] = c.get_continuous_state()[1];
    xdot[1] = -gravity_;
  }
  double gravity_, restitution_;
  int impacts_ = 0;
};

/// u_k = -gain * x(k T), held: a discrete proportional controller.
class DiscreteProportional final : public LeafSystem {
 public:
  DiscreteProportional(double gain, double period) {
    DeclareVectorInputPort("x", 1);
    DeclareDiscreteState(Eigen::VectorXd::Zero(1));
    DeclareVectorOutputPort(
        "u", 1, [](const Context& c, Eigen::VectorXd* y) { *y = c.get_discrete_state(); },
        kNoInputs);
    DeclarePeriodicDiscreteUpdateEvent(
        period, 0.0, [this, gain](const Context& c, Eigen::Ref<Eigen::VectorXd> next) {
          next[0] = -gain * EvalInput(c, 0)[0];
        });
  }
};

class SimulatorTest : public ::testing::TestWithParam<IntegratorKind> {};

std::string KindName(const ::testing::TestParamInfo<IntegratorKind>& info) {
  return ToString(info.param);
}

TEST_P(SimulatorTest, HarmonicOscillatorMatchesCosine) {
  for (const double tolerance : {1e-6, 1e-9}) {
    const double omega = 2.0;
    HarmonicOscillator oscillator(omega);
    Simulator simulator(oscillator);
    simulator.set_integrator(GetParam(), {tolerance, tolerance});
    double worst = 0.0;
    for (int k = 1; k <= 50; ++k) {
      const double t = 0.2 * k;
      simulator.AdvanceTo(t);
      const auto x = simulator.get_context().get_continuous_state();
      worst = std::max({worst, std::abs(x[0] - std::cos(omega * t)),
                        std::abs(x[1] + omega * std::sin(omega * t))});
    }
    std::printf("[measured] %s oscillator tol %.0e: max error %.3e (%.1f x tol)\n",
                ToString(GetParam()).c_str(), tolerance, worst, worst / tolerance);
    EXPECT_LT(worst, ErrorFactor(GetParam()) * tolerance);
  }
}

TEST_P(SimulatorTest, ExponentialDecayMatchesExp) {
  for (const double tolerance : {1e-6, 1e-9}) {
    ExponentialDecay decay(3.0);
    Simulator simulator(decay);
    simulator.set_integrator(GetParam(), {tolerance, tolerance});
    double worst = 0.0;
    for (int k = 1; k <= 20; ++k) {
      const double t = 0.1 * k;
      simulator.AdvanceTo(t);
      worst = std::max(
          worst, std::abs(simulator.get_context().get_continuous_state()[0] - std::exp(-3.0 * t)));
    }
    std::printf("[measured] %s decay tol %.0e: max error %.3e (%.1f x tol)\n",
                ToString(GetParam()).c_str(), tolerance, worst, worst / tolerance);
    EXPECT_LT(worst, ErrorFactor(GetParam()) * tolerance);
  }
}

// With and without checks between steps (the impacts are then found by the
// integrator's root finding or by the checks, whichever comes first; the
// handler resets the state either way).
TEST_P(SimulatorTest, BouncingBallImpactsAtAnalyticTimes) {
  const double h = 1.0, g = 9.81, e = 0.8;
  for (const double check_interval : {0.0, 0.01}) {
    BouncingBall ball(h, g, e);
    Simulator simulator(ball);
    simulator.set_integrator(GetParam(), {1e-12, 1e-12});
    simulator.set_check_interval(check_interval);
    simulator.AdvanceTo(3.0);
    const auto& impacts = ball.impacts(simulator.get_context());
    // First impact at sqrt(2h/g); each flight after lasts 2 e^k v1 / g.
    const double v1 = std::sqrt(2.0 * g * h);
    std::vector<double> expected{v1 / g};
    for (double speed = e * v1; expected.back() + 2.0 * speed / g < 3.0; speed *= e) {
      expected.push_back(expected.back() + 2.0 * speed / g);
    }
    ASSERT_EQ(impacts.size(), expected.size()) << "check interval " << check_interval;
    double worst = 0.0;
    for (std::size_t k = 0; k < expected.size(); ++k) {
      worst = std::max(worst, std::abs(impacts[k] - expected[k]));
      EXPECT_NEAR(impacts[k], expected[k], 1e-9) << "impact " << k;
    }
    std::printf(
        "[measured] %s bouncing ball, check interval %g s: %zu impacts, max time error %.3e s "
        "(tol 1e-9 s)\n",
        ToString(GetParam()).c_str(), check_interval, impacts.size(), worst);
    EXPECT_EQ(simulator.get_statistics().witness_events, static_cast<long>(expected.size()));
  }
}

TEST_P(SimulatorTest, MixedDiagramMatchesHandComputedRecursion) {
  // x' = u with u_k = -K x(kT) held over [kT, (k+1)T): x((k+1)T) = (1 - K T) x(kT).
  const double gain = 2.0, period = 0.1, x0 = 1.5;
  DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<testing::Integrator1>("plant", x0);
  auto* controller = builder.AddNamedSystem<DiscreteProportional>("controller", gain, period);
  RecorderSettings settings;
  settings.period = period;
  auto* recorder = builder.AddNamedSystem<Recorder>("recorder", 1, settings);
  builder.Connect(plant->get_output_port(0), controller->get_input_port(0));
  builder.Connect(controller->get_output_port(0), plant->get_input_port(0));
  builder.Connect(plant->get_output_port(0), recorder->get_input_port(0));
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.set_integrator(GetParam(), {1e-10, 1e-12});
  simulator.AdvanceTo(2.0);
  const VectorLog& log =
      recorder->GetLog(diagram->GetSubsystemContext(*recorder, simulator.get_context()));
  ASSERT_EQ(log.num_samples(), 21);
  double worst = 0.0;
  for (int k = 0; k < log.num_samples(); ++k) {
    const double expected = x0 * std::pow(1.0 - gain * period, k);
    worst = std::max(worst, std::abs(log.value(k, 0) - expected));
    EXPECT_NEAR(log.value(k, 0), expected, 1e-9) << "sample " << k;
  }
  std::printf("[measured] %s mixed diagram: max error %.3e (tol 1e-9)\n",
              ToString(GetParam()).c_str(), worst);
  // Every discrete update restarted the integrator.
  EXPECT_EQ(simulator.get_statistics().integrator_reinitializations, 20);
}

/// x' = 1 from x(0) = 0, with a per-step publish that records (t, x) and a
/// witness that fires on entering the band |x - center| < half_width (and,
/// when `reset`, sets x back to 0): the solution is linear, so the
/// integrator's steps grow far wider than the band, and its interpolant is
/// exact.
class BandCrossing final : public LeafSystem {
 public:
  BandCrossing(double center, double half_width, bool reset = false) {
    DeclareContinuousState(Eigen::VectorXd::Zero(1));
    samples_ = DeclareRecord(std::vector<std::array<double, 2>>{});
    entries_ = DeclareRecord(std::vector<double>{});
    DeclarePerStepPublishEvent([this](const Context& c) {
      c.get_mutable_record<std::vector<std::array<double, 2>>>(samples_).push_back(
          {c.get_time(), c.get_continuous_state()[0]});
    });
    DeclareWitnessFunction(
        "band", WitnessDirection::kPositiveToNonPositive,
        [center, half_width](const Context& c) {
          return std::abs(c.get_continuous_state()[0] - center) - half_width;
        },
        reset ? EventHandler::UnrestrictedUpdate([this](Context* c) {
          c->get_mutable_record<std::vector<double>>(entries_).push_back(c->get_time());
          c->get_mutable_continuous_state()[0] = 0.0;
        })
              : EventHandler::Publish([this](const Context& c) {
                  c.get_mutable_record<std::vector<double>>(entries_).push_back(c.get_time());
                }));
  }
  const std::vector<std::array<double, 2>>& samples(const Context& c) const {
    return c.get_record<std::vector<std::array<double, 2>>>(samples_);
  }
  const std::vector<double>& entries(const Context& c) const {
    return c.get_record<std::vector<double>>(entries_);
  }

 private:
  void DoCalcTimeDerivatives(const Context&, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    xdot[0] = 1.0;
  }
  int samples_ = 0;
  int entries_ = 0;
};

double LargestGap(const std::vector<std::array<double, 2>>& samples) {
  double gap = 0.0;
  for (std::size_t k = 1; k < samples.size(); ++k) {
    gap = std::max(gap, samples[k][0] - samples[k - 1][0]);
  }
  return gap;
}

// The integrator's root finding sees only step ends: a band 0.02 wide,
// crossed in 0.02 s inside one step, is missed. With a check interval of
// 0.005 s the crossing is found, at its time, and the per-step publishes
// come at least every 0.005 s, each with the exact state; the steps stay
// as they were up to the crossing.
TEST_P(SimulatorTest, ChecksBetweenStepsFindACrossingInsideOneStep) {
  constexpr double kCenter = 0.73, kHalfWidth = 0.01, kInterval = 0.005;
  BandCrossing band(kCenter, kHalfWidth);
  Simulator unchecked(band);
  unchecked.set_integrator(GetParam(), {1e-8, 1e-10});
  unchecked.AdvanceTo(2.0);
  const Context& plain = unchecked.get_context();
  std::printf("[measured] %s: %ld steps, largest gap between step ends %.3f s\n",
              ToString(GetParam()).c_str(), unchecked.get_statistics().steps,
              LargestGap(band.samples(plain)));
  EXPECT_TRUE(band.entries(plain).empty()) << "a step ended inside the band: the test is moot";
  EXPECT_GT(LargestGap(band.samples(plain)), 10.0 * kHalfWidth);

  Simulator checked(band);
  checked.set_integrator(GetParam(), {1e-8, 1e-10});
  checked.set_check_interval(kInterval);
  checked.AdvanceTo(2.0);
  const Context& c = checked.get_context();
  ASSERT_EQ(band.entries(c).size(), 1u);
  EXPECT_NEAR(band.entries(c)[0], kCenter - kHalfWidth, 1e-12);
  EXPECT_EQ(checked.get_statistics().witness_events, 1);
  const auto& samples = band.samples(c);
  EXPECT_LE(LargestGap(samples), kInterval * (1.0 + 1e-12));
  double worst = 0.0;
  for (const auto& [t, x] : samples) worst = std::max(worst, std::abs(x - t));
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(c.get_time(), 2.0);
  EXPECT_NEAR(c.get_continuous_state()[0], 2.0, 1e-12);
}

// A crossing found between steps whose handler moves the state: the
// integrator restarts from the moved state at the crossing, and finds the
// next one a full pass later.
TEST_P(SimulatorTest, ChecksBetweenStepsRestartFromAHandlersState) {
  constexpr double kCenter = 0.73, kHalfWidth = 0.01, kInterval = 0.005;
  BandCrossing band(kCenter, kHalfWidth, /*reset=*/true);
  Simulator simulator(band);
  simulator.set_integrator(GetParam(), {1e-8, 1e-10});
  simulator.set_check_interval(kInterval);
  simulator.AdvanceTo(2.0);
  const Context& c = simulator.get_context();
  const std::vector<double>& entries = band.entries(c);
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_NEAR(entries[0], kCenter - kHalfWidth, 1e-12);
  EXPECT_NEAR(entries[1], 2.0 * (kCenter - kHalfWidth), 1e-12);
  EXPECT_NEAR(c.get_continuous_state()[0], 2.0 - entries[1], 1e-12);
  EXPECT_LE(LargestGap(band.samples(c)), kInterval * (1.0 + 1e-12));
}

// On a smooth solution the checks between steps see the interpolant, as
// accurate as the steps' ends (the bound of HarmonicOscillatorMatchesCosine),
// at least every interval, and they change no step.
TEST_P(SimulatorTest, ChecksBetweenStepsSeeTheSolution) {
  constexpr double kTolerance = 1e-8, kOmega = 2.0, kInterval = 0.001, kEnd = 3.0;
  HarmonicOscillator oscillator(kOmega, /*record=*/true);
  Simulator plain(oscillator);
  plain.set_integrator(GetParam(), {kTolerance, kTolerance});
  plain.AdvanceTo(kEnd);
  Simulator checked(oscillator);
  checked.set_integrator(GetParam(), {kTolerance, kTolerance});
  checked.set_check_interval(kInterval);
  checked.AdvanceTo(kEnd);
  const long steps = checked.get_statistics().steps;
  EXPECT_EQ(steps, plain.get_statistics().steps);
  EXPECT_EQ(checked.get_context().get_continuous_state()[0],
            plain.get_context().get_continuous_state()[0]);
  const auto& samples = oscillator.samples(checked.get_context());
  EXPECT_GT(kEnd / static_cast<double>(steps), 5.0 * kInterval)
      << "steps as short as the interval: the checks between them are not exercised";
  double worst = 0.0, gap = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto& [t, x, v] = samples[k];
    worst = std::max(
        {worst, std::abs(x - std::cos(kOmega * t)), std::abs(v + kOmega * std::sin(kOmega * t))});
    if (k > 0) gap = std::max(gap, t - samples[k - 1][0]);
  }
  std::printf("[measured] %s: %ld steps, %zu checks, max error %.3e (%.1f x tol)\n",
              ToString(GetParam()).c_str(), steps, samples.size(), worst, worst / kTolerance);
  EXPECT_LE(gap, kInterval * (1.0 + 1e-12));
  EXPECT_GE(samples.size(), static_cast<std::size_t>(kEnd / kInterval));
  EXPECT_LT(worst, ErrorFactor(GetParam()) * kTolerance);
}

TEST(SimulatorSettingsTest, BadCheckIntervalIsNamed) {
  HarmonicOscillator oscillator(1.0);
  Simulator simulator(oscillator);
  for (double bad :
       {-1e-3, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    try {
      simulator.set_check_interval(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("check interval"), std::string::npos) << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllIntegrators, SimulatorTest,
                         ::testing::Values(IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                                           IntegratorKind::kArkodeDormandPrince),
                         KindName);

TEST(SimulatorStiffTest, RobertsonWithBdf) {
  Robertson robertson;
  Simulator simulator(robertson);
  IntegratorSettings settings;
  settings.rtol = 1e-8;
  settings.atol = 1e-12;
  simulator.set_integrator(IntegratorKind::kCvodeBdf, settings);
  simulator.AdvanceTo(40.0);
  const auto y = simulator.get_context().get_continuous_state();
  // Reference values at t = 40 (Hairer & Wanner's RADAU5 at tight tolerance).
  const double reference[3] = {0.7158270687193, 9.185534764557e-06, 0.2841637457393};
  for (int i = 0; i < 3; ++i) {
    const double relative = std::abs(y[i] - reference[i]) / reference[i];
    std::printf("[measured] Robertson y%d relative error %.3e (tol 1e-6)\n", i + 1, relative);
    EXPECT_LT(relative, 1e-6) << "y" << i + 1;
  }
  EXPECT_LT(simulator.get_statistics().steps, 2000);
}

TEST(SimulatorRealtimeTest, NeverAheadOfTheWallClock) {
  HarmonicOscillator oscillator(1.0);
  Simulator simulator(oscillator);
  simulator.set_target_realtime_rate(1.0);
  const auto start = std::chrono::steady_clock::now();
  simulator.AdvanceTo(0.5);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(wall, 0.5);
  std::printf("[measured] realtime rate 1.0: achieved %.4f over 0.5 s\n",
              simulator.get_statistics().achieved_realtime_rate());
  EXPECT_GT(simulator.get_statistics().achieved_realtime_rate(), 0.0);
  EXPECT_LE(simulator.get_statistics().achieved_realtime_rate(), 1.0);
}

// A system whose publish at t = 0.1 s (of one every 10 ms) stalls the
// simulating thread for 50 ms: at the next event, due 10 ms later, the
// paced run is 40 ms behind its schedule (and then catches up).
class StallOnce final : public LeafSystem {
 public:
  StallOnce() {
    DeclarePeriodicPublishEvent(0.01, 0.0, [](const Context& c) {
      if (std::abs(c.get_time() - 0.1) < 1e-9) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
};

TEST(SimulatorRealtimeTest, ReportsTheLagOfAStall) {
  StallOnce stall;
  Simulator simulator(stall);
  simulator.set_target_realtime_rate(1.0);
  simulator.AdvanceTo(0.3);
  const double lag = simulator.get_statistics().max_realtime_lag_seconds;
  std::printf("[measured] a 50 ms stall: max realtime lag %.4f s\n", lag);
  EXPECT_GE(lag, 0.039);
  // It caught up: the run still took about 0.3 s of wall time in all.
  EXPECT_LE(simulator.get_statistics().achieved_realtime_rate(), 1.0);
  EXPECT_GT(simulator.get_statistics().achieved_realtime_rate(), 0.5);

  // Not paced: no schedule, no lag.
  Simulator unpaced(stall);
  unpaced.AdvanceTo(0.3);
  EXPECT_EQ(unpaced.get_statistics().max_realtime_lag_seconds, 0.0);
}

// Pacing keeps one schedule across AdvanceTo() calls: 30 calls of 10 ms
// with 3 ms of other work between them take 0.3 s in all, not 0.39 s (the
// work is caught up), as a hardware loop checked between periods needs.
TEST(SimulatorRealtimeTest, OneScheduleAcrossCalls) {
  HarmonicOscillator oscillator(1.0);
  Simulator simulator(oscillator);
  simulator.set_target_realtime_rate(1.0);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 1; k <= 30; ++k) {
    simulator.AdvanceTo(0.01 * k);
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[measured] 30 x (10 ms paced + 3 ms outside): %.4f s of wall time\n", wall);
  EXPECT_GE(wall, 0.3);
  // Re-anchored at every call, it could not take less than 0.3 + 29 x 3 ms.
  EXPECT_LT(wall, 0.3 + 0.087);
}

// A block that throws at t = 0.5 s (as a driver fault does): what was
// simulated until then is in the statistics.
class ThrowsAtHalfASecond final : public LeafSystem {
 public:
  ThrowsAtHalfASecond() {
    DeclareContinuousState(Eigen::VectorXd::Zero(1));
    DeclarePeriodicPublishEvent(0.1, 0.0, [](const Context& c) {
      if (c.get_time() > 0.45) throw std::runtime_error("fault");
    });
  }

 private:
  void DoCalcTimeDerivatives(const Context&, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    xdot[0] = 1.0;
  }
};

TEST(SimulatorStatisticsTest, CountedAlsoWhenABlockThrows) {
  ThrowsAtHalfASecond system;
  Simulator simulator(system);
  EXPECT_THROW(simulator.AdvanceTo(2.0), std::runtime_error);
  const SimulatorStatistics& statistics = simulator.get_statistics();
  EXPECT_NEAR(statistics.simulated_seconds, 0.5, 1e-12);
  EXPECT_GT(statistics.steps, 0);
  EXPECT_GT(statistics.derivative_evaluations, 0);
  EXPECT_GT(statistics.wall_seconds, 0.0);
}

TEST(SimulatorSettingsTest, BadRealtimeRateIsNamed) {
  HarmonicOscillator oscillator(1.0);
  Simulator simulator(oscillator);
  EXPECT_THROW(simulator.set_target_realtime_rate(-1.0), std::invalid_argument);
}

// The monitor ends AdvanceTo() at the first step where it says stop, with
// that step's state; the next AdvanceTo() goes on. A monitor that never
// stops changes nothing: the same steps, the same state, bit for bit.
TEST(SimulatorMonitorTest, EndsTheAdvanceAtTheStepItStopsAt) {
  ExponentialDecay decay(2.0);
  Simulator plain(decay);
  plain.AdvanceTo(1.0);

  Simulator watched(decay);
  long checks = 0;
  watched.set_monitor([&checks](const Context&) {
    ++checks;
    return true;
  });
  watched.AdvanceTo(1.0);
  EXPECT_FALSE(watched.stopped_by_monitor());
  EXPECT_EQ(checks, watched.get_statistics().steps);
  EXPECT_EQ(watched.get_statistics().steps, plain.get_statistics().steps);
  EXPECT_EQ(watched.get_context().get_continuous_state()[0],
            plain.get_context().get_continuous_state()[0]);

  Simulator stopped(decay);
  stopped.set_monitor([](const Context& c) { return c.get_time() < 0.3; });
  stopped.AdvanceTo(1.0);
  EXPECT_TRUE(stopped.stopped_by_monitor());
  const double t = stopped.get_context().get_time();
  EXPECT_GE(t, 0.3);
  EXPECT_LT(t, 1.0);
  EXPECT_NEAR(stopped.get_context().get_continuous_state()[0], std::exp(-2.0 * t), 1e-6);
  EXPECT_NEAR(stopped.get_statistics().simulated_seconds, t, 1e-15);
  stopped.set_monitor({});
  stopped.AdvanceTo(1.0);
  EXPECT_FALSE(stopped.stopped_by_monitor());
  EXPECT_EQ(stopped.get_context().get_time(), 1.0);
}

}  // namespace
}  // namespace armguard::systems
