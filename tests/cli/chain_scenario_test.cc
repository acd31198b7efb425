// Chain scenario files (cli/chain_scenario.h, docs/chain_scenarios.md):
// presets, the two joint forms, the written form reading back identically,
// and bad input named by file, line, key and value.
#include <gtest/gtest.h>

#include <string>

#include "armguard/cli/chain_scenario.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/multibody/chain_presets.h"

namespace armguard::cli {
namespace {

ScenarioError ChainErrorOf(const std::string& text) {
  try {
    ParseChainScenarioText(text, "bad.yaml");
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return ScenarioError("", 0, 0, "", "", "", "");
}

// Two joints in the origin / axis form, with every limit.
const char* const kTwoJoints = R"(chain:
  joints:
    - {origin: [0, 0, 0], axis: [0, 0, 1], mass: 2, com: [0.2, 0, 0],
       inertia: [0.01, 0.02, 0.02, 0, 0, 0], position: [-2, 2], velocity: 3, torque: 20}
    - {origin: [0.4, 0, 0], axis: [0, 0, 1], mass: 1, com: [0.15, 0, 0],
       inertia: [0.005, 0.01, 0.01, 0, 0, 0], position: [-2.5, 2.5], velocity: 3, torque: 8}
  gravity: [0, -9.81, 0]
)";

TEST(ChainScenario, PresetGivesThePresetsChainAndDefaultsPerJoint) {
  const ChainScenario s = ParseChainScenarioText("chain: {preset: puma560}\n", "p.yaml");
  const multibody::SerialChain puma = multibody::Puma560Chain();
  ASSERT_EQ(s.chain.size(), 6);
  EXPECT_EQ(s.preset, "puma560");
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(s.chain.joints[i].origin, puma.joints[i].origin);
    EXPECT_EQ(s.chain.joints[i].orientation, puma.joints[i].orientation);
    EXPECT_EQ(s.chain.links[i].mass, puma.links[i].mass);
    EXPECT_EQ(s.chain.limits[i].torque, puma.limits[i].torque);
    EXPECT_EQ(s.chain.joints[i].armature, puma.joints[i].armature);
    EXPECT_GT(s.chain.joints[i].armature, 0.0);
  }
  EXPECT_EQ(s.kv.size(), 6u);
  EXPECT_EQ(s.reference.amplitude.size(), 6u);
  EXPECT_EQ(s.guard.payload_lower, puma.payload);
  EXPECT_EQ(s.guard.torque_reserve, 0.2);
}

TEST(ChainScenario, WrittenFormReadsBackIdentically) {
  for (const std::string& text :
       {std::string("chain: {preset: planar3}\nreference: {type: knots, knots: [[0, 0, 0, 0], "
                    "[1, 0.5, -0.25, 0.125]]}\ninitial_state: {q: [0.1, 0.2, 0.3]}\n"),
        std::string("chain: {preset: puma560, payload: 0.7}\nguard: {period: 0.005, payload: "
                    "[0.25, 1.5], enabled: false}\nsimulation: {plant: analytic, duration: 2}\n"),
        std::string("chain: {preset: planar3}\nguard: {stop_horizon: .inf}\n"),
        std::string("chain: {preset: planar3}\nguard: {search_headroom: 0.05}\n"),
        std::string("chain: {preset: planar3}\nsimulation: {plant: analytic, integrator: "
                    "cvode_adams}\n"),
        std::string("chain: {preset: planar3, payload: 0.2}\ncontroller: {payload: 0.45}\n"
                    "hardware: {period: 0.002, axes: [{axis: C}, {axis: A}, {axis: H}]}\n"),
        std::string(kTwoJoints),
        std::string("chain:\n  convention: modified\n  joints:\n    - {a: 0, armature: 0.3, com: "
                    "[0.2, 0, 0], position: [-1, 1], velocity: 1, torque: 5}\n    - {a: 0.4, com: "
                    "[0.2, 0, 0], position: [-1, 1], velocity: 1, torque: 5}\n")}) {
    const ChainScenario first = ParseChainScenarioText(text, "a.yaml");
    const std::string written = ChainScenarioToYaml(first, "comment");
    const ChainScenario second = ParseChainScenarioText(written, "b.yaml");
    EXPECT_EQ(ChainScenarioToYaml(second, "comment"), written) << text;
    for (int i = 0; i < first.chain.size(); ++i) {
      EXPECT_EQ(first.chain.joints[i].orientation, second.chain.joints[i].orientation);
      EXPECT_EQ(first.chain.links[i].inertia, second.chain.links[i].inertia);
      EXPECT_EQ(first.chain.joints[i].armature, second.chain.joints[i].armature);
    }
    EXPECT_EQ(first.guard.payload_upper, second.guard.payload_upper);
    EXPECT_EQ(first.guarded, second.guarded);
    EXPECT_EQ(first.integrator, second.integrator);
    EXPECT_EQ(first.guard.stop_horizon, second.guard.stop_horizon);
    EXPECT_EQ(first.guard.search_headroom, second.guard.search_headroom);
    EXPECT_EQ(first.controller_payload, second.controller_payload);
    EXPECT_EQ(first.hardware.given, second.hardware.given);
    ASSERT_EQ(second.hardware.axes.size(), first.chain.joints.size());
    for (std::size_t j = 0; j < first.hardware.axes.size(); ++j) {
      EXPECT_EQ(first.hardware.axes[j].axis, second.hardware.axes[j].axis);
      EXPECT_EQ(first.hardware.axes[j].torque_constant, second.hardware.axes[j].torque_constant);
    }
  }
  // The controller's payload defaults to the arm's; a hardware section's
  // axes to ones that make each joint's torque limit, on A, B, C...
  const ChainScenario defaults =
      ParseChainScenarioText("chain: {preset: puma560, payload: 0.7}\n", "d.yaml");
  EXPECT_EQ(defaults.controller_payload, 0.7);
  EXPECT_FALSE(defaults.hardware.given);
  ASSERT_EQ(defaults.hardware.axes.size(), 6u);
  for (int j = 0; j < 6; ++j) {
    const drivers::GalilAxisScaling& a = defaults.hardware.axes[j];
    EXPECT_EQ(a.axis, 'A' + j);
    EXPECT_NEAR(a.voltage_limit * a.torque_per_volt(), 1.1 * defaults.chain.limits[j].torque, 1e-9);
  }
  const ChainScenario given = ParseChainScenarioText(
      "chain: {preset: planar3, payload: 0.2}\ncontroller: {payload: 0.45}\n", "g.yaml");
  EXPECT_EQ(given.controller_payload, 0.45);
  EXPECT_EQ(ChainSimulationOptionsOf(given).controller_payload, 0.45);
  EXPECT_EQ(given.chain.payload, 0.2);
}

TEST(ChainScenario, DhRowsBuildTheChainOfTheirConvention) {
  const ChainScenario s = ParseChainScenarioText(R"(chain:
  convention: standard
  joints:
    - {a: 0.4, mass: 2, com: [-0.2, 0, 0], inertia: [0.01, 0.01, 0.01, 0, 0, 0],
       position: [-2, 2], velocity: 3, torque: 20}
    - {a: 0.3, alpha: 1.5707963267948966, d: 0.1, mass: 1, inertia: [0.01, 0.01, 0.01, 0, 0, 0],
       position: [-2, 2], velocity: 3, torque: 8}
)",
                                                 "dh.yaml");
  std::vector<multibody::ChainLink> links(2);
  links[0].mass = 2;
  links[0].com = Eigen::Vector3d(-0.2, 0, 0);
  links[1].mass = 1;
  for (multibody::ChainLink& link : links) link.inertia = 0.01 * Eigen::Matrix3d::Identity();
  const multibody::SerialChain expected =
      multibody::FromStandardDh({{0.4, 0, 0, 0}, {0.3, 1.5707963267948966, 0.1, 0}}, links);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(s.chain.joints[i].origin, expected.joints[i].origin);
    EXPECT_EQ(s.chain.joints[i].orientation, expected.joints[i].orientation);
  }
  EXPECT_EQ(s.chain.tool, expected.tool);
}

struct BadCase {
  std::string text, key, value_part;
  int line;
};

TEST(ChainScenario, BadInputNamesTheKeyTheValueAndTheLine) {
  std::string heavy = kTwoJoints;
  heavy.replace(heavy.find("mass: 1"), 7, "mass: -1");
  const std::vector<BadCase> cases = {
      {"chain: {preset: ur5}\n", "chain.preset", "ur5", 1},
      {"chain: {preset: planar3}\nguard: {margin: 2}\n", "guard.margin", "2", 2},
      {"chain: {preset: planar3}\nguard: {payload: [1, 0.5]}\n", "guard.payload", "0.5", 2},
      {"chain: {preset: planar3}\nreference: {amplitude: [1, 2]}\n", "reference.amplitude",
       "[1, 2]", 2},
      {"chain: {preset: planar3}\nreference: {amplitude: [1, -2, 1]}\n", "reference.amplitude[1]",
       "-2", 2},
      {"chain: {preset: planar3}\ncontroller: {kv: [1, 0, 1]}\n", "controller.kv[1]", "0", 2},
      {"chain: {preset: planar3}\ncontroller: {payload: -1}\n", "controller.payload", "-1", 2},
      {"chain: {preset: planar3}\nhardware: {axes: [{axis: A}, {axis: B}]}\n", "hardware.axes", "",
       2},
      {"chain: {preset: planar3}\nhardware: {controller_brake: {margin: 0.02}}\n",
       "hardware.controller_brake.margin", "", 2},
      // Axes that cannot hold 5 kg up at every posture: no brake program.
      {"chain: {preset: planar3, payload: 5}\nguard: {payload: [5, 5]}\n"
       "hardware: {address: \"127.0.0.1:23\"}\n",
       "hardware.axes", "3 axes", 3},
      {"chain: {preset: planar3}\ninitial_state: {q: [0, 9, 0]}\n", "initial_state.q[1]", "9", 2},
      {"chain: {preset: planar3}\nsimulation: {duration: 0}\n", "simulation.duration", "0", 2},
      {"chain: {preset: planar3}\nsimulation: {integrator: rk4}\n", "simulation.integrator", "rk4",
       2},
      {"chain: {preset: planar3}\nguard: {stop_horizon: 0}\n", "guard.stop_horizon", "0", 2},
      {"chain: {preset: planar3}\nguard: {search_headroom: 1}\n", "guard.search_headroom", "1", 2},
      {"chain: {preset: planar3}\nlimits: {torque: [1, 1, 1]}\n", "limits", "", 2},
      {"chain: {preset: planar3}\nreference: {type: knots, knots: [[0, 0, 0, 0], [0, 1, 1, 1]]}\n",
       "reference.knots[1][0]", "0", 2},
      {heavy, "chain.joints[1].mass", "-1", 5},
      {"chain:\n  joints:\n    - {armature: -0.1, position: [-1, 1], velocity: 1, torque: 1}\n",
       "chain.joints[0].armature", "-0.1", 3},
      {"chain:\n  joints:\n    - {axis: [0, 0, 2], position: [-1, 1], velocity: 1, torque: 1}\n",
       "chain.joints[0].axis", "", 3},
      {"chain:\n  joints:\n    - {a: 1, position: [-1, 1], velocity: 1, torque: 1}\n", "chain", "",
       2},
      {"chain:\n  joints:\n    - {position: [-1, 1], velocity: 1}\n", "chain.joints[0]", "", 3},
  };
  for (const BadCase& c : cases) {
    const ScenarioError e = ChainErrorOf(c.text);
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.key(), c.key) << c.text << "\n" << e.what();
    EXPECT_NE(e.value().find(c.value_part), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_FALSE(e.accepted().empty()) << e.what();
  }
}

TEST(ChainScenario, TwoJointCommandsRefuseAChainFileByName) {
  try {
    ParseScenarioText("chain: {preset: puma560}\n", "puma.yaml");
    ADD_FAILURE() << "a chain file read as a two-joint scenario";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "chain");
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(std::string(e.what()).find("two-joint"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace armguard::cli
