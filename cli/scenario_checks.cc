// The rules on a resolved scenario's sections other than hardware
// (scenario_hardware_checks.cc): the arm, the limits and the reference by
// hand, the guard by the library's validator, the controller's and the
// simulation's ranges from their tables, and the start inside the limits.
#include <cmath>
#include <string>

#include "armguard/cli/run_bounds.h"
#include "armguard/cli/run_options.h"
#include "armguard/cli/scenario_sections.h"
#include "armguard/cli/scenario_tables.h"
#include "armguard/systems/safety/guard_settings.h"

namespace armguard::cli {

void CheckScenario(const Reader& r, const Scenario& s) {
  auto require = [&](bool ok, const std::string& key, double value, const std::string& problem,
                     const std::string& accepted) {
    if (!ok || !std::isfinite(value)) r.FailKey(key, FormatNumber(value), problem, accepted);
  };
  const char* const out = "is out of range";

  for (int i = 0; i < 2; ++i) {
    const auto& link = s.arm.links[i];
    const std::string path = Index("arm.links", i);
    require(link.mass > 0, path + ".mass", link.mass, out, "a finite number > 0 (kg)");
    require(link.length > 0, path + ".length", link.length, out, "a finite number > 0 (m)");
    require(link.com >= 0 && link.com <= link.length, path + ".com", link.com, "is not on the link",
            "a number in [0, length = " + FormatNumber(link.length) + "] (m)");
    require(link.inertia >= 0, path + ".inertia", link.inertia, out,
            "a finite number >= 0 (kg m^2, about the centre of mass)");
    require(link.inertia + link.mass * link.com * link.com > 0, path + ".inertia", link.inertia,
            "leaves the link without inertia about its joint", "inertia > 0 when com = 0");
  }
  require(s.arm.gravity >= 0 && s.arm.gravity <= kMostGravity, "arm.gravity", s.arm.gravity, out,
          "a number in [0, " + FormatNumber(kMostGravity) + "] (m/s^2)");
  require(s.arm.payload >= 0, "arm.payload", s.arm.payload, out, "a finite number >= 0 (kg)");

  const auto& lim = s.limits;
  for (int i = 0; i < 2; ++i) {
    const std::string key = Index("limits.position", i);
    const JointPair pair{lim.position_lower[i], lim.position_upper[i]};
    if (!(std::isfinite(pair[0]) && std::isfinite(pair[1]) && pair[0] < pair[1])) {
      r.FailKey(key, FormatPair(pair), "has lo >= hi", "a pair [lo, hi] with lo < hi (rad)");
    }
    require(lim.velocity[i] > 0, Index("limits.velocity", i), lim.velocity[i], out,
            "a finite number > 0 (rad/s)");
    require(lim.torque[i] > 0, Index("limits.torque", i), lim.torque[i], out,
            "a finite number > 0 (Nm)");
  }

  const auto& ref = s.reference;
  if (ref.type == ReferenceType::kKnots) {
    if (ref.knots.size() < 2) {
      r.FailKey("reference.knots", std::to_string(ref.knots.size()) + " knots",
                "has fewer than two knots", "at least two knots [t, q1, q2]");
    }
    for (std::size_t k = 0; k < ref.knots.size(); ++k) {
      const Knot& knot = ref.knots[k];
      const std::string key = Index("reference.knots", static_cast<int>(k));
      const std::string text = "[" + FormatNumber(knot.t) + ", " + FormatNumber(knot.q[0]) + ", " +
                               FormatNumber(knot.q[1]) + "]";
      if (!(std::isfinite(knot.t) && std::isfinite(knot.q[0]) && std::isfinite(knot.q[1]))) {
        r.FailKey(key, text, "is not finite", "finite numbers");
      }
      if (k == 0 && !(knot.t >= 0)) {
        r.FailKey(key, text, "starts before t = 0", "a first knot time t >= 0 (s)");
      }
      if (k > 0 && !(knot.t > ref.knots[k - 1].t)) {
        r.FailKey(
            key, text, "does not come after the knot before it",
            "knot times strictly increasing (after t = " + FormatNumber(ref.knots[k - 1].t) + ")");
      }
    }
  }
  if (ref.type == ReferenceType::kSinusoid) {
    for (int i = 0; i < 2; ++i) {
      require(true, Index("reference.offset", i), ref.offset[i], out, "a finite number (rad)");
      require(ref.amplitude[i] >= 0, Index("reference.amplitude", i), ref.amplitude[i], out,
              "a finite number >= 0 (rad)");
      require(ref.frequency[i] >= 0, Index("reference.frequency", i), ref.frequency[i], out,
              "a finite number >= 0 (Hz)");
      require(true, Index("reference.phase", i), ref.phase[i], out, "a finite number (rad)");
    }
  }

  // The guard's ranges are the library's (safety::Validate), on the
  // scenario's keys.
  try {
    safety::Validate(GuardSettingsOf(s));
  } catch (const systems::ConfigurationError& e) {
    if (!FailOnField(r, "guard", GuardFields(), s.guard, e)) {
      r.FailKey("guard", e.value(), "is not accepted (the guard's " + e.field() + ")",
                e.accepted());
    }
  }
  CheckBounds(r, "controller", ControllerFields(), s.controller);
  const auto& sim = s.simulation;
  CheckBounds(r, "simulation", SimulationFields(), sim);
  require(sim.log_period > 0 && sim.log_period <= sim.duration, "simulation.log_period",
          sim.log_period, out,
          "a number in (0, simulation.duration = " + FormatNumber(sim.duration) + "] (s)");

  // What the run costs (run_bounds.h): checked here so that a file `check`
  // accepts runs to completion.
  const std::string most_rows = std::to_string(static_cast<long>(kMostLogRows));
  require(sim.duration / sim.log_period <= kMostLogRows, "simulation.log_period", sim.log_period,
          "makes more than " + most_rows + " rows of log.csv",
          "a log period >= simulation.duration / " + most_rows + " = " +
              FormatNumber(sim.duration / kMostLogRows) + " s");
  if (s.guard.enabled) {
    const std::string most_samples = std::to_string(static_cast<long>(kMostGuardSamples));
    require(s.guard.period >= kShortestGuardPeriod, "guard.period", s.guard.period,
            "is shorter than the guard can be paced",
            ">= " + FormatNumber(kShortestGuardPeriod) + " s");
    require(sim.duration / s.guard.period <= kMostGuardSamples, "guard.period", s.guard.period,
            "makes more than " + most_samples + " guard samples in the run",
            "a period >= simulation.duration / " + most_samples + " = " +
                FormatNumber(sim.duration / kMostGuardSamples) + " s");
  }

  // The run must start inside the limits: a state outside them is a
  // collision before the first sample.
  const JointState start = InitialState(s);
  const bool on_reference = s.initial_state.on_reference;
  for (int i = 0; i < 2; ++i) {
    const double lo = lim.position_lower[i];
    const double hi = lim.position_upper[i];
    const std::string limits_text = "[" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
    if (!(start.q[i] >= lo && start.q[i] <= hi)) {
      if (on_reference) {
        r.FailCombination(
            "initial_state",
            "reference (q" + std::to_string(i + 1) + "(0) = " + FormatNumber(start.q[i]) + ")",
            "starts outside the position limits",
            "a reference whose q" + std::to_string(i + 1) + "(0) lies in limits.position[" +
                std::to_string(i) + "] = " + limits_text + ", or initial_state {q, v}",
            {"initial_state", Index("limits.position", i), "reference"});
      }
      r.FailKey(
          Index("initial_state.q", i), FormatNumber(start.q[i]), "is outside the position limits",
          "a value in limits.position[" + std::to_string(i) + "] = " + limits_text + " (rad)");
    }
    const double vmax = lim.velocity[i];
    if (!(std::abs(start.v[i]) <= vmax)) {
      const std::string accepted =
          "|v| <= limits.velocity[" + std::to_string(i) + "] = " + FormatNumber(vmax) + " (rad/s)";
      if (on_reference) {
        r.FailCombination(
            "initial_state",
            "reference (v" + std::to_string(i + 1) + "(0) = " + FormatNumber(start.v[i]) + ")",
            "starts beyond the velocity limit", accepted,
            {"initial_state", Index("limits.velocity", i), "reference"});
      }
      r.FailKey(Index("initial_state.v", i), FormatNumber(start.v[i]),
                "is beyond the velocity limit", accepted);
    }
  }
  CheckHardware(r, s);
}

}  // namespace armguard::cli
