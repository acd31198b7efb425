// Reading a chain scenario file (chain_scenario.h, docs/chain_scenarios.md):
// the sections in the order their defaults depend on (the chain first: its
// joint count and limits size every other list), then the checks the
// libraries make, their messages turned into the file's keys.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <regex>

#include "armguard/cli/chain_scenario.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/scenario_reader.h"
#include "armguard/cli/scenario_sections.h"
#include "armguard/drivers/galil/chain_brake_program.h"
#include "armguard/multibody/chain_presets.h"
#include "armguard/systems/framework/configuration_error.h"

namespace armguard::cli {
namespace {

const char* const kChainSections =
    "a map with the sections chain, reference, guard, controller, simulation, initial_state, "
    "hardware";

// Where a section is written with content ("guard:" alone means its defaults).
YAML::Node Present(const YAML::Node& root, const char* name) {
  if (!root.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node node = root[name];
  return node.IsDefined() && !node.IsNull() ? node : YAML::Node(YAML::NodeType::Undefined);
}

Eigen::Vector3d Vector3(Reader& r, const YAML::Node& node, const std::string& key,
                        const std::string& accepted) {
  const std::vector<double> x = r.Numbers(node, key, 3, accepted);
  return {x[0], x[1], x[2]};
}

// One joint of chain.joints: its place (a DH row, or origin / rotation /
// axis), its link and its limits.
struct JointEntry {
  bool dh = false;
  multibody::DhRow row;
  multibody::ChainJoint joint;
  multibody::ChainLink link;
  multibody::ChainJointLimits limits;
};

JointEntry ReadJoint(Reader& r, const YAML::Node& node, const std::string& key) {
  r.ExpectMap(node, key,
              {"a", "alpha", "d", "offset", "origin", "rotation", "axis", "armature", "mass", "com",
               "inertia", "position", "velocity", "torque"});
  r.RememberKeys(node, key);
  JointEntry entry;
  const bool dh = node["a"] || node["alpha"] || node["d"] || node["offset"];
  if (dh && (node["origin"] || node["rotation"] || node["axis"])) {
    r.FailNode(node, key, "mixes a DH row (a, alpha, d, offset) with origin / rotation / axis",
               "one of the two forms");
  }
  entry.dh = dh;
  const auto number = [&](const char* name, double fallback, const char* accepted) {
    return node[name] ? r.Number(node[name], key + "." + name, accepted) : fallback;
  };
  entry.row = {number("a", 0.0, "a length (m)"), number("alpha", 0.0, "an angle (rad)"),
               number("d", 0.0, "a length (m)"), number("offset", 0.0, "an angle (rad)")};
  if (node["origin"]) {
    entry.joint.origin = Vector3(r, node["origin"], key + ".origin", "[x, y, z] (m)");
  }
  if (node["rotation"]) {
    const std::vector<double> m = r.Numbers(node["rotation"], key + ".rotation", 9,
                                            "a rotation matrix, 9 numbers row by row");
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) entry.joint.orientation(i, j) = m[3 * i + j];
    }
  }
  if (node["axis"]) entry.joint.axis = Vector3(r, node["axis"], key + ".axis", "a unit vector");
  entry.joint.armature = number("armature", 0.0, "an armature (kg m^2), >= 0");
  entry.link.mass = number("mass", 1.0, "a mass (kg), >= 0");
  if (node["com"]) entry.link.com = Vector3(r, node["com"], key + ".com", "[x, y, z] (m)");
  if (node["inertia"]) {
    const std::vector<double> j =
        r.Numbers(node["inertia"], key + ".inertia", 6,
                  "[Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass (kg m^2)");
    entry.link.inertia << j[0], j[3], j[4], j[3], j[1], j[5], j[4], j[5], j[2];
  }
  for (const char* name : {"position", "velocity", "torque"}) {
    if (!node[name]) {
      r.FailNode(node, key, std::string("has no ") + name,
                 "position [lo, hi] (rad), velocity (rad/s) and torque (N m) for every joint");
    }
  }
  const JointPair position = r.Pair(node["position"], key + ".position", "[lo, hi] (rad)");
  entry.limits.position_lower = position[0];
  entry.limits.position_upper = position[1];
  entry.limits.velocity = number("velocity", 0.0, "a speed limit (rad/s), > 0");
  entry.limits.torque = number("torque", 0.0, "a torque limit (N m), > 0");
  return entry;
}

void ReadChain(Reader& r, const YAML::Node& node, ChainScenario* s) {
  const char* const accepted = "a map with preset, or joints (and convention for DH rows)";
  if (!node) r.FailKey("chain", "(empty)", "has no arm", accepted);
  r.ExpectMap(node, "chain",
              {"preset", "name", "convention", "joints", "gravity", "payload", "tool"});
  r.RememberKeys(node, "chain");
  multibody::SerialChain chain;
  if (node["preset"]) {
    const int preset =
        r.Choice(node["preset"], "chain.preset", {"planar3", "puma560", "paper", "paper_low"});
    chain = preset == 0   ? multibody::Planar3Chain()
            : preset == 1 ? multibody::Puma560Chain()
                          : multibody::PaperChain(preset == 2 ? multibody::Capacity::kHigh
                                                              : multibody::Capacity::kLow);
    s->preset = node["preset"].Scalar();
  } else if (!node["joints"]) {
    r.FailNode(node, "chain", "has neither preset nor joints", accepted);
  } else {
    chain.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  }
  if (node["joints"]) {
    const YAML::Node joints = node["joints"];
    if (!joints.IsSequence() || joints.size() < 1 ||
        joints.size() > static_cast<std::size_t>(multibody::kMaxChainJoints)) {
      r.FailNode(joints, "chain.joints", "is not a list of 1 to 8 joints",
                 "a list of joint maps (docs/chain_scenarios.md)");
    }
    std::vector<JointEntry> entries;
    for (std::size_t i = 0; i < joints.size(); ++i) {
      entries.push_back(ReadJoint(r, joints[i], Index("chain.joints", static_cast<int>(i))));
    }
    const bool dh = entries[0].dh;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].dh != dh) {
        r.FailKey(Index("chain.joints", static_cast<int>(i)), "(joint)",
                  "is not in the form of joint 1 (a DH row, or origin / rotation / axis)",
                  "every joint in the same form");
      }
    }
    std::vector<multibody::ChainLink> links;
    links.reserve(entries.size());
    for (const JointEntry& e : entries) links.push_back(e.link);
    if (dh) {
      if (!node["convention"]) {
        r.FailNode(node, "chain", "has DH rows but no convention",
                   "convention standard | modified");
      }
      const int convention =
          r.Choice(node["convention"], "chain.convention", {"standard", "modified"});
      std::vector<multibody::DhRow> rows;
      rows.reserve(entries.size());
      for (const JointEntry& e : entries) rows.push_back(e.row);
      const multibody::SerialChain built = convention == 0 ? multibody::FromStandardDh(rows, links)
                                                           : multibody::FromModifiedDh(rows, links);
      chain.joints = built.joints;
      for (std::size_t i = 0; i < entries.size(); ++i) {
        chain.joints[i].armature = entries[i].joint.armature;
      }
      // Standard DH puts the last row's a and d after the last joint: the
      // tool point (unless chain.tool moves it).
      chain.tool = built.tool;
    } else {
      if (node["convention"]) {
        r.FailNode(node["convention"], "chain.convention",
                   "is given but the joints are not DH rows", "no convention with origin / axis");
      }
      chain.joints.clear();
      for (const JointEntry& e : entries) chain.joints.push_back(e.joint);
    }
    chain.links = links;
    chain.limits.clear();
    for (const JointEntry& e : entries) chain.limits.push_back(e.limits);
  }
  if (node["name"]) {
    if (!node["name"].IsScalar()) r.FailNode(node["name"], "chain.name", "is not a name", "a name");
    chain.name = node["name"].Scalar();
  }
  if (chain.name.empty()) chain.name = "chain";
  if (node["gravity"])
    chain.gravity = Vector3(r, node["gravity"], "chain.gravity", "[gx, gy, gz] (m/s^2)");
  if (node["payload"])
    chain.payload = r.Number(node["payload"], "chain.payload", "a mass (kg), >= 0");
  if (node["tool"])
    chain.tool = Vector3(r, node["tool"], "chain.tool", "[x, y, z] (m) on the last link");
  s->chain = chain;
}

// The file's key for a field multibody::Validate names ("links[1].mass" is
// chain.joints[1].mass, "limits[0].position_lower" chain.joints[0].position).
std::string ChainKeyOf(const std::string& field) {
  std::smatch match;
  static const std::regex indexed(R"((links|limits|joints)\[(\d+)\]\.(\w+).*)");
  if (std::regex_match(field, match, indexed)) {
    std::string name = match[3];
    if (name.rfind("position", 0) == 0) name = "position";
    if (name == "orientation") name = "rotation";
    return "chain.joints[" + match[2].str() + "]." + name;
  }
  return "chain." + field;
}

std::vector<double> ListOf(Reader& r, const YAML::Node& node, const std::string& key, int n,
                           const std::vector<double>& fallback, const std::string& accepted) {
  return node ? r.Numbers(node, key, static_cast<std::size_t>(n), accepted) : fallback;
}

void ReadReference(Reader& r, const YAML::Node& node, ChainScenario* s) {
  const int n = s->chain.size();
  ChainReferenceSpec& ref = s->reference;
  // Defaults: about each joint's middle, 0.4 of its range each way, 0.2 Hz.
  std::vector<double> middle(n), reach(n);
  for (int i = 0; i < n; ++i) {
    const auto& l = s->chain.limits[i];
    middle[i] = 0.5 * (l.position_lower + l.position_upper);
    reach[i] = 0.4 * (l.position_upper - l.position_lower);
  }
  ref.offset = middle;
  ref.amplitude = reach;
  ref.frequency.assign(n, 0.2);
  ref.phase.assign(n, 0.0);
  if (!node) return;
  r.ExpectMap(node, "reference", {"type", "offset", "amplitude", "frequency", "phase", "knots"});
  r.RememberKeys(node, "reference");
  const std::string per_joint = std::to_string(n) + " numbers, one per joint";
  ref.sinusoid =
      !node["type"] || r.Choice(node["type"], "reference.type", {"sinusoid", "knots"}) == 0;
  if (ref.sinusoid) {
    if (node["knots"]) {
      r.FailNode(node["knots"], "reference.knots", "is given for a sinusoid", "type knots");
    }
    ref.offset = ListOf(r, node["offset"], "reference.offset", n, ref.offset, per_joint + " (rad)");
    ref.amplitude = ListOf(r, node["amplitude"], "reference.amplitude", n, ref.amplitude,
                           per_joint + ", >= 0 (rad)");
    ref.frequency = ListOf(r, node["frequency"], "reference.frequency", n, ref.frequency,
                           per_joint + ", >= 0 (Hz)");
    ref.phase = ListOf(r, node["phase"], "reference.phase", n, ref.phase, per_joint + " (rad)");
    for (int i = 0; i < n; ++i) {
      if (!(ref.amplitude[i] >= 0.0)) {
        r.FailKey(Index("reference.amplitude", i), FormatNumber(ref.amplitude[i]), "is negative",
                  ">= 0 (rad)");
      }
      if (!(ref.frequency[i] >= 0.0)) {
        r.FailKey(Index("reference.frequency", i), FormatNumber(ref.frequency[i]), "is negative",
                  ">= 0 (Hz)");
      }
    }
    return;
  }
  for (const char* name : {"offset", "amplitude", "frequency", "phase"}) {
    if (node[name]) {
      r.FailNode(node[name], std::string("reference.") + name, "is given for knots",
                 "type sinusoid");
    }
  }
  const std::string row = "[t, q1 .. q" + std::to_string(n) + "] (s, rad)";
  const YAML::Node knots = node["knots"];
  if (!knots || !knots.IsSequence() || knots.size() < 2) {
    r.FailKey("reference.knots", knots ? Describe(knots) : "(missing)",
              "is not a list of at least two knots", "rows " + row);
  }
  ref.knots.clear();
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const std::string key = Index("reference.knots", static_cast<int>(k));
    ref.knots.push_back(r.Numbers(knots[k], key, static_cast<std::size_t>(n) + 1, row));
    const double t = ref.knots.back()[0];
    const double previous = k == 0 ? -INFINITY : ref.knots[k - 1][0];
    if (!(t >= 0.0 && t > previous)) {
      r.FailKey(Index(key, 0), FormatNumber(t), "is not after the previous knot's time",
                "times strictly increasing from t >= 0 (s)");
    }
  }
}

void ReadGuard(Reader& r, const YAML::Node& node, ChainScenario* s) {
  safety::ChainGuardSettings& g = s->guard;
  g.payload_lower = g.payload_upper = s->chain.payload;
  g.torque_reserve = 0.2;
  if (!node) return;
  r.ExpectMap(node, "guard",
              {"enabled", "period", "margin", "lambda", "payload", "torque_reserve",
               "max_enclosures", "stop_horizon", "search_headroom"});
  r.RememberKeys(node, "guard");
  if (node["enabled"]) s->guarded = r.Boolean(node["enabled"], "guard.enabled");
  if (node["period"]) g.period = r.Number(node["period"], "guard.period", "> 0 (s)");
  if (node["margin"]) g.margin = r.Number(node["margin"], "guard.margin", ">= 0 (rad)");
  if (node["lambda"]) g.lambda = r.Number(node["lambda"], "guard.lambda", "in [0, 1]");
  if (node["payload"]) {
    const JointPair p = r.Pair(node["payload"], "guard.payload", "[lo, hi] (kg), 0 <= lo <= hi");
    g.payload_lower = p[0];
    g.payload_upper = p[1];
  }
  if (node["torque_reserve"]) {
    g.torque_reserve = r.Number(node["torque_reserve"], "guard.torque_reserve", "in [0, 1)");
  }
  if (const YAML::Node horizon = node["stop_horizon"]) {
    // .inf: stops to the margin-limits, as the two-joint guard's.
    if (horizon.IsScalar() && horizon.Scalar() == ".inf") {
      r.Remember("guard.stop_horizon", horizon.Mark());
      g.stop_horizon = INFINITY;
    } else {
      g.stop_horizon = r.Number(horizon, "guard.stop_horizon", "> 0 (s), or .inf");
    }
  }
  if (node["max_enclosures"]) {
    g.max_enclosures = r.Integer(node["max_enclosures"], "guard.max_enclosures", ">= 1");
  }
  if (node["search_headroom"]) {
    g.search_headroom = r.Number(node["search_headroom"], "guard.search_headroom", "in [0, 1)");
  }
}

void ReadRest(Reader& r, const YAML::Node& root, ChainScenario* s) {
  const int n = s->chain.size();
  const std::string per_joint = std::to_string(n) + " numbers, one per joint";
  s->kv.assign(n, 20.0);
  s->controller_payload = s->chain.payload;
  if (const YAML::Node node = Present(root, "controller")) {
    r.ExpectMap(node, "controller", {"kv", "payload"});
    r.RememberKeys(node, "controller");
    if (node["payload"]) {
      s->controller_payload = r.Number(node["payload"], "controller.payload", ">= 0 (kg)");
      if (!(s->controller_payload >= 0.0 && std::isfinite(s->controller_payload))) {
        r.FailKey("controller.payload", FormatNumber(s->controller_payload), "is not a payload",
                  ">= 0 (kg)");
      }
    }
    s->kv = ListOf(r, node["kv"], "controller.kv", n, s->kv, per_joint + ", > 0 (1/s)");
    for (int i = 0; i < n; ++i) {
      if (!(s->kv[i] > 0.0 && std::isfinite(s->kv[i]))) {
        r.FailKey(Index("controller.kv", i), FormatNumber(s->kv[i]), "is not a positive gain",
                  "> 0 (1/s)");
      }
    }
  }
  if (const YAML::Node node = Present(root, "simulation")) {
    r.ExpectMap(node, "simulation", {"duration", "plant", "integrator", "rtol", "atol"});
    r.RememberKeys(node, "simulation");
    if (node["duration"])
      s->duration = r.Number(node["duration"], "simulation.duration", "> 0 (s)");
    if (node["plant"]) {
      s->plant = r.Choice(node["plant"], "simulation.plant", {"simbody", "analytic"}) == 0
                     ? diagrams::ChainPlantKind::kSimbody
                     : diagrams::ChainPlantKind::kAnalytic;
    }
    if (node["integrator"]) {
      std::vector<std::string> names;
      names.reserve(systems::kIntegratorKinds.size());
      for (systems::IntegratorKind kind : systems::kIntegratorKinds) {
        names.push_back(systems::ToString(kind));
      }
      s->integrator =
          systems::kIntegratorKinds[r.Choice(node["integrator"], "simulation.integrator", names)];
    }
    if (node["rtol"]) s->rtol = r.Number(node["rtol"], "simulation.rtol", "in (0, 1)");
    if (node["atol"]) s->atol = r.Number(node["atol"], "simulation.atol", "> 0");
  }
  if (!(s->duration > 0.0 && s->duration <= 1e6)) {
    r.FailKey("simulation.duration", FormatNumber(s->duration), "is out of range", "(0, 1e6] (s)");
  }
  if (!(s->rtol > 0.0 && s->rtol < 1.0)) {
    r.FailKey("simulation.rtol", FormatNumber(s->rtol), "is out of range", "in (0, 1)");
  }
  if (!(s->atol > 0.0 && std::isfinite(s->atol))) {
    r.FailKey("simulation.atol", FormatNumber(s->atol), "is out of range", "> 0");
  }
  const YAML::Node init = Present(root, "initial_state");
  if (!init) return;
  const char* const accepted = "'reference' or a map {q: [...], v: [...]} with one value per joint";
  r.Remember("initial_state", init.Mark());
  if (init.IsScalar() && init.Scalar() == "reference") return;
  if (!init.IsMap()) r.FailNode(init, "initial_state", "is not 'reference' or a map", accepted);
  r.ExpectMap(init, "initial_state", {"q", "v"});
  r.RememberKeys(init, "initial_state");
  if (!init["q"]) r.FailNode(init, "initial_state.q", "is missing", accepted);
  s->initial_state.on_reference = false;
  s->initial_state.q =
      r.Numbers(init["q"], "initial_state.q", n, per_joint + " inside the limits (rad)");
  s->initial_state.v = ListOf(r, init["v"], "initial_state.v", n, std::vector<double>(n, 0.0),
                              per_joint + " within the speed limits (rad/s)");
  for (int i = 0; i < n; ++i) {
    const auto& l = s->chain.limits[i];
    if (!(s->initial_state.q[i] > l.position_lower && s->initial_state.q[i] < l.position_upper)) {
      r.FailKey(
          Index("initial_state.q", i), FormatNumber(s->initial_state.q[i]),
          "is not inside the joint's limits",
          "(" + FormatNumber(l.position_lower) + ", " + FormatNumber(l.position_upper) + ") (rad)");
    }
    if (!(std::fabs(s->initial_state.v[i]) <= l.velocity)) {
      r.FailKey(Index("initial_state.v", i), FormatNumber(s->initial_state.v[i]),
                "exceeds the joint's speed limit",
                "|v| <= " + FormatNumber(l.velocity) + " (rad/s)");
    }
  }
}

std::vector<double> TorqueLimitsOf(const multibody::SerialChain& chain) {
  std::vector<double> limits;
  for (const multibody::ChainJointLimits& l : chain.limits) limits.push_back(l.torque);
  return limits;
}

// The hardware section, its axes defaulting to ones that make each joint's
// torque limit.
void ReadChainHardware(Reader& r, const YAML::Node& root, ChainScenario* s) {
  HardwareSpec& h = s->hardware;
  h.axes = drivers::GalilAxesForTorques(TorqueLimitsOf(s->chain));
  h.given = root["hardware"].IsDefined();
  ReadHardware(r, Present(root, "hardware"), s->chain.size(), ControllerBrakeKeys::kChain, &h);
}

void CheckChainHardware(const Reader& r, const ChainScenario& s) {
  CheckHardwareSection(r, s.hardware);
  if (!s.hardware.given) return;
  const int n = s.chain.size();
  CheckHardwareAgainstArm(
      r, s.hardware, TorqueLimitsOf(s.chain),
      [](int j) { return Index("chain.joints", j) + ".torque"; }, s.guard.period,
      s.initial_state.on_reference ? std::vector<double>(n, 0.0) : s.initial_state.v);
  // The controller's brake program (docs/drivers.md, "Arms of more than two
  // joints") must exist for these axes: `hardware` writes it and start-up
  // requires it.
  multibody::SerialChain believed = s.chain;
  believed.payload = s.controller_payload;
  try {
    drivers::MakeChainBrakeConstants(believed, s.hardware.axes);
  } catch (const std::invalid_argument& e) {
    r.FailCombination("hardware.axes", "(" + std::to_string(n) + " axes)",
                      std::string("make no brake program for the controller: ") + e.what(),
                      "axes whose torque holds the arm against gravity, with room to brake, at "
                      "every posture within the joint limits",
                      {"hardware.axes", "chain"});
  }
}

// The libraries' own checks (the chain, the guard's settings and model),
// their fields turned into the file's keys.
void CheckWithLibraries(Reader& r, const ChainScenario& s) {
  try {
    multibody::Validate(s.chain);
  } catch (const systems::ConfigurationError& e) {
    r.FailKey(ChainKeyOf(e.field()), e.value(), "is not accepted by the chain model", e.accepted());
  }
  try {
    safety::MakeChainGuardModel(s.chain, s.guard);
  } catch (const systems::ConfigurationError& e) {
    std::string key = "guard." + e.field();
    if (e.field() == "payload_lower" || e.field() == "payload_upper") key = "guard.payload";
    r.FailKey(key, e.value(), "is not accepted by the guard", e.accepted());
  }
  const double samples = s.duration / s.guard.period;
  if (!(samples >= 1.0 && samples <= 1e8)) {
    r.FailKey("simulation.duration", FormatNumber(s.duration),
              "is not 1 to 10^8 guard periods long", "a duration of 1 to 10^8 guard.period (s)");
  }
}

}  // namespace

ChainScenario ParseChainScenarioText(const std::string& text, const std::string& source_name) {
  Reader reader(source_name);
  const YAML::Node root = LoadScenarioDocument(text, reader, kChainSections);
  ChainScenario scenario;
  if (!root.IsMap()) reader.FailNode(root, "(document)", "is not a map", kChainSections);
  reader.ExpectMap(
      root, "",
      {"chain", "reference", "guard", "controller", "simulation", "initial_state", "hardware"});
  reader.RememberKeys(root, "");
  try {
    ReadChain(reader, Present(root, "chain"), &scenario);
    ReadReference(reader, Present(root, "reference"), &scenario);
    ReadGuard(reader, Present(root, "guard"), &scenario);
    ReadRest(reader, root, &scenario);
    ReadChainHardware(reader, root, &scenario);
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {
    reader.Fail(e.mark, "(document)", LineOf(text, e.mark.line), "cannot be read (" + e.msg + ")",
                kChainSections);
  }
  CheckWithLibraries(reader, scenario);
  CheckChainHardware(reader, scenario);
  return scenario;
}

void ValidateChainScenario(const ChainScenario& scenario) {
  ParseChainScenarioText(ChainScenarioToYaml(scenario), "<scenario>");
}

}  // namespace armguard::cli
