// The guarded arm: the paper's two-link arm is told to run past its joint
// limits, and the interval guard stops it in time.
//
//   +-----------+ stacked (6) +---------------------------+ torque (2) +---------+
//   | reference |------------>| controller subdiagram     |----------->| Simbody |
//   | (51)-(52) |------------>|  guard -> computed torque |<-----------|  plant  |
//   +-----------+ preview (6) +---------------------------+ state (4)  +---------+
//
// The reference gives (q, q', q'') now and one guard period T ahead (the
// guard plans toward where the reference will be). The controller
// subdiagram (diagrams/controller_diagram.h) is the library's: the same
// block runs on hardware (galil_swap.cc). The plant is the independent
// Simbody model, with hard stops at the limits and a witness function per
// limit that records every crossing in the plant's Context.
//
// The program runs the diagram twice: guard on, which must never cross a
// limit, and guard off, which must (otherwise the first check proves
// nothing). diagrams/simulation_diagram.h packages this diagram with a
// recorder and a run monitor: RunSimulation(PaperScenarioOptions(...)).
#include <cstdio>
#include <memory>
#include <vector>

#include "armguard/diagrams/controller_diagram.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/multibody/simbody_arm_plant.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/primitives/trajectory_source.h"

namespace ag = armguard;

// Builds the diagram, simulates `duration` s and returns the plant's record
// of limit crossings.
std::vector<ag::multibody::CollisionEvent> Run(bool guard_enabled, double duration) {
  const auto arm = ag::multibody::PaperArmParameters();
  const auto limits = ag::multibody::PaperArmLimits(ag::multibody::Capacity::kHigh);
  auto reference =
      std::make_shared<ag::systems::PiecewisePolynomial>(ag::systems::MakePaperReference());
  // The arm starts on the reference, moving: q = (-0.5, 0.4), q' = (2, 1.4).
  Eigen::VectorXd q0(2), v0(2);
  reference->Eval(0.0, 0, q0);
  reference->Eval(0.0, 1, v0);

  ag::diagrams::ControllerDiagramOptions control;
  control.arm = arm;        // the controller's model is exact here
  control.limits = limits;  // the guard plans inside these
  control.guard_enabled = guard_enabled;
  control.guard.period = 0.01;  // T
  control.guard.lambda = 0.5;   // smooth the velocity, (53)
  // The guard plans from its committed state: start it where the arm starts.
  control.initial_position = {q0[0], q0[1]};
  control.initial_velocity = {v0[0], v0[1]};

  ag::systems::DiagramBuilder builder;
  auto* source = builder.AddNamedSystem<ag::systems::TrajectorySource>("reference", reference,
                                                                       control.guard.period);
  auto* controller = builder.AddSystem(ag::diagrams::MakeControllerDiagram(control));
  auto* plant = builder.AddNamedSystem<ag::multibody::SimbodyArmPlant>("plant", arm, limits);
  builder.Connect(source->get_stacked_output(), controller->GetInputPort("reference"));
  builder.Connect(source->get_preview_output(), controller->GetInputPort("reference_preview"));
  builder.Connect(plant->get_state_output_port(), controller->GetInputPort("measured"));
  builder.Connect(controller->GetOutputPort("torque"), plant->get_torque_input_port());
  auto diagram = builder.Build(guard_enabled ? "guarded_arm" : "unguarded_arm");

  ag::systems::Simulator simulator(*diagram);
  // The plant's joint-limit witnesses and its saturation check see the
  // state at least every 1 ms, between the integrator's steps on its
  // interpolant: a crossing that returns within one step is still found.
  simulator.set_integrator(ag::systems::IntegratorKind::kCvodeBdf, {1e-8, 1e-10});
  simulator.set_check_interval(1e-3);
  auto& plant_context =
      diagram->GetMutableSubsystemContext(*plant, &simulator.get_mutable_context());
  plant->SetState(&plant_context, {q0[0], q0[1]}, {v0[0], v0[1]});
  simulator.AdvanceTo(duration);

  const auto& saturation = plant->GetSaturation(plant_context);
  std::printf("guard %-3s: %zu limit crossings; torque saturated at %ld and %ld of %ld checks\n",
              guard_enabled ? "on" : "off", plant->GetCollisions(plant_context).size(),
              saturation.saturated_checks[0], saturation.saturated_checks[1], saturation.checks);
  return plant->GetCollisions(plant_context);
}

int main() {
  // 4 s: the reference leaves the allowed region at 1.2 s (joint 2) and
  // 1.3 s (joint 1), and comes back at 2.8 s (joint 1) and 3.2 s (joint 2).
  const auto guarded = Run(true, 4.0);
  const auto unguarded = Run(false, 4.0);
  // The first crossing of each joint is its impact on the stop; the rest
  // are the bounces that follow.
  for (int joint = 0; joint < 2; ++joint) {
    for (const auto& crossing : unguarded) {
      if (crossing.joint != joint) continue;
      std::printf("  guard off: joint %d hits its %s stop at t = %.3f s at %.2f rad/s\n", joint + 1,
                  crossing.limit == ag::multibody::JointLimitSide::kUpper ? "upper" : "lower",
                  crossing.time, crossing.speed);
      break;
    }
  }
  if (!guarded.empty() || unguarded.empty()) {
    std::printf("FAILED: expected no crossing with the guard and some without it\n");
    return 1;
  }
  return 0;
}
