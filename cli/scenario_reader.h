#pragma once
/// @file
/// The YAML side of reading a scenario file: Reader turns nodes into values
/// with type checks, refuses unknown and duplicate keys, and remembers where
/// each key was written, so that a check made later on the resolved
/// scenario still points at the file's line and column. Internal to the
/// parser (scenario_parser.h is the interface).

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>
#include <vector>

#include "armguard/cli/scenario.h"
#include "armguard/cli/scenario_parser.h"

namespace armguard::cli {

/// "[a, b]" with FormatNumber's digits.
std::string FormatPair(const JointPair& pair);

/// "key[i]".
std::string Index(const std::string& key, int i);

/// The value as the user wrote it: the scalar's text, or flow YAML.
std::string Describe(const YAML::Node& node);

class Reader;

/// The line `line` (0-based) of `text`, quoted and shortened, for messages.
std::string LineOf(const std::string& text, int line);

/// The one YAML document of `text` (null when the text is empty), or a
/// ScenarioError naming the place; `sections` says what the document may
/// hold, for the message.
YAML::Node LoadScenarioDocument(const std::string& text, const Reader& reader,
                                const std::string& sections);

/// True when `text` is a YAML map with a top-level `chain` key: a scenario
/// of a serial chain of N joints (chain_scenario.h), not a two-joint one.
bool IsChainScenarioText(const std::string& text);

/// The text of the scenario file at `path`, or a ScenarioError (a folder, a
/// file larger than kMostScenarioBytes, one that cannot be read).
std::string ReadScenarioFileText(const std::string& path);

/// Reads nodes of one file into values and throws its ScenarioErrors.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  /// Records that `key` was written at `mark`.
  void Remember(const std::string& key, const YAML::Mark& mark);

  [[noreturn]] void Fail(const YAML::Mark& mark, const std::string& key, const std::string& value,
                         const std::string& problem, const std::string& accepted) const;

  /// A problem of `node` itself (its place, or its key's when it has none).
  [[noreturn]] void FailNode(const YAML::Node& node, const std::string& key,
                             const std::string& problem, const std::string& accepted) const;

  /// For checks on resolved values: the place of `key`, or of the nearest
  /// enclosing key that was written (a default is blamed on its section).
  [[noreturn]] void FailKey(const std::string& key, const std::string& value,
                            const std::string& problem, const std::string& accepted) const;

  /// Same, for a problem of a combination of keys: the place is that of the
  /// first of `places` that was written.
  [[noreturn]] void FailCombination(const std::string& key, const std::string& value,
                                    const std::string& problem, const std::string& accepted,
                                    const std::vector<std::string>& places) const;

  /// Fails unless `node` is a map whose keys are all in `allowed`, each once.
  void ExpectMap(const YAML::Node& node, const std::string& path,
                 const std::vector<std::string>& allowed) const;

  /// Records the place of every key of a map already checked by ExpectMap.
  void RememberKeys(const YAML::Node& map, const std::string& path);

  double Number(const YAML::Node& node, const std::string& key, const std::string& accepted);
  int Integer(const YAML::Node& node, const std::string& key, const std::string& accepted);
  bool Boolean(const YAML::Node& node, const std::string& key);
  /// One of `names`; returns its index.
  int Choice(const YAML::Node& node, const std::string& key, const std::vector<std::string>& names);
  /// A list of exactly `count` numbers.
  std::vector<double> Numbers(const YAML::Node& node, const std::string& key, std::size_t count,
                              const std::string& accepted);
  JointPair Pair(const YAML::Node& node, const std::string& key, const std::string& accepted);

 private:
  YAML::Mark MarkOf(const YAML::Node& node, const std::string& key) const;
  YAML::Mark Find(std::string key) const;

  std::string file_;
  std::map<std::string, YAML::Mark> marks_;
};

}  // namespace armguard::cli
