// Includes Simbody: compiled with -UNDEBUG and as C++17 (docs/platform.md
// item 1, see multibody/CMakeLists.txt).
#include "armguard/multibody/simbody_chain.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <Simbody.h>
#include <Eigen/Cholesky>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::multibody {
namespace {

// Simbody's MassProperties has no inertia without mass (it asserts "Mass is
// zero but inertia is nonzero"), yet a description may give a massless link
// an inertia (the PUMA 560's first link). The first link's origin is
// joint 1's origin, fixed in the base: a mass placed there has no kinetic
// energy and its weight acts through a fixed point, so it changes no joint
// torque and no acceleration. Its potential energy is a constant that
// CalcPotentialEnergy takes off again.
constexpr double kStandInMass = 1.0;  // kg

SimTK::Vec3 ToSimTK(const Eigen::Vector3d& v) { return SimTK::Vec3(v[0], v[1], v[2]); }

SimTK::Mat33 ToSimTK(const Eigen::Matrix3d& m) {
  return SimTK::Mat33(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1),
                      m(2, 2));
}

// Link i's body in its own frame: Simbody wants the inertia about the body
// origin, the central inertia shifted from the centre of mass.
SimTK::Body::Rigid MakeLinkBody(int i, const ChainLink& link) {
  const Eigen::Matrix3d& j = link.inertia;
  // The lower triangle, as Validate has checked the matrix symmetric.
  const SimTK::Inertia central(j(0, 0), j(1, 1), j(2, 2), j(1, 0), j(2, 0), j(2, 1));
  const SimTK::Vec3 com = ToSimTK(link.com);
  if (link.mass == 0.0) {
    if (j.isZero(0.0))
      return SimTK::Body::Rigid(SimTK::MassProperties(0.0, com, SimTK::Inertia(0)));
    if (i != 0) {
      throw systems::ConfigurationError(
          "SimbodyChain", "links[" + std::to_string(i) + "].inertia", "nonzero with zero mass",
          "zero inertia for a massless link (Simbody has no inertia without mass; only the first "
          "link, whose origin is fixed in the base, can carry a stand-in mass there)");
    }
    return SimTK::Body::Rigid(SimTK::MassProperties(kStandInMass, SimTK::Vec3(0), central));
  }
  const SimTK::Inertia about_origin = central.shiftFromMassCenter(-com, link.mass);
  return SimTK::Body::Rigid(SimTK::MassProperties(link.mass, com, about_origin));
}

}  // namespace

struct SimbodyChain::Impl {
  Impl(const SerialChain& chain, const HardStopSettings* stops);

  void Require(const Eigen::VectorXd& x, const char* what) const {
    if (x.size() != size()) {
      throw std::invalid_argument("SimbodyChain: " + std::string(what) + " has " +
                                  std::to_string(x.size()) + " entries; the chain has " +
                                  std::to_string(size()) + " joints");
    }
  }
  int size() const { return chain.size(); }
  int U(int joint) const { return static_cast<int>(joints[joint].getFirstUIndex(state)); }

  void SetQ(const Eigen::VectorXd& q) {
    Require(q, "q");
    for (int i = 0; i < size(); ++i) joints[i].setOneQ(state, 0, q[i]);
  }
  void SetU(const Eigen::VectorXd& v) {
    Require(v, "v");
    for (int i = 0; i < size(); ++i) joints[i].setOneU(state, 0, v[i]);
  }
  void SetTau(const Eigen::VectorXd& tau) {
    Require(tau, "tau");
    // Discrete variables: setting them invalidates Stage::Dynamics, so no
    // stale acceleration survives a torque change (docs/platform.md item 7).
    for (int i = 0; i < size(); ++i) torques[i].setMobilityForce(state, tau[i]);
  }
  // Joint entries of a mobility-indexed Simbody vector, in joint order.
  Eigen::VectorXd ByJoint(const SimTK::Vector& mobility, double sign = 1.0) const {
    Eigen::VectorXd out(size());
    for (int i = 0; i < size(); ++i) out[i] = sign * mobility[U(i)];
    return out;
  }
  // Gravity's spatial forces on the bodies (state realized to Velocity).
  const SimTK::Vector_<SimTK::SpatialVec>& GravityForces() {
    gravity.calcForceContribution(state, body_forces, particle_forces, mobility_scratch);
    return body_forces;
  }

  // Simbody's M(q) of the links, payload included (state realized to Position).
  Eigen::MatrixXd LinkMass() {
    SimTK::Matrix mass;
    matter.calcM(state, mass);
    Eigen::MatrixXd m(size(), size());
    for (int i = 0; i < size(); ++i) {
      for (int j = 0; j < size(); ++j) m(i, j) = mass(U(i), U(j));
    }
    return m;
  }

  SerialChain chain;
  // The joints' armatures, on M's diagonal (docs/chain_plants.md), and
  // whether any is nonzero.
  Eigen::VectorXd armature;
  bool has_armature = false;
  bool has_stops = false;
  double stand_in_potential = 0.0;  // J, see kStandInMass
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::UniformGravity gravity;
  std::vector<SimTK::MobilizedBody::Pin> joints;
  SimTK::MobilizedBody::Weld payload;  // empty handle without a payload
  std::vector<SimTK::Force::MobilityDiscreteForce> torques;
  std::vector<SimTK::Force::MobilityLinearStop> stops;
  SimTK::State state;
  // Scratch, sized by Simbody on first use.
  SimTK::Vector_<SimTK::SpatialVec> body_forces;
  SimTK::Vector_<SimTK::Vec3> particle_forces;
  SimTK::Vector mobility_scratch;
  SimTK::Vector mobility;
};

SimbodyChain::Impl::Impl(const SerialChain& description, const HardStopSettings* stop_settings)
    : chain(description) {
  Validate(chain);
  if (stop_settings != nullptr) Validate(*stop_settings);
  const int n = size();
  armature.resize(n);
  for (int i = 0; i < n; ++i) armature[i] = chain.joints[i].armature;
  has_armature = (armature.array() != 0.0).any();
  gravity = SimTK::Force::UniformGravity(forces, matter, ToSimTK(chain.gravity));
  SimTK::MobilizedBody parent = matter.updGround();
  for (int i = 0; i < n; ++i) {
    const ChainJoint& joint = chain.joints[i];
    // A pin turns about z of its frames: both get a rotation taking z to
    // the axis, so that the link turns about the axis (file comment).
    const SimTK::Rotation z_to_axis(SimTK::UnitVec3(ToSimTK(joint.axis)), SimTK::ZAxis);
    const SimTK::Rotation orientation(ToSimTK(joint.orientation), true);  // Validate checked it
    const SimTK::Transform inboard(orientation * z_to_axis, ToSimTK(joint.origin));
    const SimTK::Transform outboard(z_to_axis);
    joints.emplace_back(parent, inboard, MakeLinkBody(i, chain.links[i]), outboard);
    parent = joints.back();
  }
  if (chain.links[0].mass == 0.0 && !chain.links[0].inertia.isZero(0.0)) {
    stand_in_potential = -kStandInMass * chain.gravity.dot(chain.joints[0].origin);
  }
  if (chain.payload > 0.0) {
    const SimTK::Body::Rigid point(
        SimTK::MassProperties(chain.payload, SimTK::Vec3(0), SimTK::Inertia(0)));
    payload = SimTK::MobilizedBody::Weld(joints.back(), SimTK::Transform(ToSimTK(chain.tool)),
                                         point, SimTK::Transform());
  }
  for (int i = 0; i < n; ++i) {
    torques.emplace_back(forces, joints[i], SimTK::MobilizerUIndex(0), 0.0);
    if (stop_settings != nullptr) {
      stops.emplace_back(forces, joints[i], SimTK::MobilizerQIndex(0), stop_settings->stiffness,
                         stop_settings->dissipation, chain.limits[i].position_lower,
                         chain.limits[i].position_upper);
    }
  }
  has_stops = stop_settings != nullptr;
  state = system.realizeTopology();
  system.realizeModel(state);
}

SimbodyChain::SimbodyChain(const SerialChain& chain)
    : impl_(std::make_unique<Impl>(chain, nullptr)) {}

SimbodyChain::SimbodyChain(const SerialChain& chain, const HardStopSettings& stops)
    : impl_(std::make_unique<Impl>(chain, &stops)) {}

SimbodyChain::~SimbodyChain() = default;
SimbodyChain::SimbodyChain(SimbodyChain&&) noexcept = default;
SimbodyChain& SimbodyChain::operator=(SimbodyChain&&) noexcept = default;

const SerialChain& SimbodyChain::chain() const { return impl_->chain; }
int SimbodyChain::size() const { return impl_->size(); }
bool SimbodyChain::has_hard_stops() const { return impl_->has_stops; }

Eigen::MatrixXd SimbodyChain::CalcMassMatrix(const Eigen::VectorXd& q) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.system.realize(s.state, SimTK::Stage::Position);
  Eigen::MatrixXd m = s.LinkMass();
  m.diagonal() += s.armature;
  return m;
}

Eigen::VectorXd SimbodyChain::CalcInverseDynamics(const Eigen::VectorXd& q,
                                                  const Eigen::VectorXd& v,
                                                  const Eigen::VectorXd& a) const {
  Impl& s = *impl_;
  s.Require(a, "a");
  s.SetQ(q);
  s.SetU(v);
  s.system.realize(s.state, SimTK::Stage::Velocity);
  SimTK::Vector udot(s.matter.getNumMobilities(), 0.0);
  for (int i = 0; i < s.size(); ++i) udot[s.U(i)] = a[i];
  // The residual M udot + C v - f_applied with gravity the applied force is
  // M a + C v + G, equation (1)'s left-hand side.
  s.matter.calcResidualForceIgnoringConstraints(s.state, SimTK::Vector(), s.GravityForces(), udot,
                                                s.mobility);
  return s.ByJoint(s.mobility) + s.armature.cwiseProduct(a);
}

Eigen::VectorXd SimbodyChain::CalcGravityTorque(const Eigen::VectorXd& q) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(Eigen::VectorXd::Zero(s.size()));
  s.system.realize(s.state, SimTK::Stage::Velocity);
  s.matter.multiplyBySystemJacobianTranspose(s.state, s.GravityForces(), s.mobility);
  // J^T F_g is the generalized force gravity applies; G(q) of (1) is its
  // negative (it sits on the left-hand side).
  return s.ByJoint(s.mobility, -1.0);
}

Eigen::VectorXd SimbodyChain::CalcBiasTorque(const Eigen::VectorXd& q,
                                             const Eigen::VectorXd& v) const {
  return CalcInverseDynamics(q, v, Eigen::VectorXd::Zero(size()));
}

Eigen::VectorXd SimbodyChain::CalcForwardDynamics(const Eigen::VectorXd& q,
                                                  const Eigen::VectorXd& v,
                                                  const Eigen::VectorXd& tau) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(v);
  s.SetTau(tau);
  s.system.realize(s.state, SimTK::Stage::Acceleration);
  Eigen::VectorXd a(s.size());
  for (int i = 0; i < s.size(); ++i) a[i] = s.joints[i].getOneUDot(s.state, 0);
  if (!s.has_armature) return a;
  // Simbody's links alone accelerate at a0 with M a0 = f - b (every force,
  // the stops' included); with the armatures D on the diagonal,
  // (M + D) a = f - b = M a0.
  const Eigen::MatrixXd m = s.LinkMass();
  Eigen::MatrixXd with_armature = m;
  with_armature.diagonal() += s.armature;
  return with_armature.llt().solve(m * a);
}

Eigen::VectorXd SimbodyChain::CalcStopTorque(const Eigen::VectorXd& q,
                                             const Eigen::VectorXd& v) const {
  Impl& s = *impl_;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(s.size());
  s.SetQ(q);
  s.SetU(v);
  if (!s.has_stops) return tau;
  s.system.realize(s.state, SimTK::Stage::Velocity);
  // calcForceContribution zeroes its outputs: one call per stop, then add.
  for (const SimTK::Force::MobilityLinearStop& stop : s.stops) {
    stop.calcForceContribution(s.state, s.body_forces, s.particle_forces, s.mobility);
    tau += s.ByJoint(s.mobility);
  }
  return tau;
}

Eigen::Vector3d SimbodyChain::CalcToolPosition(const Eigen::VectorXd& q) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.system.realize(s.state, SimTK::Stage::Position);
  const SimTK::Vec3 p = s.joints.back().findStationLocationInGround(s.state, ToSimTK(s.chain.tool));
  return {p[0], p[1], p[2]};
}

double SimbodyChain::CalcKineticEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(v);
  s.system.realize(s.state, SimTK::Stage::Velocity);
  return s.system.calcKineticEnergy(s.state) + 0.5 * v.dot(s.armature.cwiseProduct(v));
}

double SimbodyChain::CalcPotentialEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(v);
  s.SetTau(Eigen::VectorXd::Zero(s.size()));  // the torque elements have no potential energy
  s.system.realize(s.state, SimTK::Stage::Dynamics);
  return s.system.calcPotentialEnergy(s.state) - s.stand_in_potential;
}

}  // namespace armguard::multibody
