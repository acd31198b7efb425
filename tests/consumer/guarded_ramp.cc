// A consumer of an installed armguard: its own LeafSystem (a ramp reference
// that runs joint 1 past its limit), the guard + controller subdiagram, and
// the Simbody plant, wired in its own diagram. It also uses SUNDIALS' shared
// CVODE directly, which must not disturb armguard's (hidden) copy.
#include <cmath>
#include <cstdio>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <armguard/diagrams/controller_diagram.h>
#include <armguard/multibody/arm_presets.h>
#include <armguard/multibody/simbody_arm_plant.h>
#include <armguard/systems/analysis/simulator.h>
#include <armguard/systems/framework/diagram_builder.h>
#include <armguard/systems/framework/leaf_system.h>

namespace ag = armguard;

// q1 = 1.5 t (past the 2.09 rad limit at 1.4 s), q2 = 0; outputs (q, q', q'')
// now and one guard period ahead.
class RampReference final : public ag::systems::LeafSystem {
 public:
  explicit RampReference(double horizon) {
    for (const double ahead : {0.0, horizon}) {
      DeclareVectorOutputPort(
          ahead == 0.0 ? "stacked" : "preview", 6,
          [ahead](const ag::systems::Context& c, Eigen::VectorXd* y) {
            const double t = c.get_time() + ahead;
            *y << 1.5 * t, 0.0, 1.5, 0.0, 0.0, 0.0;
          },
          ag::systems::kNoInputs);
    }
  }
};

// y' = -y on [0, 1] with the consumer's own (shared) CVODE.
static int Decay(sunrealtype, N_Vector y, N_Vector ydot, void*) {
  NV_Ith_S(ydot, 0) = -NV_Ith_S(y, 0);
  return 0;
}

static double SolveWithOwnCvode() {
  SUNContext sun;
  SUNContext_Create(nullptr, &sun);
  N_Vector y = N_VNew_Serial(1, sun);
  NV_Ith_S(y, 0) = 1.0;
  void* cvode = CVodeCreate(CV_BDF, sun);
  CVodeInit(cvode, Decay, 0.0, y);
  CVodeSStolerances(cvode, 1e-10, 1e-12);
  SUNMatrix a = SUNDenseMatrix(1, 1, sun);
  SUNLinearSolver solver = SUNLinSol_Dense(y, a, sun);
  if (solver == nullptr) return -1.0;  // docs/platform.md item 2 would show here
  CVodeSetLinearSolver(cvode, solver, a);
  sunrealtype t = 0.0;
  CVode(cvode, 1.0, y, &t, CV_NORMAL);
  const double result = NV_Ith_S(y, 0);
  SUNLinSolFree(solver);
  SUNMatDestroy(a);
  N_VDestroy(y);
  CVodeFree(&cvode);
  SUNContext_Free(&sun);
  return result;
}

int main() {
  const double own = SolveWithOwnCvode();
  std::printf("own CVODE: y(1) = %.10f (exp(-1) = %.10f)\n", own, std::exp(-1.0));
  if (std::abs(own - std::exp(-1.0)) > 1e-7) return 1;

  const auto arm = ag::multibody::PaperArmParameters();
  const auto limits = ag::multibody::PaperArmLimits(ag::multibody::Capacity::kHigh);
  ag::diagrams::ControllerDiagramOptions control;
  control.arm = arm;
  control.limits = limits;
  control.guard.period = 0.01;

  ag::systems::DiagramBuilder builder;
  auto* reference = builder.AddNamedSystem<RampReference>("reference", control.guard.period);
  auto* controller = builder.AddSystem(ag::diagrams::MakeControllerDiagram(control));
  auto* plant = builder.AddNamedSystem<ag::multibody::SimbodyArmPlant>("plant", arm, limits);
  builder.Connect(reference->GetOutputPort("stacked"), controller->GetInputPort("reference"));
  builder.Connect(reference->GetOutputPort("preview"),
                  controller->GetInputPort("reference_preview"));
  builder.Connect(plant->get_state_output_port(), controller->GetInputPort("measured"));
  builder.Connect(controller->GetOutputPort("torque"), plant->get_torque_input_port());
  auto diagram = builder.Build("consumer");

  ag::systems::Simulator simulator(*diagram);
  simulator.set_integrator(ag::systems::IntegratorKind::kCvodeBdf, {1e-8, 1e-10, 1e-3, 1000000});
  simulator.AdvanceTo(3.0);
  const auto& plant_context = diagram->GetSubsystemContext(*plant, simulator.get_context());
  const auto q = plant_context.get_continuous_state();
  const auto collisions = plant->GetCollisions(plant_context).size();
  std::printf("q1(3) = %.4f rad (limit %.4f), collisions %zu, steps %ld\n", q[0],
              limits.position_upper[0], collisions, simulator.get_statistics().steps);
  return collisions == 0 && q[0] < limits.position_upper[0] ? 0 : 1;
}
