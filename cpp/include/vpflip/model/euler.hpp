#pragma once
/// @file model/euler.hpp
/// Eq. 6: the Euler-angle model of section 2 with J(xi2) = W^T I W and the Coriolis matrix C
/// (Luukkonen 2011, ZYX angles), and the Euler-rate matrix W that maps xi2dot to body rates.
/// Models hold a copy of validated parameters and are immutable; rhs() allocates nothing.
///
/// Scalar: the functions and EulerModelT<S> exist for S = float and double (instantiated in
/// euler.cpp); EulerModel is the double one. Parameters stay double and are converted to S once,
/// at construction. try_ forms never throw; the throwing forms exist only with exceptions.

#include <vpflip/constants.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip {

/// Euler-rate matrix W(xi2) with body rates nu = W xi2dot (Luukkonen 2011, ZYX angles):
/// W = [[1, 0, -s_theta], [0, c_phi, s_phi c_theta], [0, -s_phi, c_phi c_theta]].
template <class S> Mat3T<S> euler_rate_matrix(const Vec3T<S>& euler);
/// Time derivative of W along xi2dot.
template <class S> Mat3T<S> euler_rate_matrix_dot(const Vec3T<S>& euler, const Vec3T<S>& euler_rate);
/// J(xi2) = W^T I W, the inertia matrix of eq. 4 in Euler coordinates [kg m^2].
template <class S> Mat3T<S> euler_inertia_matrix(const Vec3T<S>& inertia, const Vec3T<S>& euler);
/// Coriolis matrix C(xi2, xi2dot) of eq. 4 in Luukkonen's (2011) closed form [kg m^2/s].
/// Satisfies Jdot - 2C skew-symmetric and equals the Christoffel-symbol form of J.
template <class S>
Mat3T<S> coriolis_matrix(const Vec3T<S>& inertia, const Vec3T<S>& euler, const Vec3T<S>& euler_rate);
/// True where J(xi2) and W(xi2) are singular: |cos theta| < ScalarThresholds<S>::
/// euler_singularity_cos (kEulerSingularityCos in double), or theta is not finite.
template <class S> bool euler_singular(const Vec3T<S>& euler);
/// J(xi2)^-1 and C(xi2, xi2dot) together, from one evaluation of the roll and pitch sines and
/// cosines (the same values as euler_inertia_matrix(...).inverse() and coriolis_matrix). False,
/// with both NaN, where euler_singular(euler).
template <class S>
bool try_euler_inertia_inverse_and_coriolis(const Vec3T<S>& inertia, const Vec3T<S>& euler,
                                            const Vec3T<S>& euler_rate, Mat3T<S>& J_inv,
                                            Mat3T<S>& C) noexcept;

/// The generalized torque conjugate to the Euler angles (the tau_B of eq. 4 in Luukkonen's
/// convention) that does the same work as the body torque tau_body: W(xi2)^T tau_body [N m].
/// With it, EulerModel and RigidBodyModel describe the same motion.
template <class S> Vec3T<S> generalized_torque_from_body(const Vec3T<S>& euler, const Vec3T<S>& tau_body);

// Eigen expressions as arguments: evaluated into the fixed-size type of their scalar.
template <class D>
Mat3T<typename D::Scalar> euler_rate_matrix(const Eigen::MatrixBase<D>& euler) {
  return euler_rate_matrix<typename D::Scalar>(Vec3T<typename D::Scalar>(euler));
}
template <class D1, class D2>
Mat3T<typename D1::Scalar> euler_rate_matrix_dot(const Eigen::MatrixBase<D1>& euler,
                                                 const Eigen::MatrixBase<D2>& euler_rate) {
  using S = typename D1::Scalar;
  return euler_rate_matrix_dot<S>(Vec3T<S>(euler), Vec3T<S>(euler_rate));
}
template <class D1, class D2>
Mat3T<typename D1::Scalar> euler_inertia_matrix(const Eigen::MatrixBase<D1>& inertia,
                                                const Eigen::MatrixBase<D2>& euler) {
  using S = typename D1::Scalar;
  return euler_inertia_matrix<S>(Vec3T<S>(inertia), Vec3T<S>(euler));
}
template <class D1, class D2, class D3>
Mat3T<typename D1::Scalar> coriolis_matrix(const Eigen::MatrixBase<D1>& inertia,
                                           const Eigen::MatrixBase<D2>& euler,
                                           const Eigen::MatrixBase<D3>& euler_rate) {
  using S = typename D1::Scalar;
  return coriolis_matrix<S>(Vec3T<S>(inertia), Vec3T<S>(euler), Vec3T<S>(euler_rate));
}
template <class D>
bool euler_singular(const Eigen::MatrixBase<D>& euler, typename D::Scalar* = nullptr) {
  return euler_singular<typename D::Scalar>(Vec3T<typename D::Scalar>(euler));
}
template <class D1, class D2>
Vec3T<typename D1::Scalar> generalized_torque_from_body(const Eigen::MatrixBase<D1>& euler,
                                                        const Eigen::MatrixBase<D2>& tau_body) {
  using S = typename D1::Scalar;
  return generalized_torque_from_body<S>(Vec3T<S>(euler), Vec3T<S>(tau_body));
}

/// Eq. 6: the Euler-angle state-space model. Input u = (T, tau_phi, tau_theta, tau_psi).
/// tau_B enters as the generalized torque conjugate to xi2 (eq. 4), as in Luukkonen (2011).
template <class S>
class EulerModelT {
 public:
  using Scalar = S;
  /// Copies the parameters. With exceptions: validates them (InvalidArgument); without:
  /// records the result in valid().
  explicit EulerModelT(const QuadrotorParams& params);

  /// False when the parameters given at construction were invalid (only without exceptions).
  bool valid() const noexcept { return valid_; }

  /// xdot = f(x, u), eq. 6, never throwing. False (xdot NaN) when x or u is not finite, J(xi2)
  /// is singular (euler_singular(): the Euler-angle singularity the paper's geometric design
  /// avoids) or the model is not valid().
  bool try_rhs(const StateT<S>& x, const WrenchT<S>& u, StateT<S>& xdot) const noexcept;
  /// Euler accelerations J^-1 (tau - C xi2dot) of eqs. 4/6 [rad/s^2]; false (NaN) where J(xi2)
  /// is singular.
  bool try_euler_acceleration(const Vec3T<S>& euler, const Vec3T<S>& euler_rate, const Vec3T<S>& tau,
                              Vec3T<S>& acc) const noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// xdot = f(x, u), eq. 6. Throws InvalidArgument when x or u is not finite or J(xi2) is
  /// singular (|cos theta| < kEulerSingularityCos in double).
  void rhs(const StateT<S>& x, const WrenchT<S>& u, StateT<S>& xdot) const;
  StateT<S> rhs(const StateT<S>& x, const WrenchT<S>& u) const;
  /// Euler accelerations J^-1 (tau - C xi2dot) of eqs. 4/6 [rad/s^2]; throws InvalidArgument
  /// where J(xi2) is singular.
  Vec3T<S> euler_acceleration(const Vec3T<S>& euler, const Vec3T<S>& euler_rate, const Vec3T<S>& tau) const;
#endif

  /// Translational acceleration of eqs. 3/6 with a given thrust direction (unit vector) [m/s^2].
  Vec3T<S> translational_acceleration(const Vec3T<S>& thrust_dir, S thrust, const Vec3T<S>& velocity) const;

  const QuadrotorParams& params() const { return params_; }

 private:
  QuadrotorParams params_;
  bool valid_ = true;
  S mass_ = S(0), gravity_ = S(0);  ///< [kg], [m/s^2]
  Vec3T<S> drag_ = Vec3T<S>::Zero(), inertia_ = Vec3T<S>::Zero();  ///< [kg/s], [kg m^2]
};
using EulerModel = EulerModelT<double>;

#define VPFLIP_EULER_EXTERN(S)                                                                  \
  extern template Mat3T<S> euler_rate_matrix<S>(const Vec3T<S>&);                               \
  extern template Mat3T<S> euler_rate_matrix_dot<S>(const Vec3T<S>&, const Vec3T<S>&);          \
  extern template Mat3T<S> euler_inertia_matrix<S>(const Vec3T<S>&, const Vec3T<S>&);           \
  extern template Mat3T<S> coriolis_matrix<S>(const Vec3T<S>&, const Vec3T<S>&, const Vec3T<S>&); \
  extern template bool euler_singular<S>(const Vec3T<S>&);                                      \
  extern template bool try_euler_inertia_inverse_and_coriolis<S>(                               \
      const Vec3T<S>&, const Vec3T<S>&, const Vec3T<S>&, Mat3T<S>&, Mat3T<S>&) noexcept;        \
  extern template Vec3T<S> generalized_torque_from_body<S>(const Vec3T<S>&, const Vec3T<S>&);   \
  extern template class EulerModelT<S>;
VPFLIP_EULER_EXTERN(float)
VPFLIP_EULER_EXTERN(double)
#undef VPFLIP_EULER_EXTERN

}  // namespace vpflip
