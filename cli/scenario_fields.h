#pragma once
/// @file
/// The table of a section's fields: each key of a scenario section spelled
/// once, with the member it sets and what it accepts. One table drives
/// reading the section (scenario_sections.h), checking the ranges the file
/// itself sets, putting a library validator's error on the key, writing
/// the section (ScenarioToYaml) and the summary's scenario block. The
/// tables are in scenario_tables.h.

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "armguard/cli/scenario_reader.h"
#include "armguard/systems/framework/configuration_error.h"

namespace armguard::cli {

/// A range the file sets where no library validator judges the value
/// (or judges it in other units): its accepted text is written from it.
struct Bounds {
  double lowest;
  double highest;  ///< infinity: no upper bound
  bool lowest_open = false;
  bool highest_open = false;
};

/// An enum member read and written by name.
template <class S>
struct Choice {
  std::vector<std::string> names;
  std::function<int(const S&)> get;  ///< index into names
  std::function<void(S&, int)> set;
};

/// The file's names of an enum member: names[i] stands for values[i].
template <class S, class E>
Choice<S> Names(E S::*member, std::vector<std::pair<std::string, E>> names) {
  Choice<S> choice;
  for (const auto& [name, value] : names) choice.names.push_back(name);
  choice.get = [member, names](const S& s) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i].second == s.*member) return static_cast<int>(i);
    }
    return 0;
  };
  choice.set = [member, names](S& s, int i) { s.*member = names[i].second; };
  return choice;
}

/// Two members written as one pair [lower, upper].
template <class S>
struct Interval {
  double S::*lower;
  double S::*upper;
};

/// What a key holds: a number, an integer, a boolean, an axis letter, a
/// text, a pair of numbers (optionally absent), an interval or a name.
template <class S>
using Member = std::variant<double S::*, int S::*, bool S::*, char S::*, std::string S::*,
                            JointPair S::*, std::optional<JointPair> S::*, Interval<S>, Choice<S>>;

/// One key of a section.
template <class S>
struct Field {
  const char* key;
  Member<S> member;
  /// What the key accepts, in the file's words and units, for a value of
  /// the wrong type; null when `bounds` says it.
  const char* accepted = nullptr;
  /// The file's own range, checked on the resolved value ("is out of
  /// range"); unset when a library validator judges the value.
  std::optional<Bounds> bounds = std::nullopt;
  /// Appended in parentheses to the accepted text (and to a validator's,
  /// which does not name the file's units).
  const char* unit = nullptr;
  /// The library's members this key sets: a validator's error on one of
  /// them is put on this key.
  std::vector<std::string> library_fields = {};
  /// Whether that error shows the validator's accepted text (else the
  /// key's own: the validator's names members the file does not have).
  bool library_text = true;
};

template <class S>
using Fields = std::vector<Field<S>>;

namespace fields_internal {

inline std::string UnitSuffix(const char* unit) {
  return unit ? std::string(" (") + unit + ")" : std::string();
}

inline std::string Bound(double x, bool integer) {
  return integer ? std::to_string(static_cast<long long>(x)) : FormatNumber(x);
}

// "a number in (0, 10000]", "an integer in [1, 1000000]", "a finite number
// >= 0"; "two finite numbers > 0" for a pair.
inline std::string BoundsText(const Bounds& b, bool integer, bool pair) {
  const std::string kind =
      pair ? (integer ? "two integers" : "two numbers") : (integer ? "an integer" : "a number");
  if (std::isinf(b.highest)) {
    const std::string finite = pair ? "two finite numbers" : "a finite number";
    return (integer ? kind : finite) + (b.lowest_open ? " > " : " >= ") + Bound(b.lowest, integer);
  }
  return kind + " in " + (b.lowest_open ? "(" : "[") + Bound(b.lowest, integer) + ", " +
         Bound(b.highest, integer) + (b.highest_open ? ")" : "]");
}

inline bool Within(const Bounds& b, double x) {
  if (!std::isfinite(x)) return false;
  const bool above = b.lowest_open ? x > b.lowest : x >= b.lowest;
  const bool below = b.highest_open ? x < b.highest : x <= b.highest;
  return above && below;
}

template <class S>
bool IsInteger(const Field<S>& f) {
  return std::holds_alternative<int S::*>(f.member);
}

template <class S>
bool IsPair(const Field<S>& f) {
  return std::holds_alternative<JointPair S::*>(f.member) ||
         std::holds_alternative<std::optional<JointPair> S::*>(f.member);
}

template <class>
inline constexpr bool kAlwaysFalse = false;

}  // namespace fields_internal

/// What `f` accepts, as messages show it (for one element of a pair when
/// `element`).
template <class S>
std::string AcceptedText(const Field<S>& f, bool element = false) {
  using namespace fields_internal;
  if (const auto* choice = std::get_if<Choice<S>>(&f.member)) {
    std::string list;
    for (const auto& name : choice->names) list += (list.empty() ? "" : " | ") + name;
    return list;
  }
  if (std::holds_alternative<bool S::*>(f.member)) return "true or false";
  const std::string text =
      f.accepted ? std::string(f.accepted)
                 : (f.bounds ? BoundsText(*f.bounds, IsInteger(f), IsPair(f) && !element) : "");
  return text + UnitSuffix(f.unit);
}

/// Reads the keys of `fields` that `map` has into `section` (the map's keys
/// already checked by Reader::ExpectMap); `path` is the section's dotted key.
template <class S>
void ReadFields(Reader& r, const YAML::Node& map, const std::string& path, const Fields<S>& fields,
                S* section) {
  for (const Field<S>& f : fields) {
    const YAML::Node node = map[f.key];
    if (!node) continue;
    const std::string key = path + "." + f.key;
    const std::string accepted = AcceptedText(f);
    std::visit(
        [&](const auto& member) {
          using M = std::decay_t<decltype(member)>;
          if constexpr (std::is_same_v<M, double S::*>) {
            section->*member = r.Number(node, key, accepted);
          } else if constexpr (std::is_same_v<M, int S::*>) {
            section->*member = r.Integer(node, key, accepted);
          } else if constexpr (std::is_same_v<M, bool S::*>) {
            section->*member = r.Boolean(node, key);
          } else if constexpr (std::is_same_v<M, char S::*>) {
            if (!node.IsScalar() || node.Scalar().size() != 1) {
              r.FailNode(node, key, "is not one axis letter", accepted);
            }
            r.Remember(key, node.Mark());
            section->*member = node.Scalar()[0];
          } else if constexpr (std::is_same_v<M, std::string S::*>) {
            if (node.IsNull()) return;  // "key:" written empty: the default
            if (!node.IsScalar()) r.FailNode(node, key, "is not a text", accepted);
            section->*member = node.Scalar();
          } else if constexpr (std::is_same_v<M, JointPair S::*> ||
                               std::is_same_v<M, std::optional<JointPair> S::*>) {
            section->*member = r.Pair(node, key, accepted);
          } else if constexpr (std::is_same_v<M, Interval<S>>) {
            const JointPair pair = r.Pair(node, key, accepted);
            section->*member.lower = pair[0];
            section->*member.upper = pair[1];
          } else if constexpr (std::is_same_v<M, Choice<S>>) {
            member.set(*section, r.Choice(node, key, member.names));
          } else {
            static_assert(fields_internal::kAlwaysFalse<M>);
          }
        },
        f.member);
  }
}

/// The keys of `fields`, for Reader::ExpectMap.
template <class S>
std::vector<std::string> KeysOf(const Fields<S>& fields) {
  std::vector<std::string> keys;
  for (const Field<S>& f : fields) keys.push_back(f.key);
  return keys;
}

/// The value of `f` as the file writes it; nullopt for an unset optional.
template <class S>
std::optional<std::string> YamlValue(const Field<S>& f, const S& s) {
  return std::visit(
      [&](const auto& member) -> std::optional<std::string> {
        using M = std::decay_t<decltype(member)>;
        if constexpr (std::is_same_v<M, double S::*>) {
          return FormatNumber(s.*member);
        } else if constexpr (std::is_same_v<M, int S::*>) {
          return std::to_string(s.*member);
        } else if constexpr (std::is_same_v<M, bool S::*>) {
          return s.*member ? "true" : "false";
        } else if constexpr (std::is_same_v<M, char S::*>) {
          return std::string(1, s.*member);
        } else if constexpr (std::is_same_v<M, std::string S::*>) {
          return "\"" + s.*member + "\"";
        } else if constexpr (std::is_same_v<M, JointPair S::*>) {
          return FormatPair(s.*member);
        } else if constexpr (std::is_same_v<M, std::optional<JointPair> S::*>) {
          if (!(s.*member)) return std::nullopt;
          return FormatPair(*(s.*member));
        } else if constexpr (std::is_same_v<M, Interval<S>>) {
          return FormatPair({s.*member.lower, s.*member.upper});
        } else {
          return member.names[member.get(s)];
        }
      },
      f.member);
}

/// The section as block YAML: one "key: value" line per field, the first
/// line after `first`, the others after `indent`.
template <class S>
std::string YamlBlock(const Fields<S>& fields, const S& s, const std::string& indent,
                      const std::string& first) {
  std::string out;
  for (const Field<S>& f : fields) {
    if (const auto value = YamlValue(f, s)) {
      out += (out.empty() ? first : indent) + f.key + ": " + *value + "\n";
    }
  }
  return out;
}

/// The section as a flow map "{key: value, ...}".
template <class S>
std::string YamlFlow(const Fields<S>& fields, const S& s) {
  std::string out;
  for (const Field<S>& f : fields) {
    if (const auto value = YamlValue(f, s)) {
      out += (out.empty() ? "" : ", ") + std::string(f.key) + ": " + *value;
    }
  }
  return "{" + out + "}";
}

/// The section as the summary reports it (an unset optional is null).
template <class S>
nlohmann::ordered_json FieldsJson(const Fields<S>& fields, const S& s) {
  using json = nlohmann::ordered_json;
  json out = json::object();
  for (const Field<S>& f : fields) {
    out[f.key] = std::visit(
        [&](const auto& member) -> json {
          using M = std::decay_t<decltype(member)>;
          if constexpr (std::is_same_v<M, char S::*>) {
            return std::string(1, s.*member);
          } else if constexpr (std::is_same_v<M, JointPair S::*>) {
            return json::array({(s.*member)[0], (s.*member)[1]});
          } else if constexpr (std::is_same_v<M, std::optional<JointPair> S::*>) {
            if (!(s.*member)) return json(nullptr);
            return json::array({(*(s.*member))[0], (*(s.*member))[1]});
          } else if constexpr (std::is_same_v<M, Interval<S>>) {
            return json::array({s.*member.lower, s.*member.upper});
          } else if constexpr (std::is_same_v<M, Choice<S>>) {
            return member.names[member.get(s)];
          } else {
            return s.*member;
          }
        },
        f.member);
  }
  return out;
}

/// Fails on the first field whose value is outside its `bounds`.
template <class S>
void CheckBounds(const Reader& r, const std::string& path, const Fields<S>& fields, const S& s) {
  for (const Field<S>& f : fields) {
    if (!f.bounds) continue;
    const std::string key = path + "." + f.key;
    const auto check = [&](double value, const std::string& element_key) {
      if (!fields_internal::Within(*f.bounds, value)) {
        r.FailKey(element_key, FormatNumber(value), "is out of range", AcceptedText(f, true));
      }
    };
    std::visit(
        [&](const auto& member) {
          using M = std::decay_t<decltype(member)>;
          if constexpr (std::is_same_v<M, double S::*> || std::is_same_v<M, int S::*>) {
            check(s.*member, key);
          } else if constexpr (std::is_same_v<M, JointPair S::*>) {
            for (int i = 0; i < 2; ++i) check((s.*member)[i], Index(key, i));
          } else if constexpr (std::is_same_v<M, std::optional<JointPair> S::*>) {
            if (s.*member) {
              for (int i = 0; i < 2; ++i) check((*(s.*member))[i], Index(key, i));
            }
          }
        },
        f.member);
  }
}

/// The field of `fields` that sets the library's member `library_field`.
template <class S>
const Field<S>* FieldOfLibrary(const Fields<S>& fields, const std::string& library_field) {
  for (const Field<S>& f : fields) {
    for (const std::string& name : f.library_fields) {
      if (name == library_field) return &f;
    }
  }
  return nullptr;
}

/// A validator's error `e` on the key of `fields` (under `path`) that sets
/// e.field(), with the value as the file writes it; false when no field
/// sets it.
template <class S>
bool FailOnField(const Reader& r, const std::string& path, const Fields<S>& fields, const S& s,
                 const systems::ConfigurationError& e) {
  if (const Field<S>* f = FieldOfLibrary(fields, e.field())) {
    const std::string accepted =
        f->library_text ? e.accepted() + fields_internal::UnitSuffix(f->unit) : AcceptedText(*f);
    r.FailKey(path + "." + f->key, YamlValue(*f, s).value_or(e.value()), "is not accepted",
              accepted);
  }
  return false;
}

}  // namespace armguard::cli
