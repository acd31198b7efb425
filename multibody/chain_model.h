#pragma once
/// @file
/// ChainModel<C>: the canonical form of a SerialChain that the dynamics
/// (chain_dynamics.h) run on, templated on the scalar of its mass properties
/// (double, or multibody::Interval when an interval payload is folded in),
/// with the payload in forms linear in its mass (docs/multibody.md, "Serial
/// chains").
///
/// Canonical form. Every joint turns about the z axis of its own frame: a
/// joint whose axis a is not z gets its frame turned by a fixed rotation
/// R_a with R_a e_z = a (a signed permutation when a is a coordinate axis,
/// so exact), and the rotation is folded into the fixed transform before
/// it and into the link's mass properties. Then the rotation of link i in
/// link i - 1 is E_i Rz(q_i) and its origin p_i, with E_i and p_i doubles.
/// Each link's mass properties are its mass m, first moment h = m c and
/// rotational inertia J about its frame's origin (the joint), the form in
/// which the Newton-Euler equations and the composite inertias are linear
/// (Featherstone, Rigid Body Dynamics Algorithms, 2008, section 2.13).
///
/// The doubles of the canonical form are computed once from the
/// description and are the arm from then on: SimbodyChain builds its model
/// from the description on its own, and the tests compare the two.
///
/// Payload. A point mass m_p at the tool point t adds m_p (1, t,
/// |t|^2 I - t t^T) to the last link; inverse dynamics and M(q) are linear
/// in the mass properties, so tau = tau_base + m_p tau_per_kg
/// (ChainSplitModel), which uses an interval payload once per result.

#include <array>

#include "armguard/multibody/serial_chain.h"

namespace armguard::multibody {

/// A 3-vector of scalar T.
template <typename T>
using Vec3 = std::array<T, 3>;

/// A symmetric 3x3 matrix of scalar T: xx, yy, zz, xy, yz, xz.
template <typename T>
struct Sym3 {
  T xx, yy, zz, xy, yz, xz;  ///< the six distinct entries
};

/// One link's mass properties about its frame's origin, in its frame.
template <typename T>
struct ChainInertia {
  T mass;                ///< m, kg
  Vec3<T> first_moment;  ///< h = m c, kg m
  Sym3<T> rotational;    ///< J about the origin, kg m^2
  bool present = true;   ///< false for a link with no mass and no inertia (skipped)
};

/// The fixed placement of a joint's canonical frame in the previous link's.
struct ChainFrame {
  /// E, row major: the canonical joint frame's axes (columns) in the
  /// previous link's canonical frame.
  std::array<double, 9> rotation{};
  Vec3<double> origin{};  ///< p, m
  /// True when E is the identity (skips the multiplications).
  bool identity_rotation = false;
};

/// The canonical chain, for scalar T (the inertias; the geometry is double).
template <typename T>
struct ChainModel {
  int joints = 0;                                        ///< N
  std::array<ChainFrame, kMaxChainJoints> frames{};      ///< per joint
  std::array<ChainInertia<T>, kMaxChainJoints> links{};  ///< per link
  Vec3<double> gravity{};                                ///< in the base frame, m/s^2
  Vec3<double> tool{};                                   ///< in the last link's canonical frame, m
  /// Per joint, kg m^2, added to M(q)'s diagonal (serial_chain.h,
  /// ChainJoint::armature); zero in a split model's per_kg part.
  std::array<double, kMaxChainJoints> armature{};
};

/// The chain split by payload: model(m_p) = base + m_p per_kg. `per_kg`
/// has the unit point mass at the tool point on its last link and nothing
/// elsewhere; it is not an arm by itself.
template <typename T>
struct ChainSplitModel {
  ChainModel<double> base;    ///< the arm without payload
  ChainModel<double> per_kg;  ///< what one kg at the tool point adds
  T payload;                  ///< the payload mass (range), kg
};

/// The canonical form in doubles (the arm without payload, and the unit
/// point mass at the tool), from a validated chain. Validates `chain`.
struct CanonicalChain {
  ChainModel<double> base;    ///< links as described, no payload
  ChainModel<double> per_kg;  ///< the unit payload alone
};
CanonicalChain MakeCanonicalChain(const SerialChain& chain);

namespace internal {

template <typename T>
ChainModel<T> ConvertModel(const ChainModel<double>& model) {
  ChainModel<T> out;
  out.joints = model.joints;
  out.frames = model.frames;
  out.gravity = model.gravity;
  out.tool = model.tool;
  out.armature = model.armature;
  for (int i = 0; i < model.joints; ++i) {
    const ChainInertia<double>& in = model.links[i];
    ChainInertia<T>& link = out.links[i];
    link.mass = T(in.mass);
    for (int k = 0; k < 3; ++k) link.first_moment[k] = T(in.first_moment[k]);
    link.rotational = {T(in.rotational.xx), T(in.rotational.yy), T(in.rotational.zz),
                       T(in.rotational.xy), T(in.rotational.yz), T(in.rotational.xz)};
    link.present = in.present;
  }
  return out;
}

}  // namespace internal

/// The chain carrying `payload` (a double, or an Interval for a payload
/// known only to lie in a range), the payload folded into the last link's
/// mass properties as base + payload per_kg.
template <typename T>
ChainModel<T> MakeChainModel(const CanonicalChain& canonical, const T& payload) {
  ChainModel<T> model = internal::ConvertModel<T>(canonical.base);
  const int last = model.joints - 1;
  const ChainInertia<double>& unit = canonical.per_kg.links[last];
  ChainInertia<T>& link = model.links[last];
  link.mass = link.mass + payload * unit.mass;
  for (int k = 0; k < 3; ++k) {
    link.first_moment[k] = link.first_moment[k] + payload * unit.first_moment[k];
  }
  Sym3<T>& j = link.rotational;
  const Sym3<double>& u = unit.rotational;
  j = {j.xx + payload * u.xx, j.yy + payload * u.yy, j.zz + payload * u.zz,
       j.xy + payload * u.xy, j.yz + payload * u.yz, j.xz + payload * u.xz};
  link.present = true;
  return model;
}

/// The same from the description (the chain's own payload field is
/// ignored). Validates `chain`.
template <typename T>
ChainModel<T> MakeChainModel(const SerialChain& chain, const T& payload) {
  return MakeChainModel<T>(MakeCanonicalChain(chain), payload);
}

/// The split model carrying `payload`.
template <typename T>
ChainSplitModel<T> MakeChainSplitModel(const CanonicalChain& canonical, const T& payload) {
  return {canonical.base, canonical.per_kg, payload};
}

/// The same from the description (the chain's own payload field is
/// ignored). Validates `chain`.
template <typename T>
ChainSplitModel<T> MakeChainSplitModel(const SerialChain& chain, const T& payload) {
  return MakeChainSplitModel<T>(MakeCanonicalChain(chain), payload);
}

}  // namespace armguard::multibody
