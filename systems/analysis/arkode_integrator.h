#pragma once
/// @file
/// SUNDIALS 6.4 ARKODE (5.4) ERKStep behind the Integrator interface: the
/// explicit Dormand-Prince 5(4) pair (ARKODE_DORMAND_PRINCE_7_4_5), for
/// non-stiff problems. SUNDIALS stays out of this header (docs/platform.md item 2).

#include <memory>
#include <string>

#include "armguard/systems/analysis/integrator.h"

namespace armguard::systems {

/// ERKStep in one-step mode with a stop time per Step() and ARKODE's own root
/// finding for the OdeSystem's root functions.
///
/// Step() semantics:
///  - The returned time is exactly t_stop (bit for bit) when the step reaches
///    it; a root return gives the located root time (ARKODE locates roots to
///    about 100 ulps of t).
///  - t_stop equal to the current time returns at once, without a step.
///  - t_stop earlier than ARKODE's internal time (possible right after a root
///    return, when the solver has already stepped past the root) is served
///    from ARKODE's interpolant, after looking for further roots up to t_stop.
///  - A stop time too close to the start of a fresh (re)initialization for
///    ARKODE to begin (its ARK_TOO_CLOSE test) is crossed with one explicit
///    Euler step of at most a few ulps of t.
/// Statistics are cumulative over Reinitialize() (they are banked before
/// every reset, whether or not ARKODE clears its own counters).
class ArkodeIntegrator final : public Integrator {
 public:
  /// Validates `settings` (ValidateIntegratorSettings). Nothing is allocated
  /// before Initialize().
  explicit ArkodeIntegrator(const IntegratorSettings& settings);
  ~ArkodeIntegrator() override;
  ArkodeIntegrator(const ArkodeIntegrator&) = delete;
  ArkodeIntegrator& operator=(const ArkodeIntegrator&) = delete;

  /// Creates the SUNContext, vectors and the ERKStep memory. Calling it again starts over,
  /// statistics included. Throws std::invalid_argument for a null system, a state size < 1, a
  /// negative root count, a root direction outside {-1, 0, 1} or an atol_per_state whose size
  /// is not the state size.
  void Initialize(OdeSystem* ode, double t0, const double* x0) override;
  /// ERKStepReset at (t, x); keeps tolerances, limits, table, root functions
  /// and the step-size history (the next step starts near the last size).
  void Reinitialize(double t, const double* x) override;
  IntegratorStep Step(double t_stop, double* x) override;
  void GetRootFlags(int* flags) const override;
  void CalcDenseState(double t, double* x) const override;
  IntegratorStatistics statistics() const override;
  /// "arkode_dp5".
  std::string name() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armguard::systems
