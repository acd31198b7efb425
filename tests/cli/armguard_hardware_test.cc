// `armguard hardware` end to end: the built executable against the
// armguard-galil-sim emulator (a child process on port 0, killed in one
// test), short realtime runs.

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "armguard/drivers/galil/galil_connection.h"
#include "armguard/tests/common/child_emulator.h"
#include "command_runner.h"

namespace armguard::cli::testing {
namespace {

using namespace std::chrono_literals;

// armguard-galil-sim as a child process (the build's, beside armguard).
class ChildEmulator : public test::ChildEmulator {
 public:
  explicit ChildEmulator(std::vector<std::string> args)
      : test::ChildEmulator(std::move(args),
                            test::EmulatorExecutableNear(fs::path(ARMGUARD_EXECUTABLE))) {}
};

// The paper's scenario (high capacity, T = 0.01 s) for `duration` seconds,
// with the margin and torque reserve a hardware loop on a shared machine
// needs (tests/diagrams/hardware_diagram_test.cc), logged every millisecond. The arm starts at rest
// at the reference's start pose.
std::string HardwareScenario(double duration, const std::string& torque = "[2.5, 1.0]") {
  return "arm:\n  preset: paper\n"
         "limits:\n  torque: " +
         torque +
         "\n"
         "reference:\n  type: paper\n"
         "guard:\n  period: 0.01\n  margin: 0.05\n  lambda: 0.5\n  torque_reserve: 0.2\n"
         "simulation:\n  duration: " +
         std::to_string(duration) + "\n  log_period: 0.001\n";
}

// The emulator's default axes written out (DefaultGalilAxes: axes A and B,
// 160000 counts per revolution, 0.5 A/V, 0.55 and 0.22 Nm/A), with the
// controlled stop's settings.
const char* const kDefaultAxesSection =
    "hardware:\n"
    "  period: 0.001\n"
    "  axes:\n"
    "    - {axis: A, counts_per_radian: 25464.790894703256, amplifier_gain: 0.5,\n"
    "       torque_constant: 0.55, direction: 1, voltage_limit: 9.998}\n"
    "    - {axis: B, counts_per_radian: 25464.790894703256, amplifier_gain: 0.5,\n"
    "       torque_constant: 0.22, direction: 1, voltage_limit: 9.998}\n"
    "  stop: {time_constant: 0.1, speed: 0.02, timeout: 2}\n";

// The stop in summary.json: at rest, below the stop speed, within its timeout.
void ExpectStoppedAtRest(const nlohmann::json& summary, double speed) {
  ASSERT_TRUE(summary.contains("stop")) << summary.dump();
  const auto& stop = summary["stop"];
  EXPECT_TRUE(stop["at_rest"].get<bool>()) << stop.dump();
  // The stop ends once the arm has stood still for 0.1 s (its criterion's window).
  EXPECT_GE(stop["seconds"].get<double>(), 0.1 - 1e-9);
  EXPECT_LE(stop["seconds"].get<double>(), 2.0 + 0.01);
  ASSERT_EQ(stop["speed_at_motors_off"].size(), 2u);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(std::abs(stop["speed_at_motors_off"][j].get<double>()), speed) << stop.dump();
  }
}

// Hard stops at the paper's limits (50): touching one is a collision.
std::vector<std::string> EmulatorArgs() {
  return {"--port",        "0",   "--plant", "analytic", "--q0", "-0.5,0.4",
          "--watchdog-ms", "100", "--stops", "2.0943951"};
}

// The emulator's watchdog here is 100 ms (EmulatorArgs(): the host's loop
// stalls for tens of milliseconds on a shared machine, more than the
// scenarios' 30 ms allow), so the guard's controller-brake condition must
// assume 100 ms too (hardware.controller_brake.watchdog_ms; start-up
// refuses a longer one): every file gets it, in its hardware section or in
// one of its own. (At 300 ms the condition covers no motion from rest
// towards the paper's reference: the arm would not move.)
std::string WithTestWatchdog(const std::string& text) {
  const std::string line = "  controller_brake: {watchdog_ms: 100}\n";
  const auto at = text.find("hardware:\n");
  if (at == std::string::npos) return text + "hardware:\n" + line;
  std::string out = text;
  out.insert(at + std::string("hardware:\n").size(), line);
  return out;
}

class ArmguardHardware : public CommandTest {
 protected:
  std::string HardwareFile(const std::string& name, const std::string& text) const {
    return Scenario(name, WithTestWatchdog(text));
  }
  // cli/scenarios/`name` on the emulator, the link dropped after each of
  // `drops` commands (see the definition).
  void SweepLinkDrops(const std::string& name, const std::vector<long>& drops);
};

TEST_F(ArmguardHardware, RunsTheScenarioOnTheEmulatorAndWritesEveryOutput) {
  ChildEmulator emulator(EmulatorArgs());
  ASSERT_GT(emulator.port(), 0);
  // The paper's torque limits; the default axes make 2.749 and 1.0998 Nm.
  const std::string scenario = HardwareFile("hw.yaml", HardwareScenario(2.0) + kDefaultAxesSection);
  const auto start = std::chrono::steady_clock::now();
  const Outcome r =
      Run({"hardware", scenario, "--address", "127.0.0.1:" + std::to_string(emulator.port()),
           "--out", Path("out"), "--max-late-cycles", "1000"});
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(wall, 2.0);  // real time
  const fs::path out = Path("out");
  ASSERT_TRUE(fs::exists(out / "summary.json")) << r.out << r.err;
  const auto summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  // The emulator's own account of its timing (its final statistics line).
  const std::string emulator_end = emulator.Stop();
  const auto lag_at = emulator_end.find("realtime lag max ");
  ASSERT_NE(lag_at, std::string::npos) << emulator_end;
  const double emulator_lag_ms = std::stod(emulator_end.substr(lag_at + 17));
  // Safe (exit 0). A loop or an emulator that stalled for more than 5
  // cycles holds the last torque that long, and the feedback's correction
  // may then command more than the limit (exit 1, torque_exceeded; never a
  // collision), as in the hardware diagram's test: then exit 1 is accepted,
  // and only then.
  const bool punctual =
      summary["loop"]["lateness_max_us"].get<double>() < 5000.0 && emulator_lag_ms < 5.0;
  std::printf("[ timing   ] loop lateness max %.3f ms, emulator lag max %.3f ms, exit %d\n",
              summary["loop"]["lateness_max_us"].get<double>() / 1000.0, emulator_lag_ms, r.status);
  if (punctual || r.status == 0) {
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_EQ(summary["status"], "safe");
    for (int j = 0; j < 2; ++j) EXPECT_LE(summary["max_torque_ratio"][j].get<double>(), 1.0);
  } else {
    ASSERT_EQ(r.status, 1) << r.out << r.err;
    EXPECT_EQ(summary["status"], "torque_exceeded");
  }

  // log.csv: the simulate header, one row per millisecond.
  std::ifstream log(out / "log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header, "t,q1,q2,v1,v2,qd1,qd2,qr1,qr2,vr1,vr2,ar1,ar2,tau1,tau2,mode");
  EXPECT_GE(CountLines(out / "log.csv") - 1, 1990);

  EXPECT_TRUE(summary["collisions"].empty());
  for (int j = 0; j < 2; ++j) EXPECT_GT(summary["min_limit_distance"][j].get<double>(), 0.0);
  EXPECT_GE(summary["guard"]["samples"].get<long>(), 199);
  // The loop statistics.
  const auto& loop = summary["loop"];
  EXPECT_GE(loop["cycles"].get<long>(), 1990);
  EXPECT_NEAR(loop["achieved_rate_hz"].get<double>(), 1000.0, 50.0);
  EXPECT_GT(loop["latency_us"]["median"].get<double>(), 0.0);
  EXPECT_LE(loop["latency_us"]["median"].get<double>(), loop["latency_us"]["p99"].get<double>());
  EXPECT_LE(loop["latency_us"]["p99"].get<double>(), loop["latency_us"]["max"].get<double>());
  EXPECT_GE(loop["deadline_misses"].get<long>(), 0);
  EXPECT_FALSE(summary["driver"]["faulted"].get<bool>());
  EXPECT_TRUE(summary["driver"]["shutdown_confirmed"].get<bool>());
  EXPECT_EQ(summary["scenario"]["guard"]["margin"].get<double>(), 0.05);
  // The hardware section as used: the file's, with the flag's override.
  EXPECT_TRUE(summary["scenario"]["hardware"]["given"].get<bool>());
  EXPECT_EQ(summary["scenario"]["hardware"]["max_late_cycles"].get<int>(), 1000);
  EXPECT_EQ(summary["scenario"]["hardware"]["stop"]["speed"].get<double>(), 0.02);
  ExpectStoppedAtRest(summary, 0.02);
  EXPECT_NE(ReadFile(out / "scenario.yaml").find("\nhardware:\n  address: \"127.0.0.1:"),
            std::string::npos);
  EXPECT_NE(ReadFile(out / "scenario.yaml").find("max_late_cycles: 1000"), std::string::npos);

  // driver.log: start-up and shutdown.
  const std::string driver_log = ReadFile(out / "driver.log");
  EXPECT_NE(driver_log.find("servo on: SH AB"), std::string::npos) << driver_log;
  EXPECT_NE(driver_log.find("start-up: done"), std::string::npos) << driver_log;
  EXPECT_NE(driver_log.find("shutdown: motors off: MO"), std::string::npos) << driver_log;
  EXPECT_TRUE(fs::exists(out / "scenario.yaml"));
  for (const char* png : {"run_angles.png", "run_rates.png", "run_xy.png", "run_torque.png"}) {
    EXPECT_TRUE(fs::exists(out / png)) << png << "\n" << r.out;
  }
  EXPECT_NE(r.out.find("loop: cycles"), std::string::npos) << r.out;
}

// Largest |q_i - qr_i| over log.csv (measured vs guarded reference), and
// each joint's travel (max q - min q).
struct Tracking {
  double max_error[2] = {0, 0};
  double travel[2] = {0, 0};
};
Tracking TrackingOf(const fs::path& log_csv) {
  std::ifstream in(log_csv);
  std::string line;
  std::getline(in, line);  // header: t,q1,q2,v1,v2,qd1,qd2 (raw),qr1,qr2 (guarded),...
  Tracking t;
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',') && v.size() < 9) v.push_back(std::stod(cell));
    if (v.size() < 9) continue;
    for (int j = 0; j < 2; ++j) {
      t.max_error[j] = std::max(t.max_error[j], std::abs(v[1 + j] - v[7 + j]));
      lo[j] = std::min(lo[j], v[1 + j]);
      hi[j] = std::max(hi[j], v[1 + j]);
    }
  }
  for (int j = 0; j < 2; ++j) t.travel[j] = hi[j] - lo[j];
  return t;
}

// Axes unlike the default: joint 2's motor turns against the joint, other
// encoders and amplifiers, all told to the emulator (the true hardware) and
// written in the scenario's hardware section. The run is safe and the arm
// follows the guarded reference as with the default axes; the same run with
// joint 2's direction wrong in the file (positive feedback) is not.
TEST_F(ArmguardHardware, NonDefaultScalingRunsSafeAndRight) {
  std::vector<std::string> args = EmulatorArgs();
  for (const char* a : {"--counts-per-radian", "100000,40000", "--amplifier-gain", "0.6,0.5",
                        "--torque-constant", "0.5,0.25", "--direction", "1,-1"}) {
    args.push_back(a);
  }
  const auto section = [](int direction2) {
    return std::string(
               "hardware:\n"
               "  axes:\n"
               "    - {axis: A, counts_per_radian: 100000, amplifier_gain: 0.6,\n"
               "       torque_constant: 0.5, direction: 1}\n"
               "    - {axis: B, counts_per_radian: 40000, amplifier_gain: 0.5,\n"
               "       torque_constant: 0.25, direction: ") +
           std::to_string(direction2) + "}\n  stop: {speed: 0.02}\n";
  };
  {
    ChildEmulator emulator(args);
    ASSERT_GT(emulator.port(), 0);
    // The paper's torque limits: 9.998 x 0.6 x 0.5 = 3.0 and 9.998 x 0.5 x 0.25 = 1.25 Nm.
    const std::string scenario = HardwareFile("hw.yaml", HardwareScenario(2.0) + section(-1));
    const Outcome r =
        Run({"hardware", scenario, "--address", "127.0.0.1:" + std::to_string(emulator.port()),
             "--out", Path("out"), "--max-late-cycles", "1000"});
    const fs::path out = Path("out");
    ASSERT_TRUE(fs::exists(out / "summary.json")) << r.out << r.err;
    const auto summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
    if (summary["loop"]["lateness_max_us"].get<double>() < 5000.0 || r.status == 0) {
      ASSERT_EQ(r.status, 0) << r.out << r.err;
      EXPECT_EQ(summary["status"], "safe");
    } else {
      ASSERT_EQ(r.status, 1) << r.out << r.err;  // see the first test
    }
    EXPECT_TRUE(summary["collisions"].empty());
    for (int j = 0; j < 2; ++j) EXPECT_GT(summary["min_limit_distance"][j].get<double>(), 0.0);
    ExpectStoppedAtRest(summary, 0.02);
    // Right: the arm moved (the paper's reference swings both joints by
    // more than a radian in 2 s) and followed the guarded reference within
    // the margin the guard keeps from the limits.
    const Tracking t = TrackingOf(out / "log.csv");
    for (int j = 0; j < 2; ++j) {
      EXPECT_GT(t.travel[j], 0.5) << "joint " << j + 1;
      EXPECT_LT(t.max_error[j], 0.05) << "joint " << j + 1;
    }
  }
  {
    // Joint 2's sign wrong in the file: the controller's brake program
    // (which the emulator built from its true axes) has the other sign of
    // Nm per volt than the guard's condition assumes, so start-up refuses
    // before the motors go on.
    ChildEmulator emulator(args);
    ASSERT_GT(emulator.port(), 0);
    const std::string scenario = HardwareFile("wrong.yaml", HardwareScenario(2.0) + section(1));
    const Outcome r =
        Run({"hardware", scenario, "--address", "127.0.0.1:" + std::to_string(emulator.port()),
             "--out", Path("wrong"), "--max-late-cycles", "1000"});
    EXPECT_EQ(r.status, 3) << r.out << r.err;
    EXPECT_NE(r.err.find("the controller's brake program has NMV2 = -125"), std::string::npos)
        << r.err;
    EXPECT_EQ(ReadFile(Path("wrong") + "/driver.log").find("servo on"), std::string::npos);
  }
  {
    // The same without the condition (guard_keeps: false): nothing checks
    // the sign before the motors go on; the feedback pushes the joint away
    // from its reference, the measured state leaves the limits or the
    // tracking fails; never a safe run.
    ChildEmulator emulator(args);
    ASSERT_GT(emulator.port(), 0);
    std::string text = WithTestWatchdog(HardwareScenario(2.0) + section(1));
    text.replace(text.find("{watchdog_ms: 100}"), 18, "{guard_keeps: false}");
    const std::string scenario = Scenario("wrong_unchecked.yaml", text);
    const Outcome r =
        Run({"hardware", scenario, "--address", "127.0.0.1:" + std::to_string(emulator.port()),
             "--out", Path("wrong_unchecked"), "--max-late-cycles", "1000"});
    EXPECT_NE(r.status, 0) << r.out << r.err;
    const Tracking t = TrackingOf(Path("wrong_unchecked") + "/log.csv");
    EXPECT_GT(t.max_error[1], 0.05);
  }
}

TEST_F(ArmguardHardware, AddressFromTheFileAndFlagsOverrideIt) {
  ChildEmulator emulator(EmulatorArgs());
  ASSERT_GT(emulator.port(), 0);
  const std::string address = "127.0.0.1:" + std::to_string(emulator.port());
  // The file's address is used when the flag is missing.
  const std::string scenario =
      HardwareFile("hw.yaml", HardwareScenario(0.3, "[2.4, 0.95]") + "hardware:\n  address: \"" +
                                  address + "\"\n  max_late_cycles: 1000\n");
  Outcome r = Run({"hardware", scenario, "--out", Path("out")});
  EXPECT_NE(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.status, 3) << r.out << r.err;
  auto summary = nlohmann::json::parse(ReadFile(Path("out") + "/summary.json"));
  EXPECT_EQ(summary["driver"]["address"], address);
  EXPECT_EQ(summary["driver"]["period"].get<double>(), 0.001);
  // The flags override the file: --address (to a port nothing listens on:
  // a refused connection, exit 3) ...
  const std::string file_only =
      HardwareFile("hw2.yaml", HardwareScenario(0.3, "[2.4, 0.95]") + "hardware:\n  address: \"" +
                                   address + "\"\n  period: 0.001\n");
  r = Run({"hardware", file_only, "--address", "127.0.0.1:1", "--out", Path("out2")});
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_NE(ReadFile(Path("out2") + "/driver.log").find("127.0.0.1:1"), std::string::npos)
      << ReadFile(Path("out2") + "/driver.log");
  // ... and --period (checked against the scenario: longer than guard.period
  // is bad input).
  r = Run({"hardware", file_only, "--period", "0.02", "--out", Path("out3")});
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("hardware.period = 0.02"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Path("out3")));
}

// The emulator's hard-stop contacts, from its final statistics line.
int HardStopContacts(const std::string& emulator_end) {
  const auto at = emulator_end.find(" hard-stop contacts");
  if (at == std::string::npos) return -1;
  const auto start = emulator_end.rfind(' ', at - 1);
  return std::stoi(emulator_end.substr(start + 1, at - start - 1));
}

// Ctrl-C (SIGINT) or SIGTERM mid-run, as a user would: the arm is brought
// to rest by the guard's controlled stop before the motors go off, the run
// ends "interrupted" (exit 4) with every output written, and the emulated
// arm never touched a hard stop.
TEST_F(ArmguardHardware, InterruptStopsTheArmUnderControlAndExits4) {
  const struct {
    int signal_number;
    const char* name;
    std::chrono::milliseconds after;
  } cases[] = {{SIGINT, "SIGINT", 700ms}, {SIGTERM, "SIGTERM", 1300ms}, {SIGINT, "SIGINT", 2200ms}};
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.name) + " after " + std::to_string(c.after.count()) + " ms");
    ChildEmulator emulator(EmulatorArgs());
    ASSERT_GT(emulator.port(), 0);
    const std::string out_name = "out_" + std::string(c.name) + std::to_string(c.after.count());
    const std::string scenario =
        HardwareFile("hw.yaml", HardwareScenario(4.0) + kDefaultAxesSection);
    const pid_t pid =
        Start({"hardware", scenario, "--address", "127.0.0.1:" + std::to_string(emulator.port()),
               "--out", Path(out_name), "--max-late-cycles", "1000",
               // A reply late by 10 ms on a loaded machine (or
               // under AddressSanitizer) is not what this tests.
               "--cycle-timeout-ms", "200"});
    std::this_thread::sleep_for(c.after);
    ::kill(pid, c.signal_number);
    const Outcome r = Wait(pid);
    const std::string emulator_end = emulator.Stop();
    EXPECT_EQ(HardStopContacts(emulator_end), 0) << emulator_end;
    const fs::path out = Path(out_name);
    ASSERT_TRUE(fs::exists(out / "summary.json")) << r.out << r.err;
    const auto summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
    // Interrupted (4); unsafe (1) only if a stall made the feedback command
    // more than the torque limit first, as in the run above.
    if (r.status == 1) {
      EXPECT_EQ(summary["status"], "torque_exceeded");
      EXPECT_GT(summary["loop"]["lateness_max_us"].get<double>(), 5000.0);
    } else {
      ASSERT_EQ(r.status, 4) << r.out << r.err;
      EXPECT_EQ(summary["status"], "interrupted");
    }
    EXPECT_TRUE(summary["collisions"].empty());
    EXPECT_EQ(summary["driver"]["end"], "interrupted");
    EXPECT_EQ(summary["driver"]["signal"], c.name);
    EXPECT_FALSE(summary["driver"]["faulted"].get<bool>());
    EXPECT_TRUE(summary["driver"]["shutdown_confirmed"].get<bool>());
    ExpectStoppedAtRest(summary, 0.02);
    EXPECT_LT(summary["driver"]["end_time"].get<double>(), 4.0);
    const std::string driver_log = ReadFile(out / "driver.log");
    EXPECT_NE(driver_log.find("run ended early"), std::string::npos) << driver_log;
    EXPECT_NE(driver_log.find("shutdown: at rest after"), std::string::npos) << driver_log;
    EXPECT_NE(driver_log.find("shutdown: motors off: MO"), std::string::npos) << driver_log;
    EXPECT_NE(r.err.find("stop requested"), std::string::npos) << r.err;
    EXPECT_GT(CountLines(out / "log.csv"), 500);
  }
}

// A second signal turns the motors off at once (category 0): exit 3, the
// outputs kept.
TEST_F(ArmguardHardware, SecondInterruptTurnsTheMotorsOffAtOnce) {
  ChildEmulator emulator(EmulatorArgs());
  ASSERT_GT(emulator.port(), 0);
  const std::string scenario = HardwareFile("hw.yaml", HardwareScenario(4.0) + kDefaultAxesSection);
  const pid_t pid =
      Start({"hardware", scenario, "--address", "127.0.0.1:" + std::to_string(emulator.port()),
             "--out", Path("out"), "--max-late-cycles", "1000", "--cycle-timeout-ms", "200"});
  std::this_thread::sleep_for(1200ms);
  ::kill(pid, SIGINT);
  std::this_thread::sleep_for(50ms);
  ::kill(pid, SIGINT);
  const Outcome r = Wait(pid);
  emulator.Stop();
  ASSERT_EQ(r.status, 3) << r.out << r.err;
  const auto summary = nlohmann::json::parse(ReadFile(fs::path(Path("out")) / "summary.json"));
  EXPECT_TRUE(summary["driver"]["faulted"].get<bool>());
  EXPECT_EQ(summary["driver"]["fault_kind"], "power off");
  EXPECT_TRUE(summary["driver"]["motors_off_confirmed"].get<bool>());
  EXPECT_NE(r.err.find("second interrupt"), std::string::npos) << r.err;
}

TEST_F(ArmguardHardware, EmulatorKilledMidRunExits3WithTheLogKept) {
  ChildEmulator emulator(EmulatorArgs());
  ASSERT_GT(emulator.port(), 0);
  const std::string scenario = HardwareFile("hw.yaml", HardwareScenario(3.0));
  const pid_t pid =
      Start({"hardware", scenario, "--address", "127.0.0.1:" + std::to_string(emulator.port()),
             "--out", Path("out"), "--max-late-cycles", "1000"});
  std::this_thread::sleep_for(1000ms);
  emulator.Kill();
  const auto killed = std::chrono::steady_clock::now();
  const Outcome r = Wait(pid);
  // Ends within the fault handling (cycle timeout, then the plots).
  EXPECT_LT(std::chrono::steady_clock::now() - killed, 1500ms);
  ASSERT_EQ(r.status, 3) << r.out << r.err;
  // The link lost, or a timeout when the killed process outlives the cycle
  // timeout before its sockets close (tests/diagrams/hardware_diagram_test.cc).
  const bool lost = r.err.find("driver fault (connection)") != std::string::npos;
  const std::string kind = lost ? "connection" : "timeout";
  EXPECT_NE(r.err.find("driver fault (" + kind + ")"), std::string::npos) << r.err;

  const fs::path out = Path("out");
  const int rows = CountLines(out / "log.csv") - 1;
  EXPECT_GT(rows, 300);
  EXPECT_LT(rows, 2000);
  const auto summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  // Failed; or, when a stall before the kill (the loop late by 5 ms or
  // more) made the feedback command more than the limit, unsafe first:
  // what happened before a failure still happened (Classify()).
  if (summary["loop"]["lateness_max_us"].get<double>() < 5000.0) {
    EXPECT_EQ(summary["status"], "failed");
  } else {
    EXPECT_TRUE(summary["status"] == "failed" || summary["status"] == "torque_exceeded")
        << summary["status"];
  }
  EXPECT_TRUE(summary["driver"]["faulted"].get<bool>());
  EXPECT_EQ(summary["driver"]["fault_kind"], kind);
  EXPECT_FALSE(summary["driver"]["motors_off_confirmed"].get<bool>());
  // One row per completed cycle, plus the start-up measurement at t = 0.
  EXPECT_NEAR(summary["loop"]["cycles"].get<long>(), rows - 1, 1);
  EXPECT_NE(ReadFile(out / "driver.log").find("FAULT (" + kind + ")"), std::string::npos);
}

TEST_F(ArmguardHardware, BadUsageExits2AndWritesNothing) {
  const std::string scenario = HardwareFile("hw.yaml", HardwareScenario(1.0));
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"hardware", scenario, "--out", Path("out")},
        std::vector<std::string>{"hardware", scenario, "--address", "localhost", "--out",
                                 Path("out")},
        std::vector<std::string>{"hardware", scenario, "--address", "127.0.0.1:70000", "--out",
                                 Path("out")},
        std::vector<std::string>{"hardware", scenario, "--address", "127.0.0.1:23", "--out",
                                 Path("out"), "--period=0"},
        std::vector<std::string>{"hardware", scenario, "--address", "127.0.0.1:23", "--out",
                                 Path("out"), "--loop-priority", "100"},
        std::vector<std::string>{"hardware", scenario, "--address", "127.0.0.1:23", "--out",
                                 Path("out"), "--planner-cpus", "1,1"},
        std::vector<std::string>{"hardware", Scenario("bad.yaml", "arm:\n  preset: nope\n"),
                                 "--address", "127.0.0.1:23", "--out", Path("out")},
        std::vector<std::string>{"hardware",
                                 Scenario("moving.yaml",
                                          "initial_state:\n  q: [0, 0]\n"
                                          "  v: [1, 0]\n"),
                                 "--address", "127.0.0.1:23", "--out", Path("out")},
        // A hardware section whose axes cannot make the torque limits
        // (the default axes make 2.749 Nm on joint 1).
        std::vector<std::string>{
            "hardware",
            HardwareFile("weak.yaml", HardwareScenario(1.0, "[2.8, 1.0]") + "hardware:\n"),
            "--address", "127.0.0.1:23", "--out", Path("out")},
        std::vector<std::string>{
            "hardware",
            HardwareFile("bad_axis.yaml", HardwareScenario(1.0, "[2.4, 0.95]") +
                                              "hardware:\n  axes:\n    - {direction: 0}\n"
                                              "    - {axis: B}\n"),
            "--address", "127.0.0.1:23", "--out", Path("out")}}) {
    const Outcome r = Run(args);
    EXPECT_EQ(r.status, 2) << args[2] << " " << args.back() << "\n" << r.err;
    EXPECT_FALSE(r.err.empty());
    EXPECT_FALSE(fs::exists(Path("out"))) << r.err;
  }
  const Outcome help = Run({"hardware", "--help"});
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--address HOST:PORT"), std::string::npos);
  EXPECT_NE(help.out.find("Precedence"), std::string::npos);
}

// Start-up refuses a controller another client is connected to: exit 3,
// the reason on stderr, in driver.log and summary.json, and the motors
// never switched on.
TEST_F(ArmguardHardware, AnotherClientOnTheControllerExits3AndLeavesTheMotorsOff) {
  ChildEmulator emulator(EmulatorArgs());
  ASSERT_GT(emulator.port(), 0);
  drivers::GalilConnection other;
  other.Connect("127.0.0.1", emulator.port(), 1s);
  other.Command("MG TIME", 500ms);
  const Outcome r = Run({"hardware", HardwareFile("hw.yaml", HardwareScenario(1.0)), "--address",
                         "127.0.0.1:" + std::to_string(emulator.port()), "--out", Path("out")});
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("driver fault (start-up)"), std::string::npos) << r.err;
  const std::string others_line = "TH lists IHA TCP PORT " + std::to_string(emulator.port()) +
                                  " TO IP ADDRESS 127,0,0,1 PORT " +
                                  std::to_string(other.local_port());
  EXPECT_NE(r.err.find("another client is connected to the controller: " + others_line),
            std::string::npos)
      << r.err;
  const std::string driver_log = ReadFile(Path("out") + "/driver.log");
  EXPECT_EQ(driver_log.find("servo on"), std::string::npos) << driver_log;
  EXPECT_NE(driver_log.find("FAULT (start-up)"), std::string::npos) << driver_log;
  const auto summary = nlohmann::json::parse(ReadFile(Path("out") + "/summary.json"));
  EXPECT_EQ(summary["driver"]["fault_kind"], "start-up");
  EXPECT_TRUE(summary["driver"]["motors_off_confirmed"].get<bool>());
  EXPECT_EQ(summary["scenario"]["hardware"]["start"]["sole_client"], true);
  // The controller's own answer: both motors off.
  EXPECT_EQ(std::string(other.Command("MG _MOA,_MOB", 500ms).data), " 1.0000 1.0000");
}

// Start-up refuses an arm that moves with the motors off (the emulated arm
// coasting at 1 rad/s) and encoders that disagree with the start pose (no
// DP: the counts, 0 at power-up, are the pose): exit 3, the motors off, no
// servo on.
TEST_F(ArmguardHardware, MovingArmAndWrongPoseExit3AndLeaveTheMotorsOff) {
  struct Case {
    const char* name;
    std::vector<std::string> emulator_extra;
    std::string hardware;
    std::string message;
  };
  const Case cases[] = {
      {"moving", {"--v0", "1.0,0"}, "", "the arm is moving with the motors off: joint 1 at q' = "},
      {"pose",
       {},
       "hardware:\n  define_positions: false\n",
       "the encoders disagree with the start pose: joint 1 reads q = 0 rad, "
       "initial_position[0] = -0.5 rad, off by 0.5 rad; accepted: at most start_pose_tolerance "
       "= 0.01 rad (checked because define_positions is off: the counts are the pose)"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::vector<std::string> args = EmulatorArgs();
    args.insert(args.end(), c.emulator_extra.begin(), c.emulator_extra.end());
    ChildEmulator emulator(args);
    ASSERT_GT(emulator.port(), 0);
    const std::string out = Path(c.name);
    const Outcome r =
        Run({"hardware",
             HardwareFile(std::string(c.name) + ".yaml",
                          HardwareScenario(1.0, "[2.4, 0.95]") + c.hardware),
             "--address", "127.0.0.1:" + std::to_string(emulator.port()), "--out", out});
    EXPECT_EQ(r.status, 3) << r.out << r.err;
    EXPECT_NE(r.err.find("driver fault (start-up)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(ReadFile(out + "/driver.log").find("servo on"), std::string::npos);
    const auto summary = nlohmann::json::parse(ReadFile(out + "/summary.json"));
    EXPECT_EQ(summary["driver"]["fault_kind"], "start-up");
    EXPECT_TRUE(summary["driver"]["motors_off_confirmed"].get<bool>());
    drivers::GalilConnection probe;
    probe.Connect("127.0.0.1", emulator.port(), 1s);
    EXPECT_EQ(std::string(probe.Command("MG _MOA,_MOB", 500ms).data), " 1.0000 1.0000");
  }
}

// Scheduling asked by flags is reported as asked and as granted; what the
// system refuses (here an affinity to a CPU that is not online) is a
// warning on stderr and in driver.log, and the run goes on.
TEST_F(ArmguardHardware, SchedulingIsReportedAskedAndGranted) {
  ChildEmulator emulator(EmulatorArgs());
  ASSERT_GT(emulator.port(), 0);
  const Outcome r =
      Run({"hardware", HardwareFile("hw.yaml", HardwareScenario(0.3, "[2.4, 0.95]")), "--address",
           "127.0.0.1:" + std::to_string(emulator.port()), "--out", Path("out"),
           "--max-late-cycles", "1000", "--cycle-timeout-ms", "500", "--loop-priority", "5",
           "--loop-cpus", "1000", "--lock-memory", "--planner-priority", "4"});
  // The run itself is not the point (a stall of the shared machine may end
  // it in a fault, exit 3); the report is written whatever the outcome. A
  // refusal is never bad input.
  EXPECT_NE(r.status, 2) << r.out << r.err;
  ASSERT_TRUE(fs::exists(Path("out") + "/summary.json")) << r.out << r.err;
  const auto summary = nlohmann::json::parse(ReadFile(Path("out") + "/summary.json"));
  const auto& loop = summary["scheduling"]["loop"];
  EXPECT_EQ(loop["asked"]["fifo_priority"], 5);
  EXPECT_EQ(loop["asked"]["cpus"], nlohmann::json::array({1000}));
  ASSERT_TRUE(loop["granted"].is_object()) << summary["scheduling"].dump();
  EXPECT_NE(loop["granted"]["cpus"], nlohmann::json::array({1000}));
  std::string warnings;
  for (const auto& w : loop["warnings"]) warnings += w.get<std::string>() + "\n";
  EXPECT_NE(warnings.find("affinity to CPU 1000 refused"), std::string::npos) << warnings;
  // SCHED_FIFO: granted, or a warning saying why not.
  const bool fifo = loop["granted"]["policy"] == "SCHED_FIFO";
  if (fifo) {
    EXPECT_EQ(loop["granted"]["priority"], 5);
  } else {
    EXPECT_NE(warnings.find("SCHED_FIFO priority 5 refused"), std::string::npos) << warnings;
  }
  const auto& lock = summary["scheduling"]["lock_memory"];
  EXPECT_TRUE(lock["asked"].get<bool>());
  EXPECT_EQ(lock["granted"].get<bool>(), lock["warning"].is_null()) << lock.dump();
  // The guard's planner thread applied its request as it started.
  const auto& planner = summary["scheduling"]["planner"];
  EXPECT_EQ(planner["asked"]["fifo_priority"], 4);
  ASSERT_TRUE(planner["granted"].is_object()) << summary["scheduling"].dump();
  if (planner["granted"]["policy"] == "SCHED_FIFO") {
    EXPECT_EQ(planner["granted"]["priority"], 4);
  } else {
    std::string planner_warnings;
    for (const auto& w : planner["warnings"]) planner_warnings += w.get<std::string>() + "\n";
    EXPECT_NE(planner_warnings.find("SCHED_FIFO priority 4 refused"), std::string::npos)
        << planner_warnings;
  }
  EXPECT_NE(r.err.find("armguard hardware: WARNING: loop thread: affinity to CPU 1000 refused"),
            std::string::npos)
      << r.err;
  const std::string driver_log = ReadFile(Path("out") + "/driver.log");
  EXPECT_NE(driver_log.find("WARNING: scheduling: loop thread: affinity to CPU 1000 refused"),
            std::string::npos)
      << driver_log;
  EXPECT_NE(driver_log.find("scheduling: asked: loop SCHED_FIFO 5 on CPU 1000"), std::string::npos)
      << driver_log;
}

TEST_F(ArmguardHardware, NothingListeningExits3) {
  // A port that was free a moment ago: connecting is refused.
  ChildEmulator emulator(EmulatorArgs());
  ASSERT_GT(emulator.port(), 0);
  const int port = emulator.port();
  emulator.Kill();
  const Outcome r = Run({"hardware", HardwareFile("hw.yaml", HardwareScenario(1.0)), "--address",
                         "127.0.0.1:" + std::to_string(port), "--out", Path("out")});
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("driver fault (connection)"), std::string::npos) << r.err;
  EXPECT_NE(ReadFile(Path("out") + "/driver.log").find("connect"), std::string::npos);
}

// armguard-galil-sim --scenario: the brake program's constants show what it
// took from the file (axes, joint limits as hard stops), and a flag given
// explicitly wins over the file.
TEST_F(ArmguardHardware, EmulatorTakesTheScenarioAndFlagsOverrideIt) {
  const std::string scenario =
      std::string(ARMGUARD_SOURCE_DIR) + "/cli/scenarios/paper_hardware.yaml";
  auto constants = [](const std::vector<std::string>& args) {
    ChildEmulator emulator(args);
    EXPECT_GT(emulator.port(), 0);
    drivers::GalilConnection c;
    c.Connect("127.0.0.1", emulator.port(), 1s);
    return std::string(c.Command("MG CPR1,CPR2,NMV1,NMV2,QHI1,QLO2", 500ms).data);
  };
  // The file's axes (260760.5855 counts/rad, joint 2 reversed, 0.3 and 0.12
  // Nm/V) and its limits +-2 pi / 3, the brake aiming 0.02 rad inside.
  EXPECT_EQ(constants({"--port", "0", "--scenario", scenario}),
            " 260760.5855 -260760.5855 300.0000 -120.0000 2.0744 -2.0744");
  // --stops and --torque-constant given: they win.
  EXPECT_EQ(constants({"--port", "0", "--scenario", scenario, "--stops", "2.3", "--torque-constant",
                       "0.5,0.25"}),
            " 260760.5855 -260760.5855 300.0000 -150.0000 2.2800 -2.2800");
  // Without a scenario: the emulator's defaults (DefaultGalilAxes, +-2.3).
  EXPECT_EQ(constants({"--port", "0"}), " 25464.7909 25464.7909 275.0000 110.0000 2.2800 -2.2800");
}

// The number after `key` in `text` (the first occurrence after `from`), or
// NaN when `key` is missing.
double NumberAfter(const std::string& text, const std::string& key, std::size_t from = 0) {
  const auto at = text.find(key, from);
  if (at == std::string::npos) return std::nan("");
  return std::stod(text.substr(at + key.size()));
}

// Link drops swept over a hardware run (the emulator taking the same
// scenario, so its watchdog is the scenario's
// hardware.controller_brake.watchdog_ms, 30 ms, which the guard's
// condition assumes): the controller closes the link after N commands, at
// times spread over the run, some while the arm races towards its limits.
// The controller's own brake must stop the arm short of the hard stops
// (the joint limits) and turn the motors off at rest, by the emulator's own
// record.
void ArmguardHardware::SweepLinkDrops(const std::string& name, const std::vector<long>& drops) {
  const std::string scenario = std::string(ARMGUARD_SOURCE_DIR) + "/cli/scenarios/" + name;
  std::printf(
      "[ sweep    ] armguard-galil-sim --scenario %s --plant analytic --drop-after N; "
      "armguard hardware (same file) --address ...\n",
      scenario.c_str());
  std::printf("[ sweep    ] %6s %9s %12s %14s %24s %8s\n", "N", "drop t/s", "brake t/s",
              "rest after/ms", "speed at MO (rad/s)", "contacts");
  for (const long n : drops) {
    ChildEmulator emulator({"--port", "0", "--scenario", scenario, "--plant", "analytic",
                            "--drop-after", std::to_string(n)});
    ASSERT_GT(emulator.port(), 0);
    const std::string out = Path("drop" + std::to_string(n));
    const Outcome r =
        Run({"hardware", scenario, "--address", "127.0.0.1:" + std::to_string(emulator.port()),
             "--out", out, "--max-late-cycles", "1000", "--cycle-timeout-ms", "500"});
    // The link is lost (or, after a stall of the shared machine longer than
    // the watchdog, the controller's brake came first and switched the
    // motors off): a driver fault either way. The host's own timeouts are
    // set long, so that the host does not end the run first (its stop on a
    // fault is not this test's subject).
    EXPECT_EQ(r.status, 3) << "N = " << n << "\n" << r.out << r.err;
    // Let the controller finish its brake (at most its BTMX, 3 s).
    std::this_thread::sleep_for(3500ms);
    const std::string log = emulator.Stop();
    const auto stopped = log.find("stopped");
    ASSERT_NE(stopped, std::string::npos) << log;
    const std::string stats = log.substr(stopped);
    const double contacts = NumberAfter(stats, "watchdog trips, ");
    const double offs = NumberAfter(stats, "hard-stop contacts, ");
    const double brakes = NumberAfter(stats, "), ", stats.find("motors-off events"));
    EXPECT_EQ(contacts, 0.0) << "N = " << n << "\n" << log;
    EXPECT_GE(offs, 1.0) << log;
    EXPECT_NE(stats.find("at rest: yes"), std::string::npos) << "N = " << n << "\n" << log;
    EXPECT_EQ(brakes, 1.0) << "N = " << n << "\n" << log;
    EXPECT_NE(stats.find(" 0 timed out, 0 unfinished"), std::string::npos) << log;
    EXPECT_EQ(log.find("hard stop: joint"), std::string::npos) << log;
    // When and how: the drop, the brake, MO (the emulator's log lines).
    const double dropped = NumberAfter(log, "dropped after " + std::to_string(n) + " commands (");
    const auto drop_line = log.find("dropped after " + std::to_string(n));
    const double drop_t = NumberAfter(log, " at t = ", drop_line);
    const auto brake_line = log.find("brake started at v = ");
    const auto off_line = log.find("motors off at t = ");
    const double off_t = NumberAfter(log, "motors off at t = ");
    const double off_v1 = NumberAfter(log, "arm speed ", off_line);
    const auto comma = log.find(", ", log.find("arm speed ", off_line));
    const double off_v2 = NumberAfter(log, ", ", comma);
    const bool link_dropped = !std::isnan(dropped);
    // Every run ends in the controller's brake: after the drop, or after a
    // stall that silenced the heartbeat first.
    if (!link_dropped) std::printf("[ sweep    ] N = %ld: %s", n, r.err.c_str());
    std::printf("[ sweep    ] %6ld %9.3f %12s %14.1f %11.4f,%11.4f %8.0f%s\n", n, drop_t,
                brake_line == std::string::npos ? "-" : "yes", (off_t - drop_t) * 1e3, off_v1,
                off_v2, contacts, link_dropped ? "" : "  (run ended before the drop)");
  }
}

TEST_F(ArmguardHardware, LinkDropsSweptOverThePaperRunEndAtRestWithoutContacts) {
  SweepLinkDrops("paper_hardware.yaml", {600L, 1200L, 2200L, 2600L, 3000L, 3400L, 4400L, 6000L});
}

// The hard scenario: references far outside the limits, a payload interval,
// T = 5 ms. Drops while the joints approach their limits (about 0.8-1.6 s
// and 4-5.5 s) and between.
TEST_F(ArmguardHardware, LinkDropsSweptOverTheHardRunEndAtRestWithoutContacts) {
  SweepLinkDrops("hard_hardware.yaml",
                 {1400L, 2000L, 2600L, 3500L, 5200L, 7000L, 8000L, 9000L, 10400L});
}

}  // namespace
}  // namespace armguard::cli::testing
