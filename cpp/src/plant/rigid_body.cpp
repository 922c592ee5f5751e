#include <vpflip/model/euler.hpp>
#include <vpflip/plant/rigid_body.hpp>

namespace vpflip::plant {

RigidBodyState RigidBody::to_model_state(const State& s) {
  RigidBodyState rb;
  rb.position = s.y.segment<3>(kPosition);
  rb.velocity = s.y.segment<3>(kVelocity);
  rb.R = s.R;
  rb.omega = s.y.segment<3>(kOmega);
  return rb;
}

RigidBody::State RigidBody::initial_state(const vpflip::State& x0, const Mat3& R0) const {
  State s;
  s.y.segment<3>(kPosition) = x0.segment<3>(vpflip::kPosition);
  s.y.segment<3>(kVelocity) = x0.segment<3>(vpflip::kVelocity);
  // The body rate from the initial Euler rates, Omega = W(xi2) xi2dot.
  s.y.segment<3>(kOmega) = euler_rate_matrix(x0.segment<3>(kEuler)) * x0.segment<3>(kEulerRate);
  s.R = R0;
  return s;
}

void RigidBody::derivative(double /*t*/, const State& s, const ActuatorCommand& u, Derivative& d) const {
  RigidBodyDerivative rd;
  model_.rhs(to_model_state(s), u.wrench, rd);
  d.y_dot.segment<3>(kPosition) = rd.position_dot;
  d.y_dot.segment<3>(kVelocity) = rd.velocity_dot;
  d.y_dot.segment<3>(kOmega) = rd.omega_dot;
  d.omega = s.y.segment<3>(kOmega);
}

void RigidBody::measure(const State& s, control::Measurement& m) const {
  const RigidBodyState rb = to_model_state(s);
  vpflip::State x = rb.to_state();
  // Continuous Euler angles for the controller and the log: phi and psi are only defined mod 2 pi.
  x(kPhi) = unwrap_angle(x(kPhi), m.x(kPhi));
  x(kPsi) = unwrap_angle(x(kPsi), m.x(kPsi));
  m.x = x;
  m.R = s.R;
  m.omega = rb.omega;
}

}  // namespace vpflip::plant
