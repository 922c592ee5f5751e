#pragma once
/// @file sim/integrator.hpp
/// One classical RK4 step of any plant (plant/plant.hpp) with the input held (zero-order hold):
/// RK4 on the Euclidean part y, and R by RK4 on its matrix ODE Rdot = R hat(omega) (as the
/// paper does) or by the Lie-group step, which keeps R on SO(3).

#include <vpflip/plant/plant.hpp>
#include <vpflip/sim/config.hpp>
#include <vpflip/so3.hpp>

namespace vpflip::sim {

namespace detail {

/// R hat(w), column by column: (R hat(w)) e_j = R (w x e_j). The same entries as the product
/// R * so3::hat(w) (whose terms with hat's zeros are exact zeros) for half its multiplications;
/// the matrix ODE's stages form it seven times per step.
inline Mat3 times_hat(const Mat3& R, const Vec3& w) {
  Mat3 P;
  P.col(0) = R.col(1) * w(2) - R.col(2) * w(1);
  P.col(1) = R.col(2) * w(0) - R.col(0) * w(2);
  P.col(2) = R.col(0) * w(1) - R.col(1) * w(0);
  return P;
}

}  // namespace detail

/// Advances `s` from t to t + h [s] under the held command u.
/// kRk4: classical RK4 on the matrix ODE (stage k_i = R_i hat(w_i), R_{i+1} = R + c h k_i).
/// kLieGroup: stages R exp(c h hat(w_i)) and the step R exp(h hat(w_bar)), w_bar the RK4 mean
/// rate, so R never leaves SO(3). Plants that do not integrate R keep it unchanged.
template <class Plant>
void rk4_step(const Plant& plant, double t, double h, const plant::ActuatorCommand& u,
              AttitudeIntegrator integrator, typename Plant::State& s) {
  using State = typename Plant::State;
  using Derivative = typename Plant::Derivative;
  constexpr bool kAttitude = Plant::kIntegratesAttitude;
  const bool lie = integrator == AttitudeIntegrator::kLieGroup;
  Derivative d1, d2, d3, d4;
  State s2, s3, s4;
  plant.derivative(t, s, u, d1);
  s2.y = s.y + 0.5 * h * d1.y_dot;
  if constexpr (kAttitude) {
    s2.R = lie ? so3::lie_step(s.R, d1.omega, 0.5 * h)
               : Mat3(s.R + 0.5 * h * detail::times_hat(s.R, d1.omega));
  } else {
    s2.R = s.R;
  }
  plant.derivative(t + 0.5 * h, s2, u, d2);
  s3.y = s.y + 0.5 * h * d2.y_dot;
  if constexpr (kAttitude) {
    s3.R = lie ? so3::lie_step(s.R, d2.omega, 0.5 * h)
               : Mat3(s.R + 0.5 * h * detail::times_hat(s2.R, d2.omega));
  } else {
    s3.R = s.R;
  }
  plant.derivative(t + 0.5 * h, s3, u, d3);
  s4.y = s.y + h * d3.y_dot;
  if constexpr (kAttitude) {
    s4.R = lie ? so3::lie_step(s.R, d3.omega, h) : Mat3(s.R + h * detail::times_hat(s3.R, d3.omega));
  } else {
    s4.R = s.R;
  }
  plant.derivative(t + h, s4, u, d4);
  s.y += (h / 6.0) * (d1.y_dot + 2.0 * d2.y_dot + 2.0 * d3.y_dot + d4.y_dot);
  if constexpr (kAttitude) {
    if (lie) {
      s.R = so3::lie_step(s.R, (d1.omega + 2.0 * d2.omega + 2.0 * d3.omega + d4.omega) / 6.0, h);
    } else {
      s.R += (h / 6.0) * (detail::times_hat(s.R, d1.omega) + 2.0 * detail::times_hat(s2.R, d2.omega) +
                          2.0 * detail::times_hat(s3.R, d3.omega) + detail::times_hat(s4.R, d4.omega));
    }
  }
}

}  // namespace vpflip::sim
