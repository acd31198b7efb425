// Writing a resolved scenario as a scenario file (ScenarioToYaml): the
// sections with tables from them (scenario_tables.h), the arm, the limits,
// the reference, the initial state and the list of axes by hand.
#include <sstream>

#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/scenario_sections.h"
#include "armguard/cli/scenario_tables.h"

namespace armguard::cli {

void WriteHardware(const HardwareSpec& h, ControllerBrakeKeys brake_keys, std::ostream& stream) {
  std::ostringstream out;
  out << "hardware:\n" << YamlBlock(HardwareFields(), h, "  ", "  ");
  out << "  axes:\n";
  for (const auto& a : h.axes) out << YamlBlock(AxisFields(), a, "      ", "    - ");
  out << "  stop: " << YamlFlow(StopFields(), h.stop) << "\n";
  out << "  start: " << YamlFlow(StartFields(), h.start) << "\n";
  out << "  controller_brake: " << YamlFlow(ControllerBrakeFields(brake_keys), h.controller_brake)
      << "\n";
  if (h.given) {
    stream << out.str();
    return;
  }
  stream << "# No hardware section: 'armguard hardware' uses these defaults (write the section\n"
            "# to describe the arm's Galil axes; it is then checked against the limits).\n";
  WriteCommentLines(stream, out.str());
}

void WriteCommentLines(std::ostream& out, const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) out << "# " << line << "\n";
}

std::string ScenarioToYaml(const Scenario& s, const std::string& comment) {
  std::ostringstream out;
  WriteCommentLines(out, comment);
  const auto n = [](double x) { return FormatNumber(x); };
  const auto pair = [](const JointPair& p) { return FormatPair(p); };
  out << "arm:\n";
  if (s.preset != ArmPreset::kNone) out << "  preset: " << ToString(s.preset) << "\n";
  out << "  links:\n";
  for (const auto& link : s.arm.links) {
    out << "    - {mass: " << n(link.mass) << ", length: " << n(link.length)
        << ", com: " << n(link.com) << ", inertia: " << n(link.inertia) << "}\n";
  }
  out << "  gravity: " << n(s.arm.gravity) << "\n";
  out << "  payload: " << n(s.arm.payload) << "\n";
  const auto& lim = s.limits;
  out << "limits:\n";
  out << "  position: [" << pair({lim.position_lower[0], lim.position_upper[0]}) << ", "
      << pair({lim.position_lower[1], lim.position_upper[1]}) << "]\n";
  out << "  velocity: " << pair(lim.velocity) << "\n";
  out << "  torque: " << pair(lim.torque) << "\n";
  out << "reference:\n";
  out << "  type: " << ToString(s.reference.type) << "\n";
  if (s.reference.type == ReferenceType::kKnots) {
    out << "  knots:\n";
    for (const Knot& knot : s.reference.knots) {
      out << "    - [" << n(knot.t) << ", " << n(knot.q[0]) << ", " << n(knot.q[1]) << "]\n";
    }
  }
  if (s.reference.type == ReferenceType::kCsv) {
    out << "  file: \"" << s.reference.file << "\"\n";
  }
  if (s.reference.type == ReferenceType::kSinusoid) {
    out << "  offset: " << pair(s.reference.offset) << "\n";
    out << "  amplitude: " << pair(s.reference.amplitude) << "\n";
    out << "  frequency: " << pair(s.reference.frequency) << "\n";
    out << "  phase: " << pair(s.reference.phase) << "\n";
  }
  out << "guard:\n" << YamlBlock(GuardFields(), s.guard, "  ", "  ");
  out << "controller:\n" << YamlBlock(ControllerFields(), s.controller, "  ", "  ");
  out << "simulation:\n" << YamlBlock(SimulationFields(), s.simulation, "  ", "  ");
  if (s.initial_state.on_reference) {
    out << "initial_state: reference\n";
  } else {
    out << "initial_state: {q: " << pair(s.initial_state.q) << ", v: " << pair(s.initial_state.v)
        << "}\n";
  }
  WriteHardware(s.hardware, ControllerBrakeKeys::kTwoLink, out);
  return out.str();
}

}  // namespace armguard::cli
