#include <vpflip/constants.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/rigid_body.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

namespace vpflip {

State RigidBodyState::to_state() const {
  State x;
  const Vec3 euler = so3::to_euler_zyx(R);
  x.segment<3>(kPosition) = position;
  x.segment<3>(kEuler) = euler;
  x.segment<3>(kVelocity) = velocity;
  const Mat3 W = euler_rate_matrix(euler);
  if (euler_singular(euler)) {
    // Gimbal lock: W is rank 2 and the Euler rates are not unique; take the minimum-norm ones.
    x.segment<3>(kEulerRate) = W.jacobiSvd(Eigen::ComputeFullU | Eigen::ComputeFullV).solve(omega);
  } else {
    x.segment<3>(kEulerRate) = W.partialPivLu().solve(omega);
  }
  return x;
}

RigidBodyState RigidBodyState::from_state(const State& x) {
  RigidBodyState s;
  s.position = x.segment<3>(kPosition);
  s.velocity = x.segment<3>(kVelocity);
  s.R = so3::from_euler_zyx(x.segment<3>(kEuler));
  s.omega = euler_rate_matrix(x.segment<3>(kEuler)) * x.segment<3>(kEulerRate);
  return s;
}

RigidBodyModel::RigidBodyModel(const QuadrotorParams& params) : params_(params) { params_.validate(); }

void RigidBodyModel::rhs(const RigidBodyState& s, const Wrench& u, RigidBodyDerivative& d) const {
  require_finite("position", s.position);
  require_finite("velocity", s.velocity);
  require_finite("rotation R", s.R);
  require_finite("body rate omega", s.omega);
  require_finite("wrench u", u);
  d.position_dot = s.velocity;
  d.velocity_dot = (u(kThrust) / params_.mass) * s.R.col(2) -
                   params_.drag.cwiseProduct(s.velocity) / params_.mass;
  d.velocity_dot.z() -= params_.gravity;
  d.R_dot = s.R * so3::hat(s.omega);
  const Vec3 Iw = params_.inertia.cwiseProduct(s.omega);
  d.omega_dot = (u.segment<3>(kTauPhi) - s.omega.cross(Iw)).cwiseQuotient(params_.inertia);
}

double RigidBodyModel::kinetic_energy(const RigidBodyState& s) const {
  return 0.5 * params_.mass * s.velocity.squaredNorm() +
         0.5 * s.omega.dot(params_.inertia.cwiseProduct(s.omega));
}

Vec3 RigidBodyModel::angular_momentum(const RigidBodyState& s) const {
  return s.R * params_.inertia.cwiseProduct(s.omega);
}

}  // namespace vpflip
