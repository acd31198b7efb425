#include "armguard/multibody/chain_model.h"

#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "armguard/multibody/chain_dynamics.h"
#include "armguard/systems/framework/configuration_error.h"

namespace armguard::multibody {

namespace internal {
void ValidateDescription(const SerialChain& chain);  // serial_chain.cc
}  // namespace internal

namespace {

// A rotation R with R e_z = axis: columns (u, axis x u, axis) with u a unit
// vector normal to the axis. For a coordinate axis u is another coordinate
// axis, so R is a signed permutation and exact.
Eigen::Matrix3d AxisToZ(const Eigen::Vector3d& axis_in) {
  const Eigen::Vector3d axis = axis_in.normalized();
  Eigen::Index smallest = 0;
  axis.cwiseAbs().minCoeff(&smallest);
  Eigen::Vector3d helper = Eigen::Vector3d::Zero();
  helper[smallest] = 1.0;
  // For axis = +-e_z the helper is e_x, and R is the identity or a turn by
  // pi about x.
  Eigen::Vector3d u = helper - helper.dot(axis) * axis;
  u.normalize();
  Eigen::Matrix3d r;
  r.col(0) = u;
  r.col(1) = axis.cross(u);
  r.col(2) = axis;
  return r;
}

ChainFrame MakeFrame(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& origin) {
  ChainFrame frame;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) frame.rotation[3 * r + c] = rotation(r, c);
    frame.origin[r] = origin[r];
  }
  frame.identity_rotation = rotation == Eigen::Matrix3d::Identity();
  return frame;
}

// Mass m at centre c with central inertia I, as (m, m c, I + m (|c|^2 1 - c c^T)).
ChainInertia<double> AboutOrigin(double mass, const Eigen::Vector3d& com,
                                 const Eigen::Matrix3d& central) {
  const Eigen::Matrix3d j =
      central + mass * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
  ChainInertia<double> link;
  link.mass = mass;
  link.first_moment = {mass * com[0], mass * com[1], mass * com[2]};
  link.rotational = {j(0, 0), j(1, 1), j(2, 2), j(0, 1), j(1, 2), j(0, 2)};
  link.present = mass != 0.0 || !central.isZero(0.0);
  return link;
}

CanonicalChain Canonicalize(const SerialChain& chain) {
  CanonicalChain canonical;
  const int n = chain.size();
  canonical.base.joints = canonical.per_kg.joints = n;
  Eigen::Matrix3d previous_turn = Eigen::Matrix3d::Identity();
  for (int i = 0; i < n; ++i) {
    const ChainJoint& joint = chain.joints[i];
    const Eigen::Matrix3d turn = AxisToZ(joint.axis);
    // The canonical frame of link i is its frame times `turn`.
    const ChainFrame frame = MakeFrame(previous_turn.transpose() * joint.orientation * turn,
                                       previous_turn.transpose() * joint.origin);
    canonical.base.frames[i] = canonical.per_kg.frames[i] = frame;
    const ChainLink& link = chain.links[i];
    canonical.base.links[i] =
        AboutOrigin(link.mass, turn.transpose() * link.com, turn.transpose() * link.inertia * turn);
    canonical.per_kg.links[i] = AboutOrigin(0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero());
    canonical.base.armature[i] = joint.armature;  // a payload adds none
    previous_turn = turn;
  }
  const Eigen::Vector3d tool = previous_turn.transpose() * chain.tool;
  canonical.per_kg.links[n - 1] = AboutOrigin(1.0, tool, Eigen::Matrix3d::Zero());
  for (int k = 0; k < 3; ++k) {
    canonical.base.gravity[k] = canonical.per_kg.gravity[k] = chain.gravity[k];
    canonical.base.tool[k] = canonical.per_kg.tool[k] = tool[k];
  }
  return canonical;
}

// M(q) must be positive definite, or no torque accelerates some joint. It
// is checked at q = 0 and at the middle of the joint ranges: a chain whose
// links are all massless beyond a joint fails at every q.
void RequireInvertibleMass(const SerialChain& chain, const CanonicalChain& canonical) {
  const int n = chain.size();
  for (int pose = 0; pose < 2; ++pose) {
    JointVector<double> q{};
    for (int i = 0; i < n; ++i) {
      q[i] =
          pose == 0 ? 0.0 : 0.5 * (chain.limits[i].position_lower + chain.limits[i].position_upper);
    }
    const JointMatrix<double> m = MassMatrix(canonical.base, q);
    Eigen::MatrixXd mass(n, n);
    double largest = 0.0;
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) mass(r, c) = m[r][c];
      largest = std::max(largest, std::abs(m[r][r]));
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(mass);
    const Eigen::VectorXd pivots = ldlt.vectorD();
    for (int i = 0; i < n; ++i) {
      if (!(pivots[i] > 1e-12 * largest)) {
        systems::RejectValue(
            "SerialChain", "links", pivots[i],
            "links whose mass and inertia let every joint be accelerated: the mass matrix at q = " +
                std::string(pose == 0 ? "0" : "the middle of the limits") +
                " is singular (an LDL^T pivot of " + systems::FormatValue(pivots[i]) +
                "; is there a joint with no mass or inertia outboard of it about its axis?)");
      }
    }
  }
}

}  // namespace

void Validate(const SerialChain& chain) {
  internal::ValidateDescription(chain);
  RequireInvertibleMass(chain, Canonicalize(chain));
}

CanonicalChain MakeCanonicalChain(const SerialChain& chain) {
  internal::ValidateDescription(chain);
  CanonicalChain canonical = Canonicalize(chain);
  RequireInvertibleMass(chain, canonical);
  return canonical;
}

JointVector<double> ForwardDynamics(const ChainModel<double>& model, const JointVector<double>& q,
                                    const JointVector<double>& v, const JointVector<double>& tau) {
  using Matrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxChainJoints, kMaxChainJoints>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxChainJoints, 1>;
  const int n = model.joints;
  const JointMatrix<double> m = MassMatrix(model, q);
  const JointVector<double> bias = BiasTorque(model, q, v);
  Matrix mass(n, n);
  Vector rhs(n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) mass(r, c) = m[r][c];
    rhs[r] = tau[r] - bias[r];
  }
  const Eigen::LLT<Matrix> llt(mass);
  const Vector accel = llt.solve(rhs);
  JointVector<double> out{};
  for (int i = 0; i < n; ++i) out[i] = accel[i];
  return out;
}

}  // namespace armguard::multibody
