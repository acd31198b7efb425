// Reading the hardware section of a scenario file: its own keys, stop,
// start and controller_brake from their tables (scenario_tables.h), the
// list of two axes by hand around the axis table. Types and shapes only;
// the driver's and the hardware diagram's validators judge the values
// (scenario_hardware_checks.cc).
#include <string>

#include "armguard/cli/scenario_sections.h"
#include "armguard/cli/scenario_tables.h"

namespace armguard::cli {
namespace {

// A map of `fields` under `path`; "key:" written empty keeps the defaults.
template <class S>
void ReadSubsection(Reader& r, const YAML::Node& node, const std::string& path,
                    const Fields<S>& fields, S* section) {
  if (!node || node.IsNull()) return;
  r.ExpectMap(node, path, KeysOf(fields));
  r.RememberKeys(node, path);
  ReadFields(r, node, path, fields, section);
}

void ReadAxes(Reader& r, const YAML::Node& axes, int joints, HardwareSpec* h) {
  std::string keys;
  for (const std::string& key : KeysOf(AxisFields())) keys += (keys.empty() ? "" : ", ") + key;
  if (!axes.IsSequence() || axes.size() != static_cast<std::size_t>(joints)) {
    const std::string count = joints == 2 ? "two" : std::to_string(joints);
    r.FailNode(axes, "hardware.axes", "is not a list of " + count + " axes",
               "a list of " + count + " maps (" +
                   (joints == 2 ? "joint 1, joint 2" : "one per joint, joint 1 first") + ") with " +
                   keys);
  }
  h->axes.resize(joints);
  for (int j = 0; j < joints; ++j) {
    const std::string path = Index("hardware.axes", j);
    r.ExpectMap(axes[j], path, KeysOf(AxisFields()));  // an empty item too
    r.RememberKeys(axes[j], path);
    r.Remember(path, axes[j].Mark());
    ReadFields(r, axes[j], path, AxisFields(), &h->axes[j]);
  }
}

}  // namespace

void ReadHardware(Reader& r, const YAML::Node& node, int joints, ControllerBrakeKeys brake_keys,
                  HardwareSpec* h) {
  if (!node) return;
  std::vector<std::string> keys = KeysOf(HardwareFields());
  for (const char* key : {"axes", "stop", "start"}) keys.push_back(key);
  keys.push_back("controller_brake");
  r.ExpectMap(node, "hardware", keys);
  r.RememberKeys(node, "hardware");
  ReadFields(r, node, "hardware", HardwareFields(), h);
  if (const YAML::Node axes = node["axes"]) ReadAxes(r, axes, joints, h);
  ReadSubsection(r, node["stop"], "hardware.stop", StopFields(), &h->stop);
  ReadSubsection(r, node["start"], "hardware.start", StartFields(), &h->start);
  ReadSubsection(r, node["controller_brake"], "hardware.controller_brake",
                 ControllerBrakeFields(brake_keys), &h->controller_brake);
}

}  // namespace armguard::cli
