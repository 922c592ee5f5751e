#pragma once
/// @file model/so3_sdc.hpp
/// An SDC pair of the rigid body's attitude error dynamics on SO(3), with no Euler angle in it
/// (beyond the paper; derivation in docs/so3_sdre.md).
///
/// Errors (Lee, Leok & McClamroch 2010): e_R = 1/2 vee(R_d^T R - R^T R_d), e_Omega = Omega -
/// w, w = R^T R_d Omega_d. With Rdot = R hat(Omega), R_ddot = R_d hat(Omega_d) and
/// J Omegadot = tau - Omega x J Omega:
///   de_R/dt     = E e_Omega,  E = 1/2 (tr(R^T R_d) I - R^T R_d)
///   de_Omega/dt = -(J^-1 hat(Omega) J + hat(w)) e_Omega + J^-1 (tau - tau_ff)
///   tau_ff      = Omega x J w + J R^T R_d Omegadot_d
/// so with the feedback torque u = tau - tau_ff the pair on e = [e_R; e_Omega] is
///   A = [[0, E], [0, -(J^-1 hat(Omega) J + hat(w))]],  B = [0; J^-1],
/// exact (A e + B u is the error dynamics, not an approximation of it).

#include <vpflip/model/sdc.hpp>
#include <vpflip/types.hpp>

namespace vpflip {

/// The attitude, rates and desired motion the pair is evaluated at, in the scalar S.
template <class S>
struct So3ErrorPointT {
  Mat3T<S> R = Mat3T<S>::Identity();       ///< attitude, body to inertial [-]
  Mat3T<S> R_d = Mat3T<S>::Identity();     ///< desired attitude [-]
  Vec3T<S> Omega = Vec3T<S>::Zero();       ///< body rate [rad/s]
  Vec3T<S> Omega_d = Vec3T<S>::Zero();     ///< desired body rate (of R_d) [rad/s]
  Vec3T<S> Omega_d_dot = Vec3T<S>::Zero(); ///< its derivative [rad/s^2]
};
using So3ErrorPoint = So3ErrorPointT<double>;

// The functions below are instantiated for float and double (so3_sdc.cpp); S is deduced from
// the arguments, which must be plain matrices of S.

/// E(R, R_d) = 1/2 (tr(R^T R_d) I - R^T R_d): de_R/dt = E e_Omega [-]. Its singular values
/// are |cos a| (along the error's axis) and |cos(a / 2)| (twice) for an error of angle a: rank 2
/// at a = pi / 2, rank 1 at a = pi.
template <class S>
Mat3T<S> lee_error_kinematics(const Mat3T<S>& R, const Mat3T<S>& R_d);

/// The pair (A, B) above at `p` for the principal inertia `inertia` [kg m^2].
template <class S>
SDCPairT<S> so3_attitude_sdc(const Vec3T<S>& inertia, const So3ErrorPointT<S>& p);

/// tau_ff above [N m]: the torque that keeps e_Omega's dynamics free of terms not proportional
/// to e_Omega (zero when Omega_d and its derivative are).
template <class S>
Vec3T<S> so3_feedforward_torque(const Vec3T<S>& inertia, const So3ErrorPointT<S>& p);

/// The exact error rates (de_R/dt, de_Omega/dt) of the rigid body under the torque tau [N m],
/// from the kinematics and Euler's equation directly (no SDC form): what the pair must match.
template <class S>
Vec6T<S> so3_error_rates(const Vec3T<S>& inertia, const So3ErrorPointT<S>& p, const Vec3T<S>& tau);

/// sigma_min of the 6 x 6 matrix [B, AB] [-]. For the attitude pairs here (A's upper right
/// block is the only path from u to the first three states) the pair is controllable iff it
/// is > 0; it is the distance of [B, AB] to the nearest rank-deficient matrix. For pairs of
/// so3_attitude_sdc's shape (A = [[0, E], [0, A22]], B = [0; D], D diagonal) it is the root of a
/// 3 x 3 Schur complement's least eigenvalue (Newton, derivation in the source); any other pair,
/// or a step that does not settle, gets the 6 x 6 Gram matrix's eigenvalues.
template <class S>
S controllability_sigma_min(const SDCPairT<S>& pair);

/// The same, with the Newton iteration started from sigma_hint^2 [-] (e.g. the previous control
/// step's value: along a maneuver it moves little between steps, and the iteration converges
/// from either side of the root, so a close start saves most of its 3 x 3 eigenproblems). A
/// hint outside the bracket (0.01, 1) min_i D_ii starts from 0, as the overload above does (near
/// a rank loss, where only the start at 0 resolves sigma below sqrt(eps)).
template <class S>
S controllability_sigma_min(const SDCPairT<S>& pair, S sigma_hint);

}  // namespace vpflip
