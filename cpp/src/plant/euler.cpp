#include <vpflip/plant/euler.hpp>
#include <vpflip/so3.hpp>

namespace vpflip::plant {

Euler::State Euler::initial_state(const vpflip::State& x0, const Mat3& /*R0*/) const {
  State s;
  s.y = x0;
  s.R = so3::from_euler_zyx(x0.segment<3>(kEuler));
  return s;
}

void Euler::derivative(double /*t*/, const State& s, const ActuatorCommand& u, Derivative& d) const {
  model_.rhs(s.y, u.wrench, d.y_dot);  // eq. 6
  d.omega.setZero();                   // R is not integrated: it is R_ZYX(xi2)
}

void Euler::measure(const State& s, control::Measurement& m) const {
  const Vec3 euler = s.y.segment<3>(kEuler);
  m.x = s.y;
  m.R = so3::from_euler_zyx(euler);
  m.omega = euler_rate_matrix(euler) * s.y.segment<3>(kEulerRate);
}

}  // namespace vpflip::plant
