// Fuzz target: the scenario-file parser. Any input either parses into a
// scenario that validates and survives a round trip through ScenarioToYaml,
// or is rejected with a ScenarioError. Anything else (another exception, a
// crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "armguard/cli/scenario_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  armguard::cli::Scenario scenario;
  try {
    scenario = armguard::cli::ParseScenarioText(text, "fuzz.yaml");
  } catch (const armguard::cli::ScenarioError& error) {
    // The message must name the file (the contract of bad input).
    if (std::string(error.what()).rfind("fuzz.yaml", 0) != 0) {
      std::fprintf(stderr, "ScenarioError without the file name: %s\n", error.what());
      std::abort();
    }
    return 0;
  }
  // Accepted: it must validate and read back identically.
  armguard::cli::ValidateScenario(scenario);
  const std::string written = armguard::cli::ScenarioToYaml(scenario);
  const armguard::cli::Scenario again = armguard::cli::ParseScenarioText(written, "round-trip");
  if (armguard::cli::ScenarioToYaml(again) != written) {
    std::fprintf(stderr, "round trip changed the scenario:\n%s\n", written.c_str());
    std::abort();
  }
  return 0;
}
