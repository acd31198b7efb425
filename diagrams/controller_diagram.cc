#include "armguard/diagrams/controller_diagram.h"

#include <stdexcept>

#include "armguard/diagrams/guard_bypass.h"
#include "armguard/systems/framework/diagram_builder.h"

namespace armguard::diagrams {
namespace {

using Vec2 = multibody::Vec2<double>;

}  // namespace

int ControllerStatisticsSize() { return safety::IntervalGuard::kStatisticsSize; }

std::unique_ptr<systems::Diagram> MakeControllerDiagram(const ControllerDiagramOptions& options) {
  multibody::Validate(options.arm);
  multibody::Validate(options.limits);
  controllers::Validate(options.gains);
  safety::GuardSettings guard_settings = options.guard;
  guard_settings.limits = options.limits;
  systems::DiagramBuilder builder;
  systems::LeafSystem* guard = nullptr;
  if (options.guard_enabled) {
    guard = builder.AddSystem(std::make_unique<safety::IntervalGuard>(
        options.arm, guard_settings, Vec2{options.initial_position[0], options.initial_position[1]},
        Vec2{options.initial_velocity[0], options.initial_velocity[1]}, options.guard_execution));
  } else {
    guard = builder.AddSystem(std::make_unique<GuardBypass>(ControllerStatisticsSize()));
  }
  guard->set_name("guard");
  auto* controller = builder.AddSystem(std::make_unique<controllers::ComputedTorqueController>(
      options.arm, options.nominal_payload, options.gains));
  builder.Connect(guard->GetOutputPort("desired"), controller->get_desired_input_port());
  builder.ExportInput(guard->GetInputPort("reference"), "reference");
  builder.ExportInput(guard->GetInputPort("reference_preview"), "reference_preview");
  if (options.guard_enabled &&
      options.guard_execution.scheduling != safety::GuardScheduling::kAtSample) {
    builder.ExportInput(guard->GetInputPort("reference_far_preview"), "reference_far_preview");
  }
  builder.ExportInput(controller->get_measured_input_port(), "measured");
  builder.ExportOutput(controller->get_torque_output_port(), "torque");
  builder.ExportOutput(guard->GetOutputPort("desired"), "desired");
  builder.ExportOutput(guard->GetOutputPort("mode"), "mode");
  builder.ExportOutput(guard->GetOutputPort("statistics"), "statistics");
  return builder.Build("controller");
}

const safety::IntervalGuard* GetGuard(const systems::Diagram& controller) {
  return dynamic_cast<const safety::IntervalGuard*>(&controller.GetSubsystemByName("guard"));
}

}  // namespace armguard::diagrams
