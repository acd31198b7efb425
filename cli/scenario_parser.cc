// Reading a scenario file as a whole (scenario_parser.h): the document
// (exactly one YAML map of sections), the sections in the order their
// defaults depend on (scenario_sections.h), then the checks on the
// resolved scenario.
#include "armguard/cli/scenario_parser.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "armguard/cli/run_bounds.h"
#include "armguard/cli/scenario_reader.h"
#include "armguard/cli/scenario_sections.h"

namespace armguard::cli {
namespace {

const char* const kSectionList =
    "a map with the sections arm, limits, reference, guard, controller, simulation, "
    "initial_state, hardware";

// Sees where a YAML document starts; ignores its content.
struct DocumentProbe : YAML::EventHandler {
  YAML::Mark start;
  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

std::string LineOf(const std::string& text, int line) {
  std::istringstream in(text);
  std::string current;
  int i = 0;
  for (; i <= line && std::getline(in, current); ++i) {
  }
  if (i <= line) return "(end of file)";
  if (current.size() > 60) current.replace(57, std::string::npos, "...");
  return "'" + current + "'";
}

YAML::Node LoadScenarioDocument(const std::string& text, const Reader& reader,
                                const std::string& sections) {
  YAML::Node root;
  try {
    // yaml-cpp 0.7's LoadAll never returns on a stray ',' outside any
    // collection (its parser stops advancing), and Load silently reads such
    // a file as empty. So: at most two passes of the event parser to see
    // that there is exactly one document, then Load it.
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    DocumentProbe first, second;
    if (parser.HandleNextDocument(first) && parser.HandleNextDocument(second)) {
      const int line = second.start.line;
      reader.Fail(second.start, "(document)", LineOf(text, line),
                  "is not a single valid YAML document (a second document, or a stray ',', "
                  "']' or '}' the parser cannot read)",
                  "one document, " + sections);
    }
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    reader.Fail(e.mark, "(document)", LineOf(text, e.mark.line),
                "is not valid YAML (" + e.msg + ")", sections);
  }
  return root;
}

bool IsChainScenarioText(const std::string& text) {
  try {
    const YAML::Node root = LoadScenarioDocument(text, Reader("<probe>"), kSectionList);
    return root.IsMap() && root["chain"].IsDefined();
  } catch (const ScenarioError&) {
    return false;  // the two-joint parser reports what is wrong with the text
  } catch (const YAML::Exception&) {
    return false;  // likewise
  }
}

Scenario ParseScenarioText(const std::string& text, const std::string& source_name) {
  Reader reader(source_name);
  const YAML::Node root = LoadScenarioDocument(text, reader, kSectionList);
  if (root.IsMap() && root["chain"].IsDefined()) {
    reader.Fail(root["chain"].Mark(), "chain", "(a serial chain)",
                "describes an arm of N joints, which 'armguard simulate', 'check' and 'campaign "
                "--base' run (docs/chain_scenarios.md); this command runs two-joint scenarios only",
                "a two-joint scenario: " + std::string(kSectionList));
  }
  Scenario scenario = DefaultScenario();
  if (root.IsDefined() && !root.IsNull()) {
    reader.ExpectMap(root, "",
                     {"arm", "limits", "reference", "guard", "controller", "simulation",
                      "initial_state", "hardware"});
    reader.RememberKeys(root, "");
  }
  const auto section = [&](const char* name) {
    return root.IsMap() ? root[name] : YAML::Node(YAML::NodeType::Undefined);
  };
  // A section written with no content ("guard:") means all its defaults.
  const auto present = [&](const char* name) {
    YAML::Node node = section(name);
    return (node.IsDefined() && !node.IsNull()) ? node : YAML::Node(YAML::NodeType::Undefined);
  };
  try {
    ReadArm(reader, present("arm"), &scenario);
    ReadLimits(reader, present("limits"), &scenario);
    ReadReference(reader, present("reference"), &scenario);
    ReadGuard(reader, present("guard"), &scenario);
    ReadController(reader, present("controller"), &scenario);
    ReadSimulation(reader, present("simulation"), &scenario);
    ReadInitialState(reader, present("initial_state"), &scenario);
    // "hardware:" with no content is a hardware section with every default.
    scenario.hardware.given = section("hardware").IsDefined();
    ReadHardware(reader, present("hardware"), 2, ControllerBrakeKeys::kTwoLink, &scenario.hardware);
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {
    // A shape the readers did not anticipate: still one message with a place.
    reader.Fail(e.mark, "(document)", LineOf(text, e.mark.line), "cannot be read (" + e.msg + ")",
                kSectionList);
  } catch (const std::invalid_argument& e) {
    // A preset that cannot be resolved.
    reader.FailKey("arm.preset", ToString(scenario.preset), e.what(), "paper | vertical");
  }
  CheckScenario(reader, scenario);
  return scenario;
}

std::string ReadScenarioFileText(const std::string& path) {
  const char* const accepted = "a readable YAML scenario file";
  std::error_code error;
  // A folder opens as an empty stream: it would read as the default scenario.
  if (std::filesystem::is_directory(path, error)) {
    throw ScenarioError(path, 0, 0, "(file)", "'" + path + "'", "is a folder", accepted);
  }
  const auto size = std::filesystem::file_size(path, error);
  if (!error && size > kMostScenarioBytes) {
    throw ScenarioError(path, 0, 0, "(file)", std::to_string(size) + " bytes",
                        "is larger than a scenario file may be",
                        "at most " + std::to_string(kMostScenarioBytes) +
                            " bytes; a long reference goes in a CSV file (reference type csv)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ScenarioError(path, 0, 0, "(file)", "'" + path + "'", "cannot be opened", accepted);
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw ScenarioError(path, 0, 0, "(file)", "'" + path + "'", "cannot be read", accepted);
  }
  return text.str();
}

Scenario ParseScenarioFile(const std::string& path) {
  return ParseScenarioText(ReadScenarioFileText(path), path);
}

void ValidateScenario(const Scenario& scenario) {
  const Reader reader("<scenario>");
  CheckScenario(reader, scenario);
}

}  // namespace armguard::cli
