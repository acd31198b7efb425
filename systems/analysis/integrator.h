#pragma once
/// @file
/// The integrator interface the Simulator drives: an error-controlled,
/// variable-step solver for x' = f(t, x) with optional root (witness)
/// functions g(t, x), stepping "no further than" a stop time.

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace armguard::systems {

/// The ODE and its root functions, as the integrator sees them. The
/// Simulator implements this on top of a System and its Context.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  /// Number of continuous states (>= 1).
  virtual int state_size() const = 0;
  /// xdot = f(t, x). Called many times per step; must not allocate.
  virtual void CalcDerivatives(double t, const double* x, double* xdot) = 0;
  /// Number of scalar root functions (witness functions); 0 for none.
  virtual int num_roots() const { return 0; }
  /// g = g(t, x), one value per root function.
  virtual void CalcRoots(double /*t*/, const double* /*x*/, double* /*g*/) {}
  /// Crossing direction that triggers root i: +1 rising (negative to
  /// positive), -1 falling, 0 either.
  virtual int root_direction(int /*i*/) const { return 0; }
};

/// Which solver. Names are stable (they appear in scenario files).
enum class IntegratorKind {
  kCvodeBdf,            ///< CVODE, BDF with dense Newton (stiff problems).
  kCvodeAdams,          ///< CVODE, Adams-Moulton with fixed-point iteration.
  kArkodeDormandPrince  ///< ARKODE ERKStep, Dormand-Prince 5(4).
};

/// Every kind, in the order their names are listed to users.
inline constexpr std::array<IntegratorKind, 3> kIntegratorKinds = {
    IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams, IntegratorKind::kArkodeDormandPrince};

/// Settings shared by every integrator. The error test on state i compares
/// the local error estimate with rtol * |x_i| + atol_i, where atol_i is
/// atol_per_state[i] when that vector is given and atol otherwise.
struct IntegratorSettings {
  double rtol = 1e-8;     ///< relative tolerance (> 0)
  double atol = 1e-10;    ///< absolute tolerance of every state (> 0)
  double max_step = 0.0;  ///< largest step, 0 = unlimited
  /// Most internal steps taken toward one stop time (over successive Step()
  /// calls with the same t_stop) before failing with "too much work";
  /// also passed to CVodeSetMaxNumSteps (docs/platform.md item 5).
  long max_steps_per_call = 1000000;
  /// One absolute tolerance per continuous state, in the order of the state
  /// vector (a Diagram's: its subsystems' states in the order they were
  /// added), each finite and > 0: for states whose scales differ by orders of
  /// magnitude, where one atol is too loose for the small ones or needlessly
  /// tight for the large ones. Empty (the default): `atol` for every state.
  /// When given it replaces `atol`, and its size must equal the state size
  /// (checked where that is known: Simulator::set_integrator() and
  /// Integrator::Initialize()). Last here so that positional initializers
  /// of the fields above keep their meaning; "= {}" so that those
  /// initializers draw no -Wmissing-field-initializers.
  std::vector<double> atol_per_state = {};
};

/// Cumulative counters; they survive Reinitialize().
struct IntegratorStatistics {
  long steps = 0;                   ///< internal steps taken
  long derivative_evaluations = 0;  ///< calls of OdeSystem::CalcDerivatives
  long root_evaluations = 0;        ///< calls of OdeSystem::CalcRoots
  long error_test_failures = 0;     ///< steps rejected by the error test
  long reinitializations = 0;       ///< Reinitialize() calls
};

/// Outcome of one call to Step().
struct IntegratorStep {
  double time = 0.0;          ///< time reached (<= the stop time asked for)
  bool root_found = false;    ///< a root function crossed at `time`
  bool reached_stop = false;  ///< time == the stop time asked for
};

/// One solver instance, bound to one OdeSystem.
class Integrator {
 public:
  virtual ~Integrator() = default;

  /// Allocates the solver for `ode` with state x0 at t0. May allocate.
  /// Throws std::invalid_argument when settings' atol_per_state is given
  /// with a size other than ode->state_size().
  virtual void Initialize(OdeSystem* ode, double t0, const double* x0) = 0;
  /// Restarts from (t, x) after a discontinuity (a discrete update or a
  /// state reset by an event). Does not allocate.
  virtual void Reinitialize(double t, const double* x) = 0;
  /// Takes one internal step toward t_stop, never past it, and writes the
  /// state at the returned time into x. Throws std::runtime_error with the
  /// solver's message on failure.
  virtual IntegratorStep Step(double t_stop, double* x) = 0;
  /// After a Step() that found a root: flags[i] is +1 / -1 when root i
  /// crossed rising / falling, 0 when it did not.
  virtual void GetRootFlags(int* flags) const = 0;
  /// After a Step() from time t_a that returned t_b: the solution at t in
  /// [t_a, t_b] into x, from the solver's interpolant (its dense output,
  /// accurate to the integration tolerance like the step's end). Throws
  /// std::invalid_argument for t outside the last step. Does not allocate.
  virtual void CalcDenseState(double t, double* x) const = 0;

  /// Counters since construction (they survive Reinitialize()).
  virtual IntegratorStatistics statistics() const = 0;
  /// The solver's name, e.g. "cvode_bdf" (as ToString(IntegratorKind)).
  virtual std::string name() const = 0;
};

/// Throws std::invalid_argument naming the setting, its value and the accepted
/// range unless rtol, atol and every entry of atol_per_state (named with its
/// index) are finite and > 0, max_step >= 0 (0 or +inf mean unlimited) and
/// max_steps_per_call > 0. Every integrator's constructor calls it; the
/// Simulator may call it to fail early.
void ValidateIntegratorSettings(const IntegratorSettings& settings);

/// The same, and throws std::invalid_argument naming the sizes unless
/// atol_per_state is empty or has state_size entries. Every integrator's
/// Initialize() calls it with its OdeSystem's state size, and
/// Simulator::set_integrator() with its System's.
void ValidateIntegratorSettings(const IntegratorSettings& settings, int state_size);

/// Makes an integrator of the given kind. Validates the settings and throws
/// std::invalid_argument naming the setting, its value and what is accepted.
std::unique_ptr<Integrator> MakeIntegrator(IntegratorKind kind, const IntegratorSettings& settings);

/// "cvode_bdf", "cvode_adams", "arkode_dp5".
std::string ToString(IntegratorKind kind);
/// Inverse of ToString; throws std::invalid_argument listing the names.
IntegratorKind IntegratorKindFromString(const std::string& name);

}  // namespace armguard::systems
