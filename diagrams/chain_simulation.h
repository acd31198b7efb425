#pragma once
/// @file
/// The simulation diagram for serial chains of N joints (issue 13): a
/// reference trajectory with one period of preview -> ChainIntervalGuard ->
/// ChainComputedTorqueController -> a chain plant with hard stops and a
/// contact record at the joint limits (Simbody, or the closed-form
/// dynamics), or the same without the guard (the controller fed the
/// reference), run to a duration and sampled once per guard period. The
/// two-joint diagrams (simulation_diagram.h) are unchanged.

#include <functional>
#include <memory>
#include <vector>

#include "armguard/multibody/arm_plant_base.h"
#include "armguard/multibody/serial_chain.h"
#include "armguard/systems/analysis/integrator.h"
#include "armguard/systems/primitives/trajectory.h"
#include "armguard/systems/safety/chain_guard_model.h"

namespace armguard::diagrams {

/// Which plant simulates the chain.
enum class ChainPlantKind {
  kSimbody,   ///< multibody::SimbodyChainPlant
  kAnalytic,  ///< multibody::AnalyticChainPlant (chain_dynamics.h)
};

/// What the run looks like at one sample t = k T (k >= 1).
struct ChainSample {
  double time = 0.0;                           ///< s
  multibody::JointVector<double> q{}, v{};     ///< the plant's state
  multibody::JointVector<double> reference{};  ///< the raw reference's positions
  /// The guard's desired q_r, q_r', q_r'' (the reference's when unguarded).
  multibody::JointVector<double> plan_q{}, plan_v{}, plan_a{};
  multibody::JointVector<double> torque{};  ///< the controller's torque command, N m
  int mode = 0;                             ///< GuardMode code (0 when unguarded)
  long torque_enclosures = 0;               ///< the guard's work on the sample that committed it
  bool budget_cut = false;                  ///< max_enclosures cut that sample's search
  /// On hardware with the controller-brake condition: a BRAKE period not
  /// verified to keep it (safety::ChainGuardStatistics::brake_unverified).
  bool brake_unverified = false;
};

/// What to run.
struct ChainSimulationOptions {
  multibody::SerialChain chain;      ///< the arm (its payload is carried)
  safety::ChainGuardSettings guard;  ///< the guard's settings (period: the sample rate)
  bool guarded = true;               ///< false: the controller tracks the reference
  std::vector<double> kv;            ///< controller gains per joint, 1/s (kp = kv^2 / 4)
  /// The payload the controller's model assumes, kg (< 0: chain.payload,
  /// the one the arm carries).
  double controller_payload = -1.0;
  std::shared_ptr<const systems::Trajectory> reference;  ///< N positions and their derivatives
  double duration = 8.0;                                 ///< s
  ChainPlantKind plant = ChainPlantKind::kSimbody;       ///< which plant
  /// The integrator: BDF by default, for the Simbody plant's hard stops;
  /// Adams or Dormand-Prince integrate the analytic plant's runs, which
  /// have no contact stiffness, in fewer steps (docs/campaigns.md, "The
  /// default base's integrator").
  systems::IntegratorKind integrator = systems::IntegratorKind::kCvodeBdf;
  double rtol = 1e-6, atol = 1e-8;  ///< the integrator's tolerances
  /// The longest gap between the plant's checks of its torque and joint
  /// limits, s (as SimulationOptions::check_interval).
  double check_interval = 1e-3;
  /// The state at t = 0; empty: at rest at the reference's start, each
  /// joint pulled 0.2 rad inside its limits.
  std::vector<double> q0, v0;
  /// Called at every sample, in order (the CLI streams its log from here).
  std::function<void(const ChainSample&)> on_sample;
  /// Asked before every sample: true ends the run there (Ctrl-C).
  std::function<bool()> stop_requested;
  bool keep_samples = true;  ///< false: the result's per-sample vectors stay empty
};

/// What happened. The vectors hold one entry per sample (when
/// keep_samples).
struct ChainSimulationResult {
  std::vector<double> time;                               ///< s
  std::vector<multibody::JointVector<double>> q;          ///< the plant's positions
  std::vector<multibody::JointVector<double>> reference;  ///< the raw reference's
  std::vector<multibody::JointVector<double>>
      plan;               ///< the guard's desired (reference if unguarded)
  std::vector<int> mode;  ///< GuardMode codes (0 unguarded)
  std::vector<multibody::CollisionEvent> collisions;  ///< the plant's contact record
  double peak_torque_ratio = 0.0;                ///< largest |tau_i| / tau_max_i asked of the plant
  multibody::JointVector<double> peak_torque{};  ///< per joint, largest |tau_i| asked, N m
  long samples = 0;                              ///< samples run
  double simulated = 0.0;                        ///< s reached (duration unless stopped)
  bool interrupted = false;                      ///< stop_requested ended the run
};

/// Builds the diagram of `options` and runs it. Validates everything.
ChainSimulationResult RunChainSimulation(const ChainSimulationOptions& options);

}  // namespace armguard::diagrams
