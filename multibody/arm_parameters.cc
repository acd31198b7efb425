#include "armguard/multibody/arm_parameters.h"

#include <cmath>
#include <string>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::multibody {
namespace {

std::string LinkField(int link, const char* field) {
  return "links[" + std::to_string(link) + "]." + field;
}

std::string JointField(const char* field, int joint) {
  return std::string(field) + "[" + std::to_string(joint) + "]";
}

// Joint-limit fields ("torque[0]") and arm fields ("links[1].com") never
// share a name, so the field says which struct the message is about.
bool IsLimitsField(const std::string& field) {
  for (const char* name : {"position_lower", "position_upper", "velocity", "torque"}) {
    if (field.rfind(name, 0) == 0) return true;
  }
  return false;
}

[[noreturn]] void Reject(const std::string& field, double value, const std::string& accepted) {
  systems::RejectValue(IsLimitsField(field) ? "ArmLimits" : "ArmParameters", field, value,
                       accepted);
}

void RequireFinite(const std::string& field, double value) {
  if (!std::isfinite(value)) Reject(field, value, "a finite number");
}

void ValidateLink(int index, const LinkParameters& link) {
  const std::string mass = LinkField(index, "mass");
  const std::string length = LinkField(index, "length");
  const std::string com = LinkField(index, "com");
  const std::string inertia = LinkField(index, "inertia");
  RequireFinite(mass, link.mass);
  RequireFinite(length, link.length);
  RequireFinite(com, link.com);
  RequireFinite(inertia, link.inertia);
  if (!(link.mass > 0.0)) Reject(mass, link.mass, "> 0 (kg)");
  if (!(link.length > 0.0)) Reject(length, link.length, "> 0 (m)");
  if (link.com > link.length) {
    Reject(com, link.com,
           "on the link, in [0, " + length + " = " + systems::FormatValue(link.length) +
               "] (m), or < 0 for the default " + length + " / 2");
  }
  // inertia < 0 is the "slender rod" sentinel, so every finite value is
  // accepted here; what must not happen is a link that cannot be
  // accelerated about its joint, which makes det M(q) vanish.
  const double c = link.com < 0.0 ? 0.5 * link.length : link.com;
  const double i = link.inertia < 0.0 ? link.mass * link.length * link.length / 12.0 : link.inertia;
  const double about_joint = i + link.mass * c * c;
  if (!(about_joint > 0.0)) {
    Reject(inertia, link.inertia,
           "the link's rotational inertia about its joint, " + inertia + " + " + mass + " * " +
               com + "^2 = " + systems::FormatValue(about_joint) +
               ", must be > 0 (a link with com = 0 needs inertia > 0)");
  }
}

}  // namespace

ArmParameters WithSlenderRodDefaults(ArmParameters parameters) {
  for (LinkParameters& link : parameters.links) {
    if (link.com < 0.0) link.com = 0.5 * link.length;
    if (link.inertia < 0.0) {
      link.inertia = link.mass * link.length * link.length / 12.0;
    }
  }
  return parameters;
}

void Validate(const ArmParameters& parameters) {
  for (int i = 0; i < 2; ++i) ValidateLink(i, parameters.links[i]);
  RequireFinite("gravity", parameters.gravity);
  if (!(parameters.gravity >= 0.0)) {
    Reject("gravity", parameters.gravity, ">= 0 (m/s^2, the in-plane component along -y)");
  }
  RequireFinite("payload", parameters.payload);
  if (!(parameters.payload >= 0.0)) {
    Reject("payload", parameters.payload, ">= 0 (kg)");
  }
}

void Validate(const ArmLimits& limits) {
  for (int j = 0; j < 2; ++j) {
    const std::string lower = JointField("position_lower", j);
    const std::string upper = JointField("position_upper", j);
    const std::string velocity = JointField("velocity", j);
    const std::string torque = JointField("torque", j);
    RequireFinite(lower, limits.position_lower[j]);
    RequireFinite(upper, limits.position_upper[j]);
    RequireFinite(velocity, limits.velocity[j]);
    RequireFinite(torque, limits.torque[j]);
    if (!(limits.position_lower[j] < limits.position_upper[j])) {
      Reject(lower, limits.position_lower[j],
             "< " + upper + " = " + systems::FormatValue(limits.position_upper[j]) + " (rad)");
    }
    if (!(limits.velocity[j] > 0.0)) {
      Reject(velocity, limits.velocity[j], "> 0 (rad/s)");
    }
    if (!(limits.torque[j] > 0.0)) {
      Reject(torque, limits.torque[j], "> 0 (Nm)");
    }
  }
}

}  // namespace armguard::multibody
