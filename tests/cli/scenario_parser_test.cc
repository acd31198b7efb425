// Scenario files: defaults, presets, the written form reading back exactly,
// and one message naming file, line, key, value and what is accepted for
// every class of bad input (issue 5).
#include "armguard/cli/scenario_parser.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "armguard/cli/chain_scenario.h"
#include "armguard/cli/chain_simulate.h"
#include "armguard/cli/hardware.h"
#include "armguard/cli/presets.h"
#include "armguard/cli/scenario_reader.h"
#include "armguard/diagrams/hardware_diagram.h"
#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/drivers/galil/galil_controller_model.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/tests/cli/scenario_error_of.h"

namespace armguard::cli {
namespace {

const char* const kFile = "bad.yaml";

// The error `text` raises, with the checks every message must pass.
ScenarioError ErrorOf(const std::string& text) { return testing::ErrorOf(text, kFile); }

// Parses `text`, expects one error at `line` about `key`, whose value text
// contains `value` and whose accepted text contains `accepted`; the message
// must carry all of them.
void ExpectError(const std::string& text, int line, const std::string& key,
                 const std::string& value, const std::string& accepted) {
  SCOPED_TRACE(text);
  const ScenarioError e = ErrorOf(text);
  EXPECT_EQ(e.file(), kFile);
  EXPECT_EQ(e.line(), line);
  EXPECT_EQ(e.key(), key);
  EXPECT_NE(e.value().find(value), std::string::npos) << e.value();
  EXPECT_NE(e.accepted().find(accepted), std::string::npos) << e.accepted();
  const std::string message = e.what();
  EXPECT_EQ(message.rfind(std::string(kFile) + ":" + std::to_string(line) + ":", 0), 0u) << message;
  for (const std::string& part : {key, value, accepted, std::string("accepted: ")}) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
}

TEST(ScenarioDefaults, EmptyFileIsThePaperScenario) {
  const Scenario s = ParseScenarioText("", "empty.yaml");
  EXPECT_EQ(ScenarioToYaml(s), ScenarioToYaml(DefaultScenario()));
  EXPECT_EQ(s.preset, ArmPreset::kPaper);
  EXPECT_EQ(s.arm.links[0].mass, 4.185);
  EXPECT_EQ(s.arm.links[1].length, 0.175);
  EXPECT_EQ(s.arm.links[1].com, 0.0875);  // slender rod: l / 2
  EXPECT_DOUBLE_EQ(s.arm.links[1].inertia, 2.854 * 0.175 * 0.175 / 12.0);
  EXPECT_EQ(s.limits.torque[0], 2.5);
  EXPECT_EQ(s.limits.torque[1], 1.0);
  EXPECT_DOUBLE_EQ(s.limits.position_upper[0], 2.0 * std::numbers::pi / 3.0);
  EXPECT_EQ(s.reference.type, ReferenceType::kPaper);
  EXPECT_TRUE(s.guard.enabled);
  EXPECT_TRUE(s.initial_state.on_reference);
  // The paper's start (-0.5, 0.4) with velocity (2, 1.4) (docs/method.md 6).
  const JointState start = InitialState(s);
  EXPECT_EQ(start.q[0], -0.5);
  EXPECT_EQ(start.q[1], 0.4);
  EXPECT_EQ(start.v[0], 2.0);
  EXPECT_EQ(start.v[1], 1.4);
  // Sections written empty mean their defaults.
  EXPECT_EQ(ScenarioToYaml(ParseScenarioText("guard:\nsimulation:\n", "e.yaml")),
            ScenarioToYaml(DefaultScenario()));
}

TEST(ScenarioDefaults, PresetsAndDependentDefaults) {
  const Scenario vertical = ParseScenarioText("arm: {preset: vertical, payload: 2}\n", "v.yaml");
  const auto arm = multibody::VerticalArmParameters();
  const auto limits = multibody::VerticalArmLimits();
  EXPECT_EQ(vertical.preset, ArmPreset::kVertical);
  EXPECT_EQ(vertical.arm.gravity, arm.gravity);
  EXPECT_EQ(vertical.arm.links[0].mass, arm.links[0].mass);
  EXPECT_EQ(vertical.arm.payload, 2.0);
  EXPECT_EQ(vertical.limits.torque, limits.torque);
  EXPECT_EQ(vertical.limits.position_lower, limits.position_lower);
  // Unless given, the guard assumes and the controller uses the true payload.
  EXPECT_EQ(vertical.guard.payload_lower, 2.0);
  EXPECT_EQ(vertical.guard.payload_upper, 2.0);
  EXPECT_EQ(vertical.controller.payload, 2.0);

  const Scenario custom = ParseScenarioText(
      "arm:\n  links:\n    - {mass: 2, length: 0.5}\n    - {mass: 1, length: 0.4, com: 0.1, "
      "inertia: 0.02}\ncontroller: {kv: [10, 30]}\n",
      "c.yaml");
  EXPECT_EQ(custom.preset, ArmPreset::kNone);
  EXPECT_EQ(custom.arm.links[0].com, 0.25);
  EXPECT_DOUBLE_EQ(custom.arm.links[0].inertia, 2 * 0.25 / 12.0);
  EXPECT_EQ(custom.arm.links[1].com, 0.1);
  EXPECT_EQ(custom.arm.links[1].inertia, 0.02);
  EXPECT_EQ(custom.arm.gravity, 0.0);
  EXPECT_EQ(custom.limits.torque, multibody::PaperArmLimits(multibody::Capacity::kHigh).torque);
  // kp = kv^2 / 4 (7) unless given.
  EXPECT_EQ(custom.controller.kp[0], 25.0);
  EXPECT_EQ(custom.controller.kp[1], 225.0);
  const Scenario kp = ParseScenarioText("controller: {kv: [10, 30], kp: [7, 8]}\n", "k.yaml");
  EXPECT_EQ(kp.controller.kp[0], 7.0);
  EXPECT_EQ(kp.controller.kp[1], 8.0);
}

TEST(ScenarioDefaults, ReferenceTypes) {
  const Scenario knots = ParseScenarioText(
      "reference:\n  type: knots\n  knots: [[0, 0.1, 0.2], [2, 1.1, -0.8], [3, 1.1, -0.8]]\n", "k");
  ASSERT_EQ(knots.reference.knots.size(), 3u);
  JointState at = EvaluateReference(knots.reference, 1.0);
  EXPECT_DOUBLE_EQ(at.q[0], 0.6);
  EXPECT_DOUBLE_EQ(at.q[1], -0.3);
  EXPECT_DOUBLE_EQ(at.v[0], 0.5);
  EXPECT_DOUBLE_EQ(at.v[1], -0.5);
  at = EvaluateReference(knots.reference, 10.0);  // held after the last knot
  EXPECT_EQ(at.q[0], 1.1);
  EXPECT_EQ(at.v[0], 0.0);
  EXPECT_DOUBLE_EQ(InitialState(knots).v[0], 0.5);  // leaves along the first segment

  const Scenario sine = ParseScenarioText(
      "reference: {type: sinusoid, offset: [0.1, -0.2], amplitude: [0.5, 1], frequency: [0.25, "
      "0.5], phase: [0, 1.5707963267948966]}\n",
      "s");
  at = EvaluateReference(sine.reference, 1.0);
  EXPECT_DOUBLE_EQ(at.q[0], 0.1 + 0.5 * std::sin(std::numbers::pi / 2));
  EXPECT_NEAR(at.v[0], 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(at.q[1], -0.2 + std::sin(std::numbers::pi + std::numbers::pi / 2));
  EXPECT_DOUBLE_EQ(at.v[1], std::numbers::pi * std::cos(std::numbers::pi * 1.5));

  at = EvaluateReference(DefaultScenario().reference, 2.0);  // (52)
  EXPECT_DOUBLE_EQ(at.q[0], 2.7 - 0.4 / 2);
  EXPECT_DOUBLE_EQ(at.q[1], 2.64 - 0.4 / 3);
}

TEST(ScenarioRoundTrip, WrittenFormReadsBackBitForBit) {
  Scenario s = DefaultScenario();
  s.preset = ArmPreset::kNone;
  s.arm.links[0].mass = 0.1 + 0.2;  // not a short decimal
  s.arm.links[1].inertia = 1.0 / 3.0 * 0.01;
  s.arm.gravity = 9.81;
  s.arm.payload = 0.3;
  s.limits.torque = {std::nextafter(40.0, 50.0), 12.5};
  s.limits.position_lower[1] = -std::numbers::pi / 2;
  s.reference.type = ReferenceType::kKnots;
  s.reference.knots = {{0.0, {0.1, 0.2}}, {0.5, {0.1, 0.2}}, {1.0 / 3.0 + 1, {2.9, -2.5}}};
  s.guard.enabled = false;
  s.guard.check_method = safety::CheckMethod::kPaperBox;
  s.guard.payload_lower = 0.2;
  s.guard.payload_upper = 0.7;
  s.guard.max_boxes = 1234;
  s.guard.torque_reserve = 0.05;
  s.controller.payload = 0.45;
  s.simulation.plant = diagrams::PlantKind::kAnalytic;
  s.simulation.integrator = systems::IntegratorKind::kArkodeDormandPrince;
  s.simulation.rtol = 1e-9;
  s.initial_state = {false, {0.2, -0.1}, {0.5, 1e-300}};
  const std::string text = ScenarioToYaml(s, "a comment\nover two lines");
  EXPECT_EQ(text.rfind("# a comment\n# over two lines\n", 0), 0u);
  const Scenario back = ParseScenarioText(text, "back.yaml");
  EXPECT_EQ(ScenarioToYaml(back), ScenarioToYaml(s));
  EXPECT_EQ(back.arm.links[0].mass, 0.1 + 0.2);
  EXPECT_EQ(back.arm.links[1].inertia, 1.0 / 3.0 * 0.01);
  EXPECT_EQ(back.limits.torque[0], std::nextafter(40.0, 50.0));
  EXPECT_EQ(back.reference.knots[2].t, 1.0 / 3.0 + 1);
  EXPECT_EQ(back.initial_state.v[1], 1e-300);
  EXPECT_FALSE(back.guard.enabled);
  EXPECT_EQ(back.guard.check_method, safety::CheckMethod::kPaperBox);
  EXPECT_EQ(back.simulation.integrator, systems::IntegratorKind::kArkodeDormandPrince);

  Scenario sine = DefaultScenario();
  sine.reference.type = ReferenceType::kSinusoid;
  sine.reference.amplitude = {0.3, 0.2};
  sine.reference.phase = {std::numbers::pi / 2, -std::numbers::pi / 2};
  EXPECT_EQ(ScenarioToYaml(ParseScenarioText(ScenarioToYaml(sine), "s")), ScenarioToYaml(sine));
  // The vertical preset is kept by name.
  const Scenario vertical = ParseScenarioText("arm: {preset: vertical}", "v");
  EXPECT_EQ(ParseScenarioText(ScenarioToYaml(vertical), "v2").preset, ArmPreset::kVertical);
}

// The example scenarios shipped with the command are valid and read back.
TEST(ScenarioExamples, AllValidate) {
  const std::filesystem::path folder =
      std::filesystem::path(ARMGUARD_SOURCE_DIR) / "cli" / "scenarios";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    if (IsChainScenarioText(ReadScenarioFileText(entry.path().string()))) {
      const ChainScenario s = LoadChainScenarioFile(entry.path().string());
      EXPECT_EQ(ChainScenarioToYaml(ParseChainScenarioText(ChainScenarioToYaml(s), "again")),
                ChainScenarioToYaml(s));
      ++files;
      continue;
    }
    const Scenario s = ParseScenarioFile(entry.path().string());
    EXPECT_EQ(ScenarioToYaml(ParseScenarioText(ScenarioToYaml(s), "again")), ScenarioToYaml(s));
    ++files;
  }
  EXPECT_GE(files, 5);
}

TEST(ScenarioErrors, UnknownKeys) {
  ExpectError("guard:\n  perod: 0.01\n", 2, "guard.perod", "0.01", "period");
  ExpectError("arm: {preset: paper}\nsimulaton:\n  duration: 1\n", 2, "simulaton", "duration",
              "initial_state");
  ExpectError(
      "arm:\n  links:\n    - {mass: 1, length: 0.2, mas: 3}\n    - {mass: 1, length: 0.2}\n", 3,
      "arm.links[0].mas", "3", "inertia");
  ExpectError("initial_state: {q: [0, 0], w: [0, 0]}\n", 1, "initial_state.w", "[0, 0]", "q, v");
  ExpectError("guard:\n  period: 0.01\n  period: 0.02\n", 3, "guard.period", "0.02",
              "each key once");
}

TEST(ScenarioErrors, WrongTypes) {
  ExpectError("guard:\n  period: fast\n", 2, "guard.period", "fast", "> 0");
  ExpectError("guard:\n  period: [0.01]\n", 2, "guard.period", "[0.01]", "> 0");
  ExpectError("guard:\n  enabled: maybe\n", 2, "guard.enabled", "maybe", "true or false");
  ExpectError("guard:\n  max_boxes: 2.5\n", 2, "guard.max_boxes", "2.5", "integer");
  ExpectError("guard:\n  check: exact\n", 2, "guard.check", "exact", "path | paper");
  ExpectError("simulation:\n  integrator: euler\n", 2, "simulation.integrator", "euler",
              "cvode_bdf | cvode_adams | arkode_dp5");
  ExpectError("simulation:\n  plant: gazebo\n", 2, "simulation.plant", "gazebo",
              "simbody | analytic");
  ExpectError("arm:\n  preset: scara\n", 2, "arm.preset", "scara", "paper | vertical");
  ExpectError("limits:\n  velocity: [3, 3, 3]\n", 2, "limits.velocity", "[3, 3, 3]", "two");
  ExpectError("limits:\n  torque: 2\n", 2, "limits.torque", "2", "two");
  ExpectError("limits:\n  position: [1, 2]\n", 2, "limits.position[0]", "1", "[lo, hi]");
  ExpectError("arm:\n  links: {mass: 1}\n", 2, "arm.links", "mass", "list of two");
  ExpectError("guard: on\n", 1, "guard", "on", "keys enabled");
  ExpectError("initial_state: rest\n", 1, "initial_state", "rest", "'reference' or a map");
  ExpectError("reference:\n  type: knots\n  knots: [[0, 1], [1, 2, 3]]\n", 3, "reference.knots[0]",
              "[0, 1]", "[t, q1, q2]");
  ExpectError("controller:\n  kv: [.nan, 20]\n", 2, "controller.kv[0]", ".nan", "> 0");
  ExpectError("arm:\n  gravity: .inf\n", 2, "arm.gravity", ".inf", ">= 0");
}

TEST(ScenarioErrors, OutOfRange) {
  ExpectError("arm:\n  links:\n    - {mass: -1, length: 0.2}\n    - {mass: 1, length: 0.2}\n", 3,
              "arm.links[0].mass", "-1", "> 0 (kg)");
  ExpectError("arm:\n  links:\n    - {mass: 1, length: 0.2}\n    - {mass: 1, length: 0}\n", 4,
              "arm.links[1].length", "0", "> 0 (m)");
  ExpectError(
      "arm:\n  links:\n    - {mass: 1, length: 0.2, com: 0.3}\n    - {mass: 1, length: 0.2}\n", 3,
      "arm.links[0].com", "0.3", "[0, length = 0.2]");
  ExpectError(
      "arm:\n  links:\n    - {mass: 1, length: 0.2, inertia: -0.1}\n    - {mass: 1, length: 0.2}\n",
      3, "arm.links[0].inertia", "-0.1", ">= 0");
  ExpectError("arm:\n  payload: -0.5\n", 2, "arm.payload", "-0.5", ">= 0");
  ExpectError("limits:\n  position: [[-1, 1], [1, -1]]\n", 2, "limits.position[1]", "[1, -1]",
              "lo < hi");
  ExpectError("limits:\n  position: [[0.5, 0.5], [-1, 1]]\n", 2, "limits.position[0]", "[0.5, 0.5]",
              "lo < hi");
  ExpectError("limits:\n  velocity: [3, 0]\n", 2, "limits.velocity[1]", "0", "> 0 (rad/s)");
  ExpectError("limits:\n  torque: [-2.5, 1]\n", 2, "limits.torque[0]", "-2.5", "> 0 (Nm)");
  // The guard's ranges are safety::Validate(GuardSettings)'s, on the keys.
  ExpectError("guard:\n  period: 0\n", 2, "guard.period", "0", "> 0 s");
  ExpectError("guard:\n  period: -0.01\n", 2, "guard.period", "-0.01", "> 0 s");
  ExpectError("guard:\n  margin: -0.001\n", 2, "guard.margin", "-0.001", ">= 0");
  ExpectError("guard:\n  margin: 2.5\n", 2, "guard.margin", "2.5",
              "< 2.0943951023931953 rad (half of joint 1's range)");
  ExpectError("guard:\n  lambda: 1.5\n", 2, "guard.lambda", "1.5", "[0, 1]");
  ExpectError("guard:\n  epsilon: 0\n", 2, "guard.epsilon", "0", "> 0");
  ExpectError("guard:\n  max_boxes: 0\n", 2, "guard.max_boxes", "0", "[1, 1000000]");
  ExpectError("guard:\n  payload: [1.3, 0.8]\n", 2, "guard.payload", "[1.3, 0.8]", "lo <= hi");
  ExpectError("guard:\n  payload: [-1, 0.8]\n", 2, "guard.payload", "[-1, 0.8]", "0 <= lo");
  ExpectError("guard:\n  torque_reserve: 1\n", 2, "guard.torque_reserve", "1", "[0, 1)");
  ExpectError("controller:\n  kv: [20, -1]\n", 2, "controller.kv[1]", "-1", "> 0");
  ExpectError("controller:\n  kp: [0, 100]\n", 2, "controller.kp[0]", "0", "> 0");
  ExpectError("controller:\n  payload: -1\n", 2, "controller.payload", "-1", ">= 0");
  ExpectError("simulation:\n  duration: 0\n", 2, "simulation.duration", "0", "(0, 10000]");
  ExpectError("simulation:\n  rtol: 1\n", 2, "simulation.rtol", "1", "(0, 1)");
  ExpectError("simulation:\n  atol: 0\n", 2, "simulation.atol", "0", "> 0");
  ExpectError("simulation:\n  duration: 1\n  log_period: 2\n", 3, "simulation.log_period", "2",
              "(0, simulation.duration = 1]");
}

TEST(ScenarioErrors, ReferenceShapes) {
  ExpectError("reference:\n  type: knots\n", 2, "reference.knots", "knots", "at least two knots");
  ExpectError("reference:\n  type: knots\n  knots: [[0, 0, 0]]\n", 3, "reference.knots",
              "[[0, 0, 0]]", "at least two knots");
  ExpectError("reference:\n  type: knots\n  knots: [[0, 0, 0], [1, 0, 0], [1, 1, 1]]\n", 3,
              "reference.knots[2]", "[1, 1, 1]", "strictly increasing");
  ExpectError("reference:\n  type: knots\n  knots: [[-1, 0, 0], [1, 0, 0]]\n", 3,
              "reference.knots[0]", "[-1, 0, 0]", "t >= 0");
  ExpectError("reference:\n  type: paper\n  amplitude: [1, 1]\n", 3, "reference.amplitude",
              "[1, 1]", "type: sinusoid");
  ExpectError("reference:\n  type: sinusoid\n  frequency: [-1, 1]\n", 3, "reference.frequency[0]",
              "-1", ">= 0 (Hz)");
  ExpectError("reference:\n  type: sinusoid\n  amplitude: [-1, 1]\n", 3, "reference.amplitude[0]",
              "-1", ">= 0 (rad)");
  ExpectError("arm:\n  links:\n    - {mass: 1}\n    - {mass: 1, length: 0.2}\n", 3,
              "arm.links[0].length", "mass", "every link needs mass and length");
}

TEST(ScenarioErrors, InitialStateOutsideTheLimits) {
  ExpectError("initial_state: {q: [2.5, 0]}\n", 1, "initial_state.q[0]", "2.5",
              "limits.position[0] = [-2.0943951023931953, 2.0943951023931953]");
  ExpectError("initial_state:\n  q: [0, 0]\n  v: [0, -3.5]\n", 3, "initial_state.v[1]", "-3.5",
              "limits.velocity[1] = 3");
  // A default initial state (on the reference) that the limits exclude is
  // blamed on the first of initial_state / the limit / the reference written.
  ExpectError("limits:\n  velocity: [1.5, 3]\n", 2, "initial_state", "v1(0) = 2",
              "limits.velocity[0] = 1.5");
  ExpectError("reference:\n  type: knots\n  knots: [[0, 2.5, 0], [1, 0, 0]]\n", 1, "initial_state",
              "q1(0) = 2.5", "initial_state {q, v}");
  ExpectError("limits:\n  position: [[0, 2], [-2, 2]]\ninitial_state: reference\n", 3,
              "initial_state", "q1(0) = -0.5", "limits.position[0] = [0, 2]");
}

TEST(ScenarioErrors, NotYaml) {
  ExpectError("guard: {period: 0.01\n", 2, "(document)", "(end of file)", "sections arm");
  ExpectError("guard:\n  period: 0.01\n lambda: [1\n", 3, "(document)", "lambda", "sections arm");
  ExpectError("just a sentence\n", 1, "(document)", "just a sentence", "sections arm");
  ExpectError("- 1\n- 2\n", 1, "(document)", "[1, 2]", "sections arm");
  ExpectError("guard: {}\n---\nguard: {}\n", 2, "(document)", "---", "one document");
  // yaml-cpp alone would hang on the first and read the second as empty.
  ExpectError(",\n", 1, "(document)", "','", "one document");
  ExpectError(",# a comment\narm: {preset: scara}\n", 1, "(document)", ",# a comment",
              "one document");
}

TEST(ScenarioErrors, UnreadableFile) {
  try {
    ParseScenarioFile("/nonexistent/dir/s.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/dir/s.yaml");
    EXPECT_EQ(e.key(), "(file)");
    EXPECT_NE(std::string(e.what()).find("cannot be opened"), std::string::npos);
  }
}

TEST(ScenarioErrors, ScenariosBuiltInCodeAreCheckedToo) {
  Scenario s = DefaultScenario();
  EXPECT_NO_THROW(ValidateScenario(s));
  s.guard.period = -1;
  try {
    ValidateScenario(s);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "guard.period");
    EXPECT_EQ(e.value(), "-1");
    EXPECT_EQ(e.line(), 0);
  }
  s = DefaultScenario();
  s.initial_state = {false, {0.0, 0.0}, {0.0, std::nan("")}};
  EXPECT_THROW(ValidateScenario(s), ScenarioError);
}

// ---------------------------------------------------------------------------
// The hardware section.

// Torque limits the default axes (DefaultGalilAxes: 2.74945 and 1.09978 Nm
// at 9.998 V) can make, so that a section with the default axes is valid.
const char* const kCoveredLimits = "limits:\n  torque: [2.4, 0.95]\n";
// A guard margin beyond the controller brake's (hardware.controller_brake.margin,
// 0.02 rad), as every scenario with a hardware section needs; written last so
// that the line numbers of the sections before it stay as they are.
const char* const kBrakeMargin = "guard:\n  margin: 0.05\n";

void ExpectSameAxis(const drivers::GalilAxisScaling& a, const drivers::GalilAxisScaling& b) {
  EXPECT_EQ(a.axis, b.axis);
  EXPECT_EQ(a.counts_per_radian, b.counts_per_radian);
  EXPECT_EQ(a.amplifier_gain, b.amplifier_gain);
  EXPECT_EQ(a.torque_constant, b.torque_constant);
  EXPECT_EQ(a.direction, b.direction);
  EXPECT_EQ(a.position_offset, b.position_offset);
  EXPECT_EQ(a.voltage_offset, b.voltage_offset);
  EXPECT_EQ(a.voltage_limit, b.voltage_limit);
}

// The section's defaults are the driver's and the hardware diagram's own.
TEST(ScenarioHardware, DefaultsAreTheDriversAndTheHardwareDiagrams) {
  const drivers::GalilArmDriverOptions driver;
  const diagrams::HardwareOptions diagram;
  for (const std::string& text :
       {std::string(), std::string(kCoveredLimits) + "hardware:\n" + kBrakeMargin}) {
    SCOPED_TRACE(text);
    const Scenario s = ParseScenarioText(text, "h.yaml");
    const HardwareSpec& h = s.hardware;
    EXPECT_EQ(h.given, !text.empty());
    EXPECT_EQ(h.address, "");
    EXPECT_EQ(h.period, driver.period);
    EXPECT_EQ(h.cycle_timeout_ms * 1e6, static_cast<double>(driver.cycle_timeout.count()));
    EXPECT_EQ(h.setup_timeout_ms * 1e6, static_cast<double>(driver.setup_timeout.count()));
    EXPECT_EQ(h.connect_timeout_ms * 1e6, static_cast<double>(driver.connect_timeout.count()));
    EXPECT_EQ(h.max_late_cycles, driver.max_consecutive_deadline_misses);
    EXPECT_EQ(h.max_lateness_ms * 1e6, static_cast<double>(driver.max_lateness.count()));
    EXPECT_EQ(h.velocity_source, drivers::GalilVelocitySource::kDifferentiatedPositions);
    EXPECT_EQ(driver.velocity_source, drivers::GalilVelocitySource::kDifferentiatedPositions);
    EXPECT_EQ(h.define_positions, driver.define_positions);
    EXPECT_EQ(h.require_watchdog, driver.require_watchdog);
    EXPECT_EQ(h.heartbeat_every, driver.heartbeat_every);
    for (int j = 0; j < 2; ++j) ExpectSameAxis(h.axes[j], driver.axes[j]);
    EXPECT_EQ(h.stop.time_constant, diagram.stop_time_constant);
    EXPECT_EQ(h.stop.speed, diagram.stop_speed);
    EXPECT_EQ(h.stop.timeout, diagram.stop_timeout);
    EXPECT_EQ(h.start.speed, driver.start_speed_limit);
    EXPECT_EQ(h.start.speed_interval, driver.start_speed_interval);
    EXPECT_EQ(h.start.pose_check, drivers::GalilStartPoseCheck::kAuto);
    EXPECT_EQ(driver.start_pose_check, drivers::GalilStartPoseCheck::kAuto);
    EXPECT_EQ(h.start.pose_tolerance, driver.start_pose_tolerance);
    EXPECT_EQ(h.start.sole_client, driver.require_sole_client);
    // The controller brake's: the program's default margin
    // (drivers::MakeGalilBrakeConstants), the emulated program's loop.
    EXPECT_TRUE(h.controller_brake.guard_keeps);
    EXPECT_EQ(h.controller_brake.margin, 0.02);
    EXPECT_EQ(h.controller_brake.loop_ms, drivers::GalilControllerModelOptions{}.program_loop_ms);
  }
  // A stop written with only some keys keeps the others' defaults.
  const Scenario s = ParseScenarioText(
      std::string(kCoveredLimits) + "hardware:\n  stop: {speed: 0.02}\n" + kBrakeMargin, "h.yaml");
  EXPECT_EQ(s.hardware.stop.speed, 0.02);
  EXPECT_EQ(s.hardware.stop.time_constant, diagram.stop_time_constant);
}

const char* const kFullHardware =
    "hardware:\n"
    "  address: \"10.0.0.7:1023\"\n"
    "  period: 0.002\n"
    "  cycle_timeout_ms: 7.5\n"
    "  setup_timeout_ms: 750\n"
    "  connect_timeout_ms: 1500\n"
    "  max_late_cycles: 25\n"
    "  max_lateness_ms: 250\n"
    "  velocity_source: tv\n"
    "  define_positions: false\n"
    "  require_watchdog: false\n"
    "  heartbeat_every: 4\n"
    "  axes:\n"
    "    - axis: C\n"
    "      counts_per_radian: 100000\n"
    "      amplifier_gain: 0.75\n"
    "      torque_constant: 0.4\n"
    "      direction: -1\n"
    "      position_offset: 0.125\n"
    "      voltage_offset: -0.01\n"
    "      voltage_limit: 9.5\n"
    "    - {axis: D, counts_per_radian: 40000.5, amplifier_gain: 1.25, torque_constant: 0.1,\n"
    "       direction: 1, position_offset: -0.25, voltage_offset: 0.02, voltage_limit: 8.5}\n"
    "  stop: {time_constant: 0.05, speed: 0.005, timeout: 1.5}\n"
    "  start: {speed: 0.03, interval: 0.1, pose_check: required, pose_tolerance: 0.002,\n"
    "          sole_client: false}\n"
    "  controller_brake: {guard_keeps: false, watchdog_ms: 45, loop_ms: 5, margin: 0.03,\n"
    "                     position_allowance: 0.002, velocity_allowance: 0.04,\n"
    "                     feedback_torque: [0.25, 0.125]}\n";

TEST(ScenarioHardware, EveryFieldIsRead) {
  const Scenario s = ParseScenarioText(kFullHardware, "h.yaml");
  const HardwareSpec& h = s.hardware;
  EXPECT_TRUE(h.given);
  EXPECT_EQ(h.address, "10.0.0.7:1023");
  EXPECT_EQ(h.period, 0.002);
  EXPECT_EQ(h.cycle_timeout_ms, 7.5);
  EXPECT_EQ(h.setup_timeout_ms, 750.0);
  EXPECT_EQ(h.connect_timeout_ms, 1500.0);
  EXPECT_EQ(h.max_late_cycles, 25);
  EXPECT_EQ(h.max_lateness_ms, 250.0);
  EXPECT_EQ(h.velocity_source, drivers::GalilVelocitySource::kControllerTV);
  EXPECT_FALSE(h.define_positions);
  EXPECT_FALSE(h.require_watchdog);
  EXPECT_EQ(h.heartbeat_every, 4);
  EXPECT_EQ(h.start.speed, 0.03);
  EXPECT_EQ(h.start.speed_interval, 0.1);
  EXPECT_EQ(h.start.pose_check, drivers::GalilStartPoseCheck::kRequired);
  EXPECT_EQ(h.start.pose_tolerance, 0.002);
  EXPECT_FALSE(h.start.sole_client);
  EXPECT_FALSE(h.controller_brake.guard_keeps);
  EXPECT_EQ(h.controller_brake.watchdog_ms, 45.0);
  EXPECT_EQ(h.controller_brake.loop_ms, 5.0);
  EXPECT_EQ(h.controller_brake.margin, 0.03);
  EXPECT_EQ(h.controller_brake.position_allowance, 0.002);
  EXPECT_EQ(h.controller_brake.velocity_allowance, 0.04);
  ASSERT_TRUE(h.controller_brake.feedback_torque.has_value());
  EXPECT_EQ((*h.controller_brake.feedback_torque)[0], 0.25);
  EXPECT_EQ((*h.controller_brake.feedback_torque)[1], 0.125);
  // And into the driver's options.
  const drivers::GalilArmDriverOptions d = DriverSettingsOf(h);
  EXPECT_EQ(d.max_lateness, std::chrono::milliseconds(250));
  EXPECT_EQ(d.start_speed_limit, 0.03);
  EXPECT_EQ(d.start_speed_interval, 0.1);
  EXPECT_EQ(d.start_pose_check, drivers::GalilStartPoseCheck::kRequired);
  EXPECT_EQ(d.start_pose_tolerance, 0.002);
  EXPECT_FALSE(d.require_sole_client);
  drivers::GalilAxisScaling a;
  a.axis = 'C';
  a.counts_per_radian = 100000;
  a.amplifier_gain = 0.75;
  a.torque_constant = 0.4;
  a.direction = -1;
  a.position_offset = 0.125;
  a.voltage_offset = -0.01;
  a.voltage_limit = 9.5;
  ExpectSameAxis(h.axes[0], a);
  drivers::GalilAxisScaling b;
  b.axis = 'D';
  b.counts_per_radian = 40000.5;
  b.amplifier_gain = 1.25;
  b.torque_constant = 0.1;
  b.direction = 1;
  b.position_offset = -0.25;
  b.voltage_offset = 0.02;
  b.voltage_limit = 8.5;
  ExpectSameAxis(h.axes[1], b);
  EXPECT_EQ(h.stop.time_constant, 0.05);
  EXPECT_EQ(h.stop.speed, 0.005);
  EXPECT_EQ(h.stop.timeout, 1.5);
  // The paper's limits stay: (9.5 - 0.01) x 0.75 x 0.4 = 2.847 Nm >= 2.5 and
  // (8.5 - 0.02) x 1.25 x 0.1 = 1.06 Nm >= 1.0.
  EXPECT_EQ(s.limits.torque[0], 2.5);
  EXPECT_EQ(s.limits.torque[1], 1.0);
}

TEST(ScenarioHardware, WrittenFormReadsBackBitForBit) {
  for (const std::string& text :
       {std::string(), std::string(kCoveredLimits) + "hardware:\n" + kBrakeMargin,
        std::string(kFullHardware)}) {
    SCOPED_TRACE(text);
    const Scenario s = ParseScenarioText(text, "h.yaml");
    const std::string yaml = ScenarioToYaml(s, "resolved");
    const Scenario back = ParseScenarioText(yaml, "again.yaml");
    EXPECT_EQ(ScenarioToYaml(back, "resolved"), yaml);
    EXPECT_EQ(back.hardware.given, s.hardware.given);
    EXPECT_EQ(back.hardware.address, s.hardware.address);
    EXPECT_EQ(back.hardware.cycle_timeout_ms, s.hardware.cycle_timeout_ms);
    for (int j = 0; j < 2; ++j) ExpectSameAxis(back.hardware.axes[j], s.hardware.axes[j]);
    // Without a section in the file the written form shows the defaults as
    // a comment; with one, as keys.
    EXPECT_NE(yaml.find(s.hardware.given ? "\nhardware:\n" : "\n# hardware:\n"), std::string::npos)
        << yaml;
  }
  // Numbers that need all their digits survive too.
  Scenario s =
      ParseScenarioText(std::string(kCoveredLimits) + "hardware:\n" + kBrakeMargin, "h.yaml");
  s.hardware.axes[1].counts_per_radian = 1.0 / 3.0 * 1e5;
  s.hardware.axes[0].position_offset = 0.1 + 0.2;
  s.hardware.period = 0.001 * 0.7;
  const Scenario back = ParseScenarioText(ScenarioToYaml(s), "again.yaml");
  EXPECT_EQ(back.hardware.axes[1].counts_per_radian, s.hardware.axes[1].counts_per_radian);
  EXPECT_EQ(back.hardware.axes[0].position_offset, s.hardware.axes[0].position_offset);
  EXPECT_EQ(back.hardware.period, s.hardware.period);
}

// A section on the paper's limits: each message names the section's key.
std::string WithHardware(const std::string& section) {
  return std::string(kCoveredLimits) + "hardware:\n" + section + kBrakeMargin;
}

TEST(ScenarioHardware, BadValuesNameTheKey) {
  // Line 3 is the first line of the section's content.
  ExpectError(WithHardware("  period: 0\n"), 4, "hardware.period", "0", "(0, 1]");
  ExpectError(WithHardware("  period: 2\n"), 4, "hardware.period", "2", "(0, 1]");
  ExpectError(WithHardware("  period: fast\n"), 4, "hardware.period", "fast", "(0, 1]");
  ExpectError(WithHardware("  cycle_timeout_ms: -1\n"), 4, "hardware.cycle_timeout_ms", "-1",
              "(0, 10000]");
  ExpectError(WithHardware("  setup_timeout_ms: 1e9\n"), 4, "hardware.setup_timeout_ms", "1e+09",
              "(0, 60000]");
  ExpectError(WithHardware("  connect_timeout_ms: 0\n"), 4, "hardware.connect_timeout_ms", "0",
              "(0, 60000]");
  ExpectError(WithHardware("  max_late_cycles: 0\n"), 4, "hardware.max_late_cycles", "0",
              "[1, 1000000]");
  ExpectError(WithHardware("  max_late_cycles: 2.5\n"), 4, "hardware.max_late_cycles", "2.5",
              "integer");
  ExpectError(WithHardware("  max_lateness_ms: 0\n"), 4, "hardware.max_lateness_ms", "0",
              "a number in (0, 60000] (ms)");
  ExpectError(WithHardware("  max_lateness_ms: 70000\n"), 4, "hardware.max_lateness_ms", "70000",
              "a number in (0, 60000] (ms)");
  ExpectError(WithHardware("  max_lateness_ms: late\n"), 4, "hardware.max_lateness_ms", "late",
              "(0, 60000]");
  ExpectError(WithHardware("  heartbeat_every: 0\n"), 4, "hardware.heartbeat_every", "0",
              "[1, 1000000]");
  ExpectError(WithHardware("  velocity_source: encoder\n"), 4, "hardware.velocity_source",
              "encoder", "differentiated | tv");
  ExpectError(WithHardware("  define_positions: maybe\n"), 4, "hardware.define_positions", "maybe",
              "true or false");
  ExpectError(WithHardware("  require_watchdog: 3\n"), 4, "hardware.require_watchdog", "3",
              "true or false");
  ExpectError(WithHardware("  address: localhost\n"), 4, "hardware.address", "localhost",
              "HOST:PORT");
  ExpectError(WithHardware("  address: \"127.0.0.1:0\"\n"), 4, "hardware.address", "127.0.0.1:0",
              "PORT in [1, 65535]");
  ExpectError(WithHardware("  address: [1, 2]\n"), 4, "hardware.address", "[1, 2]", "HOST:PORT");
  // The stop: diagrams::Validate(HardwareOptions)'s rules on the scenario's keys.
  ExpectError(WithHardware("  stop: {time_constant: 0}\n"), 4, "hardware.stop.time_constant", "0",
              "> 0 (s)");
  ExpectError(WithHardware("  stop:\n    speed: -0.1\n"), 5, "hardware.stop.speed", "-0.1",
              "> 0 (rad/s)");
  ExpectError(WithHardware("  stop: {timeout: 100}\n"), 4, "hardware.stop.timeout", "100",
              "[0, 60] (s)");
  ExpectError(WithHardware("  stop: 2\n"), 4, "hardware.stop", "2",
              "time_constant, speed, timeout");
  // The start-up checks: types here, the driver's rules on the scenario's keys.
  ExpectError(WithHardware("  start: {pose_check: sometimes}\n"), 4, "hardware.start.pose_check",
              "sometimes", "auto | required | off");
  ExpectError(WithHardware("  start: {sole_client: 2}\n"), 4, "hardware.start.sole_client", "2",
              "true or false");
  ExpectError(WithHardware("  start: {speed: 0}\n"), 4, "hardware.start.speed", "0",
              "finite and > 0 (rad/s)");
  ExpectError(WithHardware("  start: {interval: 0.001}\n"), 4, "hardware.start.interval", "0.001",
              "one encoder count of joint 1 over it is 0.0392699 rad/s");
  ExpectError(WithHardware("  start: {spede: 1}\n"), 4, "hardware.start.spede", "1", "speed");
}

// An axis written as `fields` for joint 2 (joint 1 the default axis A).
std::string WithAxis2(const std::string& fields) {
  return WithHardware("  axes:\n    - {axis: A}\n    - {axis: B, " + fields + "}\n");
}

TEST(ScenarioHardware, BadAxesNameTheAxisAndTheField) {
  // drivers::Validate(GalilAxisScaling)'s rules, on hardware.axes[1].*; line 6.
  ExpectError(WithAxis2("counts_per_radian: -3"), 6, "hardware.axes[1].counts_per_radian", "-3",
              "> 0 (encoder counts per joint radian)");
  ExpectError(WithAxis2("amplifier_gain: 0"), 6, "hardware.axes[1].amplifier_gain", "0",
              "> 0 (A/V)");
  ExpectError(WithAxis2("torque_constant: .inf"), 6, "hardware.axes[1].torque_constant", ".inf",
              "> 0");
  ExpectError(WithAxis2("direction: 2"), 6, "hardware.axes[1].direction", "2", "+1 or -1");
  ExpectError(WithAxis2("direction: 0.5"), 6, "hardware.axes[1].direction", "0.5", "+1 or -1");
  ExpectError(WithAxis2("voltage_limit: 10"), 6, "hardware.axes[1].voltage_limit", "10",
              "(0, 9.998] V");
  ExpectError(WithAxis2("voltage_offset: 9.998"), 6, "hardware.axes[1].voltage_offset", "9.998",
              "smaller in magnitude than voltage_limit");
  ExpectError(WithAxis2("position_offset: .nan"), 6, "hardware.axes[1].position_offset", ".nan",
              "finite");
  ExpectError(WithHardware("  axes:\n    - {axis: A}\n    - {axis: Z}\n"), 6,
              "hardware.axes[1].axis", "Z", "'A' to 'H'");
  ExpectError(WithHardware("  axes:\n    - {axis: A}\n    - {axis: AB}\n"), 6,
              "hardware.axes[1].axis", "AB", "axis letter");
  ExpectError(WithHardware("  axes:\n    - {axis: B}\n    - {axis: B}\n"), 6,
              "hardware.axes[1].axis", "B", "must differ from axes[0].axis");
  // +1 is accepted as a direction.
  EXPECT_EQ(ParseScenarioText(WithAxis2("direction: +1"), "h.yaml").hardware.axes[1].direction, 1);
  EXPECT_EQ(ParseScenarioText(WithAxis2("direction: -1"), "h.yaml").hardware.axes[1].direction, -1);
}

TEST(ScenarioHardware, UnknownKeysAndShapes) {
  ExpectError(WithHardware("  perod: 0.001\n"), 4, "hardware.perod", "0.001", "period");
  ExpectError(WithAxis2("gain: 0.5"), 6, "hardware.axes[1].gain", "0.5", "amplifier_gain");
  ExpectError(WithHardware("  stop: {sped: 1}\n"), 4, "hardware.stop.sped", "1", "speed");
  ExpectError(WithHardware("  period: 0.001\n  period: 0.002\n"), 5, "hardware.period", "0.002",
              "each key once");
  ExpectError(WithHardware("  axes:\n    - {axis: A}\n"), 5, "hardware.axes", "axis",
              "a list of two maps");
  ExpectError(WithHardware("  axes:\n    - {axis: A}\n    - {axis: B}\n    - {axis: C}\n"), 5,
              "hardware.axes", "axis", "a list of two maps");
  ExpectError(WithHardware("  axes: {axis: A}\n"), 4, "hardware.axes", "axis",
              "a list of two maps");
  ExpectError(WithHardware("  axes:\n    - A\n    - B\n"), 5, "hardware.axes[0]", "A",
              "counts_per_radian");
  ExpectError("hardware: 1\n", 1, "hardware", "1", "keys address");
  ExpectError("hardwear:\n  period: 0.001\n", 1, "hardwear", "period", "hardware");
}

TEST(ScenarioHardware, AxesMustMakeTheTorqueLimits) {
  // Limits [2.8, 1.0] with the default axes: joint 1 makes
  // 9.998 V x 0.5 A/V x 0.55 Nm/A = 2.74945 Nm.
  const std::string strong = "limits:\n  torque: [2.8, 1.0]\nhardware:\n";
  ExpectError(strong, 3, "hardware.axes[0].voltage_limit", "9.998",
              "limits.torque[0] <= 2.74945 Nm");
  {
    const ScenarioError e = ErrorOf(strong);
    for (const char* part : {"2.74945 Nm", "limits.torque[0] = 2.8 Nm", "amplifier_gain 0.5 A/V",
                             "torque_constant 0.55 Nm/A", "voltage_limit 9.998 V"}) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << part << ": " << e.what();
    }
  }
  // Joint 2 on a file that writes the axis: the place is the axis's
  // voltage_limit; the remedy names the voltage that would do:
  // 0.99 / (0.5 x 0.22) = 9 V.
  ExpectError(
      "limits:\n  torque: [2.4, 0.99]\nhardware:\n  axes:\n    - {axis: A}\n"
      "    - {axis: B, voltage_limit: 8}\n",
      6, "hardware.axes[1].voltage_limit", "8", "voltage_limit >= 9 V");
  // The voltage offset eats into the range in one direction:
  // (9.998 - 1.5) x 0.275 = 2.33695 < 2.4.
  ExpectError(WithHardware("  axes:\n    - {axis: A, voltage_offset: 1.5}\n    - {axis: B}\n"), 5,
              "hardware.axes[0].voltage_limit", "9.998", "limits.torque[0] <= 2.33695 Nm");
  // Covered exactly is enough; just below is not.
  const std::string exact =
      "limits:\n  torque: [2.5, 1.0]\nhardware:\n  axes:\n"
      "    - {axis: A, voltage_limit: 5, amplifier_gain: 1, torque_constant: 0.5}\n"
      "    - {axis: B, voltage_limit: 5, amplifier_gain: 1, torque_constant: 0.2}\n" +
      std::string(kBrakeMargin);
  EXPECT_NO_THROW(ParseScenarioText(exact, "h.yaml"));
  ExpectError(
      "limits:\n  torque: [2.5, 1.0001]\nhardware:\n  axes:\n"
      "    - {axis: A, voltage_limit: 5, amplifier_gain: 1, torque_constant: 0.5}\n"
      "    - {axis: B, voltage_limit: 5, amplifier_gain: 1, torque_constant: 0.2}\n",
      6, "hardware.axes[1].voltage_limit", "5", "limits.torque[1] <= 1 Nm");
  // The full section above with joint 2 at 8 V: (8 - 0.02) x 1.25 x 0.1 = 0.9975 Nm;
  // the flow map's second line is where voltage_limit is written.
  std::string full = kFullHardware;
  full.replace(full.find("voltage_limit: 8.5"), 18, "voltage_limit: 8");
  ExpectError(full, 23, "hardware.axes[1].voltage_limit", "8", "limits.torque[1] <= 0.9975 Nm");
  // Without a section the defaults are not held against the limits (the
  // command warns instead).
  EXPECT_NO_THROW(ParseScenarioText("limits:\n  torque: [2.5, 1.0]\n", "h.yaml"));
}

TEST(ScenarioHardware, TheSectionMustSuitTheRestOfTheScenario) {
  ExpectError(WithHardware("  period: 0.02\n"), 4, "hardware.period", "0.02",
              "a servo period <= guard.period");
  ExpectError(std::string(kCoveredLimits) + "initial_state: {q: [0, 0], v: [0.1, 0]}\nhardware:\n" +
                  kBrakeMargin,
              3, "initial_state.v", "[0.1, 0]", "[0, 0]");
  // The guard's stops must end inside the controller brake's targets.
  ExpectError(std::string(kCoveredLimits) + "hardware:\n  controller_brake: {margin: 0.03}\n" +
                  "guard:\n  margin: 0.025\n",
              6, "guard.margin", "0.025", "guard.margin >= hardware.controller_brake.margin");
  EXPECT_NO_THROW(ParseScenarioText(
      std::string(kCoveredLimits) + "hardware:\n  controller_brake: {guard_keeps: false}\n",
      "h.yaml"));
  ExpectError(WithHardware("  controller_brake: {watchdog_ms: 15}\n"), 4,
              "hardware.controller_brake.watchdog_ms", "15", "watchdog_ms > 20 ms");
  ExpectError(WithHardware("  controller_brake: {loop_ms: 0}\n"), 4,
              "hardware.controller_brake.loop_ms", "0", "(0, 1000]");
  ExpectError(WithHardware("  controller_brake: {feedback_torque: [0.1, -1]}\n"), 4,
              "hardware.controller_brake.feedback_torque[1]", "-1", ">= 0 (Nm)");
  // Without a section a moving start is a simulation's business.
  EXPECT_NO_THROW(ParseScenarioText("initial_state: {q: [0, 0], v: [0.1, 0]}\n", "h.yaml"));
  // `simulate` ignores the section but still validates it: the rules hold
  // for scenarios built in code too.
  Scenario s = ParseScenarioText(WithHardware(""), "h.yaml");
  EXPECT_NO_THROW(ValidateScenario(s));
  s.hardware.axes[0].counts_per_radian = 0;
  try {
    ValidateScenario(s);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "hardware.axes[0].counts_per_radian");
    EXPECT_EQ(e.value(), "0");
  }
}

}  // namespace
}  // namespace armguard::cli
