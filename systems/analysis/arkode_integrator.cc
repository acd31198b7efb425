#include "armguard/systems/analysis/arkode_integrator.h"

#include <arkode/arkode_erkstep.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "armguard/systems/analysis/sundials_core_internal.h"

namespace armguard::systems {

// The ARKODE ERKStep half of the shared SUNDIALS core
// (sundials_core_internal.h).
struct ArkodeIntegrator::Impl final : internal::SundialsCore {
  explicit Impl(const IntegratorSettings& settings) : SundialsCore("arkode_dp5", settings) {}
  ~Impl() override { Free(); }

  bool HasSolver() const override { return arkode_mem != nullptr; }

  void CreateSolver(double t0) override {
    arkode_mem = ERKStepCreate(&Derivatives, t0, y(), context());
    Require(arkode_mem != nullptr, "ERKStepCreate");
    // ARKODE sets its root-evaluation counter only in the first ERKStepEvolve.
    root_counter_stale = true;
    Check(ERKStepSetErrHandlerFn(arkode_mem, &ErrorHandler, this), "ERKStepSetErrHandlerFn");
    Check(ERKStepSetUserData(arkode_mem, this), "ERKStepSetUserData");
    Check(ERKStepSetTableNum(arkode_mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
    if (atol_per_state() != nullptr) {
      Check(ERKStepSVtolerances(arkode_mem, settings().rtol, atol_per_state()),
            "ERKStepSVtolerances");
    } else {
      Check(ERKStepSStolerances(arkode_mem, settings().rtol, settings().atol),
            "ERKStepSStolerances");
    }
    Check(ERKStepSetMaxNumSteps(arkode_mem, settings().max_steps_per_call),
          "ERKStepSetMaxNumSteps");
    // ARKODE reads 0 as "no limit"; so do we, and +inf as well.
    Check(
        ERKStepSetMaxStep(arkode_mem, std::isinf(settings().max_step) ? 0.0 : settings().max_step),
        "ERKStepSetMaxStep");
    if (num_roots() > 0) {
      Check(ERKStepRootInit(arkode_mem, num_roots(), &Roots), "ERKStepRootInit");
      Check(ERKStepSetRootDirection(arkode_mem, root_directions()), "ERKStepSetRootDirection");
      Check(ERKStepSetNoInactiveRootWarn(arkode_mem), "ERKStepSetNoInactiveRootWarn");
    }
  }

  void FreeSolver() override {
    if (arkode_mem != nullptr) ERKStepFree(&arkode_mem);
    arkode_mem = nullptr;
  }

  // ERKStepReset rather than ERKStepReInit: Reset keeps the step-size
  // history, so a restart every controller period costs about one step per
  // period instead of four (ReInit re-estimates h from scratch); the error
  // control is the same. A restart's step sequence therefore depends on what
  // came before. Reset keeps the counters (ReInit clears them); either way
  // the core measures them from their values right after the restart.
  void ResetSolver(double t0) override {
    Check(ERKStepReset(arkode_mem, t0, y()), "ERKStepReset");
    root_counter_stale = true;
  }

  IntegratorStatistics RawCounters() const override {
    IntegratorStatistics raw;
    long value = 0;
    if (ERKStepGetNumSteps(arkode_mem, &value) == ARK_SUCCESS) raw.steps = value;
    if (ERKStepGetNumRhsEvals(arkode_mem, &value) == ARK_SUCCESS) {
      raw.derivative_evaluations = value;
    }
    // ERKStepRootInit leaves the root-evaluation counter unset and
    // ERKStepReset/ReInit leave it as it was, until the next ERKStepEvolve
    // zeroes it and counts again.
    if (num_roots() > 0 && !root_counter_stale &&
        ERKStepGetNumGEvals(arkode_mem, &value) == ARK_SUCCESS) {
      raw.root_evaluations = value;
    }
    if (ERKStepGetNumErrTestFails(arkode_mem, &value) == ARK_SUCCESS) {
      raw.error_test_failures = value;
    }
    return raw;
  }

  long RawSteps() const override {
    long steps = 0;
    ERKStepGetNumSteps(arkode_mem, &steps);
    return steps;
  }

  double SolverTime() const override {
    double time = 0.0;
    ERKStepGetCurrentTime(arkode_mem, &time);
    return time;
  }

  void SetStopTime(double t_stop) override {
    Check(ERKStepSetStopTime(arkode_mem, t_stop), "ERKStepSetStopTime");
  }

  internal::SolverReturn Evolve(double t_stop, bool interpolate, double* t_returned) override {
    const int flag =
        ERKStepEvolve(arkode_mem, t_stop, y(), t_returned, interpolate ? ARK_NORMAL : ARK_ONE_STEP);
    root_counter_stale = false;
    // The solver may treat a failed callback as recoverable and retry with a
    // smaller step; an exception from the model must still reach the caller.
    if (flag < 0 || callback_failed()) Fail(flag, "ERKStepEvolve");
    if (flag == ARK_ROOT_RETURN) return internal::SolverReturn::kRoot;
    if (flag == ARK_TSTOP_RETURN) return internal::SolverReturn::kStopTime;
    return internal::SolverReturn::kStep;
  }

  void GetRootInfo(int* flags) override {
    Check(ERKStepGetRootInfo(arkode_mem, flags), "ERKStepGetRootInfo");
  }

  bool Interpolate(double t, N_Vector out) const override {
    return ERKStepGetDky(arkode_mem, t, 0, out) == ARK_SUCCESS;
  }

  std::string FlagName(int flag) const override {
    char* name = ERKStepGetReturnFlagName(flag);
    std::string text = name != nullptr ? name : "unknown flag";
    std::free(name);
    return text;
  }

  void* arkode_mem = nullptr;
  bool root_counter_stale = false;  // see RawCounters()
};

ArkodeIntegrator::ArkodeIntegrator(const IntegratorSettings& settings)
    : impl_(std::make_unique<Impl>(settings)) {}
ArkodeIntegrator::~ArkodeIntegrator() = default;

std::string ArkodeIntegrator::name() const { return impl_->name(); }
void ArkodeIntegrator::Initialize(OdeSystem* ode, double t0, const double* x0) {
  impl_->Initialize(ode, t0, x0);
}
void ArkodeIntegrator::Reinitialize(double t, const double* x) { impl_->Reinitialize(t, x); }
IntegratorStep ArkodeIntegrator::Step(double t_stop, double* x) { return impl_->Step(t_stop, x); }
void ArkodeIntegrator::GetRootFlags(int* flags) const { impl_->GetRootFlags(flags); }
void ArkodeIntegrator::CalcDenseState(double t, double* x) const { impl_->CalcDenseState(t, x); }
IntegratorStatistics ArkodeIntegrator::statistics() const { return impl_->Cumulative(); }

}  // namespace armguard::systems
