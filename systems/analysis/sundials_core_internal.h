#pragma once
/// @file
/// Internal (not installed): what the CVODE and ARKODE integrators share.
/// SundialsCore owns the SUNDIALS context and state vectors, the OdeSystem's
/// callbacks (which must not let exceptions unwind through C frames), the
/// root bookkeeping, statistics banked across restarts, and the whole Step()
/// contract of cvode_integrator.h / arkode_integrator.h; a subclass supplies
/// the solver (its memory, settings, counters and one step).

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <exception>
#include <string>
#include <vector>

#include "armguard/systems/analysis/integrator.h"

namespace armguard::systems::internal {

/// "%.17g": times in messages round-trip.
std::string FormatDouble(double value);

/// How one solver call returned (failures throw).
enum class SolverReturn { kStep, kRoot, kStopTime };

class SundialsCore {
 public:
  SundialsCore(std::string name, const IntegratorSettings& settings);
  virtual ~SundialsCore();
  SundialsCore(const SundialsCore&) = delete;
  SundialsCore& operator=(const SundialsCore&) = delete;

  /// The Integrator operations (see integrator.h and the public headers).
  void Initialize(OdeSystem* ode, double t0, const double* x0);
  void Reinitialize(double t, const double* x);
  IntegratorStep Step(double t_stop, double* x);
  void GetRootFlags(int* flags) const;
  void CalcDenseState(double t, double* x) const;
  IntegratorStatistics Cumulative() const;
  const std::string& name() const { return name_; }

 protected:
  // ---- the solver half -----------------------------------------------------
  virtual bool HasSolver() const = 0;
  /// Creates the solver at (t0, y()) with settings(), the callbacks below
  /// (user data `this`) and, when num_roots() > 0, the root functions with
  /// root_directions(). The tolerances are rtol with atol_per_state() when
  /// that is not null (the solver's SV function), else with atol (SS).
  /// Report failures with Check() or Require().
  virtual void CreateSolver(double t0) = 0;
  /// Frees what CreateSolver() made (safe to call twice). A subclass's
  /// destructor must call Free(): the base's cannot reach it.
  virtual void FreeSolver() = 0;
  /// Restarts the solver at (t0, y()).
  virtual void ResetSolver(double t0) = 0;
  /// The solver's counters as they stand (root_evaluations 0 when unknown).
  virtual IntegratorStatistics RawCounters() const = 0;
  /// RawCounters().steps alone: Step() reads it twice per step, and the
  /// other counters cost five more calls into the solver each time.
  virtual long RawSteps() const = 0;
  virtual double SolverTime() const = 0;
  virtual void SetStopTime(double t_stop) = 0;
  /// One internal step towards t_stop, or (interpolate) the solution at
  /// t_stop from the interpolant, looking for roots up to it; into y().
  /// Failures go through Fail().
  virtual SolverReturn Evolve(double t_stop, bool interpolate, double* t_returned) = 0;
  virtual void GetRootInfo(int* flags) = 0;
  /// The solution at t within the solver's last internal step into `out`
  /// (the solver's GetDky with k = 0); false when t is outside it.
  virtual bool Interpolate(double t, N_Vector out) const = 0;
  /// The solver's name of a return flag (e.g. "CV_TOO_MUCH_WORK").
  virtual std::string FlagName(int flag) const = 0;

  // ---- for the subclass ------------------------------------------------------
  static int Derivatives(sunrealtype time, N_Vector state, N_Vector derivatives, void* self);
  static int Roots(sunrealtype time, N_Vector state, sunrealtype* g, void* self);
  /// Keeps SUNDIALS quiet on stderr; the text reaches the caller in the
  /// exception (errors) or the no-progress report (the last warning).
  static void ErrorHandler(int error_code, const char* module, const char* function, char* message,
                           void* self);
  /// Throws for a failed solver call: the integrator, the time, the flag's
  /// name and the solver's message; an exception the OdeSystem threw inside a
  /// callback is rethrown as it was.
  [[noreturn]] void Fail(int flag, const char* function);
  void Check(int flag, const char* function) {
    if (flag < 0) Fail(flag, function);
  }
  void Require(bool ok, const char* what) const;
  /// True when an OdeSystem callback threw (the solver may have retried).
  bool callback_failed() const { return callback_exception_ != nullptr; }
  void Free();

  const IntegratorSettings& settings() const { return settings_; }
  SUNContext context() const { return context_; }
  N_Vector y() const { return y_; }
  /// settings().atol_per_state as a vector made at Initialize(); null when
  /// that is empty (one atol for every state).
  N_Vector atol_per_state() const { return atol_per_state_; }
  int num_roots() const { return num_roots_; }
  int* root_directions() { return root_directions_.data(); }

 private:
  void Restart(double t0, const double* x0, bool count_reinitialization);
  [[noreturn]] void RethrowCallbackException();

  const std::string name_;
  const IntegratorSettings settings_;
  OdeSystem* ode_ = nullptr;
  int state_size_ = 0;
  int num_roots_ = 0;
  SUNContext context_ = nullptr;
  N_Vector y_ = nullptr;               // state at the last returned time
  N_Vector scratch_ = nullptr;         // derivatives for the tiny Euler step
  N_Vector atol_per_state_ = nullptr;  // settings_.atol_per_state, or null
  N_Vector dense_ = nullptr;           // CalcDenseState()'s interpolated state
  double step_start_ = 0.0;            // the time the last Step() started from
  bool last_step_hopped_ = false;      // it crossed a tiny gap by explicit Euler
  std::vector<int> root_directions_;
  std::vector<int> root_flags_;
  double t_ = 0.0;  // last returned time
  double current_stop_ = 0.0;
  long steps_toward_stop_ = 0;
  std::exception_ptr callback_exception_;
  std::string solver_message_;
  std::string solver_warning_;           // the last one, for a stalled step's report
  IntegratorStatistics banked_;          // totals up to the last restart
  IntegratorStatistics raw_at_restart_;  // the solver's counters right after it
};

}  // namespace armguard::systems::internal
