// Per-state absolute tolerances, on a stiff problem whose states differ in
// scale by orders of magnitude: Robertson's chemical kinetics (1966),
//
//   y1' = -0.04 y1 + 1e4 y2 y3
//   y2' =  0.04 y1 - 1e4 y2 y3 - 3e7 y2^2      y(0) = (1, 0, 0),
//   y3' =  3e7 y2^2
//
// A turns slowly into B; B turns quickly into C (B + B -> B + C) and, meeting
// C, back into A (B + C -> A + C). The concentrations y1 and y3 are of order
// 1; y2 peaks at 3.6e-5, is below 1e-6 from t = 4000 on and falls to 1e-13
// by t = 1e11. The fast reactions make the problem stiff (CVODE BDF).
//
// The error test weights each state with rtol * |y_i| + atol_i. One atol
// fitted to the large states, 1e-6, asks y2 for nothing once y2 is smaller
// than that: from then on the solver is free to get y2 wrong by more than
// its whole size. A vector of atols, one per state
// (IntegratorSettings::atol_per_state), gives each state a tolerance at its
// own scale: here (1e-8, 1e-14, 1e-6), the values of SUNDIALS' CVODE example
// cvRoberts_dns.
//
// The program runs the Robertson block through the Simulator to t = 1e11
// with both settings, prints a table, checks the per-state run against a
// published reference solution (and once more with every tolerance 1e4
// times tighter, where the error must shrink with them) and shows that the
// scalar run gets y2 wrong: negative, a concentration it cannot have, and
// then everything else with it.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/leaf_system.h"

using namespace armguard::systems;

class Robertson final : public LeafSystem {
 public:
  Robertson() { DeclareContinuousState(Eigen::Vector3d(1.0, 0.0, 0.0)); }

 private:
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> ydot) const override {
    const auto y = c.get_continuous_state();
    ydot[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
    ydot[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
    ydot[2] = 3e7 * y[1] * y[1];
  }
};

// Reference solution at t = 1e11: F. Mazzia and C. Magherini, "Test Set for
// IVP Solvers", release 2.4, February 2008, University of Bari and INdAM,
// Problem ROBER (section II.10), Table II.10.3 "Reference solution at the end
// of the integration interval" (the same values are in the subroutine solut
// of the set's rober.f). The set computed them with RADAU on an Alphaserver
// DS20E with uround = 1.01e-19 and rtol = atol = h0 = 1.1e-18: far beyond
// what any run here asks for (at most 1e-8 relative).
constexpr double kReferenceTime = 1e11;
constexpr std::array<double, 3> kReference = {0.2083340149701255e-07, 0.8333360770334713e-13,
                                              0.9999999791665050};

struct Run {
  std::vector<std::array<double, 3>> y;  // at each output time reached
  long steps = 0;
  bool failed = false;  // the solver gave up before the last output time
};

// Simulates from t = 0 through every output time (AdvanceTo stops exactly
// there, as the table needs).
Run Simulate(const IntegratorSettings& settings, const std::vector<double>& times) {
  Robertson system;
  Simulator simulator(system);
  simulator.set_integrator(IntegratorKind::kCvodeBdf, settings);
  Run run;
  try {
    for (double t : times) {
      simulator.AdvanceTo(t);
      const auto y = simulator.get_context().get_continuous_state();
      run.y.push_back({y[0], y[1], y[2]});
    }
  } catch (const std::runtime_error& e) {
    std::printf("(the run stopped: %s)\n", e.what());
    run.failed = true;
  }
  run.steps = simulator.get_statistics().steps;
  return run;
}

// Checks the state at t = 1e11 against the reference. The local error test
// keeps each step's error on y_i within about its weight rtol |y_i| +
// atol_i, and this problem damps errors rather than piling them up: the
// error at the end is a few weights (measured: at most 0.9 of a weight with
// the first settings, 1.5 with the tighter ones). y2 has the most: late on
// it is quasi-steady at y2 = 4e-6 y1, so its error is 4e-6 times y1's,
// whose weight is the larger relative to its value. Three weights is the
// bound.
bool MatchesReference(const char* label, const Run& run, const IntegratorSettings& settings) {
  if (run.failed) return false;
  bool ok = true;
  std::printf("%s at t = 1e11, against the reference:\n", label);
  for (std::size_t i = 0; i < 3; ++i) {
    const double error = run.y.back()[i] - kReference[i];
    const double weight = settings.rtol * std::abs(kReference[i]) + settings.atol_per_state[i];
    std::printf("  y%zu = %.10e  error %9.2e  relative %9.2e  = %5.2f weights\n", i + 1,
                run.y.back()[i], error, error / kReference[i], std::abs(error) / weight);
    ok = ok && std::abs(error) <= 3.0 * weight;
  }
  return ok;
}

int main() {
  // Output times 0.4, 4, ..., 4e10 (those of cvRoberts_dns) and 1e11.
  std::vector<double> times;
  for (double t = 0.4; t < kReferenceTime; t *= 10.0) times.push_back(t);
  times.push_back(kReferenceTime);

  IntegratorSettings per_state;
  per_state.rtol = 1e-4;
  per_state.atol_per_state = {1e-8, 1e-14, 1e-6};  // y1, y2, y3
  IntegratorSettings scalar;
  scalar.rtol = per_state.rtol;
  scalar.atol = 1e-6;  // fits y1 and y3, not y2
  IntegratorSettings tighter = per_state;
  tighter.rtol = 1e-8;
  tighter.atol_per_state = {1e-12, 1e-18, 1e-10};

  const Run good = Simulate(per_state, times);
  const Run bad = Simulate(scalar, times);
  const Run best = Simulate(tighter, times);

  std::printf("CVODE BDF, rtol 1e-4\n");
  std::printf("%9s  %-38s  %s\n", "", "atol_per_state = (1e-8, 1e-14, 1e-6)", "atol = 1e-6");
  std::printf("%9s  %12s %12s %12s  %12s\n", "t", "y1", "y2", "y3", "y2");
  for (std::size_t k = 0; k < good.y.size(); ++k) {
    std::printf("%9.1e  %12.6e %12.6e %12.6e", times[k], good.y[k][0], good.y[k][1], good.y[k][2]);
    if (k < bad.y.size()) std::printf("  %12.5e", bad.y[k][1]);
    std::printf("\n");
  }
  std::printf("%9s  %-38ld  %ld\n", "steps", good.steps, bad.steps);
  std::printf("reference (IVP Test Set, ROBER): %.10e %.10e %.10e\n\n", kReference[0],
              kReference[1], kReference[2]);

  bool ok = MatchesReference("per-state atol, rtol 1e-4", good, per_state);
  ok = MatchesReference("per-state atol / 1e4, rtol 1e-8", best, tighter) && ok;

  // The lesson: with one atol of 1e-6, y2 is left uncontrolled once it is
  // below 1e-6 (t > 4000). It drifts (4 % off at t = 4e7, 170 % at 4e9),
  // then turns negative; a negative y2 turns B + C -> A into a reaction
  // that consumes A, and y1 and y3 run away with it.
  const bool scalar_wrong =
      bad.failed || std::abs(bad.y.back()[1] - kReference[1]) > std::abs(kReference[1]);
  if (!bad.failed) {
    std::printf("scalar atol 1e-6 at t = 1e11: y = %.3e %.3e %.3e (y2 %s)\n", bad.y.back()[0],
                bad.y.back()[1], bad.y.back()[2],
                scalar_wrong ? "wrong by more than its size" : "right");
  }
  if (!ok) std::printf("FAILED: the per-state runs do not match the reference\n");
  if (!scalar_wrong) std::printf("FAILED: a scalar atol of 1e-6 was expected to get y2 wrong\n");
  return ok && scalar_wrong ? 0 : 1;
}
