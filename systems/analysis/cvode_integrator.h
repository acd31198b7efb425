#pragma once
/// @file
/// SUNDIALS 6.4 CVODE behind the Integrator interface: BDF with a dense
/// Newton iteration (stiff problems) or Adams-Moulton with fixed-point
/// iteration (non-stiff). SUNDIALS stays out of this header: the library links
/// its static archives privately and hides their symbols (docs/platform.md item 2).

#include <memory>
#include <string>

#include "armguard/systems/analysis/integrator.h"

namespace armguard::systems {

/// CVODE in one-step mode with a stop time per Step() and CVODE's own root
/// finding for the OdeSystem's root functions.
///
/// Step() semantics:
///  - The returned time is exactly t_stop (bit for bit) when the step reaches
///    it; a root return gives the located root time (CVODE locates roots to
///    about 100 ulps of t).
///  - t_stop equal to the current time returns at once, without a step.
///  - t_stop earlier than CVODE's internal time (possible right after a root
///    return, when the solver has already stepped past the root) is served
///    from CVODE's interpolant, after looking for further roots up to t_stop.
///  - A stop time too close to the start of a fresh (re)initialization for
///    CVODE to begin (its CV_TOO_CLOSE test) is crossed with one explicit
///    Euler step of at most a few ulps of t.
/// Statistics are cumulative over Reinitialize() (CVodeReInit resets CVODE's
/// own counters, so they are banked before it). derivative_evaluations
/// includes the evaluations of the difference-quotient Jacobian (BDF).
class CvodeIntegrator final : public Integrator {
 public:
  /// Linear multistep family and the nonlinear solver that goes with it.
  enum class Method {
    kBdf,   ///< BDF orders 1-5, Newton with a dense difference-quotient Jacobian.
    kAdams  ///< Adams-Moulton orders 1-12, fixed-point iteration.
  };

  /// Validates `settings` (ValidateIntegratorSettings). Nothing is allocated
  /// before Initialize().
  CvodeIntegrator(Method method, const IntegratorSettings& settings);
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Creates the SUNContext, vectors, solver memory and (BDF) the dense
  /// matrix and linear solver. Calling it again starts over, statistics
  /// included. Throws std::invalid_argument for a null system, a state size
  /// < 1, a negative root count, a root direction outside {-1, 0, 1} or an
  /// atol_per_state whose size is not the state size.
  void Initialize(OdeSystem* ode, double t0, const double* x0) override;
  /// CVodeReInit at (t, x); keeps tolerances, limits and root functions.
  void Reinitialize(double t, const double* x) override;
  IntegratorStep Step(double t_stop, double* x) override;
  void GetRootFlags(int* flags) const override;
  void CalcDenseState(double t, double* x) const override;
  IntegratorStatistics statistics() const override;
  /// "cvode_bdf" or "cvode_adams".
  std::string name() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armguard::systems
