#pragma once
/// @file
/// Random serial chains for the tests: random joint placements and axes (or
/// DH tables), links that are valid rigid bodies, gravity and payload, and
/// random states within wide ranges. Shared by the dynamics, interval and
/// Simbody tests so that every oracle sees the same kind of arm.

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "armguard/multibody/serial_chain.h"

namespace armguard::testing {

/// A uniformly random rotation (from a random unit quaternion).
inline Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  return q.toRotationMatrix();
}

/// A random unit vector.
inline Eigen::Vector3d RandomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
  return v.normalized();
}

/// A random rigid body's central inertia: principal moments that obey the
/// triangle inequalities (built from a random mass distribution's second
/// moments, so every one is a body's), turned by a random rotation.
inline Eigen::Matrix3d RandomCentralInertia(std::mt19937_64& rng, double mass, double size) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Second moments of the mass along the principal axes, s_k >= 0; the
  // moments are I_x = s_y + s_z and so on.
  const auto second_moment = [&] {
    const double extent = size * unit(rng);
    return mass * extent * extent;
  };
  const double sx = second_moment(), sy = second_moment(), sz = second_moment();
  const Eigen::Matrix3d r = RandomRotation(rng);
  return r * Eigen::Vector3d(sy + sz, sx + sz, sx + sy).asDiagonal() * r.transpose();
}

/// A random chain of `joints` joints: each joint placed up to 0.5 m from
/// the previous one with a random orientation and axis (a coordinate axis
/// in a third of the joints, as real arms have), link masses 0.1-5 kg,
/// centres of mass within 0.3 m, gravity of random direction and 0-9.81
/// m/s^2, tool point within 0.2 m, payload 0-3 kg, limits +-3 rad.
/// An armature of up to 1 kg m^2 on about half the joints (drawn after
/// everything else, so that the rest of a chain is what it was before
/// armatures were drawn).
inline void AddRandomArmature(std::mt19937_64& rng, multibody::SerialChain* chain) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (multibody::ChainJoint& joint : chain->joints) {
    const double draw = unit(rng);
    joint.armature = draw < 0.5 ? 0.0 : 2.0 * (draw - 0.5);
  }
}

inline multibody::SerialChain RandomChain(std::mt19937_64& rng, int joints) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), centred(-1.0, 1.0);
  multibody::SerialChain chain;
  chain.name = "random";
  for (int i = 0; i < joints; ++i) {
    multibody::ChainJoint joint;
    joint.origin = 0.5 * Eigen::Vector3d(centred(rng), centred(rng), centred(rng));
    joint.orientation = RandomRotation(rng);
    if (unit(rng) < 1.0 / 3.0) {
      joint.axis = Eigen::Vector3d::Zero();
      joint.axis[static_cast<int>(3 * unit(rng)) % 3] = unit(rng) < 0.5 ? 1.0 : -1.0;
    } else {
      joint.axis = RandomUnitVector(rng);
    }
    chain.joints.push_back(joint);
    multibody::ChainLink link;
    link.mass = 0.1 + 4.9 * unit(rng);
    link.com = 0.3 * Eigen::Vector3d(centred(rng), centred(rng), centred(rng));
    link.inertia = RandomCentralInertia(rng, link.mass, 0.2);
    chain.links.push_back(link);
    chain.limits.push_back({-3.0, 3.0, 5.0, 100.0});
  }
  chain.tool = 0.2 * Eigen::Vector3d(centred(rng), centred(rng), centred(rng));
  chain.gravity = 9.81 * unit(rng) * RandomUnitVector(rng);
  chain.payload = 3.0 * unit(rng);
  AddRandomArmature(rng, &chain);
  return chain;
}

/// A random DH table of `joints` rows: a, d in [-0.5, 0.5] m, twists
/// multiples of pi/2 in half the rows (as tables have), offsets anywhere.
inline std::vector<multibody::DhRow> RandomDhTable(std::mt19937_64& rng, int joints) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), centred(-1.0, 1.0);
  std::vector<multibody::DhRow> rows;
  for (int i = 0; i < joints; ++i) {
    multibody::DhRow row;
    row.a = 0.5 * centred(rng);
    row.d = 0.5 * centred(rng);
    row.alpha = unit(rng) < 0.5 ? M_PI / 2 * std::floor(4 * unit(rng)) : M_PI * centred(rng);
    row.offset = M_PI * centred(rng);
    rows.push_back(row);
  }
  return rows;
}

/// Random links for a DH table (in the DH frames).
inline std::vector<multibody::ChainLink> RandomLinks(std::mt19937_64& rng, int joints) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), centred(-1.0, 1.0);
  std::vector<multibody::ChainLink> links;
  for (int i = 0; i < joints; ++i) {
    multibody::ChainLink link;
    link.mass = 0.1 + 4.9 * unit(rng);
    link.com = 0.3 * Eigen::Vector3d(centred(rng), centred(rng), centred(rng));
    link.inertia = RandomCentralInertia(rng, link.mass, 0.2);
    links.push_back(link);
  }
  return links;
}

/// A random arm as industrial arms are described: a standard DH table of
/// `joints` rows (RandomDhTable) with random links, random payload 0-3 kg,
/// gravity 9.81 m/s^2 along the base's -z, limits +-3 rad.
inline multibody::SerialChain RandomDhChain(std::mt19937_64& rng, int joints) {
  multibody::SerialChain chain =
      multibody::FromStandardDh(RandomDhTable(rng, joints), RandomLinks(rng, joints));
  chain.name = "random_dh";
  chain.gravity = {0.0, 0.0, -9.81};
  chain.payload = 3.0 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  chain.limits.assign(joints, {-3.0, 3.0, 5.0, 100.0});
  return chain;
}

}  // namespace armguard::testing
