#include "armguard/cli/chain_scenario.h"

#include <cmath>
#include <sstream>

#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/scenario_sections.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/primitives/sinusoid_trajectory.h"

namespace armguard::cli {
namespace {

std::string List(const std::vector<double>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    text += (i == 0 ? "" : ", ") + FormatNumber(values[i]);
  }
  return text + "]";
}

std::string Vector(const Eigen::Vector3d& x) { return List(std::vector<double>{x[0], x[1], x[2]}); }

}  // namespace

std::string ChainScenarioToYaml(const ChainScenario& s, const std::string& comment) {
  std::ostringstream out;
  WriteCommentLines(out, comment);
  const auto n = [](double x) { return FormatNumber(x); };
  const multibody::SerialChain& c = s.chain;
  out << "chain:\n";
  if (!s.preset.empty()) out << "  preset: " << s.preset << "\n";
  out << "  name: " << c.name << "\n";
  out << "  joints:\n";
  for (int i = 0; i < c.size(); ++i) {
    const multibody::ChainJoint& j = c.joints[i];
    const multibody::ChainLink& link = c.links[i];
    const multibody::ChainJointLimits& l = c.limits[i];
    std::vector<double> rotation;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) rotation.push_back(j.orientation(r, k));
    }
    const Eigen::Matrix3d& J = link.inertia;
    out << "    - {origin: " << Vector(j.origin) << ", rotation: " << List(rotation)
        << ", axis: " << Vector(j.axis) << ",\n"
        << "       mass: " << n(link.mass) << ", com: " << Vector(link.com)
        << ", inertia: " << List({J(0, 0), J(1, 1), J(2, 2), J(0, 1), J(0, 2), J(1, 2)}) << ",\n"
        << "       position: " << List({l.position_lower, l.position_upper})
        << ", velocity: " << n(l.velocity) << ", torque: " << n(l.torque);
    if (j.armature != 0.0) out << ",\n       armature: " << n(j.armature);
    out << "}\n";
  }
  out << "  gravity: " << Vector(c.gravity) << "\n";
  out << "  payload: " << n(c.payload) << "\n";
  out << "  tool: " << Vector(c.tool) << "\n";
  const ChainReferenceSpec& ref = s.reference;
  out << "reference:\n";
  if (ref.sinusoid) {
    out << "  type: sinusoid\n"
        << "  offset: " << List(ref.offset) << "\n"
        << "  amplitude: " << List(ref.amplitude) << "\n"
        << "  frequency: " << List(ref.frequency) << "\n"
        << "  phase: " << List(ref.phase) << "\n";
  } else {
    out << "  type: knots\n  knots:\n";
    for (const std::vector<double>& knot : ref.knots) out << "    - " << List(knot) << "\n";
  }
  const safety::ChainGuardSettings& g = s.guard;
  out << "guard:\n"
      << "  enabled: " << (s.guarded ? "true" : "false") << "\n"
      << "  period: " << n(g.period) << "\n"
      << "  margin: " << n(g.margin) << "\n"
      << "  lambda: " << n(g.lambda) << "\n"
      << "  payload: " << List({g.payload_lower, g.payload_upper}) << "\n"
      << "  torque_reserve: " << n(g.torque_reserve) << "\n"
      << "  max_enclosures: " << g.max_enclosures << "\n"
      << "  stop_horizon: " << (std::isinf(g.stop_horizon) ? ".inf" : n(g.stop_horizon)) << "\n"
      << "  search_headroom: " << n(g.search_headroom) << "\n";
  out << "controller:\n  kv: " << List(s.kv) << "\n  payload: " << n(s.controller_payload) << "\n";
  out << "simulation:\n"
      << "  duration: " << n(s.duration) << "\n"
      << "  plant: " << (s.plant == diagrams::ChainPlantKind::kSimbody ? "simbody" : "analytic")
      << "\n"
      << "  integrator: " << systems::ToString(s.integrator) << "\n"
      << "  rtol: " << n(s.rtol) << "\n"
      << "  atol: " << n(s.atol) << "\n";
  if (s.initial_state.on_reference) {
    out << "initial_state: reference\n";
  } else {
    out << "initial_state:\n  q: " << List(s.initial_state.q)
        << "\n  v: " << List(s.initial_state.v) << "\n";
  }
  WriteHardware(s.hardware, ControllerBrakeKeys::kChain, out);
  return out.str();
}

diagrams::ChainSimulationOptions ChainSimulationOptionsOf(const ChainScenario& s) {
  diagrams::ChainSimulationOptions options;
  options.chain = s.chain;
  options.guard = s.guard;
  options.guarded = s.guarded;
  options.kv = s.kv;
  options.controller_payload = s.controller_payload;
  options.duration = s.duration;
  options.plant = s.plant;
  options.integrator = s.integrator;
  options.rtol = s.rtol;
  options.atol = s.atol;
  if (!s.initial_state.on_reference) {
    options.q0 = s.initial_state.q;
    options.v0 = s.initial_state.v;
  }
  const int n = s.chain.size();
  if (s.reference.sinusoid) {
    std::vector<systems::SinusoidComponent> components(n);
    for (int i = 0; i < n; ++i) {
      components[i] = {s.reference.offset[i], s.reference.amplitude[i], s.reference.frequency[i],
                       s.reference.phase[i]};
    }
    options.reference = std::make_shared<systems::SinusoidTrajectory>(std::move(components));
  } else {
    Eigen::MatrixXd knots(static_cast<int>(s.reference.knots.size()), n + 1);
    for (std::size_t k = 0; k < s.reference.knots.size(); ++k) {
      for (int c = 0; c <= n; ++c) knots(static_cast<int>(k), c) = s.reference.knots[k][c];
    }
    options.reference = std::make_shared<systems::PiecewisePolynomial>(
        systems::MakePiecewiseLinearTrajectory(knots, systems::KnotEnds::kHold));
  }
  return options;
}

}  // namespace armguard::cli
