// Discrete events: exact scheduling, simultaneous updates, pure-discrete runs.
#include <gtest/gtest.h>

#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/recorder.h"
#include "armguard/systems/primitives/zero_order_hold.h"
#include "armguard/tests/framework/test_systems.h"

namespace armguard::systems {
namespace {

using testing::PeriodicCounter;

TEST(DiscreteEventsTest, CounterFiresExactlyNTimesAtExactlyKT) {
  const double period = 0.01;
  PeriodicCounter counter(period, 0.0);
  Simulator simulator(counter);
  const int n = 100000;
  // Updates due at the end time wait for the next AdvanceTo, so stopping
  // just before (N) T leaves exactly N firings: k = 0 .. N-1.
  simulator.AdvanceTo((n - 0.5) * period);
  const auto& times = counter.times(simulator.get_context());
  ASSERT_EQ(times.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(simulator.get_context().get_discrete_state()[0], n);
  for (int k = 0; k < n; ++k) {
    // Bit-for-bit: the time is computed as k * T, never accumulated.
    ASSERT_EQ(times[k], k * period) << "firing " << k;
  }
  // No integrator for a pure-discrete system.
  EXPECT_EQ(simulator.get_statistics().derivative_evaluations, 0);
  EXPECT_EQ(simulator.get_statistics().discrete_updates, n);
}

TEST(DiscreteEventsTest, OffsetAndSplitAdvancesKeepTheSchedule) {
  PeriodicCounter counter(0.25, 0.1);
  Simulator simulator(counter);
  simulator.AdvanceTo(0.35);  // fires at 0.1 and 0.35? 0.35 is the end: waits
  simulator.AdvanceTo(1.0);   // 0.35, 0.6, 0.85
  const auto& times = counter.times(simulator.get_context());
  const std::vector<double> expected{0.1, 0.1 + 1 * 0.25, 0.1 + 2 * 0.25, 0.1 + 3 * 0.25};
  EXPECT_EQ(times, expected);
}

TEST(DiscreteEventsTest, SimultaneousUpdatesSeeThePreUpdateState) {
  // Two holds sampling each other's output at the same instants swap values
  // each period: each update must read the other's value before either
  // changed.
  DiagramBuilder builder;
  auto* a = builder.AddNamedSystem<ZeroOrderHold>("a", 0.5, 1, Eigen::VectorXd::Constant(1, 1.0));
  auto* b = builder.AddNamedSystem<ZeroOrderHold>("b", 0.5, 1, Eigen::VectorXd::Constant(1, 2.0));
  builder.Connect(a->get_output_port(0), b->get_input_port(0));
  builder.Connect(b->get_output_port(0), a->get_input_port(0));
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(0.25);  // one update, at t = 0
  const Context& context = simulator.get_context();
  EXPECT_EQ(diagram->GetSubsystemContext(*a, context).get_discrete_state()[0], 2.0);
  EXPECT_EQ(diagram->GetSubsystemContext(*b, context).get_discrete_state()[0], 1.0);
  simulator.AdvanceTo(0.75);  // and one at t = 0.5
  EXPECT_EQ(diagram->GetSubsystemContext(*a, simulator.get_context()).get_discrete_state()[0], 1.0);
}

TEST(DiscreteEventsTest, PublishSeesStateBeforeUpdatesAtTheSameTime) {
  // A hold sampling a counter at the counter's instants, and a recorder of
  // the counter: Drake's order is publish at the end of a step, updates at
  // the start of the next, so the recorder at k T sees k (updates 0..k-1).
  DiagramBuilder builder;
  auto* counter = builder.AddNamedSystem<PeriodicCounter>("counter", 0.1, 0.0);
  RecorderSettings settings;
  settings.period = 0.1;
  auto* recorder = builder.AddNamedSystem<Recorder>("recorder", 1, settings);
  builder.Connect(counter->get_output_port(0), recorder->get_input_port(0));
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(0.5);
  const VectorLog& log =
      recorder->GetLog(diagram->GetSubsystemContext(*recorder, simulator.get_context()));
  ASSERT_EQ(log.num_samples(), 6);  // t = 0, 0.1, ..., 0.5
  for (int k = 0; k < log.num_samples(); ++k) {
    EXPECT_EQ(log.times[k], k * 0.1);
    EXPECT_EQ(log.value(k, 0), k) << "sample " << k;
  }
}

TEST(DiscreteEventsTest, BadPeriodIsRejectedWithItsValue) {
  try {
    PeriodicCounter counter(-1.0, 0.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("period -1"), std::string::npos) << error.what();
  }
}

TEST(DiscreteEventsTest, TimeMovesOnlyForward) {
  PeriodicCounter counter(0.1, 0.0);
  Simulator simulator(counter);
  simulator.AdvanceTo(1.0);
  EXPECT_THROW(simulator.AdvanceTo(0.5), std::invalid_argument);
}

}  // namespace
}  // namespace armguard::systems
