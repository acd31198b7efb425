#pragma once
/// @file
/// The random arms of a chain campaign (`armguard campaign --chains planar |
/// spatial`, chain_campaign.h), drawn from a run's RunRandom so that run i
/// of seed S has the same arm on every platform. The ranges:
///
///   both     2 to 7 joints; limits: positions +-(1.5 .. 3) rad about a
///            centre within +-0.3 rad, speeds 1-4 rad/s, torques sized to
///            the arm: 1.5-3 times the largest gravity torque over 200
///            random poses (at the heaviest payload) plus what accelerates
///            the joint alone at 3-20 rad/s^2 in the worst of those poses;
///   planar   rods in a vertical (gravity 9.81 m/s^2) or, half the time,
///            horizontal plane: lengths 0.2-0.8 m, masses 0.5-5 kg, centres
///            of mass at 0.3-0.7 of the length, inertias 0.5-1.5 times a
///            uniform rod's;
///   spatial  modified DH rows: a and d in +-0.4 m, twists a multiple of
///            pi/2 in 70 % of the rows (else any), offsets in +-pi; masses
///            0.3-5 kg, centres of mass within +-0.15 m of the joint,
///            central inertias of a random mass distribution within 0.15 m,
///            turned at random; gravity 9.81 m/s^2 along -z.
/// An arm whose mass matrix the chain model refuses (multibody::Validate)
/// is drawn again.

#include "armguard/cli/run_random.h"
#include "armguard/multibody/serial_chain.h"

namespace armguard::cli {

/// Which arms a chain campaign draws.
enum class ChainCampaignArms {
  kBase,     ///< the base scenario's chain in every run
  kPlanar,   ///< random planar chains
  kSpatial,  ///< random spatial chains
};

/// "base", "planar", "spatial": as --chains takes them.
const char* ToString(ChainCampaignArms arms);

/// A random arm of `kind` (not kBase) with the payload interval's upper end
/// `heaviest_payload` (kg) for the torque limits.
multibody::SerialChain DrawCampaignArm(RunRandom& rng, ChainCampaignArms kind,
                                       double heaviest_payload);

}  // namespace armguard::cli
