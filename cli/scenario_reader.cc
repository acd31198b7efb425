// The YAML reader of scenario files (scenario_reader.h), and the error it
// throws (ScenarioError, FormatNumber: scenario_parser.h).
#include "armguard/cli/scenario_reader.h"

#include <charconv>
#include <cmath>
#include <set>
#include <utility>

#include "armguard/cli/printable_text.h"

namespace armguard::cli {

ScenarioError::ScenarioError(std::string file, int line, int column, std::string key,
                             std::string value, std::string problem, std::string accepted)
    // Every part may echo the file's bytes: the message shows them escaped
    // (a NUL would cut it short, an escape sequence reach the terminal).
    : std::invalid_argument(PrintableText(file + ":" + std::to_string(line) + ":" +
                                          std::to_string(column) + ": " + key + " = " + value +
                                          ": " + problem + "; accepted: " + accepted)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)),
      value_(std::move(value)),
      problem_(std::move(problem)),
      accepted_(std::move(accepted)) {}

std::string FormatNumber(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string FormatPair(const JointPair& pair) {
  return "[" + FormatNumber(pair[0]) + ", " + FormatNumber(pair[1]) + "]";
}

std::string Index(const std::string& key, int i) { return key + "[" + std::to_string(i) + "]"; }

std::string Describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "(empty)";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  YAML::Emitter out;
  out.SetSeqFormat(YAML::Flow);
  out.SetMapFormat(YAML::Flow);
  out << node;
  std::string text = out.c_str();
  if (text.size() > 80) text.replace(77, std::string::npos, "...");
  return text;
}

void Reader::Remember(const std::string& key, const YAML::Mark& mark) {
  if (mark.line >= 0) marks_[key] = mark;
}

void Reader::Fail(const YAML::Mark& mark, const std::string& key, const std::string& value,
                  const std::string& problem, const std::string& accepted) const {
  throw ScenarioError(file_, mark.line >= 0 ? mark.line + 1 : 0,
                      mark.column >= 0 ? mark.column + 1 : 0, key, value, problem, accepted);
}

void Reader::FailNode(const YAML::Node& node, const std::string& key, const std::string& problem,
                      const std::string& accepted) const {
  Fail(MarkOf(node, key), key, Describe(node), problem, accepted);
}

void Reader::FailKey(const std::string& key, const std::string& value, const std::string& problem,
                     const std::string& accepted) const {
  Fail(Find(key), key, value, problem, accepted);
}

void Reader::FailCombination(const std::string& key, const std::string& value,
                             const std::string& problem, const std::string& accepted,
                             const std::vector<std::string>& places) const {
  for (const std::string& place : places) {
    const YAML::Mark mark = Find(place);
    if (mark.line >= 0) Fail(mark, key, value, problem, accepted);
  }
  Fail(Find(key), key, value, problem, accepted);
}

void Reader::ExpectMap(const YAML::Node& node, const std::string& path,
                       const std::vector<std::string>& allowed) const {
  std::string list;
  for (const auto& name : allowed) list += (list.empty() ? "" : ", ") + name;
  if (!node.IsMap()) {
    FailNode(node, path.empty() ? "(document)" : path, "is not a map",
             "a map with the " + std::string(path.empty() ? "sections " : "keys ") + list);
  }
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) {
      Fail(key.Mark(), path, Describe(key), "a key that is not a plain word", "the keys " + list);
    }
    const std::string& name = key.Scalar();
    const std::string full = path.empty() ? name : path + "." + name;
    bool known = false;
    for (const auto& a : allowed) known = known || a == name;
    if (!known) {
      Fail(key.Mark(), full, Describe(it->second), "unknown key",
           (path.empty() ? std::string("the sections ") : "in " + path + ", the keys ") + list);
    }
    if (!seen.insert(name).second) {
      Fail(key.Mark(), full, Describe(it->second), "duplicate key", "each key once");
    }
  }
}

void Reader::RememberKeys(const YAML::Node& map, const std::string& path) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string name = it->first.Scalar();
    const std::string full = path.empty() ? name : path + "." + name;
    Remember(full, it->first.Mark());
  }
}

double Reader::Number(const YAML::Node& node, const std::string& key, const std::string& accepted) {
  if (!node.IsScalar()) FailNode(node, key, "is not a number", accepted);
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    FailNode(node, key, "is not a number", accepted);
  }
  if (!std::isfinite(value)) FailNode(node, key, "is not a finite number", accepted);
  Remember(key, node.Mark());
  return value;
}

int Reader::Integer(const YAML::Node& node, const std::string& key, const std::string& accepted) {
  if (!node.IsScalar()) FailNode(node, key, "is not an integer", accepted);
  long long value = 0;
  try {
    value = node.as<long long>();
  } catch (const YAML::Exception&) {
    FailNode(node, key, "is not an integer", accepted);
  }
  if (value < -1000000000LL || value > 1000000000LL) {
    FailNode(node, key, "is out of range", accepted);
  }
  Remember(key, node.Mark());
  return static_cast<int>(value);
}

bool Reader::Boolean(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) FailNode(node, key, "is not a boolean", "true or false");
  try {
    const bool value = node.as<bool>();
    Remember(key, node.Mark());
    return value;
  } catch (const YAML::Exception&) {
    FailNode(node, key, "is not a boolean", "true or false");
  }
}

int Reader::Choice(const YAML::Node& node, const std::string& key,
                   const std::vector<std::string>& names) {
  std::string list;
  for (const auto& name : names) list += (list.empty() ? "" : " | ") + name;
  if (!node.IsScalar()) FailNode(node, key, "is not a name", list);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (node.Scalar() == names[i]) {
      Remember(key, node.Mark());
      return static_cast<int>(i);
    }
  }
  FailNode(node, key, "is not one of the accepted names", list);
}

std::vector<double> Reader::Numbers(const YAML::Node& node, const std::string& key,
                                    std::size_t count, const std::string& accepted) {
  if (!node.IsSequence() || node.size() != count) {
    FailNode(node, key, "is not a list of " + std::to_string(count) + " numbers", accepted);
  }
  Remember(key, node.Mark());
  std::vector<double> values;
  for (std::size_t i = 0; i < count; ++i) {
    values.push_back(Number(node[i], Index(key, static_cast<int>(i)), accepted));
  }
  return values;
}

JointPair Reader::Pair(const YAML::Node& node, const std::string& key,
                       const std::string& accepted) {
  const auto values = Numbers(node, key, 2, accepted);
  return {values[0], values[1]};
}

YAML::Mark Reader::MarkOf(const YAML::Node& node, const std::string& key) const {
  if (node.IsDefined() && node.Mark().line >= 0) return node.Mark();
  return Find(key);
}

YAML::Mark Reader::Find(std::string key) const {
  while (true) {
    const auto it = marks_.find(key);
    if (it != marks_.end()) return it->second;
    const auto cut = key.find_last_of(".[");
    if (cut == std::string::npos) break;
    key.resize(cut);
  }
  YAML::Mark none;  // line and column -1: no place in the file
  none.line = -1;
  none.column = -1;
  return none;
}

}  // namespace armguard::cli
