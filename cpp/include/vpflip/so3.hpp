#pragma once
/// @file so3.hpp
/// SO(3) toolkit: hat/vee, exp/log, projection, ZYX Euler angles <-> R, Lee's error function
/// Psi (eq. 28), the geometric errors e_R and e_Omega (section 3) and the Lie-group step.
/// All functions are allocation-free and work on fixed-size types.
///
/// Scalar: every function exists for S = float and S = double (templates deduced from the
/// arguments, defined and instantiated in so3.cpp; the functions of plain scalars are overloads).
/// The double ones compute exactly what they did before templating. Tolerances and series
/// thresholds have one value per scalar (So3Thresholds<S>, ScalarThresholds<S>).
///
/// Errors: a function with a precondition has a non-throwing form try_f(..., out) that returns
/// false, and sets out to NaN, where f would throw; it never throws and needs neither exceptions
/// nor the heap (the flight computer's form). The throwing form f (InvalidArgument naming the
/// quantity and its value) exists only when exceptions are enabled (VPFLIP_HAS_EXCEPTIONS).
/// Functions without a precondition (hat, vee, orthogonality_error, is_rotation, thrust
/// direction, unwrap_angle, lee_attitude_error) never throw in any build.

#include <vpflip/constants.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/types.hpp>

namespace vpflip::so3 {

namespace fwd {
template <class T>
struct TypeIdentity {
  using type = T;
};
/// A scalar parameter that takes its type from the matrix arguments (no deduction from it).
template <class T>
using Nondeduced = typename TypeIdentity<T>::type;
}  // namespace fwd

/// Series thresholds of exp/log and the Jacobians [rad] for scalar S (see so3.cpp for why).
template <class S>
struct So3Thresholds;
template <>
struct So3Thresholds<double> {
  static constexpr double exp_series = 1e-4;
  static constexpr double log_series = 1e-4;
  static constexpr double jacobian_series = 1e-3;
};
template <>
struct So3Thresholds<float> {
  /// Taylor series of sin(t)/t and (1 - cos t)/t^2 to t^4 below 0.2 rad: the first dropped
  /// terms, t^6/5040 and t^6/40320, stay below eps_f/8 there; above, the cancellation in
  /// 1 - cos t costs at most eps_f / (1 - cos 0.2) ~ 50 eps_f relative in a term of size
  /// 0.02, i.e. ~eps_f absolute in R. With the double value 1e-4 a float exp near
  /// |w| = 1e-3 would lose 6 % of its second-order term to that cancellation.
  static constexpr float exp_series = 0.2f;
  /// theta / sin(theta) has no cancellation, so only the branch point matters: at 1e-4 the
  /// dropped series term 31 t^6 / 15120 ~ 2e-27 is far below eps_f, as in double.
  static constexpr float log_series = 1e-4f;
  /// Same reasoning as exp_series for (1 - cos t)/t^2 and (t - sin t)/t^3 (dropped terms
  /// below eps_f/8 at 0.2 rad).
  static constexpr float jacobian_series = 0.2f;
};

/// hat: R^3 -> so(3), hat(w) v = w x v (section 2, after eq. 2).
template <class S> Mat3T<S> hat(const Vec3T<S>& w);
/// vee: so(3) -> R^3, the inverse of hat; uses the skew part of M (no check).
template <class S> Vec3T<S> vee(const Mat3T<S>& M);

/// Exponential map exp(hat(w)) by Rodrigues' formula; Taylor series below
/// |w| = So3Thresholds<S>::exp_series [rad]. False when w is not finite.
template <class S> bool try_exp(const Vec3T<S>& w, Mat3T<S>& R);
/// Logarithm: the rotation vector w in the closed ball |w| <= pi with exp(w) = R.
/// Small-angle series near the identity; near pi the axis is taken from the symmetric part
/// (R + R^T)/2 so the result stays accurate up to and at pi. False when R is not a rotation
/// (is_rotation with the default tolerance).
template <class S> bool try_log(const Mat3T<S>& R, Vec3T<S>& w);

/// The nearest rotation in the Frobenius norm (polar decomposition via SVD; det fixed to +1).
template <class S> Mat3T<S> project(const Mat3T<S>& M);

/// Orthogonality defect ||R^T R - I||_F.
template <class S> S orthogonality_error(const Mat3T<S>& R);
/// True when R is finite, ||R^T R - I||_F <= tol and det R > 0. The default tolerance is
/// ScalarThresholds<S>::rotation_tolerance (kRotationTolerance = 1e-6 in double).
template <class S>
bool is_rotation(const Mat3T<S>& R,
                 fwd::Nondeduced<S> tol = ScalarThresholds<S>::rotation_tolerance);

/// R_ZYX(phi, theta, psi) of eq. 1: body to inertial, R = Rz(psi) Ry(theta) Rx(phi).
/// False when an angle is not finite.
template <class S>
bool try_from_euler_zyx(fwd::Nondeduced<S> phi, fwd::Nondeduced<S> theta,
                        fwd::Nondeduced<S> psi, Mat3T<S>& R);
/// ZYX Euler angles (phi, theta, psi) of R with theta in [-pi/2, pi/2] and phi, psi in
/// [-pi, pi]. At the gimbal lock (|cos theta| < ScalarThresholds<S>::gimbal_lock_cos,
/// kGimbalLockCos in double) psi is set to 0 and phi absorbs the rest.
/// from_euler_zyx(to_euler_zyx(R)) = R to round-off everywhere, the lock included.
/// False when R is not a rotation.
template <class S> bool try_to_euler_zyx(const Mat3T<S>& R, Vec3T<S>& euler);
/// Third column of R_ZYX(phi, theta, psi), the thrust direction of eqs. 3, 6 and 40.
Vec3 thrust_direction_zyx(double phi, double theta, double psi);
Vec3T<float> thrust_direction_zyx(float phi, float theta, float psi);

/// Lee's attitude error function, eq. 28: Psi = 2 - sqrt(tr(R_d^T R) + 1). In [0, 2];
/// 0 at R = R_d, 2 at a 180-degree error. tr + 1 is clamped at 0 against round-off.
/// False when R or R_d is not a rotation (as for attitude_error and angular_velocity_error).
template <class S> bool try_psi_error(const Mat3T<S>& R, const Mat3T<S>& Rd, S& psi);

/// Geometric attitude error of section 3:
/// e_R = vee(R_d^T R - R^T R_d) / (2 sqrt(tr(R_d^T R) + 1)).
/// The denominator vanishes at a 180-degree error; it is floored at `denominator_floor`
/// (reading "e_R_floor", docs/readings.md), so e_R stays finite everywhere. e_R is the
/// gradient of Psi along R hat(Omega) (eq. 29): dPsi/dt = e_R . Omega. For R = R_d exp(hat(t a))
/// it equals sin(t/2) a (|e_R| <= 1); within ~5e-7 rad of a half turn (denominator below the
/// default floor) it falls to 2 sin(t) a / floor, and to 0 at an exact half turn.
/// denominator_floor must be > 0 (false otherwise, and when R or R_d is not a rotation).
template <class S>
bool try_attitude_error(const Mat3T<S>& R, const Mat3T<S>& Rd, fwd::Nondeduced<S> denominator_floor,
                        Vec3T<S>& e_R);

/// try_psi_error and try_attitude_error in one: R and R_d checked once, R_d^T R formed once.
/// False (psi and e_R NaN) when either would be.
template <class S>
bool try_psi_and_attitude_error(const Mat3T<S>& R, const Mat3T<S>& Rd,
                                fwd::Nondeduced<S> denominator_floor, S& psi, Vec3T<S>& e_R);

/// Angular-velocity error of section 3: e_Omega = Omega - R^T R_d Omega_d [rad/s].
/// False when R or R_d is not a rotation or a rate is not finite.
template <class S>
bool try_angular_velocity_error(const Mat3T<S>& R, const Mat3T<S>& Rd, const Vec3T<S>& Omega,
                                const Vec3T<S>& Omega_d, Vec3T<S>& e_Omega);

/// Lie-group step: R exp(hat(Omega) dt), Omega body rate [rad/s] held over dt [s], followed by
/// one Newton-Schulz re-orthonormalisation so round-off does not accumulate: |det R - 1| and
/// ||R^T R - I|| stay at round-off level (~1e-15 in double) over 10^6 steps. False when R,
/// Omega, dt or Omega dt is not finite.
template <class S>
bool try_lie_step(const Mat3T<S>& R, const Vec3T<S>& Omega, fwd::Nondeduced<S> dt, Mat3T<S>& out);

/// Right Jacobian of exp: exp(w + d) = exp(w) exp(Jr(w) d) + O(|d|^2) (series below
/// So3Thresholds<S>::jacobian_series). False when w is not finite.
template <class S> bool try_right_jacobian(const Vec3T<S>& w, Mat3T<S>& Jr);
/// Inverse of the right Jacobian: log(exp(w) exp(d)) = w + Jr^-1(w) d + O(|d|^2), |w| < 2 pi
/// (false otherwise or when w is not finite).
template <class S> bool try_right_jacobian_inverse(const Vec3T<S>& w, Mat3T<S>& Jr_inv);

/// The angle equivalent to `angle` (mod 2 pi) nearest to `reference` [rad].
double unwrap_angle(double angle, double reference);
float unwrap_angle(float angle, float reference);

/// Lee's attitude error e_R = 1/2 vee(R_d^T R - R^T R_d) (Lee, Leok & McClamroch 2010, eq. 10),
/// without the paper's denominator [-].
template <class S> Vec3T<S> lee_attitude_error(const Mat3T<S>& R, const Mat3T<S>& Rd);

#if VPFLIP_HAS_EXCEPTIONS
// ---- Throwing forms (host, Python): InvalidArgument where the try_ form returns false -----

/// exp(hat(w)); throws InvalidArgument when w is not finite.
template <class S> Mat3T<S> exp(const Vec3T<S>& w);
/// log(R); throws InvalidArgument when R is not a rotation (require_rotation).
template <class S> Vec3T<S> log(const Mat3T<S>& R);
/// Throws InvalidArgument naming `name` and R when R is not a rotation (see is_rotation).
template <class S>
void require_rotation(const char* name, const Mat3T<S>& R,
                      fwd::Nondeduced<S> tol = ScalarThresholds<S>::rotation_tolerance);
/// R_ZYX(phi, theta, psi) of eq. 1; throws InvalidArgument when an angle is not finite.
Mat3 from_euler_zyx(double phi, double theta, double psi);
Mat3T<float> from_euler_zyx(float phi, float theta, float psi);
template <class S> Mat3T<S> from_euler_zyx(const Vec3T<S>& euler);
/// ZYX Euler angles of R; throws InvalidArgument when R is not a rotation.
template <class S> Vec3T<S> to_euler_zyx(const Mat3T<S>& R);
/// Psi of eq. 28; throws InvalidArgument when R or R_d is not a rotation.
template <class S> S psi_error(const Mat3T<S>& R, const Mat3T<S>& Rd);
/// e_R of section 3; throws InvalidArgument when R or R_d is not a rotation or the floor <= 0.
template <class S>
Vec3T<S> attitude_error(const Mat3T<S>& R, const Mat3T<S>& Rd,
                        fwd::Nondeduced<S> denominator_floor = ScalarThresholds<S>::e_R_floor);
/// e_Omega of section 3; throws InvalidArgument when R or R_d is not a rotation or a rate is
/// not finite.
template <class S>
Vec3T<S> angular_velocity_error(const Mat3T<S>& R, const Mat3T<S>& Rd, const Vec3T<S>& Omega,
                                const Vec3T<S>& Omega_d);
/// R exp(hat(Omega) dt) re-orthonormalised; throws InvalidArgument on non-finite input.
template <class S> Mat3T<S> lie_step(const Mat3T<S>& R, const Vec3T<S>& Omega, fwd::Nondeduced<S> dt);
/// Jr(w); throws InvalidArgument when w is not finite.
template <class S> Mat3T<S> right_jacobian(const Vec3T<S>& w);
/// Jr^-1(w), |w| < 2 pi; throws InvalidArgument otherwise.
template <class S> Mat3T<S> right_jacobian_inverse(const Vec3T<S>& w);
#endif

// ---- Eigen expressions as arguments (e.g. so3::exp(angle * axis), so3::hat(x.segment<3>(9))):
// evaluated into the fixed-size type of their scalar and passed on. An argument that already is
// that type takes the overload above (an exact match).
namespace fwd {
template <class D>
using V3 = Vec3T<typename D::Scalar>;
template <class D>
using M3 = Mat3T<typename D::Scalar>;
}  // namespace fwd

template <class D>
fwd::M3<D> hat(const Eigen::MatrixBase<D>& w) {
  return hat<typename D::Scalar>(fwd::V3<D>(w));
}
template <class D>
fwd::V3<D> vee(const Eigen::MatrixBase<D>& M) {
  return vee<typename D::Scalar>(fwd::M3<D>(M));
}
template <class D>
fwd::M3<D> project(const Eigen::MatrixBase<D>& M) {
  return project<typename D::Scalar>(fwd::M3<D>(M));
}
template <class D>
typename D::Scalar orthogonality_error(const Eigen::MatrixBase<D>& R) {
  return orthogonality_error<typename D::Scalar>(fwd::M3<D>(R));
}
template <class D>
bool is_rotation(const Eigen::MatrixBase<D>& R,
                 typename D::Scalar tol = ScalarThresholds<typename D::Scalar>::rotation_tolerance) {
  return is_rotation<typename D::Scalar>(fwd::M3<D>(R), tol);
}
template <class D1, class D2>
fwd::V3<D1> lee_attitude_error(const Eigen::MatrixBase<D1>& R, const Eigen::MatrixBase<D2>& Rd) {
  return lee_attitude_error<typename D1::Scalar>(fwd::M3<D1>(R), fwd::M3<D1>(Rd));
}

#if VPFLIP_HAS_EXCEPTIONS
template <class D>
fwd::M3<D> exp(const Eigen::MatrixBase<D>& w) {
  return exp<typename D::Scalar>(fwd::V3<D>(w));
}
template <class D>
fwd::V3<D> log(const Eigen::MatrixBase<D>& R) {
  return log<typename D::Scalar>(fwd::M3<D>(R));
}
template <class D>
void require_rotation(const char* name, const Eigen::MatrixBase<D>& R,
                      typename D::Scalar tol = ScalarThresholds<typename D::Scalar>::rotation_tolerance) {
  require_rotation<typename D::Scalar>(name, fwd::M3<D>(R), tol);
}
template <class D>
fwd::M3<D> from_euler_zyx(const Eigen::MatrixBase<D>& euler) {
  return from_euler_zyx<typename D::Scalar>(fwd::V3<D>(euler));
}
template <class D>
fwd::V3<D> to_euler_zyx(const Eigen::MatrixBase<D>& R) {
  return to_euler_zyx<typename D::Scalar>(fwd::M3<D>(R));
}
template <class D1, class D2>
typename D1::Scalar psi_error(const Eigen::MatrixBase<D1>& R, const Eigen::MatrixBase<D2>& Rd) {
  return psi_error<typename D1::Scalar>(fwd::M3<D1>(R), fwd::M3<D1>(Rd));
}
template <class D1, class D2>
fwd::V3<D1> attitude_error(const Eigen::MatrixBase<D1>& R, const Eigen::MatrixBase<D2>& Rd,
                              typename D1::Scalar denominator_floor =
                                  ScalarThresholds<typename D1::Scalar>::e_R_floor) {
  return attitude_error<typename D1::Scalar>(fwd::M3<D1>(R), fwd::M3<D1>(Rd), denominator_floor);
}
template <class D1, class D2, class D3, class D4>
fwd::V3<D1> angular_velocity_error(const Eigen::MatrixBase<D1>& R, const Eigen::MatrixBase<D2>& Rd,
                                      const Eigen::MatrixBase<D3>& Omega,
                                      const Eigen::MatrixBase<D4>& Omega_d) {
  return angular_velocity_error<typename D1::Scalar>(fwd::M3<D1>(R), fwd::M3<D1>(Rd),
                                                     fwd::V3<D1>(Omega), fwd::V3<D1>(Omega_d));
}
template <class D1, class D2>
fwd::M3<D1> lie_step(const Eigen::MatrixBase<D1>& R, const Eigen::MatrixBase<D2>& Omega,
                        typename D1::Scalar dt) {
  return lie_step<typename D1::Scalar>(fwd::M3<D1>(R), fwd::V3<D1>(Omega), dt);
}
template <class D>
fwd::M3<D> right_jacobian(const Eigen::MatrixBase<D>& w) {
  return right_jacobian<typename D::Scalar>(fwd::V3<D>(w));
}
template <class D>
fwd::M3<D> right_jacobian_inverse(const Eigen::MatrixBase<D>& w) {
  return right_jacobian_inverse<typename D::Scalar>(fwd::V3<D>(w));
}
#endif

// ---- The instantiations (so3.cpp) --------------------------------------------------------
#define VPFLIP_SO3_EXTERN(S)                                                                   \
  extern template Mat3T<S> hat<S>(const Vec3T<S>&);                                            \
  extern template Vec3T<S> vee<S>(const Mat3T<S>&);                                            \
  extern template bool try_exp<S>(const Vec3T<S>&, Mat3T<S>&);                                 \
  extern template bool try_log<S>(const Mat3T<S>&, Vec3T<S>&);                                 \
  extern template Mat3T<S> project<S>(const Mat3T<S>&);                                        \
  extern template S orthogonality_error<S>(const Mat3T<S>&);                                   \
  extern template bool is_rotation<S>(const Mat3T<S>&, S);                                     \
  extern template bool try_from_euler_zyx<S>(S, S, S, Mat3T<S>&);                              \
  extern template bool try_to_euler_zyx<S>(const Mat3T<S>&, Vec3T<S>&);                        \
  extern template bool try_psi_error<S>(const Mat3T<S>&, const Mat3T<S>&, S&);                 \
  extern template bool try_attitude_error<S>(const Mat3T<S>&, const Mat3T<S>&, S, Vec3T<S>&);  \
  extern template bool try_angular_velocity_error<S>(const Mat3T<S>&, const Mat3T<S>&,         \
                                                     const Vec3T<S>&, const Vec3T<S>&,         \
                                                     Vec3T<S>&);                               \
  extern template bool try_lie_step<S>(const Mat3T<S>&, const Vec3T<S>&, S, Mat3T<S>&);        \
  extern template bool try_right_jacobian<S>(const Vec3T<S>&, Mat3T<S>&);                      \
  extern template bool try_right_jacobian_inverse<S>(const Vec3T<S>&, Mat3T<S>&);              \
  extern template Vec3T<S> lee_attitude_error<S>(const Mat3T<S>&, const Mat3T<S>&);
VPFLIP_SO3_EXTERN(float)
VPFLIP_SO3_EXTERN(double)
#undef VPFLIP_SO3_EXTERN

#if VPFLIP_HAS_EXCEPTIONS
#define VPFLIP_SO3_EXTERN_THROWING(S)                                                          \
  extern template Mat3T<S> exp<S>(const Vec3T<S>&);                                            \
  extern template Vec3T<S> log<S>(const Mat3T<S>&);                                            \
  extern template void require_rotation<S>(const char*, const Mat3T<S>&, S);                   \
  extern template Mat3T<S> from_euler_zyx<S>(const Vec3T<S>&);                                 \
  extern template Vec3T<S> to_euler_zyx<S>(const Mat3T<S>&);                                   \
  extern template S psi_error<S>(const Mat3T<S>&, const Mat3T<S>&);                            \
  extern template Vec3T<S> attitude_error<S>(const Mat3T<S>&, const Mat3T<S>&, S);             \
  extern template Vec3T<S> angular_velocity_error<S>(const Mat3T<S>&, const Mat3T<S>&,         \
                                                     const Vec3T<S>&, const Vec3T<S>&);        \
  extern template Mat3T<S> lie_step<S>(const Mat3T<S>&, const Vec3T<S>&, S);                   \
  extern template Mat3T<S> right_jacobian<S>(const Vec3T<S>&);                                 \
  extern template Mat3T<S> right_jacobian_inverse<S>(const Vec3T<S>&);
VPFLIP_SO3_EXTERN_THROWING(float)
VPFLIP_SO3_EXTERN_THROWING(double)
#undef VPFLIP_SO3_EXTERN_THROWING
#endif

}  // namespace vpflip::so3
