// RK4 of any plant (sim/integrator.hpp): fourth order on the Euclidean part and on R (RK4 on
// the matrix ODE), exact for a constant rate with the Lie-group step, stays on SO(3) there.
#include <gtest/gtest.h>

#include <vpflip/sim/integrator.hpp>
#include <vpflip/so3.hpp>

#include <cmath>

using namespace vpflip;

namespace {

/// A closed-form plant: y = (q, qdot) of an undamped oscillator qddot = -w0^2 q, and R spun
/// at the constant body rate Omega: q(t) = cos(w0 t), R(t) = exp(t hat(Omega)).
class Oscillator {
 public:
  static constexpr int kDim = 2;
  static constexpr bool kIntegratesAttitude = true;
  using State = plant::PlantState<kDim>;
  using Derivative = plant::PlantDerivative<kDim>;
  static constexpr double kW0 = 3.0;  // [rad/s]
  const Vec3 omega{0.7, -1.1, 2.3};   // [rad/s]

  void derivative(double /*t*/, const State& s, const plant::ActuatorCommand&, Derivative& d) const {
    d.y_dot << s.y(1), -kW0 * kW0 * s.y(0);
    d.omega = omega;
  }
};

struct Errors {
  double y, R;
};

Errors errors_at_one_second(int steps, sim::AttitudeIntegrator integ) {
  const Oscillator p;
  Oscillator::State s;
  s.y << 1.0, 0.0;
  const double h = 1.0 / steps;
  for (int k = 0; k < steps; ++k) sim::rk4_step(p, k * h, h, {}, integ, s);
  const Mat3 R_exact = so3::exp(p.omega);
  const Eigen::Vector2d y_exact(std::cos(Oscillator::kW0), -Oscillator::kW0 * std::sin(Oscillator::kW0));
  return {(s.y - y_exact).norm(), (s.R - R_exact).norm()};
}

}  // namespace

TEST(Rk4Step, HalvingTheStepDividesTheErrorBySixteen) {
  const Errors e1 = errors_at_one_second(100, sim::AttitudeIntegrator::kRk4);
  const Errors e2 = errors_at_one_second(200, sim::AttitudeIntegrator::kRk4);
  EXPECT_NEAR(e1.y / e2.y, 16.0, 1.0) << e1.y << " " << e2.y;
  EXPECT_NEAR(e1.R / e2.R, 16.0, 1.0) << e1.R << " " << e2.R;
  EXPECT_GT(e2.R, 1e-12);  // RK4 on the matrix ODE is not exact: it is the order that is checked
}

TEST(Rk4Step, TheLieGroupStepIsExactForAConstantRateAndStaysOnSo3) {
  const Errors e = errors_at_one_second(50, sim::AttitudeIntegrator::kLieGroup);
  EXPECT_LT(e.R, 1e-13);
  const Errors coarse = errors_at_one_second(50, sim::AttitudeIntegrator::kRk4);
  EXPECT_GT(coarse.R, 100 * e.R);
  EXPECT_EQ(e.y, errors_at_one_second(50, sim::AttitudeIntegrator::kRk4).y);  // y is RK4 either way
}

namespace {

/// A closed-form plant whose derivative depends on R and whose rate varies in time: the
/// oscillator q'' = -w0^2 q (q(0) = 1) turns the body about the fixed axis e3 at the rate
/// p = q', so R(t) = Rz(q(t) - 1), and v' = p (R e1)_{x,y} gives v(t) = (sin phi, 1 - cos phi)
/// with phi = q(t) - 1. Every RK4 stage (of y and of R) enters the result, and the rotations
/// commute, so both attitude integrators are fourth order here.
class SpunOscillator {
 public:
  static constexpr int kDim = 4;  // q, p = q', v_x, v_y
  static constexpr bool kIntegratesAttitude = true;
  using State = plant::PlantState<kDim>;
  using Derivative = plant::PlantDerivative<kDim>;
  static constexpr double kW0 = 2.0;  // [rad/s]

  void derivative(double /*t*/, const State& s, const plant::ActuatorCommand&, Derivative& d) const {
    const Vec3 body_x = s.R.col(0);
    d.y_dot << s.y(1), -kW0 * kW0 * s.y(0), s.y(1) * body_x.x(), s.y(1) * body_x.y();
    d.omega = Vec3(0.0, 0.0, s.y(1));
  }
};

/// Errors in y and R after 1.5 s (a third of a turn of the oscillator) in `steps` RK4 steps.
Errors spun_errors(int steps, sim::AttitudeIntegrator integ) {
  const SpunOscillator p;
  SpunOscillator::State s;
  s.y << 1.0, 0.0, 0.0, 0.0;
  s.R.setIdentity();
  const double T = 1.5, h = T / steps;
  for (int k = 0; k < steps; ++k) sim::rk4_step(p, k * h, h, {}, integ, s);
  const double w = SpunOscillator::kW0, q = std::cos(w * T), phi = q - 1.0;
  Eigen::Vector4d y_exact(q, -w * std::sin(w * T), std::sin(phi), 1.0 - std::cos(phi));
  return {(s.y - y_exact).norm(), (s.R - so3::from_euler_zyx(0.0, 0.0, phi)).norm()};
}

}  // namespace

TEST(Rk4Step, BothAttitudeIntegratorsAreFourthOrderWhenTheDerivativeDependsOnR) {
  for (auto integ : {sim::AttitudeIntegrator::kRk4, sim::AttitudeIntegrator::kLieGroup}) {
    const Errors e1 = spun_errors(80, integ), e2 = spun_errors(160, integ), e3 = spun_errors(320, integ);
    const bool lie = integ == sim::AttitudeIntegrator::kLieGroup;
    // Measured at 80, 160, 320 steps: y 16.00 and 16.00 (RK4 on the matrix ODE), 15.98 and 15.99
    // (Lie group); R 16.48 and 16.24 (RK4), 17.58 and 16.83 (Lie group, nearing 16 from above).
    EXPECT_NEAR(e1.y / e2.y, 16.0, 1.0) << lie << " " << e1.y << " " << e2.y;
    EXPECT_NEAR(e2.y / e3.y, 16.0, 1.0) << lie << " " << e2.y << " " << e3.y;
    EXPECT_NEAR(e1.R / e2.R, 16.0, 2.5) << lie << " " << e1.R << " " << e2.R;
    EXPECT_NEAR(e2.R / e3.R, 16.0, 1.5) << lie << " " << e2.R << " " << e3.R;
    EXPECT_GT(e3.y, 1e-13);  // above round-off: the ratios measure the truncation error
    EXPECT_GT(e3.R, 1e-13);
  }
}
