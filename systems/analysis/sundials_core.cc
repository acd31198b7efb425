#include "armguard/systems/analysis/sundials_core_internal.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace armguard::systems::internal {
namespace {

// CVODE's CV_TOO_CLOSE and ARKODE's ARK_TOO_CLOSE tests on a fresh start
// refuse tout - t0 below 2 * uround * max(|t0|, |tout|); this margin keeps
// us clear of them. Near t0 = 0 a gap below sqrt(DBL_MIN) fails too: the
// products of step and gap in their direction tests underflow to 0.
bool TooCloseToStart(double t0, double t_stop) {
  const double gap = t_stop - t0;
  return gap <= 4.0 * DBL_EPSILON * std::max(std::abs(t0), std::abs(t_stop)) ||
         gap < std::sqrt(DBL_MIN);
}

}  // namespace

std::string FormatDouble(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

SundialsCore::SundialsCore(std::string name, const IntegratorSettings& settings)
    : name_(std::move(name)), settings_(settings) {
  ValidateIntegratorSettings(settings);
}

SundialsCore::~SundialsCore() {
  // The subclass has freed its solver (Free()); what is left is ours.
  if (y_ != nullptr) N_VDestroy(y_);
  if (scratch_ != nullptr) N_VDestroy(scratch_);
  if (atol_per_state_ != nullptr) N_VDestroy(atol_per_state_);
  if (dense_ != nullptr) N_VDestroy(dense_);
  if (context_ != nullptr) SUNContext_Free(&context_);
}

void SundialsCore::Free() {
  FreeSolver();  // before the context it was made in
  if (y_ != nullptr) N_VDestroy(y_);
  if (scratch_ != nullptr) N_VDestroy(scratch_);
  if (atol_per_state_ != nullptr) N_VDestroy(atol_per_state_);
  if (dense_ != nullptr) N_VDestroy(dense_);
  if (context_ != nullptr) SUNContext_Free(&context_);
  y_ = nullptr;
  scratch_ = nullptr;
  atol_per_state_ = nullptr;
  dense_ = nullptr;
  context_ = nullptr;
}

void SundialsCore::Require(bool ok, const char* what) const {
  if (!ok) throw std::runtime_error(name_ + ": " + what + " failed");
}

void SundialsCore::RethrowCallbackException() {
  std::exception_ptr pending = callback_exception_;
  callback_exception_ = nullptr;
  std::rethrow_exception(pending);
}

void SundialsCore::Fail(int flag, const char* function) {
  if (callback_exception_ != nullptr) RethrowCallbackException();
  const double t_now = HasSolver() ? SolverTime() : t_;
  std::string message = name_ + ": " + function + " failed at t = " + FormatDouble(t_now) +
                        " with " + FlagName(flag) + " (" + std::to_string(flag) + ")";
  if (!solver_message_.empty()) message += ": " + solver_message_;
  solver_message_.clear();
  throw std::runtime_error(message);
}

int SundialsCore::Derivatives(sunrealtype time, N_Vector state, N_Vector derivatives, void* self) {
  auto* core = static_cast<SundialsCore*>(self);
  try {
    core->ode_->CalcDerivatives(time, N_VGetArrayPointer(state), N_VGetArrayPointer(derivatives));
    return 0;
  } catch (...) {
    // Exceptions must not unwind through the solver's C frames.
    core->callback_exception_ = std::current_exception();
    return -1;  // unrecoverable
  }
}

int SundialsCore::Roots(sunrealtype time, N_Vector state, sunrealtype* g, void* self) {
  auto* core = static_cast<SundialsCore*>(self);
  try {
    core->ode_->CalcRoots(time, N_VGetArrayPointer(state), g);
    return 0;
  } catch (...) {
    core->callback_exception_ = std::current_exception();
    return -1;
  }
}

void SundialsCore::ErrorHandler(int error_code, const char* module, const char* function,
                                char* message, void* self) {
  auto* core = static_cast<SundialsCore*>(self);
  std::string text = std::string(module) + " " + function + ": " + message;
  // Warnings have positive codes (CV_WARNING, ARK_WARNING), errors negative.
  if (error_code > 0) {
    core->solver_warning_ = std::move(text);
  } else {
    core->solver_message_ = std::move(text);
  }
}

IntegratorStatistics SundialsCore::Cumulative() const {
  IntegratorStatistics result = banked_;
  if (!HasSolver()) return result;
  const IntegratorStatistics raw = RawCounters();
  result.steps += raw.steps - raw_at_restart_.steps;
  result.derivative_evaluations +=
      raw.derivative_evaluations - raw_at_restart_.derivative_evaluations;
  result.root_evaluations += raw.root_evaluations - raw_at_restart_.root_evaluations;
  result.error_test_failures += raw.error_test_failures - raw_at_restart_.error_test_failures;
  return result;
}

void SundialsCore::Restart(double t0, const double* x0, bool count_reinitialization) {
  banked_ = Cumulative();
  if (count_reinitialization) ++banked_.reinitializations;
  std::copy(x0, x0 + state_size_, N_VGetArrayPointer(y_));
  ResetSolver(t0);
  raw_at_restart_ = RawCounters();
  t_ = t0;
  step_start_ = t0;
  std::fill(root_flags_.begin(), root_flags_.end(), 0);
}

void SundialsCore::Initialize(OdeSystem* ode, double t0, const double* x0) {
  if (ode == nullptr) throw std::invalid_argument(name_ + ": Initialize() got a null OdeSystem");
  const int n = ode->state_size();
  if (n < 1) {
    throw std::invalid_argument(name_ + ": state_size() is " + std::to_string(n) +
                                ", must be >= 1");
  }
  const int roots = ode->num_roots();
  if (roots < 0) {
    throw std::invalid_argument(name_ + ": num_roots() is " + std::to_string(roots) +
                                ", must be >= 0");
  }
  std::vector<int> directions(roots);
  for (int i = 0; i < roots; ++i) {
    directions[i] = ode->root_direction(i);
    if (directions[i] < -1 || directions[i] > 1) {
      throw std::invalid_argument(name_ + ": root_direction(" + std::to_string(i) + ") is " +
                                  std::to_string(directions[i]) + ", accepted: -1, 0 or +1");
    }
  }
  if (!std::isfinite(t0)) {
    throw std::invalid_argument(name_ + ": initial time t0 = " + FormatDouble(t0) +
                                " is not finite");
  }
  // The constructor checked the entries; their number needs the system.
  ValidateIntegratorSettings(settings_, n);

  Free();
  ode_ = ode;
  state_size_ = n;
  num_roots_ = roots;
  root_directions_ = std::move(directions);
  root_flags_.assign(roots, 0);
  banked_ = IntegratorStatistics{};
  raw_at_restart_ = IntegratorStatistics{};
  callback_exception_ = nullptr;
  solver_message_.clear();
  solver_warning_.clear();
  t_ = t0;
  step_start_ = t0;
  last_step_hopped_ = false;
  current_stop_ = t0;
  steps_toward_stop_ = 0;
  try {
    Require(SUNContext_Create(nullptr, &context_) == 0, "SUNContext_Create");
    y_ = N_VNew_Serial(n, context_);
    scratch_ = N_VNew_Serial(n, context_);
    dense_ = N_VNew_Serial(n, context_);
    Require(y_ != nullptr && scratch_ != nullptr && dense_ != nullptr, "N_VNew_Serial");
    std::copy(x0, x0 + n, N_VGetArrayPointer(y_));
    if (!settings_.atol_per_state.empty()) {
      // Made here, once: Step() and Reinitialize() must not allocate, and
      // the solvers keep the tolerances across their restarts.
      atol_per_state_ = N_VNew_Serial(n, context_);
      Require(atol_per_state_ != nullptr, "N_VNew_Serial");
      std::copy(settings_.atol_per_state.begin(), settings_.atol_per_state.end(),
                N_VGetArrayPointer(atol_per_state_));
    }
    CreateSolver(t0);
  } catch (...) {
    Free();
    throw;
  }
  raw_at_restart_ = RawCounters();
}

void SundialsCore::Reinitialize(double t, const double* x) {
  if (!HasSolver()) throw std::logic_error(name_ + ": Reinitialize() called before Initialize()");
  if (!std::isfinite(t)) {
    throw std::invalid_argument(name_ + ": Reinitialize() time t = " + FormatDouble(t) +
                                " is not finite");
  }
  Restart(t, x, /*count_reinitialization=*/true);
  current_stop_ = t;
  steps_toward_stop_ = 0;
}

IntegratorStep SundialsCore::Step(double t_stop, double* x) {
  if (!HasSolver()) throw std::logic_error(name_ + ": Step() called before Initialize()");
  const double* y = N_VGetArrayPointer(y_);
  IntegratorStep result;
  if (!(t_stop >= t_) || std::isinf(t_stop)) {
    throw std::invalid_argument(name_ + ": Step() stop time t_stop = " + FormatDouble(t_stop) +
                                " must be finite and >= the current time " + FormatDouble(t_));
  }
  std::fill(root_flags_.begin(), root_flags_.end(), 0);
  step_start_ = t_;
  last_step_hopped_ = false;
  if (t_stop == t_) {
    std::copy(y, y + state_size_, x);
    result.time = t_;
    result.reached_stop = true;
    return result;
  }
  if (t_stop != current_stop_) {
    current_stop_ = t_stop;
    steps_toward_stop_ = 0;
  }

  const long steps_before = RawSteps();
  if (steps_before == raw_at_restart_.steps && TooCloseToStart(t_, t_stop)) {
    // Cross a few-ulp gap with explicit Euler (error ~ ulp * |f|) and restart
    // the solver on the far side.
    if (Derivatives(t_, y_, scratch_, this) != 0) RethrowCallbackException();
    ++banked_.derivative_evaluations;
    const double* f = N_VGetArrayPointer(scratch_);
    const double dt = t_stop - t_;
    for (int i = 0; i < state_size_; ++i) x[i] = y[i] + dt * f[i];
    Restart(t_stop, x, /*count_reinitialization=*/false);
    step_start_ = t_stop - dt;
    last_step_hopped_ = true;
    result.time = t_stop;
    result.reached_stop = true;
    return result;
  }

  // After a root return the solver may already stand past t_stop; it then
  // looks for roots up to t_stop and interpolates, without a new step.
  const bool interpolate = t_stop < SolverTime();
  // Every call: the stop time switches itself off once reached.
  if (!interpolate) SetStopTime(t_stop);
  double t_returned = t_;
  const SolverReturn returned = Evolve(t_stop, interpolate, &t_returned);
  steps_toward_stop_ += RawSteps() - steps_before;

  if (returned == SolverReturn::kRoot) {
    result.root_found = true;
    GetRootInfo(root_flags_.data());
    result.time = t_returned;
  } else if (returned == SolverReturn::kStopTime || interpolate) {
    result.time = t_stop;
  } else {
    result.time = t_returned;
  }
  result.reached_stop = result.time == t_stop;
  if (!result.reached_stop && !result.root_found && !(result.time > t_)) {
    // The step size fell below the resolution of t (t + h == t): the
    // solution is probably singular here. The solver would keep trying.
    std::string message = name_ + ": no progress at t = " + FormatDouble(t_) +
                          " (step size below the resolution of t)";
    if (!solver_warning_.empty()) message += ": " + solver_warning_;
    throw std::runtime_error(message);
  }
  t_ = result.time;
  std::copy(y, y + state_size_, x);
  if (!result.reached_stop && steps_toward_stop_ >= settings_.max_steps_per_call) {
    throw std::runtime_error(
        name_ + ": too much work: " + std::to_string(steps_toward_stop_) +
        " steps toward t_stop = " + FormatDouble(t_stop) +
        " without reaching it, stopped at t = " + FormatDouble(t_) +
        " (max_steps_per_call = " + std::to_string(settings_.max_steps_per_call) + ")");
  }
  return result;
}

void SundialsCore::CalcDenseState(double t, double* x) const {
  if (!HasSolver()) throw std::logic_error(name_ + ": CalcDenseState() called before Initialize()");
  if (!(t >= step_start_ && t <= t_)) {
    throw std::invalid_argument(name_ + ": CalcDenseState() at t = " + FormatDouble(t) +
                                " outside the last step [" + FormatDouble(step_start_) + ", " +
                                FormatDouble(t_) + "]");
  }
  const double* y = N_VGetArrayPointer(y_);
  // A few-ulp gap crossed by explicit Euler: the step's end is the state at
  // every t of it to within ulp * |f|, the accuracy of the hop itself.
  if (last_step_hopped_ || t == t_) {
    std::copy(y, y + state_size_, x);
    return;
  }
  if (!Interpolate(t, dense_)) {
    throw std::logic_error(
        name_ + ": the solver's interpolant does not reach t = " + FormatDouble(t) +
        " (last step [" + FormatDouble(step_start_) + ", " + FormatDouble(t_) + "])");
  }
  const double* interpolated = N_VGetArrayPointer(dense_);
  std::copy(interpolated, interpolated + state_size_, x);
}

void SundialsCore::GetRootFlags(int* flags) const {
  std::copy(root_flags_.begin(), root_flags_.end(), flags);
}

}  // namespace armguard::systems::internal
