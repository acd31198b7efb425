// The DMC program runner (drivers/galil/dmc_program.h): Galil's
// left-to-right evaluation and fixed-point numbers, the control flow, the
// controller time lines take, and the errors that stop a program or refuse
// its text.
#include "armguard/drivers/galil/dmc_program.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace armguard::drivers {
namespace {

// A controller with variables, TIME in ms (1 ms per tick here), 8 axes.
class FakeMachine final : public DmcMachine {
 public:
  bool Read(std::string_view operand, double* value) const override {
    if (operand == "TIME") {
      *value = time;
      return true;
    }
    if (operand == "_TPA") {
      *value = position_a;
      return true;
    }
    const auto found = variables.find(std::string(operand));
    if (found == variables.end()) return false;
    *value = found->second;
    return true;
  }
  bool Assign(std::string_view name, double value) override {
    if (variables.size() >= capacity && variables.count(std::string(name)) == 0) return false;
    variables[std::string(name)] = value;
    return true;
  }
  bool SetOffset(int axis, double volts) override {
    if (axis >= 4) return false;
    offsets[axis] = volts;
    return true;
  }
  void MotorsOff(std::string_view axes) override { motors_off = std::string(axes) + "!"; }

  std::map<std::string, double> variables;
  std::size_t capacity = 100;
  std::array<double, 8> offsets{};
  std::string motors_off;
  double time = 0.0;
  double position_a = 0.0;
};

// Runs `text` from #AUTO until it ends or `ms` of controller time pass.
FakeMachine RunProgram(const std::string& text, double ms = 1000.0) {
  DmcProgram program(text);
  FakeMachine machine;
  program.Start("#AUTO", 0.0);
  for (double t = 0.0; t <= ms && program.running(); t += 1.0) {
    machine.time = t;
    program.Advance(t, machine);
  }
  return machine;
}

TEST(DmcProgram, EvaluatesStrictlyLeftToRightInGalilNumbers) {
  const FakeMachine m = RunProgram(
      "#AUTO\n"
      "A=2+3*4\n"         // (2 + 3) * 4: no precedence
      "B=2+(3*4)\n"       // parenthesised
      "C=1/3\n"           // 1/65536 resolution
      "D=-2.5*2\n"        // a negative literal
      "E=(A>B)|(B=14)\n"  // comparisons and logic give 1 or 0
      "F=@ABS[0-7]+@COS[60]+@SIN[30]\n"
      "G=@SQR[16]\n"
      "EN\n");
  EXPECT_EQ(m.variables.at("A"), 20.0);
  EXPECT_EQ(m.variables.at("B"), 14.0);
  EXPECT_EQ(m.variables.at("C"), std::round(65536.0 / 3.0) / 65536.0);
  EXPECT_EQ(m.variables.at("D"), -5.0);
  EXPECT_EQ(m.variables.at("E"), 1.0);
  EXPECT_NEAR(m.variables.at("F"), 8.0, 2.0 / 65536.0);
  EXPECT_EQ(m.variables.at("G"), 4.0);
}

TEST(DmcProgram, RunsNestedConditionsSubroutinesAndJumps) {
  const FakeMachine m = RunProgram(
      "#AUTO\n"
      "REM a remark is not downloaded\n"
      "N=0\n"
      "S=0\n"
      "#LOOP\n"
      "N=N+1\n"
      "IF (N<4)\n"
      "IF (N=2)\n"
      "S=S+100\n"
      "ELSE\n"
      "JS #ADD\n"
      "ENDIF\n"
      "JP #LOOP\n"
      "ENDIF\n"
      "OF 1.5,,-2\n"
      "MO AC\n"
      "EN\n"
      "#ADD\n"
      "S=S+N\n"
      "EN\n");
  EXPECT_EQ(m.variables.at("N"), 4.0);
  EXPECT_EQ(m.variables.at("S"), 1.0 + 100.0 + 3.0);
  EXPECT_EQ(m.offsets[0], 1.5);
  EXPECT_EQ(m.offsets[1], 0.0);  // an empty field keeps the axis
  EXPECT_EQ(m.offsets[2], -2.0);
  EXPECT_EQ(m.motors_off, "AC!");
}

TEST(DmcProgram, EveryLineTakesControllerTimeAndWaitAddsItsMilliseconds) {
  // 40 us a line; WT 10 pauses 10 ms more.
  DmcProgram program(
      "#AUTO\n"
      "K=0\n"
      "#L\n"
      "K=K+1\n"
      "IF (K=50)\n"
      "WT 10\n"
      "ENDIF\n"
      "JP #L\n");
  FakeMachine machine;
  program.Start("#AUTO", 0.0);
  program.Advance(1.01, machine);  // the lines due at 0, 0.04, ..., 1.00 ms
  EXPECT_EQ(program.lines_executed(), 26);
  // Each pass is #L, K=K+1, IF, ENDIF, JP: K = 50 is line 2 + 49 * 5 + 2,
  // at 9.92 ms; its IF (9.96 ms) and WT (10.00 ms) follow, and the next
  // line is due at 10.04 + 10 ms.
  program.Advance(12.0, machine);
  EXPECT_EQ(machine.variables.at("K"), 50.0);
  EXPECT_EQ(program.lines_executed(), 251);
  program.Advance(20.0, machine);
  EXPECT_EQ(program.lines_executed(), 251);
  program.Advance(20.05, machine);
  EXPECT_EQ(program.lines_executed(), 252);
}

TEST(DmcProgram, AnErrorStopsTheProgramNamingItsLine) {
  {
    DmcProgram program("#AUTO\nX=2147483000\nX=X*2\nY=1\nEN\n");
    FakeMachine machine;
    program.Start("#AUTO", 0.0);
    program.Advance(10.0, machine);
    EXPECT_FALSE(program.running());
    EXPECT_EQ(program.error(), "line 3 'X=X*2': number out of range");
    EXPECT_EQ(machine.variables.count("Y"), 0u);
  }
  for (const auto& [text, error] : std::map<std::string, std::string>{
           {"#AUTO\nX=Q+1\n", "line 2 'X=Q+1': undefined operand Q"},
           {"#AUTO\nX=0\nY=1/X\n", "line 3 'Y=1/X': division by zero"},
           {"#AUTO\nOF 10\n", "line 2 'OF 10': OF beyond 9.998 V"},
           {"#AUTO\nOF ,,,,1\n", "line 2 'OF ,,,,1': OF of an axis the controller lacks"}}) {
    DmcProgram program(text);
    FakeMachine machine;
    program.Start("#AUTO", 0.0);
    program.Advance(10.0, machine);
    EXPECT_FALSE(program.running()) << text;
    EXPECT_EQ(program.error(), error);
  }
  DmcProgram full("#AUTO\nA=1\nB=2\n");
  FakeMachine machine;
  machine.capacity = 1;
  full.Start("#AUTO", 0.0);
  full.Advance(10.0, machine);
  EXPECT_EQ(full.error(), "line 3 'B=2': variable space full");
}

TEST(DmcProgram, RefusesTextOutsideItsSubsetNamingTheLine) {
  const std::map<std::string, std::string> refused{
      {"#AUTO\nX=1\nPR 1000\n", "DMC program line 3 'PR 1000': not in the subset"},
      {"#AUTO\nIF (X>1)\nX=1\n", "DMC program line 2 'IF (X>1)': IF without ENDIF"},
      {"#AUTO\nELSE\n", "DMC program line 2 'ELSE': ELSE without IF"},
      {"#AUTO\nJP #NOWHERE\n", "DMC program line 2 'JP #NOWHERE': no label #NOWHERE"},
      {"#AUTO\nTOOLONGNAME=1\n", "DMC program line 2 'TOOLONGNAME=1': a variable name"},
      {"#AUTO\nX=(1+2\n", "DMC program line 2 'X=(1+2': missing ')'"},
      {"#AUTO\nX=@TAN[1]\n", "DMC program line 2 'X=@TAN[1]': @TAN is not one of"},
      {"#AUTO\nX=" + std::string(80, '1') + "\n", "longer than 80 characters"}};
  for (const auto& [text, message] : refused) {
    try {
      DmcProgram program(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  DmcProgram program("#MAIN\nEN\n");
  EXPECT_THROW(program.Start("#AUTO", 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace armguard::drivers
