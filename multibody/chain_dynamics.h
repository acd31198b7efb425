#pragma once
/// @file
/// Dynamics of a serial chain (chain_model.h), written once and templated on
/// two scalars: C of the model's mass properties and T of the state (double
/// for the controller and the analytic plant, multibody::Interval for the
/// guard, the MPFR oracle's Real in the tests). C is double except where an
/// interval payload is folded into the last link (MakeChainModel<Interval>):
/// the split forms (ChainSplitModel) keep the arm's constants in doubles, and
/// a double times an interval costs a fraction of an interval product.
///
///   M(q) q'' + C(q, q') q' + G(q) = tau                                 (1)
///
/// Inverse dynamics is the recursive Newton-Euler algorithm, M(q) the
/// composite-rigid-body algorithm (Featherstone, Rigid Body Dynamics
/// Algorithms, 2008, tables 5.1 and 6.2), both in each link's canonical
/// frame with its origin at the joint, so that every joint's motion
/// subspace is (e_z, 0). Gravity enters as an upward acceleration of the
/// base. Nothing allocates: the work arrays are std::arrays of
/// kMaxChainJoints entries, of which the first N are used.
///
/// Every function is linear in the links' mass properties, which is what
/// the ChainSplitModel overloads use: the kinematics are computed once and
/// the forces for the arm and for the unit payload from them.

#include <array>
#include <cmath>
#include <type_traits>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/chain_model.h"
#include "armguard/multibody/dual.h"

namespace armguard::multibody {

/// A per-joint vector; entries 0 .. N - 1 are used.
template <typename T>
using JointVector = std::array<T, kMaxChainJoints>;

/// An N x N matrix, row major: m[row][col]; rows and columns 0 .. N - 1 are used.
template <typename T>
using JointMatrix = std::array<std::array<T, kMaxChainJoints>, kMaxChainJoints>;

namespace internal {

template <typename T>
Vec3<T> Add(const Vec3<T>& a, const Vec3<T>& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}

/// a x b; either may be a vector of doubles (the fixed geometry).
template <typename A, typename B>
auto Cross(const Vec3<A>& a, const Vec3<B>& b) -> Vec3<decltype(a[0] * b[0])> {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

/// J x for a symmetric J.
template <typename C, typename T>
Vec3<T> Times(const Sym3<C>& j, const Vec3<T>& x) {
  return {j.xx * x[0] + j.xy * x[1] + j.xz * x[2], j.xy * x[0] + j.yy * x[1] + j.yz * x[2],
          j.xz * x[0] + j.yz * x[1] + j.zz * x[2]};
}

/// e x for an entry e of a fixed rotation. For intervals (and the other
/// non-double scalars) x or -x for e = +-1, exactly: the canonical
/// rotations of DH tables are signed permutations, whose products by +-1
/// would otherwise each cost an interval product and an outward step. For
/// doubles the product itself, which is as exact and costs less than the
/// branches.
template <typename T>
T TimesEntry(double e, const T& x) {
  if constexpr (!std::is_same_v<T, double>) {
    if (e == 1.0) return x;
    if (e == -1.0) return -x;
  }
  return e * x;
}

/// E x for the fixed rotation E of `frame` (the child's vector in the
/// parent's coordinates). Exact zeros of E are skipped (nothing to add),
/// and the canonical rotations of DH tables are mostly zeros.
template <typename T>
Vec3<T> FixedToParent(const ChainFrame& frame, const Vec3<T>& x) {
  if (frame.identity_rotation) return x;
  Vec3<T> out{T(0.0), T(0.0), T(0.0)};
  for (int r = 0; r < 3; ++r) {
    bool first = true;
    for (int c = 0; c < 3; ++c) {
      const double e = frame.rotation[3 * r + c];
      if (e == 0.0) continue;
      out[r] = first ? TimesEntry(e, x[c]) : out[r] + TimesEntry(e, x[c]);
      first = false;
    }
  }
  return out;
}

/// E^T x (the parent's vector in the child's fixed coordinates).
template <typename T>
Vec3<T> FixedToChild(const ChainFrame& frame, const Vec3<T>& x) {
  if (frame.identity_rotation) return x;
  Vec3<T> out{T(0.0), T(0.0), T(0.0)};
  for (int r = 0; r < 3; ++r) {
    bool first = true;
    for (int c = 0; c < 3; ++c) {
      const double e = frame.rotation[3 * c + r];
      if (e == 0.0) continue;
      out[r] = first ? TimesEntry(e, x[c]) : out[r] + TimesEntry(e, x[c]);
      first = false;
    }
  }
  return out;
}

/// Rz(q) x, with c = cos q, s = sin q.
template <typename T>
Vec3<T> TurnToParent(const T& c, const T& s, const Vec3<T>& x) {
  return {c * x[0] - s * x[1], s * x[0] + c * x[1], x[2]};
}

/// Rz(q)^T x.
template <typename T>
Vec3<T> TurnToChild(const T& c, const T& s, const Vec3<T>& x) {
  return {c * x[0] + s * x[1], c * x[1] - s * x[0], x[2]};
}

/// The joints' cosines and sines.
template <typename T>
struct JointAngles {
  JointVector<T> c, s;
};

template <typename T>
JointAngles<T> AnglesOf(int joints, const JointVector<T>& q) {
  JointAngles<T> angles;
  for (int i = 0; i < joints; ++i) SinCosOf(q[i], &angles.s[i], &angles.c[i]);
  return angles;
}

/// The motion of every link in its own canonical frame: angular velocity
/// w, angular acceleration dw, and the linear acceleration a of its origin
/// (gravity included as the base's upward acceleration when asked).
template <typename T>
struct ChainMotion {
  std::array<Vec3<T>, kMaxChainJoints> w, dw, a;
};

/// The forward pass of the recursive Newton-Euler algorithm (Featherstone
/// table 5.1, with the motion subspace e_z in every frame).
template <typename C, typename T>
ChainMotion<T> ForwardPass(const ChainModel<C>& model, const JointAngles<T>& angles,
                           const JointVector<T>& v, const JointVector<T>& a, bool with_velocity,
                           bool with_gravity) {
  ChainMotion<T> motion;
  const T zero(0.0);
  Vec3<T> w_parent{zero, zero, zero}, dw_parent{zero, zero, zero};
  Vec3<T> a_parent{zero, zero, zero};
  if (with_gravity) {
    for (int k = 0; k < 3; ++k) a_parent[k] = T(-model.gravity[k]);
  }
  for (int i = 0; i < model.joints; ++i) {
    const ChainFrame& frame = model.frames[i];
    const T& c = angles.c[i];
    const T& s = angles.s[i];
    // The origin's acceleration, carried from the parent's origin to p_i.
    Vec3<T> a_origin = a_parent;
    if (i > 0) {  // the base neither turns nor spins
      a_origin = Add(a_origin, Cross(dw_parent, frame.origin));
      if (with_velocity) a_origin = Add(a_origin, Cross(w_parent, Cross(w_parent, frame.origin)));
    }
    motion.a[i] = TurnToChild(c, s, FixedToChild(frame, a_origin));
    const Vec3<T> w_inherited = TurnToChild(c, s, FixedToChild(frame, w_parent));
    const Vec3<T> dw_inherited = TurnToChild(c, s, FixedToChild(frame, dw_parent));
    if (with_velocity) {
      motion.w[i] = {w_inherited[0], w_inherited[1], w_inherited[2] + v[i]};
      // dw = dw_inherited + a_i e_z + w_inherited x (v_i e_z).
      motion.dw[i] = {dw_inherited[0] + w_inherited[1] * v[i],
                      dw_inherited[1] - w_inherited[0] * v[i], dw_inherited[2] + a[i]};
    } else {
      motion.w[i] = {zero, zero, zero};
      motion.dw[i] = {dw_inherited[0], dw_inherited[1], dw_inherited[2] + a[i]};
    }
    w_parent = motion.w[i];
    dw_parent = motion.dw[i];
    a_parent = motion.a[i];
  }
  return motion;
}

/// The backward pass for the mass properties of `model`: the torque each
/// joint transmits (Featherstone table 5.1). With the origin at the joint,
/// link i's inertial force and moment about its origin are
///   f = m a + dw x h + w x (w x h),   n = J dw + w x (J w) + h x a.
template <typename C, typename T>
JointVector<T> BackwardPass(const ChainModel<C>& model, const JointAngles<T>& angles,
                            const ChainMotion<T>& motion, bool with_velocity) {
  JointVector<T> tau{};
  const T zero(0.0);
  Vec3<T> f_child{zero, zero, zero}, n_child{zero, zero, zero};
  bool child_loaded = false;
  for (int i = model.joints - 1; i >= 0; --i) {
    const ChainInertia<C>& link = model.links[i];
    Vec3<T> f{zero, zero, zero}, n{zero, zero, zero};
    bool loaded = false;
    if (link.present) {
      const Vec3<T>& w = motion.w[i];
      const Vec3<T>& dw = motion.dw[i];
      const Vec3<T>& a = motion.a[i];
      const Vec3<C>& h = link.first_moment;
      f = {link.mass * a[0], link.mass * a[1], link.mass * a[2]};
      f = Add(f, Cross(dw, h));
      n = Add(Times(link.rotational, dw), Cross(h, a));
      if (with_velocity) {
        f = Add(f, Cross(w, Cross(w, h)));
        n = Add(n, Cross(w, Times(link.rotational, w)));
      }
      loaded = true;
    }
    if (child_loaded) {
      const ChainFrame& child = model.frames[i + 1];
      const Vec3<T> f_here =
          FixedToParent(child, TurnToParent(angles.c[i + 1], angles.s[i + 1], f_child));
      const Vec3<T> n_here =
          FixedToParent(child, TurnToParent(angles.c[i + 1], angles.s[i + 1], n_child));
      f = loaded ? Add(f, f_here) : f_here;
      n = loaded ? Add(Add(n, n_here), Cross(child.origin, f_here))
                 : Add(n_here, Cross(child.origin, f_here));
      loaded = true;
    }
    tau[i] = loaded ? n[2] : zero;
    f_child = f;
    n_child = n;
    child_loaded = loaded;
  }
  return tau;
}

/// tau_i += I_a,i a_i for each joint with an armature (serial_chain.h,
/// ChainJoint::armature): the rotor turns with the joint, so it adds to the
/// joint's diagonal of M(q) and to nothing else. Joints without one are
/// left as they are (an interval times 0 would widen).
template <typename C, typename T>
void AddArmature(const ChainModel<C>& model, const JointVector<T>& a, JointVector<T>* tau) {
  for (int i = 0; i < model.joints; ++i) {
    if (model.armature[i] != 0.0) (*tau)[i] = (*tau)[i] + model.armature[i] * a[i];
  }
}

template <typename T>
JointVector<T> Combine(int joints, const T& payload, const JointVector<T>& base,
                       const JointVector<T>& per_kg) {
  JointVector<T> out{};
  for (int i = 0; i < joints; ++i) out[i] = base[i] + payload * per_kg[i];
  return out;
}

/// R J R^T for R = Rz(q) (c = cos q, s = sin q) and a symmetric J.
template <typename T>
Sym3<T> TurnInertiaToParent(const T& c, const T& s, const Sym3<T>& j) {
  const T cc = Square(c), ss = Square(s), cs = c * s;
  return {cc * j.xx - 2.0 * cs * j.xy + ss * j.yy,
          ss * j.xx + 2.0 * cs * j.xy + cc * j.yy,
          j.zz,
          cs * (j.xx - j.yy) + (cc - ss) * j.xy,
          s * j.xz + c * j.yz,
          c * j.xz - s * j.yz};
}

/// E J E^T for the fixed rotation of `frame`.
template <typename T>
Sym3<T> FixedInertiaToParent(const ChainFrame& frame, const Sym3<T>& j) {
  if (frame.identity_rotation) return j;
  // Columns of J, each carried to the parent, give E J; then (E J) E^T row by row.
  const Vec3<T> c0 = FixedToParent(frame, Vec3<T>{j.xx, j.xy, j.xz});
  const Vec3<T> c1 = FixedToParent(frame, Vec3<T>{j.xy, j.yy, j.yz});
  const Vec3<T> c2 = FixedToParent(frame, Vec3<T>{j.xz, j.yz, j.zz});
  // Row r of E J is (c0[r], c1[r], c2[r]); (E J E^T)(r, k) = row r . (row k of E).
  const auto entry = [&](int r, int k) {
    return FixedToParent(frame, Vec3<T>{c0[r], c1[r], c2[r]})[k];
  };
  return {entry(0, 0), entry(1, 1), entry(2, 2), entry(0, 1), entry(1, 2), entry(0, 2)};
}

/// The composite inertia of link i and everything outboard of it, shifted
/// to the parent's origin and axes (parallel-axis theorem with the first
/// moment: for a body of mass m, first moment h and inertia J about a point
/// at p, J about the origin is J + m (|p|^2 I - p p^T) + 2 (p . h) I - p h^T - h p^T).
template <typename T>
ChainInertia<T> ShiftToParent(const ChainFrame& frame, const T& c, const T& s,
                              const ChainInertia<T>& in) {
  ChainInertia<T> out;
  out.mass = in.mass;
  const Vec3<T> h = FixedToParent(frame, TurnToParent(c, s, in.first_moment));
  const Sym3<T> j = FixedInertiaToParent(frame, TurnInertiaToParent(c, s, in.rotational));
  const Vec3<double>& p = frame.origin;
  const double pp = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
  const T ph = p[0] * h[0] + p[1] * h[1] + p[2] * h[2];
  const T diagonal = pp * in.mass + 2.0 * ph;
  out.first_moment = {h[0] + p[0] * in.mass, h[1] + p[1] * in.mass, h[2] + p[2] * in.mass};
  out.rotational = {j.xx + diagonal - (p[0] * p[0] * in.mass + 2.0 * p[0] * h[0]),
                    j.yy + diagonal - (p[1] * p[1] * in.mass + 2.0 * p[1] * h[1]),
                    j.zz + diagonal - (p[2] * p[2] * in.mass + 2.0 * p[2] * h[2]),
                    j.xy - (p[0] * p[1] * in.mass + p[0] * h[1] + h[0] * p[1]),
                    j.yz - (p[1] * p[2] * in.mass + p[1] * h[2] + h[1] * p[2]),
                    j.xz - (p[0] * p[2] * in.mass + p[0] * h[2] + h[0] * p[2])};
  out.present = in.present;
  return out;
}

/// A link's mass properties in the scalar of the state (for the composite
/// inertias, which depend on q).
template <typename T, typename C>
ChainInertia<T> Lift(const ChainInertia<C>& in) {
  ChainInertia<T> out;
  out.mass = T(in.mass);
  for (int k = 0; k < 3; ++k) out.first_moment[k] = T(in.first_moment[k]);
  out.rotational = {T(in.rotational.xx), T(in.rotational.yy), T(in.rotational.zz),
                    T(in.rotational.xy), T(in.rotational.yz), T(in.rotational.xz)};
  out.present = in.present;
  return out;
}

template <typename T>
ChainInertia<T> Sum(const ChainInertia<T>& a, const ChainInertia<T>& b) {
  if (!a.present) return b;
  if (!b.present) return a;
  ChainInertia<T> out;
  out.mass = a.mass + b.mass;
  out.first_moment = Add(a.first_moment, b.first_moment);
  out.rotational = {a.rotational.xx + b.rotational.xx, a.rotational.yy + b.rotational.yy,
                    a.rotational.zz + b.rotational.zz, a.rotational.xy + b.rotational.xy,
                    a.rotational.yz + b.rotational.yz, a.rotational.xz + b.rotational.xz};
  out.present = true;
  return out;
}

/// The composite-rigid-body algorithm (Featherstone table 6.2): the
/// composite inertia of each subtree about its joint gives the force
/// (n, f) = (J_c e_z, e_z x h_c) a unit rate of joint i needs; carried
/// inboard, its z moment at joint j is M(j, i). Each joint's armature adds
/// to M(i, i).
template <typename C, typename T>
JointMatrix<T> CompositeRigidBody(const ChainModel<C>& model, const JointAngles<T>& angles) {
  JointMatrix<T> mass{};
  const T zero(0.0);
  ChainInertia<T> composite;
  composite.present = false;
  for (int i = model.joints - 1; i >= 0; --i) {
    composite = Sum(Lift<T>(model.links[i]), composite);
    if (!composite.present) {
      for (int j = 0; j <= i; ++j) mass[i][j] = mass[j][i] = zero;
      if (model.armature[i] != 0.0) mass[i][i] = T(model.armature[i]);
    } else {
      Vec3<T> n{composite.rotational.xz, composite.rotational.yz, composite.rotational.zz};
      Vec3<T> f{-composite.first_moment[1], composite.first_moment[0], zero};
      mass[i][i] = model.armature[i] != 0.0 ? n[2] + model.armature[i] : n[2];
      for (int j = i - 1; j >= 0; --j) {
        const ChainFrame& frame = model.frames[j + 1];
        f = FixedToParent(frame, TurnToParent(angles.c[j + 1], angles.s[j + 1], f));
        n = Add(FixedToParent(frame, TurnToParent(angles.c[j + 1], angles.s[j + 1], n)),
                Cross(frame.origin, f));
        mass[j][i] = mass[i][j] = n[2];
      }
    }
    if (i > 0 && composite.present) {
      composite = ShiftToParent(model.frames[i], angles.c[i], angles.s[i], composite);
    }
  }
  return mass;
}

}  // namespace internal

/// tau = M(q) a + C(q, q') q' + G(q), equation (1), by recursive
/// Newton-Euler.
template <typename C, typename T>
JointVector<T> InverseDynamics(const ChainModel<C>& model, const JointVector<T>& q,
                               const JointVector<T>& v, const JointVector<T>& a) {
  const internal::JointAngles<T> angles = internal::AnglesOf(model.joints, q);
  const auto motion = internal::ForwardPass(model, angles, v, a, true, true);
  JointVector<T> tau = internal::BackwardPass(model, angles, motion, true);
  internal::AddArmature(model, a, &tau);
  return tau;
}

/// C(q, q') q' + G(q), the torque at zero acceleration.
template <typename C, typename T>
JointVector<T> BiasTorque(const ChainModel<C>& model, const JointVector<T>& q,
                          const JointVector<T>& v) {
  JointVector<T> zero{};
  zero.fill(T(0.0));
  return InverseDynamics(model, q, v, zero);
}

/// C(q, q') q', the Coriolis and centrifugal torques (gravity left out of
/// the forward pass, not subtracted).
template <typename C, typename T>
JointVector<T> CoriolisTimesVelocity(const ChainModel<C>& model, const JointVector<T>& q,
                                     const JointVector<T>& v) {
  JointVector<T> zero{};
  zero.fill(T(0.0));
  const internal::JointAngles<T> angles = internal::AnglesOf(model.joints, q);
  const auto motion = internal::ForwardPass(model, angles, v, zero, true, false);
  return internal::BackwardPass(model, angles, motion, true);
}

/// G(q), the gravity torques.
template <typename C, typename T>
JointVector<T> Gravity(const ChainModel<C>& model, const JointVector<T>& q) {
  JointVector<T> zero{};
  zero.fill(T(0.0));
  const internal::JointAngles<T> angles = internal::AnglesOf(model.joints, q);
  const auto motion = internal::ForwardPass(model, angles, zero, zero, false, true);
  return internal::BackwardPass(model, angles, motion, false);
}

/// M(q), by the composite-rigid-body algorithm.
template <typename C, typename T>
JointMatrix<T> MassMatrix(const ChainModel<C>& model, const JointVector<T>& q) {
  return internal::CompositeRigidBody(model, internal::AnglesOf(model.joints, q));
}

/// tau = tau_base + m_p tau_per_kg: the kinematics once, the forces of the
/// arm and of the unit payload from them.
template <typename T>
JointVector<T> InverseDynamics(const ChainSplitModel<T>& model, const JointVector<T>& q,
                               const JointVector<T>& v, const JointVector<T>& a) {
  const int n = model.base.joints;
  const internal::JointAngles<T> angles = internal::AnglesOf(n, q);
  const auto motion = internal::ForwardPass(model.base, angles, v, a, true, true);
  JointVector<T> tau =
      internal::Combine(n, model.payload, internal::BackwardPass(model.base, angles, motion, true),
                        internal::BackwardPass(model.per_kg, angles, motion, true));
  internal::AddArmature(model.base, a, &tau);  // the payload adds no armature
  return tau;
}

/// The two parts of tau at a point state, tau = base + m per_kg for a
/// payload of m kg at the tool: the kinematics once, then the arm's forces
/// (armature included) and the unit payload's. What a torque at several
/// payloads costs little more than at one (the guard's screens evaluate
/// both ends of the payload interval).
template <typename T>
struct SplitTorque {
  JointVector<T> base, per_kg;
};
template <typename T>
SplitTorque<T> SplitInverseDynamics(const CanonicalChain& chain, const JointVector<T>& q,
                                    const JointVector<T>& v, const JointVector<T>& a) {
  const internal::JointAngles<T> angles = internal::AnglesOf(chain.base.joints, q);
  const auto motion = internal::ForwardPass(chain.base, angles, v, a, true, true);
  SplitTorque<T> tau{internal::BackwardPass(chain.base, angles, motion, true),
                     internal::BackwardPass(chain.per_kg, angles, motion, true)};
  internal::AddArmature(chain.base, a, &tau.base);  // the payload adds no armature
  return tau;
}

/// G(q) = G_base + m_p G_per_kg.
template <typename T>
JointVector<T> Gravity(const ChainSplitModel<T>& model, const JointVector<T>& q) {
  const int n = model.base.joints;
  JointVector<T> zero{};
  zero.fill(T(0.0));
  const internal::JointAngles<T> angles = internal::AnglesOf(n, q);
  const auto motion = internal::ForwardPass(model.base, angles, zero, zero, false, true);
  return internal::Combine(n, model.payload,
                           internal::BackwardPass(model.base, angles, motion, false),
                           internal::BackwardPass(model.per_kg, angles, motion, false));
}

/// M(q) = M_base(q) + m_p M_per_kg(q).
template <typename T>
JointMatrix<T> MassMatrix(const ChainSplitModel<T>& model, const JointVector<T>& q) {
  const int n = model.base.joints;
  const internal::JointAngles<T> angles = internal::AnglesOf(n, q);
  const JointMatrix<T> base = internal::CompositeRigidBody(model.base, angles);
  const JointMatrix<T> per_kg = internal::CompositeRigidBody(model.per_kg, angles);
  JointMatrix<T> mass{};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) mass[i][j] = base[i][j] + model.payload * per_kg[i][j];
  }
  return mass;
}

/// The two parts of M(q), M = base + m per_kg for a payload of m kg at
/// the tool: the joint angles' sines and cosines once for both.
template <typename T>
struct SplitMass {
  JointMatrix<T> base, per_kg;
};
template <typename T>
SplitMass<T> SplitMassMatrix(const CanonicalChain& chain, const JointVector<T>& q) {
  const internal::JointAngles<T> angles = internal::AnglesOf(chain.base.joints, q);
  return {internal::CompositeRigidBody(chain.base, angles),
          internal::CompositeRigidBody(chain.per_kg, angles)};
}

/// The tool point in the base frame (forward kinematics).
template <typename C, typename T>
Vec3<T> ToolPosition(const ChainModel<C>& model, const JointVector<T>& q) {
  const internal::JointAngles<T> angles = internal::AnglesOf(model.joints, q);
  Vec3<T> point{T(model.tool[0]), T(model.tool[1]), T(model.tool[2])};
  for (int i = model.joints - 1; i >= 0; --i) {
    const ChainFrame& frame = model.frames[i];
    point = internal::FixedToParent(frame, internal::TurnToParent(angles.c[i], angles.s[i], point));
    point = {point[0] + frame.origin[0], point[1] + frame.origin[1], point[2] + frame.origin[2]};
  }
  return point;
}

/// q'' = M(q)^-1 (tau - C(q, q') q' - G(q)), by a Cholesky factorisation
/// (M is symmetric positive definite), without allocation. For doubles.
JointVector<double> ForwardDynamics(const ChainModel<double>& model, const JointVector<double>& q,
                                    const JointVector<double>& v, const JointVector<double>& tau);

}  // namespace armguard::multibody
