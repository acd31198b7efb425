#include "armguard/multibody/serial_chain.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::multibody {
namespace {

constexpr double kTolerance = 1e-9;

[[noreturn]] void Reject(const std::string& field, const std::string& value,
                         const std::string& accepted) {
  throw systems::ConfigurationError("SerialChain", field, value, accepted);
}

[[noreturn]] void Reject(const std::string& field, double value, const std::string& accepted) {
  systems::RejectValue("SerialChain", field, value, accepted);
}

std::string Indexed(const char* array, int index, const char* member) {
  return std::string(array) + "[" + std::to_string(index) + "]." + member;
}

// "[1, 2, 3]" for a vector, "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]" for a matrix.
template <typename Derived>
std::string Show(const Eigen::MatrixBase<Derived>& m) {
  const auto list = [](const auto& values) {
    std::string text = "[";
    for (Eigen::Index k = 0; k < values.size(); ++k) {
      text += (k > 0 ? ", " : "") + systems::FormatValue(values(k));
    }
    return text + "]";
  };
  if (m.rows() == 1 || m.cols() == 1) return list(m.reshaped());
  std::string text = "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    text += (r > 0 ? ", " : "") + list(m.row(r));
  }
  return text + "]";
}

template <typename Derived>
void RequireFinite(const std::string& field, const Eigen::MatrixBase<Derived>& m) {
  if (!m.allFinite()) Reject(field, Show(m), "finite numbers");
}

void RequireFinite(const std::string& field, double value) {
  if (!std::isfinite(value)) Reject(field, value, "a finite number");
}

void ValidateJoint(int i, const ChainJoint& joint) {
  const std::string origin = Indexed("joints", i, "origin");
  const std::string orientation = Indexed("joints", i, "orientation");
  const std::string axis = Indexed("joints", i, "axis");
  RequireFinite(origin, joint.origin);
  RequireFinite(orientation, joint.orientation);
  RequireFinite(axis, joint.axis);
  const double orthogonality =
      (joint.orientation.transpose() * joint.orientation - Eigen::Matrix3d::Identity())
          .cwiseAbs()
          .maxCoeff();
  if (orthogonality > kTolerance || joint.orientation.determinant() < 0.0) {
    Reject(orientation, Show(joint.orientation),
           "a rotation matrix (orthonormal to 1e-9, determinant +1)");
  }
  if (std::abs(joint.axis.norm() - 1.0) > kTolerance) {
    Reject(axis, Show(joint.axis), "a unit vector (to 1e-9)");
  }
  const std::string armature = Indexed("joints", i, "armature");
  RequireFinite(armature, joint.armature);
  if (!(joint.armature >= 0.0)) Reject(armature, joint.armature, ">= 0 (kg m^2)");
}

void ValidateLink(int i, const ChainLink& link) {
  const std::string mass = Indexed("links", i, "mass");
  const std::string com = Indexed("links", i, "com");
  const std::string inertia = Indexed("links", i, "inertia");
  RequireFinite(mass, link.mass);
  RequireFinite(com, link.com);
  RequireFinite(inertia, link.inertia);
  if (!(link.mass >= 0.0)) Reject(mass, link.mass, ">= 0 (kg)");
  const Eigen::Matrix3d& j = link.inertia;
  const double scale = std::max(j.cwiseAbs().maxCoeff(), 1e-300);
  if ((j - j.transpose()).cwiseAbs().maxCoeff() > kTolerance * scale) {
    Reject(inertia, Show(j), "a symmetric matrix (kg m^2, about the centre of mass)");
  }
  const Eigen::Vector3d moments = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(j).eigenvalues();
  const double slack = kTolerance * scale;
  // A rigid body's principal moments are >= 0 and each is at most the sum
  // of the other two (its mass lies in space, not outside it).
  if (moments.minCoeff() < -slack || moments[0] + moments[1] < moments[2] - slack) {
    Reject(inertia, Show(j),
           "a rigid body's central inertia: principal moments >= 0, each at most the sum of the "
           "other two (these are " +
               Show(moments) + ")");
  }
}

void ValidateLimits(int i, const ChainJointLimits& limits) {
  const std::string lower = Indexed("limits", i, "position_lower");
  const std::string upper = Indexed("limits", i, "position_upper");
  const std::string velocity = Indexed("limits", i, "velocity");
  const std::string torque = Indexed("limits", i, "torque");
  RequireFinite(lower, limits.position_lower);
  RequireFinite(upper, limits.position_upper);
  RequireFinite(velocity, limits.velocity);
  RequireFinite(torque, limits.torque);
  if (!(limits.position_lower < limits.position_upper)) {
    Reject(lower, limits.position_lower,
           "< " + upper + " = " + systems::FormatValue(limits.position_upper) + " (rad)");
  }
  if (!(limits.velocity > 0.0)) Reject(velocity, limits.velocity, "> 0 (rad/s)");
  if (!(limits.torque > 0.0)) Reject(torque, limits.torque, "> 0 (N m)");
}

// Twist angles within 1e-12 rad of a multiple of pi/2 are taken as that
// multiple, so the frames of the usual tables (alpha = +-pi/2, written as
// the double nearest pi/2, whose cosine is 6e-17) are exact signed
// permutations, as their authors mean them.
void SnappedCosSin(double angle, double* c, double* s) {
  const double quarter_turns = angle / (0.5 * M_PI);
  const double nearest = std::round(quarter_turns);
  if (std::abs(angle - nearest * 0.5 * M_PI) < 1e-12) {
    const int k = static_cast<int>(std::fmod(std::fmod(nearest, 4.0) + 4.0, 4.0));
    constexpr double kCos[4] = {1.0, 0.0, -1.0, 0.0};
    constexpr double kSin[4] = {0.0, 1.0, 0.0, -1.0};
    *c = kCos[k];
    *s = kSin[k];
    return;
  }
  *c = std::cos(angle);
  *s = std::sin(angle);
}

Eigen::Matrix3d RotationX(double angle) {
  double c = 0.0, s = 0.0;
  SnappedCosSin(angle, &c, &s);
  Eigen::Matrix3d r;
  r << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return r;
}

Eigen::Matrix3d RotationZ(double angle) {
  double c = 0.0, s = 0.0;
  SnappedCosSin(angle, &c, &s);
  Eigen::Matrix3d r;
  r << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return r;
}

}  // namespace

SerialChain FromStandardDh(const std::vector<DhRow>& rows, const std::vector<ChainLink>& links) {
  // Frame i = frame i-1 Rz(theta_i) C_i with C_i = Tz(d_i) Tx(a_i) Rx(alpha_i).
  // Link i's frame is frame i-1 Rz(theta_i) = (link i-1's frame) C_{i-1}
  // Rz(offset_i) Rz(q_i), and DH frame i is link i's frame times C_i.
  SerialChain chain;
  const int n = static_cast<int>(rows.size());
  chain.joints.resize(n);
  chain.links.resize(links.size());
  for (int i = 0; i < n; ++i) {
    ChainJoint& joint = chain.joints[i];
    if (i == 0) {
      joint.orientation = RotationZ(rows[0].offset);
    } else {
      joint.orientation = RotationX(rows[i - 1].alpha) * RotationZ(rows[i].offset);
      joint.origin = {rows[i - 1].a, 0.0, rows[i - 1].d};
    }
  }
  for (int i = 0; i < static_cast<int>(links.size()) && i < n; ++i) {
    const Eigen::Matrix3d r = RotationX(rows[i].alpha);
    const Eigen::Vector3d p(rows[i].a, 0.0, rows[i].d);
    chain.links[i] = links[i];
    chain.links[i].com = r * links[i].com + p;
    chain.links[i].inertia = r * links[i].inertia * r.transpose();
  }
  if (n > 0) chain.tool = {rows[n - 1].a, 0.0, rows[n - 1].d};
  return chain;
}

SerialChain FromModifiedDh(const std::vector<DhRow>& rows, const std::vector<ChainLink>& links) {
  // Frame i = frame i-1 Rx(alpha_i) Tx(a_i) Rz(offset_i) Tz(d_i) Rz(q_i):
  // Tz and Rz commute, so the joint frame is everything before Rz(q_i).
  SerialChain chain;
  chain.joints.resize(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const Eigen::Matrix3d twist = RotationX(rows[i].alpha);
    chain.joints[i].orientation = twist * RotationZ(rows[i].offset);
    chain.joints[i].origin =
        Eigen::Vector3d(rows[i].a, 0.0, 0.0) + twist * Eigen::Vector3d(0.0, 0.0, rows[i].d);
  }
  chain.links = links;
  return chain;
}

SerialChain PlanarChain(const std::vector<PlanarLink>& links, double gravity_y) {
  SerialChain chain;
  double previous_length = 0.0;
  for (const PlanarLink& rod : links) {
    ChainJoint joint;
    joint.origin = {previous_length, 0.0, 0.0};
    chain.joints.push_back(joint);
    ChainLink link;
    link.mass = rod.mass;
    const double com = rod.com < 0.0 ? 0.5 * rod.length : rod.com;
    const double inertia =
        rod.inertia < 0.0 ? rod.mass * rod.length * rod.length / 12.0 : rod.inertia;
    link.com = {com, 0.0, 0.0};
    link.inertia = Eigen::Vector3d(0.0, inertia, inertia).asDiagonal();
    chain.links.push_back(link);
    previous_length = rod.length;
  }
  chain.tool = {previous_length, 0.0, 0.0};
  chain.gravity = {0.0, -gravity_y, 0.0};
  return chain;
}

namespace internal {

void ValidateDescription(const SerialChain& chain) {
  const int n = chain.size();
  if (n < 1 || n > kMaxChainJoints) {
    Reject("joints", static_cast<double>(n), "1 to " + std::to_string(kMaxChainJoints) + " joints");
  }
  if (static_cast<int>(chain.links.size()) != n) {
    Reject("links", static_cast<double>(chain.links.size()),
           "one link per joint (" + std::to_string(n) + ")");
  }
  if (static_cast<int>(chain.limits.size()) != n) {
    Reject("limits", static_cast<double>(chain.limits.size()),
           "one set of limits per joint (" + std::to_string(n) + ")");
  }
  for (int i = 0; i < n; ++i) {
    ValidateJoint(i, chain.joints[i]);
    ValidateLink(i, chain.links[i]);
    ValidateLimits(i, chain.limits[i]);
  }
  RequireFinite("tool", chain.tool);
  RequireFinite("gravity", chain.gravity);
  RequireFinite("payload", chain.payload);
  if (!(chain.payload >= 0.0)) Reject("payload", chain.payload, ">= 0 (kg)");
}

}  // namespace internal

}  // namespace armguard::multibody
