// The brake program's constants (drivers/galil/galil_brake_program.h) and
// drivers/galil/watchdog.dmc: the file's constants are those of the paper
// hardware scenario, and every variable the file assigns is one the
// emulated controller's copy of the program defines.

#include "armguard/drivers/galil/galil_brake_program.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "armguard/cli/scenario_parser.h"
#include "armguard/drivers/galil/galil_controller_model.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_presets.h"

namespace armguard::drivers {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

const std::string kSource = ARMGUARD_SOURCE_DIR;

TEST(GalilBrakeProgram, WatchdogDmcCarriesThePaperHardwareConstants) {
  const auto scenario = cli::ParseScenarioFile(kSource + "/cli/scenarios/paper_hardware.yaml");
  const auto constants =
      MakeGalilBrakeConstants(scenario.arm, {scenario.hardware.axes[0], scenario.hardware.axes[1]},
                              scenario.limits.position_lower, scenario.limits.position_upper);
  const std::string dmc = ReadText(kSource + "/drivers/galil/watchdog.dmc");
  ASSERT_FALSE(dmc.empty());
  std::istringstream expected(BrakeConstantsAsDmc(constants));
  std::string line;
  int n = 0;
  while (std::getline(expected, line)) {
    EXPECT_NE(dmc.find("\n" + line + "\n"), std::string::npos) << "watchdog.dmc lacks " << line;
    ++n;
  }
  EXPECT_EQ(n, 24);
}

TEST(GalilBrakeProgram, EveryVariableOfTheFileIsTheModels) {
  const std::string dmc = ReadText(kSource + "/drivers/galil/watchdog.dmc");
  std::set<std::string> assigned;
  std::istringstream lines(dmc);
  std::string line;
  const std::regex assignment("^([A-Z][A-Z0-9]{0,7})=");
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_search(line, m, assignment)) assigned.insert(m[1]);
  }
  EXPECT_GT(assigned.size(), 50u);
  // A brake run on the model: every variable of the file is then defined.
  GalilControllerModel model;
  std::string reply;
  model.ExecuteLine("KP 0,0;KI 0,0;KD 0,0;SH AB;BRK=1", &reply);
  std::array<long long, GalilControllerModel::kMaxAxes> raw{};
  for (int k = 1; k <= 400; ++k) {
    if (k <= 100) {
      raw[0] += 30;  // both joints moving, so the brake runs a few passes
      raw[1] -= 20;
    }  // then still: at rest, held, MO
    model.ServoTick(0.001 * k, raw);
  }
  EXPECT_TRUE(model.motor_off(0));
  for (const auto& name : assigned) EXPECT_TRUE(model.variable(name).has_value()) << name;
}

TEST(GalilBrakeProgram, DefaultsAndValidation) {
  const GalilBrakeConstants c = DefaultGalilBrakeConstants();
  EXPECT_NO_THROW(Validate(c));
  const auto model = multibody::MakeArmModel(multibody::PaperArmParameters(), 0.0);
  EXPECT_DOUBLE_EQ(c.beta, model.beta);
  // The least decelerations use at most half of each axis at rest.
  const auto axes = DefaultGalilAxes();
  const double tau1 =
      (c.alpha + 2 * c.beta) * c.min_deceleration[0] + (c.delta + c.beta) * c.min_deceleration[1];
  const double tau2 = (c.delta + c.beta) * c.min_deceleration[0] + c.delta * c.min_deceleration[1];
  EXPECT_LE(tau1, 0.5 * 9.998 * axes[0].torque_per_volt() + 1e-12);
  EXPECT_LE(tau2, 0.5 * 9.998 * axes[1].torque_per_volt() + 1e-12);
  GalilBrakeConstants bad = c;
  bad.min_deceleration[1] = 0.0;
  EXPECT_THROW(Validate(bad), std::invalid_argument);
  bad = c;
  bad.target_lower[0] = 3.0;
  EXPECT_THROW(Validate(bad), std::invalid_argument);
}

}  // namespace
}  // namespace armguard::drivers
