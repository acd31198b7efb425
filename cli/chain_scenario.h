#pragma once
/// @file
/// A scenario of a serial chain of N revolute joints (issue 13), read from
/// a scenario file whose top level has a `chain` section; the two-joint
/// scenario (scenario.h) and its files are unchanged. The format is in
/// docs/chain_scenarios.md:
///
///   chain:          preset planar3 | puma560 | paper, or
///                   convention standard | modified with joints of DH rows
///                   {a, alpha, d, offset}, or joints {origin, rotation,
///                   axis}; each joint also {mass, com, inertia, position,
///                   velocity, torque}; gravity, payload, tool
///   reference:      type sinusoid | knots; offset, amplitude, frequency,
///                   phase (N each) | knots [[t, q1 .. qN], ...]
///   guard:          enabled, period, margin, lambda, payload [lo, hi],
///                   torque_reserve, max_enclosures, stop_horizon
///   controller:     kv (N), payload (the controller's model's, kg)
///   simulation:     duration, plant simbody | analytic,
///                   integrator cvode_bdf | cvode_adams | arkode_dp5, rtol, atol
///   initial_state:  reference | {q (N), v (N)}
///   hardware:       the Galil controller for `armguard hardware`: the
///                   two-joint file's section (scenario.h, HardwareSpec)
///                   with one axis per joint; its controller_brake takes
///                   guard_keeps, position_allowance and velocity_allowance
///                   (the chain's generated brake program fixes its own
///                   timing and targets: diagrams/chain_brake_condition.h)

#include <string>
#include <vector>

#include "armguard/cli/scenario.h"
#include "armguard/diagrams/chain_simulation.h"
#include "armguard/multibody/serial_chain.h"
#include "armguard/systems/safety/chain_guard_model.h"

namespace armguard::cli {

/// The raw reference of a chain scenario.
struct ChainReferenceSpec {
  bool sinusoid = true;  ///< "sinusoid"; false: "knots"
  /// sinusoid: q_i(t) = offset_i + amplitude_i sin(2 pi frequency_i t + phase_i).
  std::vector<double> offset, amplitude, frequency, phase;
  /// knots: t, then the N angles; at least two, t strictly increasing from
  /// t >= 0; held before the first and after the last.
  std::vector<std::vector<double>> knots;
};

/// The state at t = 0: on the reference (at rest when the reference moves
/// there only through its velocity), or given.
struct ChainInitialState {
  bool on_reference = true;
  std::vector<double> q, v;  ///< N each when !on_reference
};

/// One fully resolved chain scenario.
struct ChainScenario {
  std::string preset;            ///< the preset the chain came from; empty: given joint by joint
  multibody::SerialChain chain;  ///< validated (multibody::Validate)
  ChainReferenceSpec reference;  ///< the raw reference
  bool guarded = true;           ///< guard.enabled
  safety::ChainGuardSettings guard;  ///< payload interval defaults to [payload, payload]
  std::vector<double> kv;            ///< controller gains, 1/s, N (kp = kv^2 / 4)
  /// The payload the computed-torque controller's model assumes, kg
  /// (controller.payload; default: chain.payload, what the arm carries).
  double controller_payload = 0.0;
  diagrams::ChainPlantKind plant = diagrams::ChainPlantKind::kSimbody;
  double duration = 8.0;  ///< s, > 0
  /// The integrator (simulation.integrator).
  systems::IntegratorKind integrator = systems::IntegratorKind::kCvodeBdf;
  double rtol = 1e-6, atol = 1e-8;  ///< the integrator's tolerances
  ChainInitialState initial_state;
  /// The Galil controller (hardware runs); its axes default to
  /// drivers::GalilAxesForTorques() of the chain's torque limits.
  HardwareSpec hardware;
};

/// Reads, resolves and validates a chain scenario from `text` (a YAML map
/// with a `chain` section); `source_name` stands for the file in messages.
/// Throws ScenarioError (scenario_parser.h) naming the file, line, key,
/// value and what is accepted.
ChainScenario ParseChainScenarioText(const std::string& text, const std::string& source_name);

/// The resolved scenario as a file with every key, joints in the origin /
/// rotation / axis form; reads back to an identical ChainScenario.
std::string ChainScenarioToYaml(const ChainScenario& scenario, const std::string& comment = "");

/// Throws ScenarioError (file "<scenario>") when a scenario built in code
/// breaks a rule the parser enforces (the chain campaign checks the
/// scenarios it draws with this): its written form must read back.
void ValidateChainScenario(const ChainScenario& scenario);

/// The options diagrams::RunChainSimulation runs the scenario with.
diagrams::ChainSimulationOptions ChainSimulationOptionsOf(const ChainScenario& scenario);

}  // namespace armguard::cli
