// Context: parameters, abstract state, records, initialization and per-step
// events, and the output cache.
#include "armguard/systems/framework/context.h"

#include <gtest/gtest.h>

#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/leaf_system.h"

namespace armguard::systems {
namespace {

/// x' = -a x with a a numeric parameter; counts its output computations.
class ParameterizedDecay final : public LeafSystem {
 public:
  ParameterizedDecay() {
    DeclareContinuousState(Eigen::VectorXd::Constant(1, 1.0));
    rate_ = DeclareNumericParameter(Eigen::VectorXd::Constant(1, 1.0));
    label_ = DeclareAbstractState(std::string("initial"));
    steps_ = DeclareRecord(0);
    DeclareInitializationEvent(
        [this](Context* c) { c->get_mutable_abstract_state<std::string>(label_) = "initialized"; });
    DeclarePerStepPublishEvent([this](const Context& c) { ++c.get_mutable_record<int>(steps_); });
    DeclareVectorOutputPort(
        "x", 1,
        [this](const Context& c, Eigen::VectorXd* y) {
          ++computations_;
          *y = c.get_continuous_state();
        },
        kNoInputs);
  }
  int rate_index() const { return rate_; }
  int label_index() const { return label_; }
  int steps_index() const { return steps_; }
  mutable int computations_ = 0;

 private:
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    xdot[0] = -c.get_numeric_parameter(rate_)[0] * c.get_continuous_state()[0];
  }
  int rate_ = 0, label_ = 0, steps_ = 0;
};

TEST(ContextTest, ParametersLiveInTheContext) {
  ParameterizedDecay decay;
  Simulator fast(decay);
  fast.get_mutable_context().get_mutable_numeric_parameter(decay.rate_index())[0] = 2.0;
  fast.set_integrator(IntegratorKind::kCvodeAdams, {1e-10, 1e-12});
  fast.AdvanceTo(1.0);
  EXPECT_NEAR(fast.get_context().get_continuous_state()[0], std::exp(-2.0), 1e-8);
  // The same (immutable) system with a fresh context still has the default.
  Simulator slow(decay);
  slow.set_integrator(IntegratorKind::kCvodeAdams, {1e-10, 1e-12});
  slow.AdvanceTo(1.0);
  EXPECT_NEAR(slow.get_context().get_continuous_state()[0], std::exp(-1.0), 1e-8);
}

TEST(ContextTest, InitializationAndPerStepEventsRun) {
  ParameterizedDecay decay;
  Simulator simulator(decay);
  EXPECT_EQ(simulator.get_context().get_abstract_state<std::string>(decay.label_index()),
            "initial");
  simulator.AdvanceTo(1.0);
  EXPECT_EQ(simulator.get_context().get_abstract_state<std::string>(decay.label_index()),
            "initialized");
  // One per-step publish at initialization, then one per step.
  EXPECT_EQ(simulator.get_context().get_record<int>(decay.steps_index()),
            simulator.get_statistics().steps + 1);
}

TEST(ContextTest, OutputsAreCachedUntilSomethingChanges) {
  ParameterizedDecay decay;
  auto context = decay.CreateDefaultContext();
  decay.EvalOutput(*context, 0);
  decay.EvalOutput(*context, 0);
  EXPECT_EQ(decay.computations_, 1);
  context->get_mutable_continuous_state()[0] = 3.0;
  EXPECT_EQ(decay.EvalOutput(*context, 0)[0], 3.0);
  EXPECT_EQ(decay.computations_, 2);
}

TEST(ContextTest, WrongTypeAndIndexAreNamed) {
  ParameterizedDecay decay;
  auto context = decay.CreateDefaultContext();
  EXPECT_THROW(context->get_abstract_state<int>(decay.label_index()), std::logic_error);
  EXPECT_THROW(context->get_numeric_parameter(7), std::out_of_range);
  EXPECT_THROW(context->FixInputPort(0, Eigen::VectorXd::Zero(1)), std::out_of_range);
}

}  // namespace
}  // namespace armguard::systems
