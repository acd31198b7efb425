// Our SUNDIALS 6 integrators and Simbody's own integrators (whose CPodes is
// built on the SUNDIALS 2.x code embedded in, and exported by, libSimTKmath)
// in one process (docs/platform.md item 2). armguard_systems links the static
// SUNDIALS archives and hides their symbols (-Wl,--exclude-libs,ALL); if it
// did not, one of the two would pick up the other's N_VNew_Serial & co. and
// break (our SUNLinSol_Dense returning NULL, or Simbody aborting).
//
// This file does not include Simbody headers: Simbody is reached through
// multibody/simbody_arm.h (pimpl), so no -UNDEBUG / C++17 special case is
// needed here (docs/platform.md item 1 applies to simbody_arm.cc only).

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/simbody_arm.h"
#include "armguard/systems/analysis/integrator.h"

namespace armguard::systems {
namespace {

using multibody::ArmModel;
using multibody::ArmParameters;
using multibody::SimbodyArm;
using multibody::SimbodyIntegratorKind;
using multibody::SimbodyRunResult;
using multibody::Vec2;

constexpr IntegratorKind kAllKinds[] = {IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                                        IntegratorKind::kArkodeDormandPrince};

ArmParameters TestArm() {
  ArmParameters p;
  p.links[0] = {2.0, 0.8, 0.35, 0.12};
  p.links[1] = {1.2, 0.6, 0.3, 0.05};
  p.gravity = 9.81;
  p.payload = 0.5;
  return p;
}

// A free swing under constant torques: violent enough to exercise the
// solvers, smooth enough that tight tolerances agree closely.
const Vec2<double> kQ0 = {0.3, -0.5};
const Vec2<double> kV0 = {1.0, -2.0};
const Vec2<double> kTau = {0.5, -0.2};
constexpr double kDuration = 2.0;

// The arm as an OdeSystem, with the closed-form model or Simbody's forward
// dynamics as the right-hand side. x = (q1, q2, v1, v2).
class ArmOde final : public OdeSystem {
 public:
  ArmOde(const ArmModel<double>& model, const SimbodyArm* simbody)
      : model_(model), simbody_(simbody) {}
  int state_size() const override { return 4; }
  void CalcDerivatives(double, const double* x, double* xdot) override {
    const Vec2<double> q{x[0], x[1]}, v{x[2], x[3]};
    const Vec2<double> a = simbody_ != nullptr ? simbody_->CalcForwardDynamics(q, v, kTau)
                                               : multibody::ForwardDynamics(model_, q, v, kTau);
    xdot[0] = v[0];
    xdot[1] = v[1];
    xdot[2] = a[0];
    xdot[3] = a[1];
  }

 private:
  ArmModel<double> model_;
  const SimbodyArm* simbody_;
};

std::array<double, 4> RunOurs(IntegratorKind kind, OdeSystem& ode, double tol) {
  IntegratorSettings settings;
  settings.rtol = tol;
  settings.atol = tol;
  auto integrator = MakeIntegrator(kind, settings);
  std::array<double, 4> x = {kQ0[0], kQ0[1], kV0[0], kV0[1]};
  integrator->Initialize(&ode, 0.0, x.data());
  while (!integrator->Step(kDuration, x.data()).reached_stop) {
  }
  return x;
}

double MaxDiff(const std::array<double, 4>& ours, const SimbodyRunResult& simbody) {
  const std::array<double, 4> theirs = {simbody.q[0], simbody.q[1], simbody.v[0], simbody.v[1]};
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(ours[i] - theirs[i]));
  return worst;
}

// Harmonic oscillator x'' = -x against cos / sin: a closed-form check that
// our solver still works after Simbody's integrators ran in this process.
double OscillatorError(IntegratorKind kind) {
  struct Oscillator final : OdeSystem {
    int state_size() const override { return 2; }
    void CalcDerivatives(double, const double* x, double* xdot) override {
      xdot[0] = x[1];
      xdot[1] = -x[0];
    }
  } oscillator;
  IntegratorSettings settings;
  settings.rtol = 1e-10;
  settings.atol = 1e-10;
  auto integrator = MakeIntegrator(kind, settings);
  std::array<double, 2> x = {1.0, 0.0};
  integrator->Initialize(&oscillator, 0.0, x.data());
  while (!integrator->Step(5.0, x.data()).reached_stop) {
  }
  return std::max(std::abs(x[0] - std::cos(5.0)), std::abs(x[1] + std::sin(5.0)));
}

// The conflict this file is about exists in this process (Simbody's
// embedded SUNDIALS 2.x is loaded and global), and libarmguard_systems does
// not add SUNDIALS 6 symbols to the global namespace.
TEST(IntegratorSimbodyTest, SundialsSymbolsHiddenInsideArmguardSystems) {
  const SimbodyArm arm(TestArm());  // make sure Simbody is really in use
  ASSERT_NE(dlsym(RTLD_DEFAULT, "N_VNew_Serial"), nullptr)
      << "Simbody's embedded SUNDIALS is not loaded: this test would prove nothing";

  Dl_info info{};
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&MakeIntegrator), &info), 0);
  const std::string library = info.dli_fname;
  ASSERT_NE(library.find("libarmguard_systems"), std::string::npos) << library;
  void* handle = dlopen(library.c_str(), RTLD_LAZY | RTLD_NOLOAD);
  ASSERT_NE(handle, nullptr) << dlerror();
  // dlsym on the handle searches the library and its own dependencies only.
  for (const char* symbol :
       {"CVodeCreate", "CVode", "ERKStepCreate", "ERKStepEvolve", "N_VNew_Serial", "SUNDenseMatrix",
        "SUNLinSol_Dense", "SUNNonlinSol_FixedPoint", "SUNContext_Create", "denseGETRF"}) {
    EXPECT_EQ(dlsym(handle, symbol), nullptr) << symbol << " is exported by " << library;
  }
  dlclose(handle);
}

// Ours, then Simbody's CPodes (SUNDIALS 2.x) and Runge-Kutta-Merson, then
// ours again, all in one process; each checked against the others and ours
// against a closed form. Tolerances / accuracy 1e-10: the bound 1e-6 on
// |q|, |v| differences leaves room for the solvers' differing error norms
// without hiding a broken solver (which would be off by O(1) or abort;
// linked without hidden symbols, cvode_bdf fails at SUNLinSol_Dense).
TEST(IntegratorSimbodyTest, OursAndSimbodysIntegratorsAgreeInOneProcess) {
  const ArmParameters parameters = TestArm();
  const SimbodyArm simbody(parameters);
  const ArmModel<double> model = multibody::MakeArmModel<double>(
      multibody::WithSlenderRodDefaults(parameters), parameters.payload);
  ArmOde closed_form(model, nullptr);

  std::array<std::array<double, 4>, 3> ours_before{};
  for (int k = 0; k < 3; ++k) {
    ours_before[k] = RunOurs(kAllKinds[k], closed_form, 1e-10);
    EXPECT_LT(OscillatorError(kAllKinds[k]), 1e-6) << ToString(kAllKinds[k]);
  }

  const SimbodyRunResult cpodes = simbody.SimulateWithSimbodyIntegrator(
      kQ0, kV0, kTau, kDuration, 1e-10, SimbodyIntegratorKind::kCPodes);
  const SimbodyRunResult merson = simbody.SimulateWithSimbodyIntegrator(
      kQ0, kV0, kTau, kDuration, 1e-10, SimbodyIntegratorKind::kRungeKuttaMerson);
  ASSERT_EQ(cpodes.time, kDuration);
  ASSERT_EQ(merson.time, kDuration);
  EXPECT_GT(cpodes.steps_taken, 10);
  const double simbody_pair = MaxDiff({cpodes.q[0], cpodes.q[1], cpodes.v[0], cpodes.v[1]}, merson);
  std::printf("[measure] Simbody CPodes vs RungeKuttaMerson (accuracy 1e-10): %.3g\n",
              simbody_pair);
  EXPECT_LT(simbody_pair, 1e-6);

  for (int k = 0; k < 3; ++k) {
    const IntegratorKind kind = kAllKinds[k];
    // Ours again, now after Simbody's CVODE 2.x ran, and with Simbody's
    // forward dynamics called from inside our SUNDIALS 6 callbacks.
    const std::array<double, 4> after = RunOurs(kind, closed_form, 1e-10);
    ArmOde through_simbody(model, &simbody);
    const std::array<double, 4> simbody_rhs = RunOurs(kind, through_simbody, 1e-10);
    EXPECT_LT(OscillatorError(kind), 1e-6) << ToString(kind);

    double repeat = 0.0;
    for (int i = 0; i < 4; ++i) repeat = std::max(repeat, std::abs(after[i] - ours_before[k][i]));
    EXPECT_EQ(repeat, 0.0) << ToString(kind) << ": same run, different answer";
    const double vs_cpodes = MaxDiff(after, cpodes);
    const double vs_merson = MaxDiff(after, merson);
    const double rhs_vs_cpodes = MaxDiff(simbody_rhs, cpodes);
    std::printf(
        "[measure] %s closed-form arm vs CPodes %.3g, vs Merson %.3g; "
        "%s on Simbody's dynamics vs CPodes %.3g\n",
        ToString(kind).c_str(), vs_cpodes, vs_merson, ToString(kind).c_str(), rhs_vs_cpodes);
    EXPECT_LT(vs_cpodes, 1e-6) << ToString(kind);
    EXPECT_LT(vs_merson, 1e-6) << ToString(kind);
    EXPECT_LT(rhs_vs_cpodes, 1e-6) << ToString(kind);
  }
}

}  // namespace
}  // namespace armguard::systems
