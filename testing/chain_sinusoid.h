#pragma once
/// @file
/// A reference for serial chains that leaves the joint limits: joint i
/// follows centre_i + amplitude_i sin(omega_i t + phase_i), the first
/// `leaving` joints with amplitudes 1.3 times their half range (so their
/// references leave both limits) and the others 0.7 times, each at a
/// frequency that keeps its speed below 0.6-0.9 of its speed limit. Shared
/// by the N-joint guard's tests and benchmark.

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/serial_chain.h"
#include "armguard/systems/primitives/sinusoid_trajectory.h"

namespace armguard::testing {

/// The reference of the file comment, for one chain.
struct ChainSinusoid {
  int joints = 0;
  multibody::JointVector<double> centre{}, amplitude{}, omega{}, phase{};

  /// Position and velocity at time t.
  void Evaluate(double t, multibody::JointVector<double>* q,
                multibody::JointVector<double>* v) const {
    for (int i = 0; i < joints; ++i) {
      (*q)[i] = centre[i] + amplitude[i] * std::sin(omega[i] * t + phase[i]);
      (*v)[i] = amplitude[i] * omega[i] * std::cos(omega[i] * t + phase[i]);
    }
  }
};

inline ChainSinusoid MakeChainSinusoid(const multibody::SerialChain& chain, std::mt19937_64& rng,
                                       int leaving = 2) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ChainSinusoid reference;
  reference.joints = chain.size();
  for (int i = 0; i < chain.size(); ++i) {
    const multibody::ChainJointLimits& l = chain.limits[i];
    reference.centre[i] = 0.5 * (l.position_lower + l.position_upper);
    reference.amplitude[i] = (i < leaving ? 0.65 : 0.35) * (l.position_upper - l.position_lower);
    reference.omega[i] = (0.6 + 0.3 * unit(rng)) * l.velocity / reference.amplitude[i];
    reference.phase[i] = 0.6 * unit(rng) - 0.3;
  }
  return reference;
}

/// `reference` as a Trajectory (a reference source's input).
inline std::shared_ptr<const systems::Trajectory> ChainSinusoidTrajectory(
    const ChainSinusoid& reference) {
  std::vector<systems::SinusoidComponent> components;
  components.reserve(reference.joints);
  for (int i = 0; i < reference.joints; ++i) {
    components.push_back({reference.centre[i], reference.amplitude[i],
                          reference.omega[i] / (2.0 * M_PI), reference.phase[i]});
  }
  return std::make_shared<systems::SinusoidTrajectory>(std::move(components));
}

}  // namespace armguard::testing
