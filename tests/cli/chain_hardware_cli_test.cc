// `armguard hardware` on a chain scenario end to end (issue 13): the built
// executable against armguard-galil-sim emulating the same scenario's arm
// (a child process on port 0), cli/scenarios/puma560_hardware.yaml
// shortened. The oracle for safety is the emulator's own record of
// hard-stop contacts, printed when it stops.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "armguard/tests/common/child_emulator.h"
#include "command_runner.h"

namespace armguard::cli::testing {
namespace {

using namespace std::chrono_literals;

const std::string kSource = ARMGUARD_SOURCE_DIR;

// The repository's PUMA hardware scenario, `duration` seconds long, the
// address left to --address.
std::string PumaScenario(double duration) {
  std::string text = ReadFile(kSource + "/cli/scenarios/puma560_hardware.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  };
  replace("  duration: 10\n", "  duration: " + std::to_string(duration) + "\n");
  replace("  address: \"127.0.0.1:15023\"\n", "");
  return text;
}

// The repository's PUMA hardware scenario's work bound (guard.max_enclosures).
long PumaWorkBound() {
  const std::string text = ReadFile(kSource + "/cli/scenarios/puma560_hardware.yaml");
  const std::string key = "max_enclosures: ";
  const auto at = text.find(key);
  EXPECT_NE(at, std::string::npos) << key;
  return at == std::string::npos ? 0 : std::stol(text.substr(at + key.size()));
}

int HardStopContacts(const std::string& emulator_end) {
  const auto at = emulator_end.find(" hard-stop contacts");
  if (at == std::string::npos) return -1;
  const auto start = emulator_end.rfind(' ', at - 1);
  return std::stoi(emulator_end.substr(start + 1, at - start - 1));
}

class ChainHardwareCli : public CommandTest {
 protected:
  // The emulator of `scenario` (its chain, hard stops at its limits, its
  // axes), with a watchdog timeout for a shared machine.
  test::ChildEmulator Emulator(const std::string& scenario) const {
    return test::ChildEmulator({"--scenario", scenario, "--port", "0", "--watchdog-ms", "300"},
                               test::EmulatorExecutableNear(fs::path(ARMGUARD_EXECUTABLE)));
  }
  // `armguard hardware` on it, tolerant of a shared machine's late cycles.
  std::vector<std::string> HardwareArgs(const std::string& scenario, std::uint16_t port,
                                        const std::string& out) const {
    return {"hardware",
            scenario,
            "--address",
            "127.0.0.1:" + std::to_string(port),
            "--out",
            Path(out),
            "--max-late-cycles",
            "1000",
            "--cycle-timeout-ms",
            "200"};
  }
};

void ExpectAtRest(const nlohmann::json& summary) {
  const auto& stop = summary["stop"];
  ASSERT_TRUE(stop.is_object()) << summary.dump();
  EXPECT_TRUE(stop["at_rest"].get<bool>()) << stop.dump();
  ASSERT_EQ(stop["speed_at_motors_off"].size(), 6u);
  // The stop's criterion: each joint's mean speed over its last 0.1 s
  // below hardware.stop.speed (0.01 rad/s).
  for (const auto& speed : stop["speed_at_motors_off"]) {
    EXPECT_LT(std::abs(speed.get<double>()), 0.01) << stop.dump();
  }
}

TEST_F(ChainHardwareCli, ThePumaRunsOnSixAxesAndStopsShortOfEveryLimit) {
  const std::string scenario = Scenario("puma_hw.yaml", PumaScenario(4.0));
  test::ChildEmulator emulator = Emulator(scenario);
  ASSERT_GT(emulator.port(), 0);
  std::vector<std::string> args = HardwareArgs(scenario, emulator.port(), "out");
  // The planner thread on CPU 0, asked and reported (granted or refused,
  // as this machine allows: never a failure).
  args.insert(args.end(), {"--planner-cpus", "0"});
  const Outcome r = Run(args);
  const std::string emulator_end = emulator.Stop();
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_EQ(HardStopContacts(emulator_end), 0) << emulator_end;
  EXPECT_NE(emulator_end.find("1 motors-off events"), std::string::npos) << emulator_end;
  const fs::path out = Path("out");
  const auto summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  EXPECT_EQ(summary["status"], "safe");
  EXPECT_EQ(summary["joints"], 6);
  EXPECT_TRUE(summary["collisions"].empty());
  EXPECT_GT(summary["guard"]["limit"].get<long>() + summary["guard"]["brake"].get<long>(), 0);
  EXPECT_LE(summary["guard"]["enclosures_max"].get<long>(), PumaWorkBound());
  // The guard kept the controller's brake (the default), and the arm moved.
  EXPECT_TRUE(summary["controller_brake"]["guard_keeps"].get<bool>());
  EXPECT_GE(summary["controller_brake"]["brake_unverified_samples"].get<long>(), 0);
  EXPECT_EQ(summary["hardware"]["controller_brake"]["guard_keeps"], true);
  EXPECT_GT(summary["guard"]["track"].get<long>() + summary["guard"]["limit"].get<long>(),
            summary["guard"]["samples"].get<long>() / 4);
  EXPECT_EQ(summary["driver"]["end"], "completed");
  EXPECT_TRUE(summary["driver"]["shutdown_confirmed"].get<bool>());
  EXPECT_EQ(summary["driver"]["start_state"].size(), 12u);
  EXPECT_GT(summary["loop"]["cycles"].get<long>(), 4000);
  EXPECT_EQ(summary["hardware"]["axes"].size(), 6u);
  EXPECT_EQ(summary["scheduling"]["planner"]["asked"]["cpus"], nlohmann::json::array({0}));
  EXPECT_TRUE(summary["scheduling"]["planner"]["granted"].is_object() ||
              !summary["scheduling"]["planner"]["warnings"].empty())
      << summary["scheduling"].dump();
  ExpectAtRest(summary);
  // The log: the chain's columns, a row per guard period (the stop's too).
  const std::string log = ReadFile(out / "log.csv");
  EXPECT_EQ(log.substr(0, log.find('\n')).find("t,q1,q2,q3,q4,q5,q6,v1,"), 0u);
  EXPECT_GT(CountLines(out / "log.csv"), 400);
  EXPECT_TRUE(fs::exists(out / "run_angles.png"));
  EXPECT_NE(r.out.find((out / "run_angles.png").string()), std::string::npos) << r.out;
  const std::string driver_log = ReadFile(out / "driver.log");
  EXPECT_NE(driver_log.find("servo on: SH ABCDEF"), std::string::npos) << driver_log;
  EXPECT_NE(driver_log.find("shutdown: at rest after"), std::string::npos) << driver_log;
  // The written scenario reads back and runs as the same chain.
  EXPECT_EQ(Run({"check", (out / "scenario.yaml").string()}).status, 0);
  // The brake program the run wrote is the one the emulated controller
  // runs (start-up compared their identities, BRKID).
  const std::string program = ReadFile(out / "brake_program.dmc");
  const std::size_t id_at = program.find("\nBRKID=");
  ASSERT_NE(id_at, std::string::npos) << program.substr(0, 400);
  const std::string id = program.substr(id_at + 7, program.find('\n', id_at + 1) - id_at - 7);
  EXPECT_NE(driver_log.find("the controller's brake program is this arm's (BRKID = " + id + ")"),
            std::string::npos)
      << driver_log;
  EXPECT_EQ(std::to_string(summary["brake_program"]["id"].get<long>()), id);
  EXPECT_GT(summary["brake_program"]["torque_lines"].get<int>(), 0);
}

TEST_F(ChainHardwareCli, AnInterruptStopsThePumaUnderControlAndExits4) {
  const std::string scenario = Scenario("puma_hw.yaml", PumaScenario(6.0));
  test::ChildEmulator emulator = Emulator(scenario);
  ASSERT_GT(emulator.port(), 0);
  const pid_t pid = Start(HardwareArgs(scenario, emulator.port(), "out"));
  std::this_thread::sleep_for(2000ms);
  ::kill(pid, SIGINT);
  const Outcome r = Wait(pid);
  const std::string emulator_end = emulator.Stop();
  ASSERT_EQ(r.status, 4) << r.out << r.err;
  EXPECT_EQ(HardStopContacts(emulator_end), 0) << emulator_end;
  const auto summary = nlohmann::json::parse(ReadFile(Path("out") + "/summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  EXPECT_EQ(summary["driver"]["end"], "interrupted");
  EXPECT_EQ(summary["driver"]["signal"], "SIGINT");
  EXPECT_LT(summary["driver"]["end_time"].get<double>(), 6.0);
  ExpectAtRest(summary);
}

TEST_F(ChainHardwareCli, AHardwareSectionThatDoesNotFitTheChainIsRefused) {
  // Five axes for six joints.
  std::string text = PumaScenario(4.0);
  const std::string last = "    - {axis: F, torque_constant: 4.41}\n";
  text.erase(text.find(last), last.size());
  const Outcome five = Run({"check", Scenario("five.yaml", text)});
  EXPECT_EQ(five.status, 2);
  EXPECT_NE(five.err.find("hardware.axes"), std::string::npos) << five.err;
  EXPECT_NE(five.err.find("6 maps"), std::string::npos) << five.err;
  // A chain.s brake program fixes its own targets: no margin key.
  const Outcome brake =
      Run({"check",
           Scenario("brake.yaml", PumaScenario(4.0) + "  controller_brake: {margin: 0.02}\n")});
  EXPECT_EQ(brake.status, 2);
  EXPECT_NE(brake.err.find("controller_brake"), std::string::npos) << brake.err;
  // A flag that breaks the scenario is refused by name, nothing written.
  const Outcome slow = Run({"hardware", Scenario("ok.yaml", PumaScenario(4.0)), "--address",
                            "127.0.0.1:1", "--out", Path("never"), "--period", "0.02"});
  EXPECT_EQ(slow.status, 2);
  EXPECT_NE(slow.err.find("hardware.period"), std::string::npos) << slow.err;
  EXPECT_FALSE(fs::exists(Path("never")));
}

}  // namespace
}  // namespace armguard::cli::testing
