#pragma once
// Shared fixtures of the model tests (tests/cpp/model/test_*.cpp): the paper's and an asymmetric
// inertia (Ixx != Iyy, so that a swapped Ixx/Iyy typo is visible), random Euler points, body
// rates from eq. 1 by finite differences, classical RK4 for the Euler and the rigid-body model,
// a state from its four parts, and the message of bad input (error_of / EXPECT_HAS, from
// error_text.hpp).

#include "error_text.hpp"
#include "numbers.hpp"

#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/so3.hpp>
#include <vpflip/types.hpp>

#include <algorithm>
#include <functional>
#include <random>

namespace vpflip::test_support {

inline QuadrotorParams paper() { return QuadrotorParams::paper(); }

inline QuadrotorParams asymmetric() {
  QuadrotorParams p = QuadrotorParams::paper();
  p.inertia = Vec3(4.0e-3, 6.0e-3, 8.8e-3);
  p.validate();
  return p;
}

inline QuadrotorParams drag_free(QuadrotorParams p) {
  p.drag.setZero();
  return p;
}

// A random Euler-angle configuration with |cos(theta)| >= 0.1 and random rates.
struct EulerPoint {
  Vec3 q, qd;
};
inline EulerPoint random_point(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-kPi, kPi), ut(-1.47, 1.47), r(-3.0, 3.0);
  return {Vec3(u(rng), ut(rng), u(rng)), Vec3(r(rng), r(rng), r(rng))};
}

// Body rates of R_ZYX(q(t)) by finite differences of eq. 1: Omega = vee(R^T Rdot). Column i
// of this map is W's column i, independent of euler_rate_matrix().
inline Mat3 W_from_eq1(const Vec3& q) {
  const double h = 1e-6;
  Mat3 W;
  const Mat3 R = so3::from_euler_zyx(q);
  for (int i = 0; i < 3; ++i) {
    const Vec3 d = h * Vec3::Unit(i);
    W.col(i) = so3::vee(R.transpose() * (so3::from_euler_zyx(q + d) - so3::from_euler_zyx(q - d)) / (2 * h));
  }
  return W;
}

inline State rk4(const std::function<State(const State&)>& f, const State& x, double dt) {
  const State k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2), k4 = f(x + dt * k3);
  return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// Classical RK4 on (p, v, R, Omega) with the model's rhs, R re-projected onto SO(3) after
// each step.
inline RigidBodyState rk4(const RigidBodyModel& m, const RigidBodyState& s, const Wrench& u, double dt) {
  auto add = [](const RigidBodyState& a, const RigidBodyDerivative& d, double h) {
    RigidBodyState b = a;
    b.position += h * d.position_dot;
    b.velocity += h * d.velocity_dot;
    b.R += h * d.R_dot;
    b.omega += h * d.omega_dot;
    return b;
  };
  RigidBodyDerivative k1, k2, k3, k4;
  m.rhs(s, u, k1);
  m.rhs(add(s, k1, 0.5 * dt), u, k2);
  m.rhs(add(s, k2, 0.5 * dt), u, k3);
  m.rhs(add(s, k3, dt), u, k4);
  RigidBodyState n = s;
  n.position += dt / 6 * (k1.position_dot + 2 * k2.position_dot + 2 * k3.position_dot + k4.position_dot);
  n.velocity += dt / 6 * (k1.velocity_dot + 2 * k2.velocity_dot + 2 * k3.velocity_dot + k4.velocity_dot);
  n.R = so3::project(s.R + dt / 6 * (k1.R_dot + 2 * k2.R_dot + 2 * k3.R_dot + k4.R_dot));
  n.omega += dt / 6 * (k1.omega_dot + 2 * k2.omega_dot + 2 * k3.omega_dot + k4.omega_dot);
  return n;
}

inline State make_state(const Vec3& pos, const Vec3& q, const Vec3& v, const Vec3& qd) {
  State x;
  x << pos, q, v, qd;
  return x;
}

/// A random state of eq. 5 in S: positions, velocities and rates in [-3, 3], phi and psi in
/// [-pi, pi], |theta| <= 1.2 (cos theta >= 0.36, away from the Euler singularity).
template <class S>
StateT<S> random_state_in(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State x;
  for (int i = 0; i < kStateDim; ++i) x(i) = 3.0 * u(rng);
  x(kPhi) = kPi * u(rng);
  x(kTheta) = 1.2 * u(rng);
  x(kPsi) = kPi * u(rng);
  return x.cast<S>();
}

/// A random wrench in S: |T| <= 10 N, |tau_phi|, |tau_theta| <= 0.5 N m, |tau_psi| <= 0.1 N m.
template <class S>
WrenchT<S> random_wrench_in(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Wrench(10.0 * u(rng), 0.5 * u(rng), 0.5 * u(rng), 0.1 * u(rng)).cast<S>();
}

/// The largest difference of a float state derivative from the double one, each 3-block
/// (velocity, Euler rate, acceleration, Euler acceleration) relative to max(|block|, 1).
inline double float_block_error(const StateT<float>& f, const State& d) {
  double worst = 0.0;
  for (int b = 0; b < 4; ++b) {
    const double scale = std::max(d.segment<3>(3 * b).norm(), 1.0);
    worst = std::max(worst, (f.segment<3>(3 * b).cast<double>() - d.segment<3>(3 * b)).norm() / scale);
  }
  return worst;
}

}  // namespace vpflip::test_support
