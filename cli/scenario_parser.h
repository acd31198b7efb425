#pragma once
/// @file
/// Reading and writing scenario files (YAML, yaml-cpp). Reading is strict:
/// an unknown or duplicate key, a value of the wrong type, a value out of
/// range, an inconsistent combination (lo >= hi, an initial state outside
/// the limits, ...) or a file that is not YAML throws one ScenarioError
/// naming the file, the line, the key, the value and what is accepted.
/// Anything the file omits takes its default (scenario.h); the written form
/// (ScenarioToYaml) has every key and reads back to the same Scenario, bit
/// for bit.

#include <ostream>
#include <stdexcept>
#include <string>

#include "armguard/cli/scenario.h"

namespace armguard::cli {

/// A scenario file that does not validate. what() is the whole message:
///   "FILE:LINE:COL: KEY = VALUE: PROBLEM; accepted: ACCEPTED"
class ScenarioError : public std::invalid_argument {
 public:
  /// Keeps every part and builds what() from them in the form above.
  ScenarioError(std::string file, int line, int column, std::string key, std::string value,
                std::string problem, std::string accepted);

  /// The scenario file's path as given.
  const std::string& file() const { return file_; }
  /// 1-based line and column; 0 when the problem has no place in the file
  /// (a file that cannot be opened).
  int line() const { return line_; }
  /// 1-based column; 0 when the problem has no place in the file.
  int column() const { return column_; }
  /// Dotted path of the key, e.g. "guard.period" or "arm.links[1].mass".
  const std::string& key() const { return key_; }
  /// The offending value as written (flow YAML for a sequence or a map).
  const std::string& value() const { return value_; }
  /// What is wrong with the value.
  const std::string& problem() const { return problem_; }
  /// What the key accepts.
  const std::string& accepted() const { return accepted_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_;
  std::string value_;
  std::string problem_;
  std::string accepted_;
};

/// Reads, resolves and validates the scenario file at `path`.
Scenario ParseScenarioFile(const std::string& path);

/// Same, from text; `source_name` stands for the file in messages.
Scenario ParseScenarioText(const std::string& text, const std::string& source_name);

/// The resolved scenario as a scenario file with every key present. Numbers
/// are written in their shortest round-trip form, so reading the text back
/// gives an identical Scenario. `comment` (if not empty) is written first as
/// "# ..." lines.
std::string ScenarioToYaml(const Scenario& scenario, const std::string& comment = "");

/// Writes each line of `text` as a YAML comment, "# LINE" (nothing for an
/// empty text).
void WriteCommentLines(std::ostream& out, const std::string& text);

/// Throws ScenarioError (file "<scenario>", line 0) when a scenario built in
/// code breaks a rule the parser enforces (the campaign checks the scenarios
/// it draws with this).
void ValidateScenario(const Scenario& scenario);

/// Shortest text that reads back as the same double ("0.01", "1e-08").
std::string FormatNumber(double value);

}  // namespace armguard::cli
