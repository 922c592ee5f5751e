// The three plants (plant/): each derivative is its model's right-hand side, and measure()
// gives the controller eq. 5 states, R and the rate of R's kinematics consistently.
#include <gtest/gtest.h>

#include <vpflip/model.hpp>
#include <vpflip/plant/euler.hpp>
#include <vpflip/plant/paper_eq7.hpp>
#include <vpflip/plant/rigid_body.hpp>
#include <vpflip/so3.hpp>

#include <cmath>

using namespace vpflip;

namespace {

State sample_state() {
  State x;
  x << 0.1, -0.2, 0.3, 0.4, -0.3, 0.2, 0.5, 0.6, -0.7, 0.8, -0.9, 1.0;
  return x;
}

plant::ActuatorCommand command() {
  plant::ActuatorCommand u;
  u.wrench << 5.0, 0.01, -0.02, 0.003;
  return u;
}

}  // namespace

TEST(PaperEq7Plant, DerivativeIsEq7AndRTurnsWithTheEulerRates) {
  const auto p = QuadrotorParams::paper();
  const plant::PaperEq7 plant(p);
  const State x = sample_state();
  const Mat3 R = so3::exp(Vec3(0.2, 0.1, -0.3));
  const auto s = plant.initial_state(x, R);
  plant::PaperEq7::Derivative d;
  plant.derivative(0.0, s, command(), d);
  State xdot;
  Mat3 Rdot;
  PaperSO3Model(p).rhs(SO3ModelState{x, R}, command().wrench, xdot, Rdot);
  EXPECT_EQ(d.y_dot, xdot);
  EXPECT_LT((s.R * so3::hat(d.omega) - Rdot).norm(), 1e-15);
  control::Measurement m;
  plant.measure(s, m);
  EXPECT_EQ(m.x, x);
  EXPECT_EQ(m.R, R);
  EXPECT_EQ(m.omega, Vec3(x.segment<3>(kEulerRate)));
}

TEST(EulerPlant, DerivativeIsEq6AndTheMeasuredRIsRzyxWithItsBodyRate) {
  const auto p = QuadrotorParams::paper();
  const plant::Euler plant(p);
  const State x = sample_state();
  const auto s = plant.initial_state(x, Mat3::Identity());
  plant::Euler::Derivative d;
  plant.derivative(0.0, s, command(), d);
  EXPECT_EQ(d.y_dot, EulerModel(p).rhs(x, command().wrench));
  EXPECT_EQ(d.omega, Vec3::Zero());  // R is not integrated
  control::Measurement m;
  plant.measure(s, m);
  EXPECT_EQ(m.R, so3::from_euler_zyx(x.segment<3>(kEuler)));
  // omega is the body rate of R_ZYX(xi2(t)): Rdot = R hat(omega), checked by finite differences
  const double h = 1e-6;
  const Mat3 Rp = so3::from_euler_zyx(x.segment<3>(kEuler) + h * x.segment<3>(kEulerRate));
  const Mat3 Rm = so3::from_euler_zyx(x.segment<3>(kEuler) - h * x.segment<3>(kEulerRate));
  EXPECT_LT(((Rp - Rm) / (2 * h) - m.R * so3::hat(m.omega)).norm(), 1e-8);
}

TEST(RigidBodyPlant, DerivativeIsTheRigidBodyAndMeasureKeepsTheAnglesContinuous) {
  const auto p = QuadrotorParams::paper();
  const plant::RigidBody plant(p);
  const State x = sample_state();
  const auto s = plant.initial_state(x, so3::from_euler_zyx(x.segment<3>(kEuler)));
  plant::RigidBody::Derivative d;
  plant.derivative(0.0, s, command(), d);
  RigidBodyDerivative rd;
  RigidBodyModel(p).rhs(RigidBodyState::from_state(x), command().wrench, rd);
  EXPECT_LT((d.y_dot.segment<3>(plant::RigidBody::kVelocity) - rd.velocity_dot).norm(), 1e-15);
  EXPECT_LT((d.y_dot.segment<3>(plant::RigidBody::kOmega) - rd.omega_dot).norm(), 1e-12);
  control::Measurement m;
  m.x = x;
  plant.measure(s, m);
  EXPECT_LT((m.x - x).cwiseAbs().maxCoeff(), 1e-12);  // from_state and to_state are inverse
  // Past +pi in roll the measured phi continues (3.2 rad, not 3.2 - 2 pi) from the last one.
  auto turned = s;
  turned.R = so3::from_euler_zyx(3.2, 0.0, 0.0);
  m.x(kPhi) = 3.1;
  plant.measure(turned, m);
  EXPECT_NEAR(m.x(kPhi), 3.2, 1e-12);
}
