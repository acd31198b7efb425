// What `check` accepts runs to completion (issue 10): the bounds on a run's
// work and memory (cli/run_bounds.h), long references from a CSV file
// (cli/reference_csv.h), and messages safe to print (cli/printable_text.h).
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "armguard/cli/printable_text.h"
#include "armguard/cli/run_bounds.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/tests/cli/scenario_error_of.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;

// The error `text` raises (file "bad.yaml").
ScenarioError ErrorOf(const std::string& text) { return testing::ErrorOf(text, "bad.yaml"); }

void ExpectRejected(const std::string& text, const std::string& key, const std::string& problem,
                    const std::string& accepted) {
  SCOPED_TRACE(text);
  const ScenarioError e = ErrorOf(text);
  EXPECT_EQ(e.key(), key) << e.what();
  EXPECT_NE(e.problem().find(problem), std::string::npos) << e.what();
  EXPECT_NE(e.accepted().find(accepted), std::string::npos) << e.what();
}

TEST(ScenarioBounds, EveryQuantitySettingARunsWorkIsBounded) {
  // The reports' cases: each accepted by check before, and each a run that
  // could not complete.
  ExpectRejected("simulation: {duration: 1e9}\n", "simulation.duration", "is out of range",
                 "(0, 10000]");
  ExpectRejected("simulation: {duration: 100, log_period: 1e-12}\n", "simulation.log_period",
                 "makes more than 1000000 rows of log.csv",
                 "a log period >= simulation.duration / 1000000 = 1e-04 s");
  ExpectRejected("guard: {period: 1e-9}\n", "guard.period",
                 "is shorter than the guard can be paced", ">= 1e-04 s");
  ExpectRejected("guard: {period: 0.001}\nsimulation: {duration: 5000, log_period: 1}\n",
                 "guard.period", "makes more than 1000000 guard samples",
                 "a period >= simulation.duration / 1000000 = 0.005 s");
  ExpectRejected("arm: {gravity: 1e12}\n", "arm.gravity", "is out of range", "[0, 100] (m/s^2)");
  // At the bounds: accepted.
  EXPECT_NO_THROW(ParseScenarioText(
      "simulation: {duration: 10000, log_period: 0.01}\nguard: {period: 0.01}\n", "ok.yaml"));
  EXPECT_NO_THROW(
      ParseScenarioText("guard: {period: 0.0001}\nsimulation: {duration: 1}\n"
                        "arm: {gravity: 100}\n",
                        "ok.yaml"));
  // With the guard off its period sets no work.
  EXPECT_NO_THROW(ParseScenarioText("guard: {enabled: false, period: 0.00001}\n", "ok.yaml"));
}

TEST(ScenarioBounds, TheKnotsListHasALimitThatPointsToTheCsvReference) {
  std::string text = "reference:\n  type: knots\n  knots:\n";
  for (std::size_t k = 0; k <= kMostKnots; ++k) {
    text += "    - [" + std::to_string(k) + ", 0, 0]\n";
  }
  ExpectRejected(text, "reference.knots", "has 10001 knots",
                 "at most 10000 knots in a scenario file; a longer reference goes in a CSV file: "
                 "reference: {type: csv, file: FILE.csv}");
}

class CsvReference : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("armguard_csv_reference_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  fs::path dir_;
};

TEST_F(CsvReference, ReadsRowsRelativeToTheScenarioAndWritesTheFileBack) {
  Write("recorded.csv", "t,q1,q2,v1,v2\n0,-0.5,0.4,0,0\n1,0.5,0.9,1,0.5\n2,1,1,0,0\n");
  const std::string scenario = Write("s.yaml", "reference: {type: csv, file: recorded.csv}\n");
  const Scenario s = ParseScenarioFile(scenario);
  ASSERT_EQ(s.reference.type, ReferenceType::kCsv);
  EXPECT_EQ(s.reference.file, (dir_ / "recorded.csv").string());
  ASSERT_EQ(s.reference.knots.size(), 3u);
  ASSERT_EQ(s.reference.velocities.size(), 3u);
  EXPECT_EQ(s.reference.knots[1].q[1], 0.9);
  EXPECT_EQ(s.reference.velocities[1][0], 1.0);
  // Position and velocity met at each row, and a cubic between.
  const JointState at_one = EvaluateReference(s.reference, 1.0);
  EXPECT_EQ(at_one.q[0], 0.5);
  EXPECT_EQ(at_one.v[1], 0.5);
  EXPECT_NEAR(EvaluateReference(s.reference, 1.999999).v[0], 0.0, 1e-5);
  // The written form names the file, not its rows, and reads back.
  const std::string yaml = ScenarioToYaml(s);
  EXPECT_NE(yaml.find("file: \"" + (dir_ / "recorded.csv").string() + "\""), std::string::npos)
      << yaml;
  const Scenario again = ParseScenarioText(yaml, "again.yaml");
  EXPECT_EQ(again.reference.knots.size(), 3u);
  // Without velocities: straight segments, as knots.
  Write("line.csv", "t,q1,q2\n0,0,0\n2,1,-1\n");
  const Scenario line =
      ParseScenarioFile(Write("l.yaml", "reference: {type: csv, file: line.csv}\n"));
  EXPECT_TRUE(line.reference.velocities.empty());
  EXPECT_EQ(EvaluateReference(line.reference, 1.0).q[1], -0.5);
  EXPECT_EQ(EvaluateReference(line.reference, 1.0).v[0], 0.5);
}

TEST_F(CsvReference, ABadRowIsNamedByItsLineAndColumn) {
  const auto error_of = [&](const std::string& csv) {
    Write("r.csv", csv);
    try {
      ParseScenarioFile(Write("s.yaml", "reference: {type: csv, file: r.csv}\n"));
    } catch (const ScenarioError& e) {
      return e;
    }
    ADD_FAILURE() << "accepted:\n" << csv;
    return ScenarioError("", 0, 0, "", "", "", "");
  };
  const std::string file = (dir_ / "r.csv").string();
  ScenarioError e = error_of("t,q1,q2\n0,0,0\n1,0,x\n");
  EXPECT_EQ(e.file(), file);
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 5);
  EXPECT_EQ(e.key(), "q2");
  EXPECT_EQ(e.problem(), "is not a finite number");
  e = error_of("t,q1,q2\n0,0,0\n0,1,1\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.problem(), "does not come after the row before");
  e = error_of("t,q1,q2\n0,0,0\n1,1\n");
  EXPECT_EQ(e.key(), "q2");
  EXPECT_EQ(e.problem(), "is missing");
  e = error_of("t,q1,q2\n0,0,0\n1,1,1,1\n");
  EXPECT_EQ(e.problem(), "has more fields than the header");
  e = error_of("time,a,b\n0,0,0\n");
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.accepted(), "t,q1,q2 or t,q1,q2,v1,v2");
  e = error_of("t,q1,q2\n0,0,0\n");
  EXPECT_EQ(e.problem(), "has fewer than two rows");
  // A file that is not there: the scenario's key names it.
  try {
    ParseScenarioFile(Write("s.yaml", "reference: {type: csv, file: missing.csv}\n"));
    ADD_FAILURE();
  } catch (const ScenarioError& missing) {
    EXPECT_EQ(missing.key(), "reference.file");
    EXPECT_EQ(missing.problem(), "is not a readable file");
  }
}

// A scenario file larger than any scenario needs is refused before YAML
// reads it (a 50 MB knots list took a minute and 4.9 GB to check).
TEST_F(CsvReference, AnOversizedScenarioFileIsRefusedUnread) {
  std::string text = "reference:\n  type: knots\n  knots:\n";
  while (text.size() <= kMostScenarioBytes) text += "    - [0, 0, 0]\n";
  const std::string path = Write("huge.yaml", text);
  try {
    ParseScenarioFile(path);
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "(file)");
    EXPECT_EQ(e.problem(), "is larger than a scenario file may be");
    EXPECT_NE(e.accepted().find("at most 1048576 bytes; a long reference goes in a CSV file"),
              std::string::npos)
        << e.what();
  }
}

TEST(PrintableText, ShowsControlBytesAndBrokenUtf8Escaped) {
  EXPECT_EQ(PrintableText("plain text, 1.5 rad"), "plain text, 1.5 rad");
  EXPECT_EQ(PrintableText(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(PrintableText("\x1b[31mred"), "\\x1b[31mred");
  EXPECT_EQ(PrintableText("tab\there\n"), "tab\\x09here\\x0a");
  EXPECT_EQ(PrintableText("\x7f"), "\\x7f");
  EXPECT_EQ(PrintableText("caf\xc3\xa9 90\xc2\xb0"), "caf\xc3\xa9 90\xc2\xb0");  // UTF-8 stays
  EXPECT_EQ(PrintableText("\xc2\x9b"
                          "2J"),
            "\\xc2\\x9b2J");  // C1 CSI
  EXPECT_EQ(PrintableText("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(PrintableText("\xe2\x82"), "\\xe2\\x82");  // cut short
}

TEST(PrintableText, AScenarioErrorShowsTheFilesBytesEscapedAndWhole) {
  const char bytes[] = "guard:\n  period: \x01\x02\0\x1b[2J\n";
  const std::string binary(bytes, sizeof bytes - 1);
  const ScenarioError e = ErrorOf(binary);
  const std::string message = e.what();
  EXPECT_EQ(message.find('\x1b'), std::string::npos) << message;
  EXPECT_NE(message.find("accepted: "), std::string::npos) << message;  // not cut short
  EXPECT_NE(message.find("\\x1b"), std::string::npos) << message;
}

}  // namespace
}  // namespace armguard::cli
