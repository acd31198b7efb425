// The serial-chain dynamics in double (chain_dynamics.h) against oracles
// that share none of its code: the two-link closed form (arm_model.h) for
// planar chains; for spatial chains, Jacobians built from the description's
// own frames (or from the DH tables' 4x4 products) give M(q) and G(q), and
// Lagrange's equations by central differences of that M give C(q, q') q'.
// Simbody is the third oracle (simbody_chain_test.cc).
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/chain_presets.h"
#include "armguard/systems/framework/configuration_error.h"
#include "armguard/testing/chain_vectors.h"
#include "armguard/testing/random_chain.h"

namespace armguard::multibody {
namespace {

using testing::ToEigen;

using testing::RandomChain;
using testing::RandomDhTable;
using testing::RandomLinks;

JointVector<double> RandomJoints(std::mt19937_64& rng, int n, double range) {
  std::uniform_real_distribution<double> value(-range, range);
  JointVector<double> x{};
  for (int i = 0; i < n; ++i) x[i] = value(rng);
  return x;
}

// ---------------------------------------------------------------------------
// The oracle for spatial chains: each link's pose and each joint's axis in
// the base frame, straight from the description's frame rule (serial_chain.h).

struct Body {
  double mass;
  Eigen::Vector3d com;      // in the base frame
  Eigen::Matrix3d inertia;  // central, in the base frame
  int moved_by;             // the last joint that moves it
};

struct WorldModel {
  std::vector<Eigen::Vector3d> axis, origin;  // joint axes and points, base frame
  std::vector<Body> bodies;                   // links and the payload
  std::vector<double> armature;               // per joint, on M's diagonal
  Eigen::Vector3d tool;
};

WorldModel FromDescription(const SerialChain& chain, const JointVector<double>& q) {
  WorldModel world;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < chain.size(); ++i) {
    const ChainJoint& joint = chain.joints[i];
    const Eigen::Matrix3d r_joint = r * joint.orientation;
    p = p + r * joint.origin;
    world.axis.push_back(r_joint * joint.axis);
    world.origin.push_back(p);
    r = r_joint * Eigen::AngleAxisd(q[i], joint.axis).toRotationMatrix();
    const ChainLink& link = chain.links[i];
    world.bodies.push_back({link.mass, p + r * link.com, r * link.inertia * r.transpose(), i});
    world.armature.push_back(joint.armature);
  }
  world.tool = p + r * chain.tool;
  world.bodies.push_back({chain.payload, world.tool, Eigen::Matrix3d::Zero(), chain.size() - 1});
  return world;
}

// M = sum over bodies of m Jv^T Jv + Jw^T I Jw, with Jv's column j = a_j x
// (c - o_j) and Jw's column j = a_j for the joints j that move the body,
// plus each joint's armature on the diagonal (serial_chain.h).
Eigen::MatrixXd OracleMass(const WorldModel& world) {
  const int n = static_cast<int>(world.axis.size());
  Eigen::MatrixXd mass = Eigen::MatrixXd::Zero(n, n);
  for (const Body& body : world.bodies) {
    Eigen::MatrixXd jv = Eigen::MatrixXd::Zero(3, n), jw = Eigen::MatrixXd::Zero(3, n);
    for (int j = 0; j <= body.moved_by; ++j) {
      jv.col(j) = world.axis[j].cross(body.com - world.origin[j]);
      jw.col(j) = world.axis[j];
    }
    mass += body.mass * jv.transpose() * jv + jw.transpose() * body.inertia * jw;
  }
  for (int j = 0; j < n; ++j) mass(j, j) += world.armature[j];
  return mass;
}

// G = dV/dq with V = -sum m g . c.
Eigen::VectorXd OracleGravity(const WorldModel& world, const Eigen::Vector3d& gravity) {
  const int n = static_cast<int>(world.axis.size());
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (const Body& body : world.bodies) {
    for (int j = 0; j <= body.moved_by; ++j) {
      g[j] -= body.mass * gravity.dot(world.axis[j].cross(body.com - world.origin[j]));
    }
  }
  return g;
}

// C(q, q') q' = (dM/dt) q' - 1/2 d(q'^T M q')/dq (Lagrange), the derivatives
// by central differences of OracleMass (error O(h^2), about 1e-9 relative).
Eigen::VectorXd OracleCoriolis(const SerialChain& chain, const JointVector<double>& q,
                               const Eigen::VectorXd& v) {
  const int n = chain.size();
  constexpr double kStep = 1e-5;
  Eigen::MatrixXd m_dot = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd energy_gradient(n);
  for (int k = 0; k < n; ++k) {
    JointVector<double> plus = q, minus = q;
    plus[k] += kStep;
    minus[k] -= kStep;
    const Eigen::MatrixXd dm =
        (OracleMass(FromDescription(chain, plus)) - OracleMass(FromDescription(chain, minus))) /
        (2 * kStep);
    m_dot += dm * v[k];
    energy_gradient[k] = v.dot(dm * v);
  }
  return m_dot * v - 0.5 * energy_gradient;
}

// ---------------------------------------------------------------------------

double RelativeError(const Eigen::MatrixXd& value, const Eigen::MatrixXd& reference, double scale) {
  return (value - reference).cwiseAbs().maxCoeff() / scale;
}

TEST(ChainDynamics, RandomSpatialChainsAgreeWithTheJacobianOracle) {
  std::mt19937_64 rng(20261223);
  double worst_mass = 0, worst_gravity = 0, worst_coriolis = 0, worst_tool = 0;
  int states = 0;
  for (int arm = 0; arm < 300; ++arm) {
    const int n = 1 + arm % kMaxChainJoints;
    const SerialChain chain = RandomChain(rng, n);
    const ChainModel<double> model = MakeChainModel<double>(chain, chain.payload);
    for (int k = 0; k < 10; ++k, ++states) {
      const JointVector<double> q = RandomJoints(rng, n, M_PI), v = RandomJoints(rng, n, 3.0);
      const WorldModel world = FromDescription(chain, q);
      const Eigen::MatrixXd m_oracle = OracleMass(world);
      const double m_scale = m_oracle.cwiseAbs().maxCoeff();
      worst_mass =
          std::max(worst_mass, RelativeError(ToEigen(MassMatrix(model, q), n), m_oracle, m_scale));
      const Eigen::VectorXd g_oracle = OracleGravity(world, chain.gravity);
      // Gravity's scale: the torque of every body's weight at its lever arm.
      double g_scale = 1e-300;
      for (const Body& body : world.bodies) {
        g_scale += body.mass * chain.gravity.norm() * (body.com - world.origin[0]).norm();
      }
      worst_gravity =
          std::max(worst_gravity, RelativeError(ToEigen(Gravity(model, q), n), g_oracle, g_scale));
      const Eigen::VectorXd v_e = ToEigen(v, n);
      const Eigen::VectorXd c_oracle = OracleCoriolis(chain, q, v_e);
      const double c_scale = m_scale * v_e.squaredNorm() + 1e-300;
      worst_coriolis = std::max(
          worst_coriolis,
          RelativeError(ToEigen(CoriolisTimesVelocity(model, q, v), n), c_oracle, c_scale));
      const Vec3<double> tool = ToolPosition(model, q);
      worst_tool =
          std::max(worst_tool, (Eigen::Vector3d(tool[0], tool[1], tool[2]) - world.tool).norm() /
                                   (1.0 + world.tool.norm()));
    }
  }
  std::printf("%d states: worst relative M %.2e, G %.2e, C q' %.2e (differences), tool %.2e\n",
              states, worst_mass, worst_gravity, worst_coriolis, worst_tool);
  EXPECT_LT(worst_mass, 1e-12);
  EXPECT_LT(worst_gravity, 1e-12);
  EXPECT_LT(worst_coriolis, 1e-7);  // the oracle's own central differences
  EXPECT_LT(worst_tool, 1e-12);
}

// The oracle tells a wrong model apart: one link's mass 1e-9 heavier moves M
// by far more than the tolerance.
TEST(ChainDynamics, TheOracleSeesAPerturbedMass) {
  std::mt19937_64 rng(7);
  const SerialChain chain = RandomChain(rng, 6);
  SerialChain heavier = chain;
  heavier.links[3].mass *= 1.0 + 1e-9;
  const JointVector<double> q = RandomJoints(rng, 6, M_PI);
  const Eigen::MatrixXd m_oracle = OracleMass(FromDescription(chain, q));
  const Eigen::MatrixXd m_heavier =
      ToEigen(MassMatrix(MakeChainModel<double>(heavier, heavier.payload), q), 6);
  EXPECT_GT(RelativeError(m_heavier, m_oracle, m_oracle.cwiseAbs().maxCoeff()), 1e-11);
}

// ---------------------------------------------------------------------------
// DH tables: the builders against the tables' own 4x4 products, with the
// links given in the DH frames.

Eigen::Matrix4d Rx(double a) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return t;
}
Eigen::Matrix4d Rz(double a) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}
Eigen::Matrix4d Translate(double x, double z) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(0, 3) = x;
  t(2, 3) = z;
  return t;
}

// The world model of a DH arm: frames from the table, joint i turning
// about z of frame i - 1 (standard) or of frame i (modified).
WorldModel FromDh(const std::vector<DhRow>& rows, const std::vector<ChainLink>& links,
                  bool modified, const JointVector<double>& q) {
  WorldModel world;
  Eigen::Matrix4d frame = Eigen::Matrix4d::Identity();
  for (size_t i = 0; i < rows.size(); ++i) {
    const DhRow& row = rows[i];
    const double theta = q[i] + row.offset;
    if (modified) {
      frame = frame * Rx(row.alpha) * Translate(row.a, 0.0) * Rz(theta) * Translate(0.0, row.d);
      world.axis.push_back(frame.block<3, 1>(0, 2));
      world.origin.push_back(frame.block<3, 1>(0, 3));
    } else {
      world.axis.push_back(frame.block<3, 1>(0, 2));
      world.origin.push_back(frame.block<3, 1>(0, 3));
      frame = frame * Rz(theta) * Translate(row.a, row.d) * Rx(row.alpha);
    }
    const Eigen::Matrix3d r = frame.block<3, 3>(0, 0);
    world.bodies.push_back({links[i].mass, frame.block<3, 1>(0, 3) + r * links[i].com,
                            r * links[i].inertia * r.transpose(), static_cast<int>(i)});
  }
  world.tool = frame.block<3, 1>(0, 3);
  world.armature.assign(rows.size(), 0.0);  // DH tables carry none
  return world;
}

TEST(ChainDynamics, DhTablesAgreeWithTheirOwnFrameProducts) {
  std::mt19937_64 rng(99);
  double worst_mass = 0, worst_tool = 0;
  for (int arm = 0; arm < 400; ++arm) {
    const int n = 1 + arm % 7;
    const bool modified = arm % 2 == 1;
    const std::vector<DhRow> rows = RandomDhTable(rng, n);
    const std::vector<ChainLink> links = RandomLinks(rng, n);
    SerialChain chain = modified ? FromModifiedDh(rows, links) : FromStandardDh(rows, links);
    chain.limits.assign(n, {-3.0, 3.0, 1.0, 1.0});
    const ChainModel<double> model = MakeChainModel<double>(chain, 0.0);
    for (int k = 0; k < 10; ++k) {
      const JointVector<double> q = RandomJoints(rng, n, M_PI);
      const WorldModel world = FromDh(rows, links, modified, q);
      const Eigen::MatrixXd m_oracle = OracleMass(world);
      worst_mass = std::max(worst_mass, RelativeError(ToEigen(MassMatrix(model, q), n), m_oracle,
                                                      m_oracle.cwiseAbs().maxCoeff()));
      const Vec3<double> tool = ToolPosition(model, q);
      worst_tool =
          std::max(worst_tool, (Eigen::Vector3d(tool[0], tool[1], tool[2]) - world.tool).norm());
    }
  }
  std::printf("worst relative M %.2e, tool %.2e m\n", worst_mass, worst_tool);
  EXPECT_LT(worst_mass, 1e-12);
  EXPECT_LT(worst_tool, 1e-12);
}

// ---------------------------------------------------------------------------
// Planar chains against the two-link closed form.

SerialChain ChainOf(const ArmParameters& parameters) {
  const ArmParameters p = WithSlenderRodDefaults(parameters);
  std::vector<PlanarLink> links;
  for (const LinkParameters& link : p.links)
    links.push_back({link.mass, link.length, link.com, link.inertia});
  SerialChain chain = PlanarChain(links, p.gravity);
  chain.limits.assign(2, {-2.0, 2.0, 3.0, 3.0});
  chain.payload = p.payload;
  return chain;
}

TEST(ChainDynamics, TwoLinkPlanarChainsAgreeWithTheClosedForm) {
  std::mt19937_64 rng(2011);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0.0;
  for (int arm = 0; arm < 1000; ++arm) {
    ArmParameters p;
    for (LinkParameters& link : p.links) {
      link.mass = 0.2 + 4.8 * unit(rng);
      link.length = 0.1 + 1.4 * unit(rng);
      link.com = link.length * unit(rng);
      link.inertia = link.mass * link.length * link.length / 3.0 * unit(rng);
    }
    p.gravity = arm % 2 == 0 ? 9.81 : 0.0;
    p.payload = 3.0 * unit(rng);
    const ArmModel<double> closed = MakeArmModel<double>(p, p.payload);
    const SerialChain chain = ChainOf(p);
    const ChainModel<double> model = MakeChainModel<double>(chain, p.payload);
    const ChainSplitModel<double> split = MakeChainSplitModel<double>(chain, p.payload);
    for (int k = 0; k < 20; ++k) {
      const JointVector<double> q = RandomJoints(rng, 2, M_PI), v = RandomJoints(rng, 2, 5.0),
                                a = RandomJoints(rng, 2, 20.0);
      const Vec2<double> q2 = {q[0], q[1]}, v2 = {v[0], v[1]}, a2 = {a[0], a[1]};
      const Mat2<double> m_closed = MassMatrix(closed, q2);
      const Vec2<double> c_closed = CoriolisTimesVelocity(closed, q2, v2);
      const Vec2<double> g_closed = Gravity(closed, q2);
      const Vec2<double> tau_closed = InverseDynamics(closed, q2, v2, a2);
      const Vec2<double> tip_closed = EndEffectorPosition(closed, q2);
      const JointMatrix<double> m = MassMatrix(model, q);
      const JointMatrix<double> m_split = MassMatrix(split, q);
      const JointVector<double> c = CoriolisTimesVelocity(model, q, v);
      const JointVector<double> g = Gravity(model, q);
      const JointVector<double> tau = InverseDynamics(model, q, v, a);
      const JointVector<double> tau_split = InverseDynamics(split, q, v, a);
      const Vec3<double> tip = ToolPosition(model, q);
      // Scales: M's largest entry; the torque terms' magnitudes summed.
      const double m_scale = std::abs(m_closed(0, 0)) + std::abs(m_closed(0, 1));
      const double tau_scale = m_scale * (std::abs(a[0]) + std::abs(a[1])) +
                               m_scale * (v[0] * v[0] + 2 * std::abs(v[0] * v[1]) + v[1] * v[1]) +
                               std::abs(closed.gravity1) + std::abs(closed.gravity2);
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
          worst = std::max(worst, std::abs(m[i][j] - m_closed(i, j)) / m_scale);
          worst = std::max(worst, std::abs(m_split[i][j] - m_closed(i, j)) / m_scale);
        }
        worst = std::max(worst, std::abs(c[i] - c_closed[i]) / tau_scale);
        worst = std::max(worst, std::abs(g[i] - g_closed[i]) / tau_scale);
        worst = std::max(worst, std::abs(tau[i] - tau_closed[i]) / tau_scale);
        worst = std::max(worst, std::abs(tau_split[i] - tau_closed[i]) / tau_scale);
        worst =
            std::max(worst, std::abs(tip[i] - tip_closed[i]) / (closed.length1 + closed.length2));
      }
      worst = std::max(worst, std::abs(tip[2]));
    }
  }
  std::printf("worst relative difference from the closed form: %.2e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

// ---------------------------------------------------------------------------
// The algorithms against each other: RNEA's acceleration part is CRBA's M,
// ForwardDynamics inverts InverseDynamics, the split model is the folded one.

TEST(ChainDynamics, NewtonEulerCompositeInertiaAndForwardDynamicsAreConsistent) {
  std::mt19937_64 rng(5);
  double worst_m = 0, worst_forward = 0, worst_split = 0, worst_symmetry = 0;
  for (int arm = 0; arm < 400; ++arm) {
    const int n = 1 + arm % kMaxChainJoints;
    const SerialChain chain = RandomChain(rng, n);
    const ChainModel<double> model = MakeChainModel<double>(chain, chain.payload);
    const ChainSplitModel<double> split = MakeChainSplitModel<double>(chain, chain.payload);
    for (int k = 0; k < 10; ++k) {
      const JointVector<double> q = RandomJoints(rng, n, M_PI), v = RandomJoints(rng, n, 3.0),
                                a = RandomJoints(rng, n, 10.0);
      const Eigen::MatrixXd m = ToEigen(MassMatrix(model, q), n);
      const Eigen::VectorXd tau = ToEigen(InverseDynamics(model, q, v, a), n);
      const Eigen::VectorXd bias = ToEigen(BiasTorque(model, q, v), n);
      const Eigen::VectorXd a_e = ToEigen(a, n);
      const double scale =
          m.cwiseAbs().maxCoeff() * (a_e.cwiseAbs().sum() + ToEigen(v, n).squaredNorm()) +
          bias.cwiseAbs().maxCoeff();
      worst_m = std::max(worst_m, (tau - bias - m * a_e).cwiseAbs().maxCoeff() / scale);
      worst_symmetry = std::max(worst_symmetry, (m - m.transpose()).cwiseAbs().maxCoeff());
      JointVector<double> tau_array{};
      for (int i = 0; i < n; ++i) tau_array[i] = tau[i];
      const Eigen::VectorXd a_back = ToEigen(ForwardDynamics(model, q, v, tau_array), n);
      // A backward-stable solve is accurate to cond(M) eps relative.
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
      const double condition = svd.singularValues()(0) / svd.singularValues()(n - 1);
      worst_forward = std::max(worst_forward, (a_back - a_e).cwiseAbs().maxCoeff() /
                                                  (a_e.cwiseAbs().maxCoeff() * condition));
      worst_split = std::max(
          worst_split,
          (ToEigen(InverseDynamics(split, q, v, a), n) - tau).cwiseAbs().maxCoeff() / scale);
      // The two parts apart, combined at the chain's payload.
      const SplitTorque<double> parts = SplitInverseDynamics(MakeCanonicalChain(chain), q, v, a);
      for (int i = 0; i < n; ++i) {
        worst_split =
            std::max(worst_split,
                     std::abs(parts.base[i] + chain.payload * parts.per_kg[i] - tau[i]) / scale);
      }
    }
  }
  std::printf("worst: tau - bias - M a %.2e, M - M^T %.2e, forward %.2e (per cond M), split %.2e\n",
              worst_m, worst_symmetry, worst_forward, worst_split);
  EXPECT_LT(worst_m, 1e-13);
  EXPECT_EQ(worst_symmetry, 0.0);
  EXPECT_LT(worst_forward, 1e-13);
  EXPECT_LT(worst_split, 1e-13);
}

// ---------------------------------------------------------------------------
// Presets.

TEST(ChainPresets, EveryPresetValidatesAndHasItsJoints) {
  EXPECT_EQ(ChainPresetNames(), (std::vector<std::string>{"paper", "planar3", "puma560"}));
  const int joints[] = {2, 3, 6};
  for (size_t i = 0; i < 3; ++i) {
    const SerialChain chain = ChainPreset(ChainPresetNames()[i]);
    EXPECT_NO_THROW(Validate(chain)) << chain.name;
    EXPECT_EQ(chain.size(), joints[i]) << chain.name;
    EXPECT_EQ(chain.name, ChainPresetNames()[i]);
  }
  EXPECT_THROW(ChainPreset("puma"), systems::ConfigurationError);
}

// The PUMA's poses of Corke's mdl_puma560akb, worked by hand from the
// table: at q = 0 ("L" shaped) the upper arm lies along x (a2 = 0.4318),
// the forearm points up (d4 = 0.4331) with the elbow offset a3 = -0.0203
// along x and the shoulder offset d2 + d3 = 0.2435 - 0.0934 along y; at
// "stretch" (q3 = pi/2) the forearm lies along x, the elbow offset now up.
TEST(ChainPresets, PumaWristCentreAtThePublishedPoses) {
  const ChainModel<double> puma = MakeChainModel<double>(Puma560Chain(), 0.0);
  JointVector<double> zero{};
  const Vec3<double> l_pose = ToolPosition(puma, zero);
  EXPECT_NEAR(l_pose[0], 0.4318 - 0.0203, 1e-15);
  EXPECT_NEAR(l_pose[1], 0.2435 - 0.0934, 1e-15);
  EXPECT_NEAR(l_pose[2], 0.4331, 1e-15);
  JointVector<double> stretch{};
  stretch[2] = M_PI / 2;
  const Vec3<double> s_pose = ToolPosition(puma, stretch);
  EXPECT_NEAR(s_pose[0], 0.4318 + 0.4331, 1e-15);
  EXPECT_NEAR(s_pose[1], 0.2435 - 0.0934, 1e-15);
  EXPECT_NEAR(s_pose[2], 0.0203, 1e-15);
}

// Gravity never asks for more than the preset's torque limits anywhere in
// the ranges (sampled), so every preset can hold itself still.
TEST(ChainPresets, GravityStaysWithinTheTorqueLimits) {
  std::mt19937_64 rng(3);
  for (const std::string& name : ChainPresetNames()) {
    const SerialChain chain = ChainPreset(name);
    const ChainModel<double> model = MakeChainModel<double>(chain, 0.0);
    std::vector<double> worst(chain.size(), 0.0);
    for (int k = 0; k < 20000; ++k) {
      JointVector<double> q{};
      for (int i = 0; i < chain.size(); ++i) {
        q[i] = std::uniform_real_distribution<double>(chain.limits[i].position_lower,
                                                      chain.limits[i].position_upper)(rng);
      }
      const JointVector<double> g = Gravity(model, q);
      for (int i = 0; i < chain.size(); ++i) worst[i] = std::max(worst[i], std::abs(g[i]));
    }
    for (int i = 0; i < chain.size(); ++i) {
      std::printf("%s joint %d: max |G| %.3f N m of %.1f\n", name.c_str(), i + 1, worst[i],
                  chain.limits[i].torque);
      EXPECT_LT(worst[i], 0.5 * chain.limits[i].torque + 0.05) << name << " joint " << i + 1;
    }
  }
}

// ---------------------------------------------------------------------------
// Validation names the field, the value and what is accepted.

std::string ErrorOf(const SerialChain& chain) {
  try {
    Validate(chain);
  } catch (const systems::ConfigurationError& e) {
    return e.field() + " | " + e.value() + " | " + e.accepted();
  }
  return "accepted";
}

TEST(ChainValidation, NamesTheFieldTheValueAndWhatIsAccepted) {
  const SerialChain good = Planar3Chain();
  EXPECT_EQ(ErrorOf(good), "accepted");
  SerialChain c = good;
  c.links[1].mass = -1.0;
  EXPECT_EQ(ErrorOf(c), "links[1].mass | -1 | >= 0 (kg)");
  c = good;
  c.joints[2].axis = {0.0, 0.0, 2.0};
  EXPECT_EQ(ErrorOf(c), "joints[2].axis | [0, 0, 2] | a unit vector (to 1e-9)");
  c = good;
  c.links[0].inertia = Eigen::Vector3d(1.0, 0.1, 0.1).asDiagonal();
  EXPECT_NE(ErrorOf(c).find("links[0].inertia"), std::string::npos) << ErrorOf(c);
  EXPECT_NE(ErrorOf(c).find("each at most the sum of the other two"), std::string::npos);
  c = good;
  c.limits[2].torque = 0.0;
  EXPECT_EQ(ErrorOf(c), "limits[2].torque | 0 | > 0 (N m)");
  c = good;
  c.limits.pop_back();
  EXPECT_EQ(ErrorOf(c), "limits | 2 | one set of limits per joint (3)");
  c = good;
  c.joints[1].orientation(0, 1) = 0.5;
  EXPECT_NE(ErrorOf(c).find("joints[1].orientation"), std::string::npos);
  c = good;
  c.gravity[1] = std::nan("");
  EXPECT_EQ(ErrorOf(c), "gravity | [0, nan, 0] | finite numbers");
  SerialChain empty;
  EXPECT_EQ(ErrorOf(empty), "joints | 0 | 1 to 8 joints");
  // A last link with no mass and no inertia cannot be accelerated.
  c = good;
  c.links[2].mass = 0.0;
  c.links[2].inertia.setZero();
  EXPECT_NE(ErrorOf(c).find("is singular"), std::string::npos) << ErrorOf(c);
  // ... unless its joint has an armature: the rotor is accelerated with it.
  c.joints[2].armature = 0.01;
  EXPECT_EQ(ErrorOf(c), "accepted");
  c = good;
  c.joints[1].armature = -0.5;
  EXPECT_EQ(ErrorOf(c), "joints[1].armature | -0.5 | >= 0 (kg m^2)");
  c.joints[1].armature = INFINITY;
  EXPECT_EQ(ErrorOf(c), "joints[1].armature | inf | a finite number");
}

}  // namespace
}  // namespace armguard::multibody
