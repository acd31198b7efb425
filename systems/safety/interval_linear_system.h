#pragma once
/// @file
/// An enclosure of the solutions of a linear system whose matrix and
/// right-hand side are intervals and affine in a parameter p,
/// {x : (A0 + p A1) x = b0 + p b1, A0 in [A0], ..., p in [p]}, for the
/// accelerations M(q) a = tau - C(q, v) v - G(q) over a box of states and
/// payloads (the N-joint controller-brake check, chain_controller_brake.h:
/// M and the bias are affine in the payload).
///
/// The method is the textbook one (A. Neumaier, "Interval Methods for
/// Systems of Equations", 1990, on linear systems): precondition with C, the inverse of A's
/// midpoint in doubles (any C is sound: it only has to make C A close to
/// the identity), so that every solution satisfies x = C b + (I - C A) x.
/// With beta = ||I - C [A]||_inf < 1, |x|_inf <= ||C [b]||_inf / (1 - beta),
/// a first box; interval Gauss-Seidel sweeps on (C [A]) x = C [b] then
/// narrow it. The preconditioned system is formed as C A0 + p (C A1) and
/// C b0 + p (C b1), p entering each entry once: formed from the interval
/// matrix A0 + p A1 it would carry p's width times |C|, which on an
/// ill-conditioned arm (planar3: cond(M) about 600, the payload most of
/// its inertia) leaves beta above 1 for payload ranges of 0.025 kg.
/// Outward rounding throughout (multibody/interval.h).

#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/interval.h"

namespace armguard::safety {

/// A system (A0 + p A1) x = b0 + p b1 (the first n rows and columns).
struct AffineLinearSystem {
  multibody::JointMatrix<multibody::Interval> a0{}, a1{};
  multibody::JointVector<multibody::Interval> b0{}, b1{};
  multibody::Interval p{0.0};
};

/// The inverse of the midpoint matrix mid A0 + mid p mid A1 in doubles
/// (Gauss-Jordan elimination with partial pivoting): the preconditioner.
/// False when a pivot vanishes.
bool InvertMidpoint(int n, const AffineLinearSystem& system,
                    multibody::JointMatrix<double>* inverse);

/// The solve of an already preconditioned system (C A) x = C b (C A near
/// the identity): beta and the first box, then the Gauss-Seidel sweeps.
/// False when beta >= 1. For a caller that forms C A and C b itself, with
/// its own dependencies kept (chain_controller_brake.cc). Does not allocate.
bool EnclosePreconditionedSolutions(int n, const multibody::JointMatrix<multibody::Interval>& ca,
                                    const multibody::JointVector<multibody::Interval>& cb,
                                    multibody::JointVector<multibody::Interval>* x);

/// Encloses the solutions of `system` in *x. False (x unset) when the
/// preconditioned matrix is not close enough to the identity (beta >= 1:
/// too wide, or near singular). Does not allocate.
bool EncloseLinearSolutions(int n, const AffineLinearSystem& system,
                            multibody::JointVector<multibody::Interval>* x);

}  // namespace armguard::safety
