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
