// The controller-resident brake of a serial chain
// (drivers/galil/chain_brake_program.h): its computed torque, run as the
// controller runs it (Galil numbers, left to right), against the host's
// dynamics; the whole program on the emulated controller against a dense
// simulation of the arm, from moving states towards the joint limits.
#include "armguard/drivers/galil/chain_brake_program.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "armguard/drivers/galil/dmc_program.h"
#include "armguard/drivers/galil/galil_controller_model.h"
#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/chain_model.h"
#include "armguard/multibody/chain_presets.h"
#include "armguard/testing/chain_brake_run.h"
#include "armguard/testing/random_chain.h"

namespace armguard::drivers {
namespace {

using testing::Brake;
using testing::BrakeOutcome;

using multibody::JointVector;
using multibody::SerialChain;

// Variables only: what the torque lines read and write.
class Variables final : public DmcMachine {
 public:
  bool Read(std::string_view operand, double* value) const override {
    const auto found = values.find(std::string(operand));
    if (found == values.end()) return false;
    *value = found->second;
    return true;
  }
  bool Assign(std::string_view name, double value) override {
    values[std::string(name)] = value;
    return true;
  }
  bool SetOffset(int, double) override { return false; }
  void MotorsOff(std::string_view) override {}
  std::map<std::string, double> values;
};

std::vector<GalilAxisScaling> AxesFor(const SerialChain& chain) {
  std::vector<double> torques;
  for (const auto& l : chain.limits) torques.push_back(l.torque);
  return GalilAxesForTorques(torques);
}

// The torque lines, in Galil numbers, against the double dynamics at
// random states: the worst error relative to the joint's torque limit or
// the torque itself, whichever is larger.
double WorstTorqueError(const SerialChain& chain, std::mt19937_64& rng, int states) {
  const int n = chain.size();
  std::string text = "#AUTO\n";
  for (const std::string& line : ChainTorqueLines(chain)) text += line + "\n";
  text += "EN\n";
  const DmcProgram lines(text);
  const auto model =
      multibody::MakeChainModel<double>(multibody::MakeCanonicalChain(chain), chain.payload);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < states; ++k) {
    JointVector<double> q{}, v{}, a{};
    Variables machine;
    for (int j = 0; j < n; ++j) {
      const auto& l = chain.limits[j];
      q[j] = l.position_lower + (l.position_upper - l.position_lower) * unit(rng);
      v[j] = l.velocity * (2.0 * unit(rng) - 1.0);
      a[j] = 100.0 * (2.0 * unit(rng) - 1.0);
      // As the program stores them: Galil numbers.
      auto galil = [](double x) { return std::round(x * 65536.0) / 65536.0; };
      q[j] = galil(q[j]);
      v[j] = galil(v[j]);
      a[j] = galil(a[j]);
      machine.values["QP" + std::to_string(j + 1)] = q[j];
      machine.values["VL" + std::to_string(j + 1)] = v[j];
      machine.values["AC" + std::to_string(j + 1)] = a[j];
    }
    DmcProgram run = lines;
    run.Start("#AUTO", 0.0);
    run.Advance(1e9, machine);
    EXPECT_TRUE(run.error().empty()) << chain.name << ": " << run.error();
    const JointVector<double> tau = multibody::InverseDynamics(model, q, v, a);
    for (int j = 0; j < n; ++j) {
      const double program = 1e-4 * machine.values.at("TQ" + std::to_string(j + 1));
      worst = std::max(
          worst, std::abs(program - tau[j]) / std::max(chain.limits[j].torque, std::abs(tau[j])));
    }
  }
  return worst;
}

TEST(ChainBrakeProgram, ItsTorqueIsTheHostsDynamicsInGalilNumbers) {
  std::mt19937_64 rng(20261224);
  // The presets: DH frames, whose fixed rotations are signed permutations
  // (exact literals). The program's numbers have 16 bits of fraction: cos
  // and sin are within 1/131072 and every product and sum is rounded to
  // 1/65536 (of 1e-4 N m for torques).
  for (const SerialChain& chain : {multibody::Puma560Chain(), multibody::Planar3Chain()}) {
    const double error = WorstTorqueError(chain, rng, 1000);
    std::printf("%s, %d joints: worst |tau_program - tau| = %.2e max(tau_max, |tau|)\n",
                chain.name.c_str(), chain.size(), error);
    EXPECT_LT(error, 1e-4) << chain.name;
  }
  // Random spatial chains of 1 to 8 joints (general frames and axes,
  // armatures, payloads) at accelerations up to 100 rad/s^2. Their fixed
  // rotations are literals of 4 decimals, orthonormal only to about 1e-4,
  // and the error grows with the number of frames it passes through.
  for (int n = 1; n <= 8; ++n) {
    const SerialChain chain = armguard::testing::RandomChain(rng, n);
    const double error = WorstTorqueError(chain, rng, 300);
    std::printf("random, %d joints: worst |tau_program - tau| = %.2e max(tau_max, |tau|)\n", n,
                error);
    EXPECT_LT(error, 1e-2) << n << " joints";
  }
}

TEST(ChainBrakeProgram, ThePumaProgramFitsTheController) {
  const SerialChain puma = multibody::Puma560Chain();
  const ChainBrakeConstants c = MakeChainBrakeConstants(puma, AxesFor(puma));
  const ChainBrakeProgram program = MakeChainBrakeProgram(puma, c);
  std::printf("puma560: %d lines (%d of them the torque), %d variables, BMN %.3f rad/s^2\n",
              program.lines, program.torque_lines, program.variables, c.min_deceleration[0]);
  EXPECT_LE(program.variables, GalilControllerModelOptions{}.max_variables);
  EXPECT_LE(program.lines, 4000);  // a DMC-40x0's program memory
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(c.target_lower[j], puma.limits[j].position_lower + 0.02, 1e-12);
    EXPECT_NEAR(c.target_upper[j], puma.limits[j].position_upper - 0.02, 1e-12);
    EXPECT_GT(c.min_deceleration[j], 1.0);
  }
  // Named errors.
  std::vector<GalilAxisScaling> five = AxesFor(puma);
  five.pop_back();
  EXPECT_THROW(MakeChainBrakeConstants(puma, five), std::invalid_argument);
  std::vector<GalilAxisScaling> twice = AxesFor(puma);
  twice[3].axis = 'A';
  try {
    MakeChainBrakeConstants(puma, twice);
    ADD_FAILURE() << "an axis used twice was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("axes[3]"), std::string::npos) << e.what();
  }
  std::vector<GalilAxisScaling> weak = AxesFor(puma);
  weak[1].torque_constant = 0.5;  // 2.5 N m on the shoulder, which carries about 100
  EXPECT_THROW(MakeChainBrakeConstants(puma, weak), std::invalid_argument);
}

// The longest a lost link leaves the last command applied before the
// brake's first output on the PUMA: the last heartbeat (the host here sends
// one every 1 ms tick), the watchdog's 30 ms, the rest of the loop in which
// the timeout passes (5.9 ms when the program does not brake), and the
// lines of its first braking pass up to OF (at most 21.5 ms for a whole
// braking pass; docs/method.md, "The controller's brake for a chain").
constexpr double kLostLinkDelay = 0.001 + 0.030 + 0.0059 + 0.0215;

// From moving states that need up to 1.5 times the least deceleration to
// stop before the brake's targets (each joint moving towards the nearer
// limit at 0.2 to 1 of its speed limit), the program on the emulated
// controller brings the arm to rest short of every joint limit, then turns
// the motors off. With `lost_link` the states are those at the loss, and
// the distance each joint travels during kLostLinkDelay at its speed is
// added to its room.
void ExpectBrakesShortOfTheLimits(const SerialChain& arm, int states, bool lost_link,
                                  std::mt19937_64& rng) {
  const int n = arm.size();
  const std::vector<GalilAxisScaling> axes = AxesFor(arm);
  const ChainBrakeConstants c = MakeChainBrakeConstants(arm, axes);
  const std::string program = MakeChainBrakeProgram(arm, c).text;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double closest = 1e9, slowest = 0.0;
  int short_of_limits = 0, at_rest = 0;
  for (int k = 0; k < states; ++k) {
    JointVector<double> q{}, v{};
    for (int j = 0; j < n; ++j) {
      const double speed = arm.limits[j].velocity * (0.2 + 0.8 * unit(rng));
      const double need = c.min_deceleration[j] * (0.1 + 1.4 * unit(rng));
      const double delay = lost_link ? speed * kLostLinkDelay : 0.0;
      const double room = std::min(speed * speed / (2.0 * need) + delay,
                                   0.45 * (c.target_upper[j] - c.target_lower[j]));
      const bool up = unit(rng) < 0.5;
      q[j] = up ? c.target_upper[j] - room : c.target_lower[j] + room;
      v[j] = up ? speed : -speed;
    }
    const BrakeOutcome o = Brake(arm, c, program, axes, q, v, lost_link);
    if (o.closest > 0.0) ++short_of_limits;
    if (o.at_rest) ++at_rest;
    EXPECT_GT(o.closest, 0.0) << arm.name << " state " << k << ": joint " << o.closest_joint + 1
                              << " reached its limit";
    EXPECT_TRUE(o.at_rest && !o.timed_out) << arm.name << " state " << k;
    closest = std::min(closest, o.closest);
    slowest = std::max(slowest, o.seconds);
  }
  std::printf(
      "%s, %s: %d of %d brakes short of every limit (closest %.4f rad), %d at rest, "
      "slowest %.2f s to MO\n",
      arm.name.c_str(), lost_link ? "link lost" : "BRK=1", short_of_limits, states, closest,
      at_rest, slowest);
}

TEST(ChainBrakeProgram, BrakesThePumaAndPlanar3ToRestShortOfTheirLimits) {
  std::mt19937_64 rng(7);
  SerialChain puma = multibody::Puma560Chain();
  puma.payload = 1.0;
  ExpectBrakesShortOfTheLimits(puma, 200, false, rng);
  ExpectBrakesShortOfTheLimits(multibody::Planar3Chain(), 100, false, rng);
}

TEST(ChainBrakeProgram, ALostLinkIsBrakedShortOfTheLimitsAfterTheWatchdogsDelay) {
  std::mt19937_64 rng(8);
  SerialChain puma = multibody::Puma560Chain();
  puma.payload = 1.0;
  ExpectBrakesShortOfTheLimits(puma, 100, true, rng);
  ExpectBrakesShortOfTheLimits(multibody::Planar3Chain(), 50, true, rng);
}

}  // namespace
}  // namespace armguard::drivers
