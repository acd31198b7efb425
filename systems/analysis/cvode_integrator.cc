#include "armguard/systems/analysis/cvode_integrator.h"

#include <cvode/cvode.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "armguard/systems/analysis/sundials_core_internal.h"

namespace armguard::systems {

// The CVODE half of the shared SUNDIALS core (sundials_core_internal.h).
struct CvodeIntegrator::Impl final : internal::SundialsCore {
  Impl(Method method_in, const IntegratorSettings& settings)
      : SundialsCore(method_in == Method::kBdf ? "cvode_bdf" : "cvode_adams", settings),
        method(method_in) {}
  ~Impl() override { Free(); }

  bool HasSolver() const override { return cvode_mem != nullptr; }

  void CreateSolver(double t0) override {
    cvode_mem = CVodeCreate(method == Method::kBdf ? CV_BDF : CV_ADAMS, context());
    Require(cvode_mem != nullptr, "CVodeCreate");
    restart_step = 0.0;
    watching_first_step = true;
    // The handler first, so that every later failure carries CVODE's text.
    Check(CVodeSetErrHandlerFn(cvode_mem, &ErrorHandler, this), "CVodeSetErrHandlerFn");
    Check(CVodeInit(cvode_mem, &Derivatives, t0, y()), "CVodeInit");
    Check(CVodeSetUserData(cvode_mem, this), "CVodeSetUserData");
    if (atol_per_state() != nullptr) {
      Check(CVodeSVtolerances(cvode_mem, settings().rtol, atol_per_state()), "CVodeSVtolerances");
    } else {
      Check(CVodeSStolerances(cvode_mem, settings().rtol, settings().atol), "CVodeSStolerances");
    }
    Check(CVodeSetMaxNumSteps(cvode_mem, settings().max_steps_per_call), "CVodeSetMaxNumSteps");
    // CVODE reads 0 as "no limit"; so do we, and +inf as well.
    Check(CVodeSetMaxStep(cvode_mem, std::isinf(settings().max_step) ? 0.0 : settings().max_step),
          "CVodeSetMaxStep");
    const int n = static_cast<int>(N_VGetLength(y()));
    if (method == Method::kBdf) {
      matrix = SUNDenseMatrix(n, n, context());
      Require(matrix != nullptr, "SUNDenseMatrix");
      linear_solver = SUNLinSol_Dense(y(), matrix, context());
      Require(linear_solver != nullptr, "SUNLinSol_Dense");
      // No Jacobian function: CVODE's difference quotients.
      Check(CVodeSetLinearSolver(cvode_mem, linear_solver, matrix), "CVodeSetLinearSolver");
    } else {
      nonlinear_solver = SUNNonlinSol_FixedPoint(y(), 0, context());
      Require(nonlinear_solver != nullptr, "SUNNonlinSol_FixedPoint");
      Check(CVodeSetNonlinearSolver(cvode_mem, nonlinear_solver), "CVodeSetNonlinearSolver");
    }
    if (num_roots() > 0) {
      Check(CVodeRootInit(cvode_mem, num_roots(), &Roots), "CVodeRootInit");
      Check(CVodeSetRootDirection(cvode_mem, root_directions()), "CVodeSetRootDirection");
      // A root function that is zero at a restart (a ball reset onto the
      // floor) is expected, not worth a warning.
      Check(CVodeSetNoInactiveRootWarn(cvode_mem), "CVodeSetNoInactiveRootWarn");
    }
  }

  void FreeSolver() override {
    if (cvode_mem != nullptr) CVodeFree(&cvode_mem);
    if (linear_solver != nullptr) SUNLinSolFree(linear_solver);
    if (nonlinear_solver != nullptr) SUNNonlinSolFree(nonlinear_solver);
    if (matrix != nullptr) SUNMatDestroy(matrix);
    cvode_mem = nullptr;
    linear_solver = nullptr;
    nonlinear_solver = nullptr;
    matrix = nullptr;
  }

  // CVodeReInit resets CVODE's counters: the core banks them before. It
  // also forgets the step size, and CVODE's estimate of a first step (from
  // a difference quotient of f, and safe for order 1 by a wide margin) is
  // far below what the error test accepts on this kind of restart: 8e-7 s
  // where 1 ms passed, on the paper's run, at every guard sample. So a
  // restart begins with the step the error control chose after the
  // previous restart's first step (unless that first step failed an error
  // test, then CVODE estimates again). Like ARKODE's Reset, this makes a
  // restart's steps depend on the past; the error control is the same.
  void ResetSolver(double t0) override {
    Check(CVodeReInit(cvode_mem, t0, y()), "CVodeReInit");
    Check(CVodeSetInitStep(cvode_mem, restart_step), "CVodeSetInitStep");  // 0: estimate
    restart_step = 0.0;
    watching_first_step = true;
  }

  // After the first step since the start or a restart (CVodeReInit zeroes
  // the counters): the step the error control picked next, unless an error
  // test failed or the step ended at the stop time or a root.
  void RememberRestartStep(int flag) {
    watching_first_step = false;
    long failures = 0;
    double next = 0.0;
    if (flag == CV_SUCCESS && CVodeGetNumErrTestFails(cvode_mem, &failures) == CV_SUCCESS &&
        failures == 0 && CVodeGetCurrentStep(cvode_mem, &next) == CV_SUCCESS && next > 0.0) {
      restart_step = next;
    }
  }

  IntegratorStatistics RawCounters() const override {
    IntegratorStatistics raw;
    long value = 0;
    if (CVodeGetNumSteps(cvode_mem, &value) == CV_SUCCESS) raw.steps = value;
    if (CVodeGetNumRhsEvals(cvode_mem, &value) == CV_SUCCESS) raw.derivative_evaluations = value;
    // The difference-quotient Jacobian's evaluations count too. CVodeReInit
    // leaves the linear solver's counters as they were; CVODE zeroes them
    // in the first step after it. Until then they count the past, which the
    // core has banked already.
    if (method == Method::kBdf && !watching_first_step &&
        CVodeGetNumLinRhsEvals(cvode_mem, &value) == CV_SUCCESS) {
      raw.derivative_evaluations += value;
    }
    if (num_roots() > 0 && CVodeGetNumGEvals(cvode_mem, &value) == CV_SUCCESS) {
      raw.root_evaluations = value;
    }
    if (CVodeGetNumErrTestFails(cvode_mem, &value) == CV_SUCCESS) {
      raw.error_test_failures = value;
    }
    return raw;
  }

  long RawSteps() const override {
    long steps = 0;
    CVodeGetNumSteps(cvode_mem, &steps);
    return steps;
  }

  double SolverTime() const override {
    double time = 0.0;
    CVodeGetCurrentTime(cvode_mem, &time);
    return time;
  }

  void SetStopTime(double t_stop) override {
    Check(CVodeSetStopTime(cvode_mem, t_stop), "CVodeSetStopTime");
  }

  internal::SolverReturn Evolve(double t_stop, bool interpolate, double* t_returned) override {
    const int flag =
        CVode(cvode_mem, t_stop, y(), t_returned, interpolate ? CV_NORMAL : CV_ONE_STEP);
    // The solver may treat a failed callback as recoverable and retry with a
    // smaller step; an exception from the model must still reach the caller.
    if (flag < 0 || callback_failed()) Fail(flag, "CVode");
    if (watching_first_step && !interpolate) RememberRestartStep(flag);
    if (flag == CV_ROOT_RETURN) return internal::SolverReturn::kRoot;
    if (flag == CV_TSTOP_RETURN) return internal::SolverReturn::kStopTime;
    return internal::SolverReturn::kStep;
  }

  void GetRootInfo(int* flags) override {
    Check(CVodeGetRootInfo(cvode_mem, flags), "CVodeGetRootInfo");
  }

  bool Interpolate(double t, N_Vector out) const override {
    return CVodeGetDky(cvode_mem, t, 0, out) == CV_SUCCESS;
  }

  std::string FlagName(int flag) const override {
    char* name = CVodeGetReturnFlagName(flag);
    std::string text = name != nullptr ? name : "unknown flag";
    std::free(name);
    return text;
  }

  const Method method;
  void* cvode_mem = nullptr;
  double restart_step = 0.0;         // CVodeSetInitStep at the next restart
  bool watching_first_step = false;  // no step since the last restart yet
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  SUNNonlinearSolver nonlinear_solver = nullptr;
};

CvodeIntegrator::CvodeIntegrator(Method method, const IntegratorSettings& settings)
    : impl_(std::make_unique<Impl>(method, settings)) {}
CvodeIntegrator::~CvodeIntegrator() = default;

std::string CvodeIntegrator::name() const { return impl_->name(); }
void CvodeIntegrator::Initialize(OdeSystem* ode, double t0, const double* x0) {
  impl_->Initialize(ode, t0, x0);
}
void CvodeIntegrator::Reinitialize(double t, const double* x) { impl_->Reinitialize(t, x); }
IntegratorStep CvodeIntegrator::Step(double t_stop, double* x) { return impl_->Step(t_stop, x); }
void CvodeIntegrator::GetRootFlags(int* flags) const { impl_->GetRootFlags(flags); }
void CvodeIntegrator::CalcDenseState(double t, double* x) const { impl_->CalcDenseState(t, x); }
IntegratorStatistics CvodeIntegrator::statistics() const { return impl_->Cumulative(); }

}  // namespace armguard::systems
