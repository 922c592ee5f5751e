#pragma once
/// @file model/euler.hpp
/// Eq. 6: the Euler-angle model of section 2 with J(xi2) = W^T I W and the Coriolis matrix C
/// (Luukkonen 2011, ZYX angles), and the Euler-rate matrix W that maps xi2dot to body rates.
/// Models hold a copy of validated parameters and are immutable; rhs() allocates nothing.

#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip {

/// Euler-rate matrix W(xi2) with body rates nu = W xi2dot (Luukkonen 2011, ZYX angles):
/// W = [[1, 0, -s_theta], [0, c_phi, s_phi c_theta], [0, -s_phi, c_phi c_theta]].
Mat3 euler_rate_matrix(const Vec3& euler);
/// Time derivative of W along xi2dot.
Mat3 euler_rate_matrix_dot(const Vec3& euler, const Vec3& euler_rate);
/// J(xi2) = W^T I W, the inertia matrix of eq. 4 in Euler coordinates [kg m^2].
Mat3 euler_inertia_matrix(const Vec3& inertia, const Vec3& euler);
/// Coriolis matrix C(xi2, xi2dot) of eq. 4 in Luukkonen's (2011) closed form [kg m^2/s].
/// Satisfies Jdot - 2C skew-symmetric and equals the Christoffel-symbol form of J.
Mat3 coriolis_matrix(const Vec3& inertia, const Vec3& euler, const Vec3& euler_rate);
/// True where J(xi2) and W(xi2) are singular: |cos theta| < kEulerSingularityCos (or theta is
/// not finite).
bool euler_singular(const Vec3& euler);

/// The generalized torque conjugate to the Euler angles (the tau_B of eq. 4 in Luukkonen's
/// convention) that does the same work as the body torque tau_body: W(xi2)^T tau_body [N m].
/// With it, EulerModel and RigidBodyModel describe the same motion.
Vec3 generalized_torque_from_body(const Vec3& euler, const Vec3& tau_body);

/// Eq. 6: the Euler-angle state-space model. Input u = (T, tau_phi, tau_theta, tau_psi).
/// tau_B enters as the generalized torque conjugate to xi2 (eq. 4), as in Luukkonen (2011).
class EulerModel {
 public:
  explicit EulerModel(const QuadrotorParams& params);

  /// xdot = f(x, u), eq. 6. Throws InvalidArgument when J(xi2) is singular
  /// (|cos theta| < kEulerSingularityCos: the Euler-angle singularity the paper's geometric
  /// design avoids).
  void rhs(const State& x, const Wrench& u, State& xdot) const;
  State rhs(const State& x, const Wrench& u) const;

  /// Translational acceleration of eqs. 3/6 with a given thrust direction (unit vector) [m/s^2].
  Vec3 translational_acceleration(const Vec3& thrust_dir, double thrust, const Vec3& velocity) const;
  /// Euler accelerations J^-1 (tau - C xi2dot) of eqs. 4/6 [rad/s^2].
  Vec3 euler_acceleration(const Vec3& euler, const Vec3& euler_rate, const Vec3& tau) const;

  const QuadrotorParams& params() const { return params_; }

 private:
  QuadrotorParams params_;
};

}  // namespace vpflip
