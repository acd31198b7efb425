// Reading the sections of a scenario file other than hardware
// (scenario_hardware_section.cc): arm, limits, reference and initial_state
// by hand (their shapes are their own), guard, controller and simulation
// from their tables (scenario_tables.h). Types and shapes only; the values
// are judged in scenario_checks.cc.
#include <filesystem>
#include <string>

#include "armguard/cli/presets.h"
#include "armguard/cli/reference_csv.h"
#include "armguard/cli/run_bounds.h"
#include "armguard/cli/scenario_sections.h"
#include "armguard/cli/scenario_tables.h"

namespace armguard::cli {
namespace {

// A section that is a map of its table's keys.
template <class S>
void ReadTable(Reader& r, const YAML::Node& node, const std::string& path, const Fields<S>& fields,
               S* section) {
  r.ExpectMap(node, path, KeysOf(fields));
  r.RememberKeys(node, path);
  ReadFields(r, node, path, fields, section);
}

}  // namespace

void ReadArm(Reader& r, const YAML::Node& node, Scenario* s) {
  s->preset = ArmPreset::kPaper;
  if (!node) {
    s->arm = PresetArm(s->preset);
    return;
  }
  r.ExpectMap(node, "arm", {"preset", "links", "gravity", "payload"});
  r.RememberKeys(node, "arm");
  if (node["preset"]) {
    s->preset =
        static_cast<ArmPreset>(1 + r.Choice(node["preset"], "arm.preset", {"paper", "vertical"}));
  } else if (node["links"]) {
    s->preset = ArmPreset::kNone;
  }
  s->arm = PresetArm(s->preset);
  if (const YAML::Node links = node["links"]) {
    const char* const accepted = "a list of two maps with mass, length and optional com, inertia";
    if (!links.IsSequence() || links.size() != 2) {
      r.FailNode(links, "arm.links", "is not a list of two links", accepted);
    }
    for (int i = 0; i < 2; ++i) {
      const std::string path = Index("arm.links", i);
      const YAML::Node link = links[i];
      r.ExpectMap(link, path, {"mass", "length", "com", "inertia"});
      r.RememberKeys(link, path);
      r.Remember(path, link.Mark());
      for (const char* required : {"mass", "length"}) {
        if (!link[required]) {
          r.FailNode(
              link, path + "." + required, "is missing",
              std::string(required) + ": a finite number > 0 (every link needs mass and length)");
        }
      }
      multibody::LinkParameters parameters;
      parameters.mass = r.Number(link["mass"], path + ".mass", "a finite number > 0 (kg)");
      parameters.length = r.Number(link["length"], path + ".length", "a finite number > 0 (m)");
      parameters.com = link["com"]
                           ? r.Number(link["com"], path + ".com", "a number in [0, length] (m)")
                           : 0.5 * parameters.length;
      parameters.inertia = link["inertia"]
                               ? r.Number(link["inertia"], path + ".inertia",
                                          "a finite number >= 0 (kg m^2, about the centre of mass)")
                               : parameters.mass * parameters.length * parameters.length / 12.0;
      s->arm.links[i] = parameters;
    }
  }
  if (node["gravity"]) {
    s->arm.gravity = r.Number(node["gravity"], "arm.gravity", "a finite number >= 0 (m/s^2)");
  }
  if (node["payload"]) {
    s->arm.payload = r.Number(node["payload"], "arm.payload", "a finite number >= 0 (kg)");
  }
}

void ReadLimits(Reader& r, const YAML::Node& node, Scenario* s) {
  s->limits = PresetLimits(s->preset);
  if (!node) return;
  r.ExpectMap(node, "limits", {"position", "velocity", "torque"});
  r.RememberKeys(node, "limits");
  if (const YAML::Node position = node["position"]) {
    const char* const accepted = "two pairs [lo, hi] of finite numbers with lo < hi (rad)";
    if (!position.IsSequence() || position.size() != 2) {
      r.FailNode(position, "limits.position", "is not a list of two [lo, hi] pairs", accepted);
    }
    for (int i = 0; i < 2; ++i) {
      const JointPair pair = r.Pair(position[i], Index("limits.position", i), accepted);
      s->limits.position_lower[i] = pair[0];
      s->limits.position_upper[i] = pair[1];
    }
  }
  if (node["velocity"]) {
    const JointPair v =
        r.Pair(node["velocity"], "limits.velocity", "two finite numbers > 0 (rad/s)");
    s->limits.velocity = v;
  }
  if (node["torque"]) {
    s->limits.torque = r.Pair(node["torque"], "limits.torque", "two finite numbers > 0 (Nm)");
  }
}

void ReadReference(Reader& r, const YAML::Node& node, Scenario* s) {
  if (!node) return;
  r.ExpectMap(node, "reference",
              {"type", "knots", "file", "offset", "amplitude", "frequency", "phase"});
  r.RememberKeys(node, "reference");
  ReferenceSpec& ref = s->reference;
  if (node["type"]) {
    ref.type = static_cast<ReferenceType>(
        r.Choice(node["type"], "reference.type", {"paper", "knots", "sinusoid", "csv"}));
  }
  // Keys of another reference type are a mistake (they would be ignored).
  const char* const type_name = ToString(ref.type);
  auto only_with = [&](const char* key, ReferenceType type) {
    if (node[key] && ref.type != type) {
      r.FailNode(node[key], std::string("reference.") + key,
                 std::string("is not used by reference type ") + type_name,
                 std::string(key) + " only with type: " + ToString(type));
    }
  };
  only_with("knots", ReferenceType::kKnots);
  only_with("file", ReferenceType::kCsv);
  for (const char* key : {"offset", "amplitude", "frequency", "phase"}) {
    only_with(key, ReferenceType::kSinusoid);
  }
  if (ref.type == ReferenceType::kKnots) {
    const char* const accepted =
        "a list of at least two knots [t, q1, q2] (s, rad, rad), t strictly increasing from "
        "t >= 0";
    const YAML::Node knots = node["knots"];
    if (!knots) {
      r.FailNode(node["type"], "reference.knots", "is missing (type knots needs knots)", accepted);
    }
    if (!knots.IsSequence() || knots.size() < 2) {
      r.FailNode(knots, "reference.knots", "is not a list of at least two knots", accepted);
    }
    if (knots.size() > kMostKnots) {
      r.FailNode(knots, "reference.knots", "has " + std::to_string(knots.size()) + " knots",
                 "at most " + std::to_string(kMostKnots) +
                     " knots in a scenario file; a longer reference goes in a CSV file: "
                     "reference: {type: csv, file: FILE.csv} with the header t,q1,q2 or "
                     "t,q1,q2,v1,v2");
    }
    for (std::size_t k = 0; k < knots.size(); ++k) {
      const auto values =
          r.Numbers(knots[k], Index("reference.knots", static_cast<int>(k)), 3, accepted);
      ref.knots.push_back(Knot{values[0], {values[1], values[2]}});
    }
  }
  if (ref.type == ReferenceType::kCsv) {
    const char* const accepted =
        "the path of a CSV file (t,q1,q2 or t,q1,q2,v1,v2), relative to the scenario file's "
        "folder or absolute";
    const YAML::Node file = node["file"];
    if (!file) {
      r.FailNode(node["type"], "reference.file", "is missing (type csv needs a file)", accepted);
    }
    if (!file.IsScalar() || file.Scalar().empty()) {
      r.FailNode(file, "reference.file", "is not a path", accepted);
    }
    // Relative to the scenario file, so that a scenario and its reference
    // move together.
    std::filesystem::path path = file.Scalar();
    if (path.is_relative()) path = std::filesystem::path(r.file()).parent_path() / path;
    ref.file = std::filesystem::absolute(path).lexically_normal().string();
    ReadReferenceCsv(ref.file, "reference.file", &ref);
  }
  if (ref.type == ReferenceType::kSinusoid) {
    if (node["offset"])
      ref.offset = r.Pair(node["offset"], "reference.offset", "two finite numbers (rad)");
    if (node["amplitude"]) {
      ref.amplitude =
          r.Pair(node["amplitude"], "reference.amplitude", "two finite numbers >= 0 (rad)");
    }
    if (node["frequency"]) {
      ref.frequency =
          r.Pair(node["frequency"], "reference.frequency", "two finite numbers >= 0 (Hz)");
    }
    if (node["phase"])
      ref.phase = r.Pair(node["phase"], "reference.phase", "two finite numbers (rad)");
  }
}

void ReadGuard(Reader& r, const YAML::Node& node, Scenario* s) {
  s->guard.payload_lower = s->arm.payload;
  s->guard.payload_upper = s->arm.payload;
  if (node) ReadTable(r, node, "guard", GuardFields(), &s->guard);
}

void ReadController(Reader& r, const YAML::Node& node, Scenario* s) {
  ControllerSpec& c = s->controller;
  c.payload = s->arm.payload;
  if (node) ReadTable(r, node, "controller", ControllerFields(), &c);
  if (!(node && node["kp"])) {
    for (int i = 0; i < 2; ++i) c.kp[i] = c.kv[i] * c.kv[i] / 4.0;  // critical damping (7)
  }
}

void ReadSimulation(Reader& r, const YAML::Node& node, Scenario* s) {
  if (node) ReadTable(r, node, "simulation", SimulationFields(), &s->simulation);
}

void ReadInitialState(Reader& r, const YAML::Node& node, Scenario* s) {
  if (!node) return;
  InitialStateSpec& init = s->initial_state;
  const char* const accepted = "'reference' or a map {q: [q1, q2], v: [v1, v2]}";
  r.Remember("initial_state", node.Mark());
  if (node.IsScalar()) {
    if (node.Scalar() != "reference") {
      r.FailNode(node, "initial_state", "is not 'reference' or a map", accepted);
    }
    init.on_reference = true;
    return;
  }
  if (!node.IsMap()) r.FailNode(node, "initial_state", "is not 'reference' or a map", accepted);
  r.ExpectMap(node, "initial_state", {"q", "v"});
  r.RememberKeys(node, "initial_state");
  if (!node["q"]) r.FailNode(node, "initial_state.q", "is missing", accepted);
  init.on_reference = false;
  init.q = r.Pair(node["q"], "initial_state.q", "two finite numbers inside limits.position (rad)");
  init.v = node["v"] ? r.Pair(node["v"], "initial_state.v",
                              "two finite numbers within limits.velocity (rad/s)")
                     : JointPair{0.0, 0.0};
}

}  // namespace armguard::cli
