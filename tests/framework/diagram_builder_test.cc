// Wiring: what a DiagramBuilder accepts, and the message of every error.
#include "armguard/systems/framework/diagram_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "armguard/systems/primitives/constant_source.h"
#include "armguard/systems/primitives/gain.h"
#include "armguard/tests/framework/test_systems.h"

namespace armguard::systems {
namespace {

using testing::AddOne;
using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::Integrator1;

/// Runs `action`, expects a std::logic_error and returns its message.
template <typename Action>
std::string LogicErrorOf(Action action) {
  try {
    action();
  } catch (const std::logic_error& error) {
    return error.what();
  }
  ADD_FAILURE() << "no std::logic_error thrown";
  return {};
}

TEST(DiagramBuilderTest, ChainEvaluatesThroughConnections) {
  DiagramBuilder builder;
  auto* source = builder.AddNamedSystem<ConstantSource>("source", Eigen::Vector2d(1.0, 2.0));
  auto* first = builder.AddNamedSystem<AddOne>("first", 2);
  auto* second = builder.AddNamedSystem<AddOne>("second", 2);
  builder.Connect(source->get_output_port(0), first->get_input_port(0));
  builder.Connect(*first, "y", *second, "u");
  builder.ExportOutput(second->get_output_port(0), "out");
  auto diagram = builder.Build();
  auto context = diagram->CreateDefaultContext();
  EXPECT_EQ(diagram->EvalOutput(*context, 0), Eigen::Vector2d(3.0, 4.0));
  EXPECT_THAT(diagram->DescribeConnections(), HasSubstr("first.y -> second.u"));
}

TEST(DiagramBuilderTest, NestedDiagramIsASystem) {
  DiagramBuilder inner_builder;
  auto* add = inner_builder.AddNamedSystem<AddOne>("add");
  inner_builder.ExportInput(add->get_input_port(0), "u");
  inner_builder.ExportOutput(add->get_output_port(0), "y");
  auto inner = inner_builder.Build("inner");
  EXPECT_TRUE(inner->HasDirectFeedthrough(0, 0));

  DiagramBuilder builder;
  auto* source =
      builder.AddNamedSystem<ConstantSource>("source", Eigen::VectorXd::Constant(1, 5.0));
  auto* nested = builder.AddSystem(std::move(inner));
  auto* outer_add = builder.AddNamedSystem<AddOne>("outer_add");
  builder.Connect(source->get_output_port(0), nested->get_input_port(0));
  builder.Connect(nested->get_output_port(0), outer_add->get_input_port(0));
  builder.ExportOutput(outer_add->get_output_port(0), "y");
  auto diagram = builder.Build();
  auto context = diagram->CreateDefaultContext();
  EXPECT_EQ(diagram->EvalOutput(*context, 0)[0], 7.0);
  // The nested system's context is reachable from the root.
  const Context& add_context = diagram->GetSubsystemContext(*add, *context);
  EXPECT_EQ(add->EvalOutput(add_context, 0)[0], 6.0);
}

TEST(DiagramBuilderTest, ExportedInputFixedOnTheDiagramContext) {
  DiagramBuilder builder;
  auto* add = builder.AddNamedSystem<AddOne>("add");
  auto* gain = builder.AddNamedSystem<Gain>("gain", 2.0, 1);
  builder.ExportInput(add->get_input_port(0), "u");
  builder.ExportInput(gain->get_input_port(0), "u");  // fan-out of one input
  builder.ExportOutput(add->get_output_port(0), "plus_one");
  builder.ExportOutput(gain->get_output_port(0), "doubled");
  auto diagram = builder.Build();
  ASSERT_EQ(diagram->num_input_ports(), 1);
  auto context = diagram->CreateDefaultContext();
  context->FixInputPort(0, Eigen::VectorXd::Constant(1, 4.0));
  EXPECT_EQ(diagram->EvalOutput(*context, 0)[0], 5.0);
  EXPECT_EQ(diagram->EvalOutput(*context, 1)[0], 8.0);
  // Outputs are recomputed when an input changes.
  context->FixInputPort(0, Eigen::VectorXd::Constant(1, 1.0));
  EXPECT_EQ(diagram->EvalOutput(*context, 1)[0], 2.0);
}

TEST(DiagramBuilderTest, UnknownSystemIsNamed) {
  DiagramBuilder builder;
  auto* added = builder.AddNamedSystem<AddOne>("added");
  AddOne stranger;
  stranger.set_name("stranger");
  const std::string message =
      LogicErrorOf([&] { builder.Connect(stranger.get_output_port(0), added->get_input_port(0)); });
  EXPECT_THAT(message,
              AllOf(HasSubstr("stranger.y"), HasSubstr("not added"), HasSubstr("AddSystem")));
}

TEST(DiagramBuilderTest, InputAlreadyConnectedIsNamed) {
  DiagramBuilder builder;
  auto* a = builder.AddNamedSystem<AddOne>("a");
  auto* b = builder.AddNamedSystem<AddOne>("b");
  auto* c = builder.AddNamedSystem<AddOne>("c");
  builder.Connect(a->get_output_port(0), c->get_input_port(0));
  const std::string message =
      LogicErrorOf([&] { builder.Connect(b->get_output_port(0), c->get_input_port(0)); });
  EXPECT_THAT(message,
              AllOf(HasSubstr("'c.u' (size 1)"), HasSubstr("already connected"), HasSubstr("a.y")));
}

TEST(DiagramBuilderTest, SizeMismatchNamesBothPortsAndSizes) {
  DiagramBuilder builder;
  auto* two = builder.AddNamedSystem<AddOne>("two", 2);
  auto* three = builder.AddNamedSystem<AddOne>("three", 3);
  const std::string message =
      LogicErrorOf([&] { builder.Connect(two->get_output_port(0), three->get_input_port(0)); });
  EXPECT_THAT(message, AllOf(HasSubstr("'two.y' (size 2)"), HasSubstr("'three.u' (size 3)"),
                             HasSubstr("sizes differ")));
}

TEST(DiagramBuilderTest, DuplicateNameIsRejected) {
  DiagramBuilder builder;
  builder.AddNamedSystem<AddOne>("same");
  const std::string message = LogicErrorOf([&] { builder.AddNamedSystem<AddOne>("same"); });
  EXPECT_THAT(message, AllOf(HasSubstr("'same'"), HasSubstr("unique")));
}

TEST(DiagramBuilderTest, UnconnectedInputFailsAtEvaluationWithItsName) {
  DiagramBuilder builder;
  auto* lonely = builder.AddNamedSystem<AddOne>("lonely", 2);
  builder.ExportOutput(lonely->get_output_port(0), "y");
  auto diagram = builder.Build();
  auto context = diagram->CreateDefaultContext();
  const std::string message = LogicErrorOf([&] { diagram->EvalOutput(*context, 0); });
  EXPECT_THAT(message, AllOf(HasSubstr("'lonely.u' (size 2)"), HasSubstr("not connected"),
                             HasSubstr("FixInputPort")));
}

TEST(DiagramBuilderTest, UnconnectedExportedInputNamesBothPorts) {
  DiagramBuilder builder;
  auto* add = builder.AddNamedSystem<AddOne>("add");
  builder.ExportInput(add->get_input_port(0), "command");
  builder.ExportOutput(add->get_output_port(0), "y");
  auto diagram = builder.Build("controller");
  auto context = diagram->CreateDefaultContext();
  const std::string message = LogicErrorOf([&] { diagram->EvalOutput(*context, 0); });
  EXPECT_THAT(message, AllOf(HasSubstr("add.u"), HasSubstr("controller.command"),
                             HasSubstr("not connected")));
}

TEST(DiagramBuilderTest, AlgebraicLoopIsPrinted) {
  DiagramBuilder builder;
  auto* a = builder.AddNamedSystem<AddOne>("a");
  auto* b = builder.AddNamedSystem<AddOne>("b");
  auto* c = builder.AddNamedSystem<AddOne>("c");
  builder.Connect(a->get_output_port(0), b->get_input_port(0));
  builder.Connect(b->get_output_port(0), c->get_input_port(0));
  builder.Connect(c->get_output_port(0), a->get_input_port(0));
  const std::string message = LogicErrorOf([&] { builder.Build(); });
  EXPECT_THAT(message, AllOf(HasSubstr("algebraic loop"), HasSubstr("a.y -> b.y -> c.y -> a.y")));
}

TEST(DiagramBuilderTest, FeedbackThroughStateIsNotALoop) {
  DiagramBuilder builder;
  auto* integrator = builder.AddNamedSystem<Integrator1>("integrator", 1.0);
  auto* add = builder.AddNamedSystem<AddOne>("add");
  builder.Connect(integrator->get_output_port(0), add->get_input_port(0));
  builder.Connect(add->get_output_port(0), integrator->get_input_port(0));
  EXPECT_NO_THROW(builder.Build());
}

TEST(DiagramBuilderTest, LoopThroughNestedDiagramFeedthroughIsFound) {
  DiagramBuilder inner_builder;
  auto* add = inner_builder.AddNamedSystem<AddOne>("add");
  inner_builder.ExportInput(add->get_input_port(0), "u");
  inner_builder.ExportOutput(add->get_output_port(0), "y");
  DiagramBuilder builder;
  auto* inner = builder.AddSystem(inner_builder.Build("inner"));
  auto* other = builder.AddNamedSystem<AddOne>("other");
  builder.Connect(inner->get_output_port(0), other->get_input_port(0));
  builder.Connect(other->get_output_port(0), inner->get_input_port(0));
  EXPECT_THAT(LogicErrorOf([&] { builder.Build(); }),
              AllOf(HasSubstr("algebraic loop"), HasSubstr("inner.y"), HasSubstr("other.y")));
}

TEST(DiagramBuilderTest, WrongContextIsRejected) {
  AddOne a, b;
  a.set_name("a");
  b.set_name("b");
  auto context = a.CreateDefaultContext();
  EXPECT_THAT(LogicErrorOf([&] { b.EvalOutput(*context, 0); }),
              AllOf(HasSubstr("system 'a'"), HasSubstr("system 'b'")));
}

TEST(DiagramBuilderTest, UnknownPortNameListsThePorts) {
  AddOne a;
  a.set_name("a");
  try {
    a.GetInputPort("torque");
    FAIL() << "no throw";
  } catch (const std::out_of_range& error) {
    EXPECT_THAT(error.what(), AllOf(HasSubstr("'torque'"), HasSubstr("'u' (1)")));
  }
}

}  // namespace
}  // namespace armguard::systems
