// The N-joint guard in closed loop (issue 13): reference -> ChainIntervalGuard
// -> ChainComputedTorqueController -> Simbody chain plant with hard stops at
// the joint limits, for the planar3 and puma560 presets, the reference's
// first two joints leaving both limits (testing/chain_sinusoid.h). The
// plant's own record of hard-stop contacts is the oracle: none with the
// guard, some without it (the controller fed the reference directly).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "armguard/diagrams/chain_simulation.h"
#include "armguard/multibody/chain_presets.h"
#include "armguard/systems/safety/chain_guard_step.h"
#include "armguard/testing/chain_sinusoid.h"

namespace armguard {
namespace {

using multibody::SerialChain;

std::shared_ptr<const systems::Trajectory> Reference(const SerialChain& chain) {
  std::mt19937_64 rng(20261223);
  return testing::ChainSinusoidTrajectory(testing::MakeChainSinusoid(chain, rng));
}

diagrams::ChainSimulationResult RunClosedLoop(const SerialChain& chain, bool guarded,
                                              double duration) {
  diagrams::ChainSimulationOptions options;
  options.chain = chain;
  options.guard.period = 0.01;
  options.guard.margin = 0.02;         // room for the controller's tracking error
  options.guard.torque_reserve = 0.2;  // and for its feedback
  options.guard.payload_lower = options.guard.payload_upper = chain.payload;
  options.guarded = guarded;
  options.kv.assign(chain.size(), 20.0);
  options.reference = Reference(chain);
  options.duration = duration;
  return diagrams::RunChainSimulation(options);
}

long Count(const std::vector<int>& modes, safety::GuardMode mode) {
  return std::count(modes.begin(), modes.end(), static_cast<int>(mode));
}

TEST(ChainGuardClosedLoop, NoJointReachesItsLimitWithTheGuardAndSomeDoWithout) {
  for (const SerialChain& preset : {multibody::Planar3Chain(), multibody::Puma560Chain()}) {
    SerialChain chain = preset;
    chain.payload = chain.name == "planar3" ? 0.3 : 1.0;
    const diagrams::ChainSimulationResult guarded = RunClosedLoop(chain, true, 8.0);
    const diagrams::ChainSimulationResult unguarded = RunClosedLoop(chain, false, 8.0);
    const long track = Count(guarded.mode, safety::GuardMode::kTrack);
    const long limit = Count(guarded.mode, safety::GuardMode::kLimit);
    const long brake = Count(guarded.mode, safety::GuardMode::kBrake);
    std::printf(
        "%s: guarded %zu contacts, peak torque %.3f tau_max (TRACK %ld, LIMIT %ld, BRAKE %ld "
        "samples); unguarded %zu contacts, peak torque %.3f tau_max\n",
        chain.name.c_str(), guarded.collisions.size(), guarded.peak_torque_ratio, track, limit,
        brake, unguarded.collisions.size(), unguarded.peak_torque_ratio);
    EXPECT_EQ(guarded.collisions.size(), 0u) << chain.name;
    // The plan keeps 80 % of tau_max; the controller's feedback stays in the 20 % reserve.
    EXPECT_LE(guarded.peak_torque_ratio, 1.0) << chain.name;
    EXPECT_GT(unguarded.collisions.size(), 0u) << chain.name;
    EXPECT_GT(track, 0) << chain.name;
    EXPECT_GT(limit + brake, 0) << chain.name;
  }
}

}  // namespace
}  // namespace armguard
