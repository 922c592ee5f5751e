#pragma once
/// @file model/rigid_body.hpp
/// Beyond the paper: the rigid body on SO(3) with body rates,
/// m vdot = T R e3 - m g e3 - D v, Rdot = R hat(Omega), I Omegadot + Omega x I Omega = tau.

#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip {

/// State of the rigid-body model: inertial position and velocity, attitude R (body to
/// inertial) and body angular velocity Omega.
struct RigidBodyState {
  Vec3 position = Vec3::Zero();  ///< [m]
  Vec3 velocity = Vec3::Zero();  ///< [m/s]
  Mat3 R = Mat3::Identity();     ///< body to inertial [-]
  Vec3 omega = Vec3::Zero();     ///< body angular velocity [rad/s]

  /// The 12 states of eq. 5: Euler angles from R (ZYX) and Euler rates W^-1 Omega
  /// (minimum-norm rates at the gimbal lock |cos theta| < kEulerSingularityCos, where they are
  /// not unique).
  State to_state() const;
  /// From the 12 states of eq. 5: R = R_ZYX(xi2), Omega = W(xi2) xi2dot.
  static RigidBodyState from_state(const State& x);
};

/// Derivative of a RigidBodyState.
struct RigidBodyDerivative {
  Vec3 position_dot = Vec3::Zero();
  Vec3 velocity_dot = Vec3::Zero();
  Mat3 R_dot = Mat3::Zero();
  Vec3 omega_dot = Vec3::Zero();
};

/// Rigid body on SO(3): m vdot = T R e3 - m g e3 - D v, Rdot = R hat(Omega),
/// I Omegadot + Omega x I Omega = tau (tau in the body frame) [SI].
class RigidBodyModel {
 public:
  explicit RigidBodyModel(const QuadrotorParams& params);
  void rhs(const RigidBodyState& s, const Wrench& u, RigidBodyDerivative& d) const;
  /// Kinetic energy 1/2 m |v|^2 + 1/2 Omega^T I Omega [J].
  double kinetic_energy(const RigidBodyState& s) const;
  /// Angular momentum in the inertial frame R I Omega [kg m^2/s].
  Vec3 angular_momentum(const RigidBodyState& s) const;
  const QuadrotorParams& params() const { return params_; }

 private:
  QuadrotorParams params_;
};

}  // namespace vpflip
