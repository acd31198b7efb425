#include "armguard/cli/chain_campaign_arms.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/chain_model.h"

namespace armguard::cli {
namespace {

double R(double x) { return RunRandom::Round(x); }

// A standard normal deviate (Box-Muller on the run's own stream).
double Normal(RunRandom& rng) {
  const double u = 1.0 - rng.Unit();  // in (0, 1]
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * rng.Unit());
}

// A uniformly random rotation, from a random unit quaternion.
Eigen::Matrix3d RandomRotation(RunRandom& rng) {
  Eigen::Quaterniond q(Normal(rng), Normal(rng), Normal(rng), Normal(rng));
  q.normalize();
  return q.toRotationMatrix();
}

// A body's central inertia: the second moments of a mass distribution
// within `size` along random principal axes (so the triangle inequalities
// hold), turned at random.
Eigen::Matrix3d RandomCentralInertia(RunRandom& rng, double mass, double size) {
  const auto second_moment = [&] {
    const double extent = size * rng.Unit();
    return mass * extent * extent;
  };
  const double sx = second_moment(), sy = second_moment(), sz = second_moment();
  const Eigen::Matrix3d r = RandomRotation(rng);
  return r * Eigen::Vector3d(sy + sz, sx + sz, sx + sy).asDiagonal() * r.transpose();
}

multibody::SerialChain PlanarArm(RunRandom& rng, int joints) {
  std::vector<multibody::PlanarLink> links;
  for (int i = 0; i < joints; ++i) {
    multibody::PlanarLink link;
    link.length = R(rng.Uniform(0.2, 0.8));
    link.mass = R(rng.Uniform(0.5, 5.0));
    link.com = R(rng.Uniform(0.3, 0.7) * link.length);
    link.inertia = R(rng.Uniform(0.5, 1.5) * link.mass * link.length * link.length / 12.0);
    links.push_back(link);
  }
  return multibody::PlanarChain(links, rng.Chance(0.5) ? 9.81 : 0.0);
}

multibody::SerialChain SpatialArm(RunRandom& rng, int joints) {
  std::vector<multibody::DhRow> rows;
  std::vector<multibody::ChainLink> links;
  for (int i = 0; i < joints; ++i) {
    multibody::DhRow row;
    row.a = R(rng.Uniform(-0.4, 0.4));
    row.d = R(rng.Uniform(-0.4, 0.4));
    row.alpha = rng.Chance(0.7) ? std::numbers::pi / 2 * rng.Integer(-1, 2)
                                : R(rng.Uniform(-std::numbers::pi, std::numbers::pi));
    row.offset = R(rng.Uniform(-std::numbers::pi, std::numbers::pi));
    rows.push_back(row);
    multibody::ChainLink link;
    link.mass = R(rng.Uniform(0.3, 5.0));
    link.com = Eigen::Vector3d(R(rng.Uniform(-0.15, 0.15)), R(rng.Uniform(-0.15, 0.15)),
                               R(rng.Uniform(-0.15, 0.15)));
    link.inertia = RandomCentralInertia(rng, link.mass, 0.15);
    links.push_back(link);
  }
  multibody::SerialChain chain = multibody::FromModifiedDh(rows, links);
  chain.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  return chain;
}

// Limits as the file comment says; the torques from the arm's own gravity
// and inertia over random poses.
void DrawLimits(RunRandom& rng, double heaviest_payload, multibody::SerialChain* chain) {
  const int n = chain->size();
  chain->limits.assign(n, {});
  for (int i = 0; i < n; ++i) {
    const double centre = R(rng.Uniform(-0.3, 0.3)), half = R(rng.Uniform(1.5, 3.0));
    chain->limits[i] = {centre - half, centre + half, R(rng.Uniform(1.0, 4.0)), 1.0};
  }
  const multibody::ChainModel<double> arm =
      multibody::MakeChainModel<double>(multibody::MakeCanonicalChain(*chain), heaviest_payload);
  multibody::JointVector<double> gravity{}, inertia{};
  for (int k = 0; k < 200; ++k) {
    multibody::JointVector<double> q{};
    for (int i = 0; i < n; ++i) {
      q[i] = rng.Uniform(chain->limits[i].position_lower, chain->limits[i].position_upper);
    }
    const multibody::JointVector<double> g = multibody::Gravity(arm, q);
    const multibody::JointMatrix<double> m = multibody::MassMatrix(arm, q);
    for (int i = 0; i < n; ++i) {
      gravity[i] = std::max(gravity[i], std::fabs(g[i]));
      inertia[i] = std::max(inertia[i], m[i][i]);
    }
  }
  for (int i = 0; i < n; ++i) {
    chain->limits[i].torque =
        R(rng.Uniform(1.5, 3.0) * gravity[i] + rng.Uniform(3.0, 20.0) * inertia[i]);
  }
}

}  // namespace

const char* ToString(ChainCampaignArms arms) {
  switch (arms) {
    case ChainCampaignArms::kBase:
      return "base";
    case ChainCampaignArms::kPlanar:
      return "planar";
    case ChainCampaignArms::kSpatial:
      return "spatial";
  }
  return "?";
}

multibody::SerialChain DrawCampaignArm(RunRandom& rng, ChainCampaignArms kind,
                                       double heaviest_payload) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int joints = rng.Integer(2, 7);
    multibody::SerialChain chain =
        kind == ChainCampaignArms::kPlanar ? PlanarArm(rng, joints) : SpatialArm(rng, joints);
    chain.name = std::string(ToString(kind)) + std::to_string(joints);
    DrawLimits(rng, heaviest_payload, &chain);
    try {
      multibody::Validate(chain);
      return chain;
    } catch (const std::invalid_argument&) {
      // A pose where the mass matrix is singular (a link with no inertia
      // about an axis): draw another arm.
    }
  }
  throw std::logic_error("DrawCampaignArm: 100 arms in a row were refused");
}

}  // namespace armguard::cli
